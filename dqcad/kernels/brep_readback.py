"""What keeps a B-rep whole through OCCT's STEP reader (FreeCAD's too): section edges that stay
on their faces, and shells that are not read inside out.

A STEP file stores no edge tolerance.  OCCT's reader (FreeCAD's too) gives every edge the
confusion tolerance, :data:`READER_TOLERANCE`, and raises it only to the deviation it samples
between the edge's 3D curve and its curves on the faces (a couple of dozen points).  The
analysis behind FreeCAD's check (``BOPAlgo_ArgumentAnalyzer``) finds the true maximum, so an
edge whose curves deviate by more than the reader's floor anywhere between its samples is read
back off its face (InvalidCurveOnSurface).  OCCT's Booleans approximate an intersection's 3D
curve and its two pcurves to about that floor (1.6e-7 mm where a cylinder cuts a saddle sheet),
and the edges that survive the writer do not survive the reader.

:func:`tighten_sections` rebuilds each such edge from points on the true intersection: every
sample of the edge is moved onto both surfaces by Newton's method, and the 3D curve and the two
pcurves interpolate those points at one set of chord-length parameters, densely enough that they
agree within half the reader's floor.

The reader also orients every closed shell by classifying the point at infinity, probing from
the shell's first face; :func:`readable_orientation` starts a shell from a face whose probe
gets it right.
"""

from __future__ import annotations

import numpy as np

#: OCCT's confusion tolerance, mm: the tolerance the STEP reader starts every edge at.
READER_TOLERANCE: float = 1e-7

#: An edge is rebuilt when its curves deviate by more than this, mm: half the reader's floor.
TIGHTEN_ABOVE: float = 0.5 * READER_TOLERANCE

#: Points of a rebuilt edge: the first count, doubled until the curves agree.
POINT_COUNTS: tuple[int, ...] = (65, 129, 257, 513, 1025, 2049, 4097)

#: Newton steps that put a sample on both surfaces (it starts within about 1e-7 mm).
NEWTON_STEPS: int = 6


def _arrays():
    """(HArray1 of gp_Pnt, of gp_Pnt2d, of double, edge -> faces map) for OCP 8 and 7.9."""
    try:
        from OCP.collections import HArray1_double, HArray1_gp_Pnt, HArray1_gp_Pnt2d
        from OCP.collections import (
            IndexedDataMap_TopoDS_Shape_List_TopoDS_Shape_TopTools_ShapeMapHasher as EdgeFaces,
        )
    except ImportError:
        from OCP.TColgp import TColgp_HArray1OfPnt as HArray1_gp_Pnt
        from OCP.TColgp import TColgp_HArray1OfPnt2d as HArray1_gp_Pnt2d
        from OCP.TColStd import TColStd_HArray1OfReal as HArray1_double
        from OCP.TopTools import TopTools_IndexedDataMapOfShapeListOfShape as EdgeFaces
    return HArray1_gp_Pnt, HArray1_gp_Pnt2d, HArray1_double, EdgeFaces


def _deviation(edge, face, samples: int) -> float:
    """Largest distance, mm, between an edge's 3D curve and its curve on a face, sampled."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve

    curve, on_face = BRepAdaptor_Curve(edge), BRepAdaptor_Curve(edge, face)
    first, last = curve.FirstParameter(), curve.LastParameter()
    return max(curve.Value(t).Distance(on_face.Value(t)) for t in np.linspace(first, last, samples))


def _on_both(surfaces, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u1, v1, u2, v2) moved by minimum-norm Newton steps until S1(u1, v1) = S2(u2, v2), and
    that common point."""
    from OCP.gp import gp_Pnt, gp_Vec

    point, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()

    def d1(surface, u, v):
        surface.D1(float(u), float(v), point, du, dv)
        return np.array(point.Coord()), np.array([du.Coord(), dv.Coord()]).T

    for step in range(NEWTON_STEPS + 1):
        p1, j1 = d1(surfaces[0], uv[0], uv[1])
        p2, j2 = d1(surfaces[1], uv[2], uv[3])
        gap = p1 - p2
        if step == NEWTON_STEPS or float(np.linalg.norm(gap)) < 1e-11:
            break
        jacobian = np.hstack([j1, -j2])  # (3, 4): the minimum-norm step J^T (J J^T)^-1 gap
        uv = uv - jacobian.T @ np.linalg.solve(jacobian @ jacobian.T, gap)
    return uv, 0.5 * (p1 + p2)


