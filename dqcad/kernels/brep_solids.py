"""Exact B-rep handlers for extrusions and revolutions (registered when dqcad.kernels.brep loads).

The profile's edges become OCCT edges as they are: lines, circles and ellipses exactly, any
other smooth edge (a spiral) as a B-spline through its points; the face is extruded with
``BRepPrimAPI_MakePrism`` or revolved with ``BRepPrimAPI_MakeRevol``. The result is checked
against the mesh kernel's volume; on disagreement the generic fitted sweep is used instead.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dqcad.bodies.nodes import Loft, Sweep
from dqcad.bodies.solids import EndTreatedExtrusion, Extrusion, Polyhedron, Revolution
from dqcad.dsl.edges import ArcEdge, LineEdge
from dqcad.kernels.brep import brep_handler

#: Largest relative disagreement with the mesh volume accepted for an exact solid (the mesh is
#: a polygonal approximation within the chordal tolerance).
VOLUME_AGREEMENT = 0.02


def _edge(edge: Any, place: Any) -> Any:
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
    from OCP.GC import GC_MakeArcOfCircle, GC_MakeSegment
    from OCP.GeomAPI import GeomAPI_PointsToBSpline
    from OCP.gp import gp_Ax2, gp_Circ, gp_Dir, gp_Elips, gp_Pnt

    from dqcad.kernels.brep_occ import collections

    def pnt(p: Any) -> Any:
        return gp_Pnt(*map(float, place(np.asarray(p, dtype=float))))

    if isinstance(edge, LineEdge):
        return BRepBuilderAPI_MakeEdge(GC_MakeSegment(pnt(edge.p0), pnt(edge.p1)).Value()).Edge()
    if isinstance(edge, ArcEdge) and edge.is_circular and not edge.closed:
        mid = edge.evaluate(0.5)
        arc = GC_MakeArcOfCircle(pnt(edge.start), pnt(mid), pnt(edge.end)).Value()
        return BRepBuilderAPI_MakeEdge(arc).Edge()
    if isinstance(edge, ArcEdge) and edge.closed:
        a = np.array(edge.axes)
        u, sig, vt = np.linalg.svd(a)
        c = place(np.array(edge.center))
        major = place(np.array(edge.center) + u[:, 0]) - c
        normal = np.cross(place(np.array(edge.center) + u[:, 0]) - c,
                          place(np.array(edge.center) + u[:, 1]) - c)  # fmt: skip
        axes = gp_Ax2(gp_Pnt(*map(float, c)), gp_Dir(*map(float, normal)),
                      gp_Dir(*map(float, major)))  # fmt: skip
        if abs(sig[0] - sig[1]) <= 1e-12 * sig[0]:
            return BRepBuilderAPI_MakeEdge(gp_Circ(axes, float(sig[0]))).Edge()
        return BRepBuilderAPI_MakeEdge(gp_Elips(axes, float(sig[0]), float(sig[1]))).Edge()
    # any other smooth edge: a B-spline through dense points (within 1e-6 mm)
    pts = edge.evaluate(np.linspace(0.0, 1.0, 129))
    array = collections().Array1_gp_Pnt(1, len(pts))
    for i, p in enumerate(pts):
        array.SetValue(i + 1, pnt(p))
    curve = GeomAPI_PointsToBSpline(array, 3, 8, 2, 1e-6).Curve()
    return BRepBuilderAPI_MakeEdge(curve).Edge()


def profile_face(profile: Any, place: Any, origin: np.ndarray, normal: np.ndarray) -> Any:
    """The OCCT face of a profile mapped into 3D by ``place`` ((2,) -> (3,)), in the plane
    (origin, normal).

    Parameters
    ----------
    profile : Profile
    place : callable (ndarray (2,)) -> ndarray (3,)
        Maps a point of the profile's plane into 3D, mm.
    origin : ndarray, shape (3,), mm
    normal : ndarray, shape (3,)
        The face's plane.

    Returns
    -------
    OCP TopoDS_Face
        Bounded by the outer loop's wire, with the holes' wires.

    Raises
    ------
    KernelError
        When OCCT cannot make the edges, wires or face.
    """
    from dqcad.kernels import brep_occ as occ

    wires = [occ.wire_of_edges([_edge(e, place) for e in lp.edges]) for lp in profile.loops]
    return occ.planar_face(origin, normal, wires[0], wires[1:])


def _agrees(shape: Any, node: Any) -> bool:
    from dqcad.kernels import brep_occ as occ

    try:
        occ.check_solid(shape, "an exact solid")
    except Exception:  # noqa: BLE001 - any OCCT trouble: use the fitted sweep
        return False
    exact, mesh = occ.volume_of(shape), node.volume
    return abs(exact - mesh) <= VOLUME_AGREEMENT * mesh


@brep_handler.register(Extrusion)
def _extrusion(node: Extrusion, chordal: float, angular: float) -> Any:
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Vec

    z0 = float(node.z0)

    def place(p: np.ndarray) -> np.ndarray:
        return np.array([p[0], p[1], z0])

    face = profile_face(node.profile, place, np.array([0.0, 0.0, z0]), np.array([0.0, 0.0, 1.0]))
    shape = BRepPrimAPI_MakePrism(face, gp_Vec(0.0, 0.0, float(node.height))).Shape()
    if _agrees(shape, node):
        return shape
    return brep_handler.dispatch(Sweep)(node, chordal, angular)


@brep_handler.register(Revolution)
def _revolution(node: Revolution, chordal: float, angular: float) -> Any:
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeRevol
    from OCP.gp import gp_Ax1, gp_Dir, gp_Pnt

    def place(p: np.ndarray) -> np.ndarray:
        return np.array([p[0], 0.0, p[1]])

    face = profile_face(node.profile, place, np.zeros(3), np.array([0.0, -1.0, 0.0]))
    axis = gp_Ax1(gp_Pnt(0.0, 0.0, 0.0), gp_Dir(0.0, 0.0, 1.0))
    if node.angle >= 360.0:
        shape = BRepPrimAPI_MakeRevol(face, axis).Shape()
    else:
        shape = BRepPrimAPI_MakeRevol(face, axis, math.radians(float(node.angle))).Shape()
    if _agrees(shape, node):
        return shape
    return brep_handler.dispatch(Sweep)(node, chordal, angular)


@brep_handler.register(Polyhedron)
def _polyhedron(node: Polyhedron, chordal: float, angular: float) -> Any:
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
    from OCP.gp import gp_Pnt

    from dqcad.kernels import brep_occ as occ

    faces = []
    for polygon in node.faces:
        maker = BRepBuilderAPI_MakePolygon()
        for i in polygon:
            maker.Add(gp_Pnt(*map(float, node.vertices[i])))
        maker.Close()
        faces.append(BRepBuilderAPI_MakeFace(maker.Wire(), True).Face())
    size = float(np.ptp(node.vertices, axis=0).max())
    solid = occ.sew_solid([faces], 1e-7 * max(size, 1.0), "the polyhedron")
    occ.check_solid(solid, "the polyhedron")
    return solid


def _end_face_edges(shape: Any, z: float) -> list:
    """The edges of the planar faces of ``shape`` that lie in the plane at height ``z``."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Plane

    from dqcad.kernels import brep_occ as occ

    edges = []
    for face in occ.subshapes(shape, "face"):
        surface = BRepAdaptor_Surface(face)
        if surface.GetType() != GeomAbs_Plane:
            continue
        plane = surface.Plane()
        if abs(abs(plane.Axis().Direction().Z()) - 1.0) > 1e-12:
            continue
        if abs(plane.Location().Z() - z) > 1e-9 * max(1.0, abs(z)):
            continue
        edges += [e for e in occ.subshapes(face, "edge") if not BRep_Tool.Degenerated_s(e)]
    return edges