def _rebuild(edge, faces, count: int):
    """The edge's 3D curve and its two pcurves through ``count`` intersection points, or None."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Curve2d
    from OCP.Geom2dAPI import Geom2dAPI_Interpolate
    from OCP.GeomAPI import GeomAPI_Interpolate
    from OCP.gp import gp_Pnt, gp_Pnt2d

    points3, points2, reals, _ = _arrays()
    curve = BRepAdaptor_Curve(edge)
    first, last = curve.FirstParameter(), curve.LastParameter()
    plane_curves = [BRepAdaptor_Curve2d(edge, face) for face in faces]
    surfaces = [BRep_Tool.Surface_s(face) for face in faces]
    uvs, xyz = [], []
    for t in np.linspace(first, last, count):
        a, b = plane_curves[0].Value(t), plane_curves[1].Value(t)
        uv, p = _on_both(surfaces, np.array([a.X(), a.Y(), b.X(), b.Y()]))
        uvs.append(uv)
        xyz.append(p)
    xyz, uvs = np.array(xyz), np.array(uvs)
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))])
    if chord[-1] <= 0.0 or np.any(np.diff(chord) <= 1e-12 * chord[-1]):
        return None
    parameters = first + (last - first) * chord / chord[-1]
    at = reals(1, count)
    space = points3(1, count)
    planes = [points2(1, count), points2(1, count)]
    for i in range(count):
        at.SetValue(i + 1, float(parameters[i]))
        space.SetValue(i + 1, gp_Pnt(*map(float, xyz[i])))
        planes[0].SetValue(i + 1, gp_Pnt2d(float(uvs[i, 0]), float(uvs[i, 1])))
        planes[1].SetValue(i + 1, gp_Pnt2d(float(uvs[i, 2]), float(uvs[i, 3])))
    spatial = GeomAPI_Interpolate(space, at, False, 1e-12)
    spatial.Perform()
    flat = [Geom2dAPI_Interpolate(plane, at, False, 1e-12) for plane in planes]
    for interpolation in flat:
        interpolation.Perform()
    if not spatial.IsDone() or not all(i.IsDone() for i in flat):
        return None
    return spatial.Curve(), [i.Curve() for i in flat], (first, last)


def _install(edge, faces, curves) -> None:
    """Put a 3D curve and its pcurves on an edge, in place, over the edge's range."""
    from OCP.BRep import BRep_Builder, BRep_Tool

    builder, tolerance = BRep_Builder(), BRep_Tool.Tolerance_s(edge)
    spatial, flat, (first, last) = curves
    builder.UpdateEdge(edge, spatial, tolerance)
    for face, plane_curve in zip(faces, flat, strict=True):
        builder.UpdateEdge(edge, plane_curve, face, tolerance)
    builder.Range(edge, first, last)


def _current(edge, faces):
    """The edge's present 3D curve, pcurves and range, to put back if a rebuild is worse."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepAdaptor import BRepAdaptor_Curve

    curve = BRepAdaptor_Curve(edge)
    first, last = curve.FirstParameter(), curve.LastParameter()
    spatial = BRep_Tool.Curve_s(edge, first, last)
    flat = [BRep_Tool.CurveOnSurface_s(edge, face, first, last) for face in faces]
    return spatial, flat, (first, last)


def _section_edges(shape, samples: int) -> list:
    """(edge, its two faces, deviation) of every edge of a shape worth rebuilding."""
    from OCP.BRep import BRep_Tool
    from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
    from OCP.TopExp import TopExp
    from OCP.TopoDS import TopoDS

    *_, edge_faces = _arrays()
    found = edge_faces()
    TopExp.MapShapesAndAncestors_s(shape, TopAbs_EDGE, TopAbs_FACE, found)
    edges = []
    for index in range(1, found.Extent() + 1):
        edge = TopoDS.Edge(found.FindKey(index))
        faces = []
        for face in found.FindFromIndex(index):
            if not any(face.IsSame(f) for f in faces):
                faces.append(TopoDS.Face(face))
        if (
            len(faces) != 2
            or BRep_Tool.Degenerated_s(edge)
            or not edge.Location().IsIdentity()
            or BRep_Tool.Curve_s(edge, 0.0, 1.0) is None
        ):
            continue
        deviation = max(_deviation(edge, face, samples) for face in faces)
        if deviation > TIGHTEN_ABOVE:
            edges.append((edge, faces, deviation))
    return edges


def tighten_sections(shape, samples: int = 200) -> tuple:
    """Rebuild every edge between two faces whose curves deviate by more than
    :data:`TIGHTEN_ABOVE` from each other, from points on both faces' surfaces.

    The edges are rebuilt on a copy of the shape's topology (the operands' cached shapes are
    not touched).  An edge keeps its curves when the rebuilt ones do not deviate less (checked
    at ``samples`` points on each face), and seams, degenerate edges and edges with a location
    of their own are left as they are.

    Parameters
    ----------
    shape : TopoDS_Shape
        A Boolean's result.
    samples : int
        Points per edge at which deviations are measured.

    Returns
    -------
    shape : TopoDS_Shape
        The shape itself when no edge needed it, else the copy with rebuilt edges.
    rebuilt : int
        How many edges were rebuilt.
    """
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy
    from OCP.TopoDS import TopoDS

    found = _section_edges(shape, samples)
    if not found:
        return shape, 0
    copy = BRepBuilderAPI_Copy(shape, False, False)  # new topology, shared geometry
    rebuilt = 0
    for edge, faces, before in found:
        edge = TopoDS.Edge(copy.ModifiedShape(edge))
        faces = [TopoDS.Face(copy.ModifiedShape(face)) for face in faces]
        kept, best, count = _current(edge, faces), before, POINT_COUNTS[0]
        while count <= POINT_COUNTS[-1]:
            curves = _rebuild(edge, faces, count)
            if curves is None:
                break
            _install(edge, faces, curves)
            now = max(_deviation(edge, face, samples) for face in faces)
            if now < best:
                kept, best = curves, now
            if best <= TIGHTEN_ABOVE:
                break
            # a cubic interpolant's error falls as the fourth power of its spacing
            factor = (now / TIGHTEN_ABOVE) ** 0.25 * 1.2 if now < before else 2.0
            count = next((c for c in POINT_COUNTS if c >= count * factor), POINT_COUNTS[-1] + 1)
        _install(edge, faces, kept)
        rebuilt += best < before
    return copy.Shape(), rebuilt


def _classified_outside(solid) -> bool:
    """Whether OCCT's solid classifier puts the point at infinity outside the solid."""
    from OCP.BRepClass3d import BRepClass3d_SolidClassifier
    from OCP.TopAbs import TopAbs_OUT

    classifier = BRepClass3d_SolidClassifier(solid)
    classifier.PerformInfinitePoint(1e-7)
    return classifier.State() == TopAbs_OUT