def _treated_prism(node: EndTreatedExtrusion) -> Any:
    """The exact prism of the untreated profile with OCCT's chamfer or fillet on its end edges.

    A 45 degree chamfer of size c and a fillet of radius r are the surfaces the inward-offset
    sections trace (planes and cones at the edges, tori where a fillet meets an arc).  Returns
    None when OCCT cannot make them.
    """
    from OCP.BRepFilletAPI import BRepFilletAPI_MakeChamfer, BRepFilletAPI_MakeFillet
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Vec
    from OCP.ShapeUpgrade import ShapeUpgrade_UnifySameDomain

    z0, z1 = float(node.z[0]), float(node.z[-1])

    def place(p: np.ndarray) -> np.ndarray:
        return np.array([p[0], p[1], z0])

    face = profile_face(node.base, place, np.array([0.0, 0.0, z0]), np.array([0.0, 0.0, 1.0]))
    shape = BRepPrimAPI_MakePrism(face, gp_Vec(0.0, 0.0, z1 - z0)).Shape()
    # arcs of one circle split by the profile's Booleans are one face for the treatment
    unify = ShapeUpgrade_UnifySameDomain(shape, True, True, False)
    unify.Build()
    shape = unify.Shape()
    for kind in ("chamfer", "fillet"):
        if kind == "chamfer":
            maker = BRepFilletAPI_MakeChamfer(shape)
        else:
            maker = BRepFilletAPI_MakeFillet(shape)
        count = 0
        for (what, size), z in zip(node.ends, (z0, z1), strict=True):
            if what != kind or size <= 0.0:
                continue
            for edge in _end_face_edges(shape, z):
                if maker.Contour(edge) == 0:  # Add takes the whole tangent chain
                    maker.Add(float(size), edge)
                    count += 1
        if not count:
            continue
        try:
            maker.Build()
        except Exception:  # noqa: BLE001 - OCCT's Standard_Failure: no exact treatment
            return None
        if not maker.IsDone():
            return None
        shape = maker.Shape()
    return shape


@brep_handler.register(EndTreatedExtrusion)
def _end_treated(node: EndTreatedExtrusion, chordal: float, angular: float) -> Any:
    """A chamfered or filleted extrusion: OCCT's exact treatment of the prism when straight.

    Otherwise (twisted or scaled) the fitted loft through the offset sections; its faces are
    checked for self-intersection, since sections whose edges differ are matched by
    resampling, and a folded result is refused rather than written.
    """
    from dqcad.errors import GeometryError
    from dqcad.kernels import brep_occ as occ

    if node.straight and node.base is not None and len(node.ends) == 2:
        shape = _treated_prism(node)
        if shape is not None and _agrees(shape, node):
            return shape
    shape = brep_handler.dispatch(Loft)(node, chordal, angular)
    fault = occ.argument_fault(shape, ("SelfInterMode",))
    if fault:
        raise GeometryError(
            f"expected a valid B-rep for the chamfered or filleted extrusion, got {fault} "
            "where its offset sections change their edges; export .stl or .3mf, or use a "
            "smaller chamfer or fillet"
        )
    return shape