def readable_orientation(shape):
    """The shape with each one-shell solid's faces reordered so that a STEP reader keeps it.

    OCCT's STEP reader (FreeCAD's too) orients every closed shell it reads by classifying the
    point at infinity, which probes along the normal of the shell's first face; a probe that
    grazes other faces (a thread's flank, whose normal ray crosses the next ridge) calls it
    inside, and the reader turns a correct solid inside out.  A solid the classifier already
    gets right is kept as it is; otherwise its shell is rebuilt starting from the first face,
    planes tried first, whose probe gets it right.  The faces, their orientations and the
    solid are unchanged.

    Parameters
    ----------
    shape : TopoDS_Shape
        A solid or a compound of solids (anything else is returned as it is; a solid with
        voids too).

    Returns
    -------
    TopoDS_Shape
    """
    from OCP.BRep import BRep_Builder
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_SurfaceType
    from OCP.TopAbs import TopAbs_COMPOUND, TopAbs_FACE, TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS, TopoDS_Compound, TopoDS_Iterator, TopoDS_Shell, TopoDS_Solid

    from dqcad.kernels.brep_occ import subshapes

    builder = BRep_Builder()

    def reordered(solid):
        if len(subshapes(solid, "shell")) != 1 or _classified_outside(solid):
            return solid
        faces, explorer = [], TopExp_Explorer(solid, TopAbs_FACE)
        while explorer.More():
            faces.append(TopoDS.Face(explorer.Current()))
            explorer.Next()
        plane = GeomAbs_SurfaceType.GeomAbs_Plane
        flat = [i for i, f in enumerate(faces) if BRepAdaptor_Surface(f).GetType() == plane]
        for first in flat + [i for i in range(len(faces)) if i not in flat]:
            shell = TopoDS_Shell()
            builder.MakeShell(shell)
            for face in [faces[first]] + faces[:first] + faces[first + 1 :]:
                builder.Add(shell, face)
            shell.Closed(True)
            candidate = TopoDS_Solid()
            builder.MakeSolid(candidate)
            builder.Add(candidate, shell)
            if _classified_outside(candidate):
                return candidate
        return solid

    if shape.ShapeType() == TopAbs_SOLID:
        return reordered(TopoDS.Solid(shape))
    if shape.ShapeType() != TopAbs_COMPOUND:
        return shape
    children, iterator = [], TopoDS_Iterator(shape)
    while iterator.More():
        children.append(iterator.Value())
        iterator.Next()
    if not children or any(child.ShapeType() != TopAbs_SOLID for child in children):
        return shape
    compound = TopoDS_Compound()
    builder.MakeCompound(compound)
    for child in children:
        builder.Add(compound, reordered(TopoDS.Solid(child)))
    return compound
