"""B-rep of an ISO thread from its one section and the screw motion (no Boolean, no mesh samples).

A thread is the section perpendicular to its axis (crest arc, flank spiral, root arc, flank
spiral; see :func:`dqcad.parts.thread_section`) carried by the screw motion of one pitch per
turn, its ridge depth blending linearly over the run-outs.  Each section edge sweeps one face
per stretch of constant blend (run-out, full depth, run-out): a B-spline fitted by least squares
to the exact surface, with knots from the motion's structure (a fixed number of spans per turn,
doubled until the measured deviation is within the B-rep tolerance), never from the mesh.

The faces share their boundary curves exactly: every boundary curve is fitted once, with its
end points fixed at the exact corners, and both faces that meet along it take its poles.  The
planar end caps are bounded by the same curves, so the shell is sewn at a tolerance of
1e-7 of the part's size.  Few poles keep OCCT's checks (and FreeCAD's) fast.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.errors import GeometryError
from dqcad.kernels import brep_occ as occ
from dqcad.kernels.brep_fit import SplineAxis, SplineSurface, _least_squares

__all__ = ["ScrewFaces", "screw_thread_solid"]

#: Fractions of a turn where the basic profile's flanks meet its crest and root flats (the
#: section at z = 0, crest centred on angle 0), as in :mod:`dqcad.parts.threads`.
KINKS = (1.0 / 16.0, 6.0 / 16.0, 10.0 / 16.0, 15.0 / 16.0)

#: Degrees of the faces: across the section (u) and along the screw motion (v).
DEGREE_U, DEGREE_V = 3, 5

#: Spans per turn along the motion to start from (a uniform quintic B-spline needs more than
#: 4 per turn to follow a helix: at 2 per turn the least-squares fit misses it entirely; at 5 it
#: is within 3e-4 of the radius), and refinement rounds (each adds half the spans).
SPANS_PER_TURN, ROUNDS = 5, 4

#: Spans across each section edge to start from: crest arc, flank spiral, root arc, flank.
SPANS_ACROSS = (1, 2, 2, 2)


@dataclass(frozen=True)
class ScrewFaces:
    """The solid of a thread and what its faces are.

    Attributes
    ----------
    shape : TopoDS_Solid
    faces : int
        Fitted B-spline faces (the two planar caps are exact and not counted).
    deviation : float
        Largest distance, mm, measured between the faces and the exact surface, at points
        between the fitted ones.
    poles : int
        Poles of all fitted faces together.
    sides : list of TopoDS_Face
        The fitted faces (sharing edges with each other and the caps).
    caps : tuple of TopoDS_Face
        The bottom and the top cap.
    """

    shape: Any
    faces: int
    deviation: float
    poles: int
    sides: list
    caps: tuple


def _axis(degree: int, spans: int) -> SplineAxis:
    knots = np.linspace(0.0, 1.0, spans + 1)
    mult = np.ones(spans + 1, dtype=int)
    mult[0] = mult[-1] = degree + 1
    return SplineAxis(degree, knots, mult, False)


def _basis(axis: SplineAxis, t: np.ndarray) -> np.ndarray:
    return axis.basis(np.clip(t, 0.0, 1.0))


def _fit_curve(points: np.ndarray, t: np.ndarray, axis: SplineAxis) -> np.ndarray:
    """Least-squares poles (m, 3) of a clamped curve through its exact end points."""
    b = _basis(axis, t)
    poles = np.zeros((b.shape[1], 3))
    poles[0], poles[-1] = points[0], points[-1]
    rest = points - b[:, [0]] * poles[0] - b[:, [-1]] * poles[-1]
    poles[1:-1] = _least_squares(b[:, 1:-1], rest)
    return poles


def _fit_patch(grid: np.ndarray, bu: np.ndarray, bv: np.ndarray, edges: dict) -> np.ndarray:
    """Poles (mu, mv, 3) of a patch whose four boundary pole rows are given in ``edges``.

    ``bu`` and ``bv`` are the basis matrices at the grid's parameters across and along.
    """
    poles = np.zeros((bu.shape[1], bv.shape[1], 3))
    poles[0, :], poles[-1, :] = edges["u0"], edges["u1"]
    poles[:, 0], poles[:, -1] = edges["v0"], edges["v1"]
    inner = poles.copy()
    inner[1:-1, 1:-1] = 0.0
    rest = grid - _grid_points(bu, inner, bv)
    # separable least squares for the inner poles: pinv(Bu) R pinv(Bv)^T
    inner_u = _least_squares(bu[:, 1:-1], rest.reshape(len(bu), -1))
    inner_u = inner_u.reshape(-1, rest.shape[1], 3).transpose(1, 0, 2)
    solved = _least_squares(bv[:, 1:-1], inner_u.reshape(len(bv), -1))
    poles[1:-1, 1:-1] = solved.reshape(-1, inner_u.shape[1], 3).transpose(1, 0, 2)
    return poles


def _grid_points(bu: np.ndarray, poles: np.ndarray, bv: np.ndarray) -> np.ndarray:
    """``sum_ab bu[i, a] poles[a, b] bv[j, b]``: (ku, kv, 3), one direction at a time."""
    mu, mv, _ = poles.shape
    across = (bu @ poles.reshape(mu, mv * 3)).reshape(len(bu), mv, 3)
    return np.einsum("jb,ibk->ijk", bv, across)


def _evaluate(poles: np.ndarray, au: SplineAxis, av: SplineAxis, s, t) -> np.ndarray:
    return _grid_points(_basis(au, s), poles, _basis(av, t))


class _Thread:
    """The exact thread surface: point of section edge ``j`` at parameter ``s`` and height z."""

    def __init__(self, d: float, d1: float, pitch: float, offset: float, depth: Any) -> None:
        self.r_min = 0.5 * d1 + offset
        self.r_top = 0.5 * d + offset
        self.pitch = pitch
        self.depth = depth
        k1, k6, k10, k15 = (2.0 * math.pi * x for x in KINKS)
        # (start angle, end angle, profile radius at start, at end) of each section edge
        hi, lo = self.r_top, self.r_min
        self.edges = (
            (k15 - 2.0 * math.pi, k1, hi, hi),
            (k1, k6, hi, lo),
            (k6, k10, lo, lo),
            (k10, k15, lo, hi),
        )

    def points(self, j: int, s: np.ndarray, z: np.ndarray) -> np.ndarray:
        a0, a1, r0, r1 = self.edges[j]
        angle = a0 + (a1 - a0) * s[:, None] + 2.0 * math.pi * z[None, :] / self.pitch
        rho = r0 + (r1 - r0) * s[:, None]
        radius = self.r_min + self.depth(z)[None, :] * (rho - self.r_min)
        zz = np.broadcast_to(z[None, :], angle.shape)
        return np.stack([radius * np.cos(angle), radius * np.sin(angle), zz], axis=-1)


def _build(
    thread: _Thread, pieces: list[tuple[float, float]], spans_v: list[int], spans_u: list[int]
) -> tuple[list, list, float, int]:
    """Fit every face; return the splines, the boundary curves, the deviation and poles.

    The curves are ``{"across": {(row boundary, edge): (poles, axis)}, "along": {(row, edge):
    (poles, axis)}}``; face ``(row, edge)`` is ``surfaces[4 * row + edge]``.
    """
    au = [_axis(DEGREE_U, n) for n in spans_u]
    nu = [8 * (n + DEGREE_U) for n in spans_u]
    su = [np.linspace(0.0, 1.0, k) for k in nu]
    # Curves across the section at the piece boundaries (shared by the pieces either side).
    heights = [pieces[0][0]] + [b for _, b in pieces]
    across = {}
    for h_index, z in enumerate(heights):
        for j in range(4):
            pts = thread.points(j, su[j], np.array([z]))[:, 0]
            across[h_index, j] = _fit_curve(pts, su[j], au[j])
    surfaces, poles_total, worst = [], 0, 0.0
    along_all: dict = {}
    for p_index, ((za, zb), nv) in enumerate(zip(pieces, spans_v, strict=True)):
        av = _axis(DEGREE_V, nv)
        tv = np.linspace(0.0, 1.0, 6 * (nv + DEGREE_V))
        z = za + (zb - za) * tv
        # Curves along the motion at the section's kinks (shared by the faces either side).
        along = [_fit_curve(thread.points(j, np.array([0.0]), z)[0], tv, av) for j in range(4)]
        bv = _basis(av, tv)
        for j in range(4):
            along_all[p_index, j] = (along[j], av)
        for j in range(4):
            grid = thread.points(j, su[j], z)
            edges = {
                "u0": along[j],
                "u1": along[(j + 1) % 4],
                "v0": across[p_index, j],
                "v1": across[p_index + 1, j],
            }
            poles = _fit_patch(grid, _basis(au[j], su[j]), bv, edges)
            # deviation at points between the fitted ones
            sm = 0.5 * (su[j][1:] + su[j][:-1])
            tm = 0.5 * (tv[1:] + tv[:-1])
            exact = thread.points(j, sm, za + (zb - za) * tm)
            error = np.linalg.norm(_evaluate(poles, au[j], av, sm, tm) - exact, axis=-1)
            worst = max(worst, float(error.max()))
            surfaces.append(SplineSurface(poles, au[j], av, float(error.max()), su[j], tv))
            poles_total += poles.shape[0] * poles.shape[1]
    curves = {"across": {k: (v, au[k[1]]) for k, v in across.items()}, "along": along_all}
    return surfaces, curves, worst, poles_total


def screw_thread_solid(
    d: float,
    d1: float,
    pitch: float,
    offset: float,
    stations: list[tuple[float, float]],
    chordal: float,
    where: str = "the thread",
) -> ScrewFaces:
    """The solid of an ISO thread from z = ``stations[0][0]`` to ``stations[-1][0]``.

    Parameters
    ----------
    d, d1 : float, mm
        Major and minor diameter of the basic profile (ISO 724).
    pitch : float, mm
        Advance per turn of the right-hand screw motion.
    offset : float, mm
        Added to every radius (negative: an external thread's printing clearance).
    stations : list of (z, depth)
        The ridge depth in [0, 1] at increasing heights, blended linearly between them; a
        kink of the blend starts a new row of faces.
    chordal : float, mm
        B-rep tolerance: the largest deviation accepted between the faces and the surface.
    where : str
        The node, for messages.

    Returns
    -------
    ScrewFaces

    Raises
    ------
    GeometryError
        When the faces do not reach the tolerance or do not close into one valid solid.
    """
    zs = np.array([z for z, _ in stations], dtype=float)
    ds = np.array([k for _, k in stations], dtype=float)

    def depth(z: np.ndarray) -> np.ndarray:
        return np.interp(z, zs, ds)

    # rows of faces: between kinks of the blend
    slopes = np.diff(ds) / np.diff(zs)
    cuts = [0] + [i for i in range(1, len(zs) - 1) if abs(slopes[i] - slopes[i - 1]) > 1e-12]
    cuts.append(len(zs) - 1)
    pieces = []
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        # one row of faces per turn at most: OCCT's interference checks then compare short
        # faces with their neighbours only, instead of every helical face with every other
        rows = max(1, math.ceil((zs[b] - zs[a]) / pitch - 1e-9))
        edges = np.linspace(zs[a], zs[b], rows + 1)
        pieces += [(float(x), float(y)) for x, y in zip(edges[:-1], edges[1:], strict=True)]
    thread = _Thread(d, d1, pitch, offset, depth)
    spans_v = [max(1, math.ceil(SPANS_PER_TURN * (b - a) / pitch)) for a, b in pieces]
    spans_u = list(SPANS_ACROSS)
    goal = 0.5 * chordal
    for _ in range(ROUNDS + 1):
        surfaces, caps, worst, poles = _build(thread, pieces, spans_v, spans_u)
        if worst <= goal:
            break
        spans_v = [math.ceil(1.5 * n) for n in spans_v]
        spans_u = [n + 1 for n in spans_u]
    else:
        raise GeometryError(
            f"expected {where}'s faces within {chordal:g} mm of the thread surface, got "
            f"{worst:.3g} mm after {ROUNDS} refinements; use a coarser B-rep tolerance "
            "(dqcad.tolerance(brep=...) or --brep-tolerance)"
        )
    size = max(1.0, 0.5 * d + abs(offset), float(np.abs(zs).max()))
    sides, ends = _assemble(surfaces, caps, len(pieces), (float(zs[0]), float(zs[-1])), 1e-7 * size)
    solid = solid_of_faces([*sides, *ends], where)
    return ScrewFaces(solid, len(surfaces), worst, poles, sides, ends)


def _assemble(surfaces: list, curves: dict, rows: int, heights: tuple, tol: float) -> tuple:
    """One closed solid from the faces, sharing each boundary edge between its two faces.

    Face (row p, edge j) runs across the section in u and up the motion in v; its boundary is
    the across curves of row boundaries p and p + 1 (v = 0 and 1) and the along curves of
    edges j and j + 1 (u = 0 and 1), each an iso-line with the face's own knots, so its
    pcurve is a straight line in (u, v).  The caps are planes bounded by the across curves
    of the first and last row boundary.  Returns the side faces and the two caps.
    """
    from OCP.BRep import BRep_Builder
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeVertex
    from OCP.BRepLib import BRepLib
    from OCP.Geom import Geom_Plane
    from OCP.Geom2d import Geom2d_Line
    from OCP.gp import gp_Dir, gp_Dir2d, gp_Pnt, gp_Pnt2d
    from OCP.TopoDS import TopoDS_Face, TopoDS_Wire

    builder = BRep_Builder()
    vertices = {}
    for (h, j), (poles, _) in curves["across"].items():
        point = gp_Pnt(*map(float, poles[0]))
        vertices[h, j] = BRepBuilderAPI_MakeVertex(point).Vertex()

    def edge(poles: np.ndarray, axis: SplineAxis, first: Any, last: Any) -> Any:
        maker = BRepBuilderAPI_MakeEdge(occ.bspline_curve(poles, axis), first, last)
        if not maker.IsDone():
            raise GeometryError(f"OCCT could not make a thread edge (error {maker.Error()})")
        return maker.Edge()

    across = {
        (h, j): edge(p, a, vertices[h, j], vertices[h, (j + 1) % 4])
        for (h, j), (p, a) in curves["across"].items()
    }
    along = {
        (r, j): edge(p, a, vertices[r, j], vertices[r + 1, j])
        for (r, j), (p, a) in curves["along"].items()
    }
    faces, caps = [], []
    lines = {
        "v0": (gp_Pnt2d(0.0, 0.0), gp_Dir2d(1.0, 0.0)),
        "u1": (gp_Pnt2d(1.0, 0.0), gp_Dir2d(0.0, 1.0)),
        "v1": (gp_Pnt2d(0.0, 1.0), gp_Dir2d(1.0, 0.0)),
        "u0": (gp_Pnt2d(0.0, 0.0), gp_Dir2d(0.0, 1.0)),
    }
    for r in range(rows):
        for j in range(4):
            surface = occ.bspline_surface(surfaces[4 * r + j])
            face = TopoDS_Face()
            builder.MakeFace(face, surface, tol)
            bounds = {
                "v0": across[r, j],
                "u1": along[r, (j + 1) % 4],
                "v1": across[r + 1, j],
                "u0": along[r, j],
            }
            wire = TopoDS_Wire()
            builder.MakeWire(wire)
            for name in ("v0", "u1", "v1", "u0"):
                e = bounds[name]
                builder.UpdateEdge(e, Geom2d_Line(*lines[name]), face, tol)
                builder.Add(wire, e if name in ("v0", "u1") else e.Reversed())
            wire.Closed(True)
            builder.Add(face, wire)
            faces.append(face)
    for h, z, up in ((0, heights[0], False), (rows, heights[1], True)):
        plane = Geom_Plane(gp_Pnt(0.0, 0.0, z), gp_Dir(0.0, 0.0, 1.0 if up else -1.0))
        face = TopoDS_Face()
        builder.MakeFace(face, plane, tol)
        wire = TopoDS_Wire()
        builder.MakeWire(wire)
        order = range(4) if up else range(3, -1, -1)
        for j in order:
            builder.Add(wire, across[h, j] if up else across[h, j].Reversed())
        wire.Closed(True)
        builder.Add(face, wire)
        caps.append(face)
    for e in across.values():
        BRepLib.SameParameter_s(e, tol)
    return faces, tuple(caps)


def solid_of_faces(faces: list, where: str) -> Any:
    """The solid bounded by faces that already share their edges (no sewing), checked.

    Raises
    ------
    GeometryError
        When the faces leave free edges or the solid is not valid.
    """
    from OCP.BRep import BRep_Builder, BRep_Tool
    from OCP.BRepLib import BRepLib
    from OCP.ShapeFix import ShapeFix_Shell
    from OCP.TopoDS import TopoDS_Shell, TopoDS_Solid

    builder = BRep_Builder()
    shell = TopoDS_Shell()
    builder.MakeShell(shell)
    for face in faces:
        builder.Add(shell, face)
    fixer = ShapeFix_Shell(shell)
    fixer.Perform()  # orients the faces consistently; they are already joined
    shells = occ.subshapes(fixer.Shell(), "shell")
    if len(shells) != 1 or not BRep_Tool.IsClosed_s(shells[0]):
        raise GeometryError(f"expected the faces of {where} to close up into one shell")
    solid = TopoDS_Solid()
    builder.MakeSolid(solid)
    builder.Add(solid, shells[0])
    BRepLib.OrientClosedSolid_s(solid)
    occ.check_solid(solid, where)
    return solid


def _flat_face(faces: list, z: float) -> Any:
    """The planar face with one wire at height ``z`` among ``faces``, or None."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Plane

    for face in faces:
        surface = BRepAdaptor_Surface(face)
        if surface.GetType() != GeomAbs_Plane:
            continue
        plane = surface.Plane()
        level = abs(plane.Location().Z() - z) <= 1e-9 * max(1.0, abs(z))
        if level and abs(plane.Axis().Direction().Z()) == 1.0:
            if len(occ.subshapes(face, "wire")) == 1:
                return face
    return None


def joined_solid(body: Any, screw: ScrewFaces, holes: dict, where: str) -> Any:
    """One solid of a body and a thread whose end sections lie in the body's flat faces.

    Each flat face of ``body`` at a height in ``holes`` gets the thread's cap there (``0``
    bottom, ``1`` top) as a hole; the thread's side faces join those holes along their own
    end edges, and its caps that are not holes stay.  The faces share edges, so no Boolean
    or sewing is needed: a bolt is its head and the thread below it, a nut its hexagon and
    the thread of its hole (the same faces, facing the axis).

    Parameters
    ----------
    body : TopoDS_Shape
        The head or the nut's prism, with flat faces normal to z at the heights of ``holes``.
    screw : ScrewFaces
        The thread.
    holes : dict of float -> int
        Height (mm) of each flat face to pierce and which cap of the thread lies there.
    where : str
        The node, for messages.

    Returns
    -------
    TopoDS_Solid

    Raises
    ------
    GeometryError
        When a flat face is missing or the faces do not close into one valid solid.
    """
    from OCP.BRepTools import BRepTools

    faces = occ.subshapes(body, "face")
    kept, rings = list(faces), []
    for z, cap in holes.items():
        flat = _flat_face(faces, z)
        if flat is None:
            raise GeometryError(f"expected {where} to have one flat face at z = {z:g}")
        kept = [f for f in kept if not f.IsSame(flat)]
        hole = occ.subshapes(screw.caps[cap], "wire")[0]
        origin, normal = np.array([0.0, 0.0, z]), np.array([0.0, 0.0, 1.0])
        rings.append(occ.planar_face(origin, normal, BRepTools.OuterWire_s(flat), [hole]))
    caps = [c for i, c in enumerate(screw.caps) if i not in holes.values()]
    return solid_of_faces([*kept, *rings, *screw.sides, *caps], where)


def _checked(node: Any, shape: Any, chordal: float) -> Any:
    """Refuse a solid whose volume the mesh kernel contradicts (as for Booleans)."""
    from dqcad.errors import KernelError
    from dqcad.kernels.brep import CROSS_CHECK_EPS

    # A 0.5 % comparison: the integration needs a few digits, not nine.
    exact, mesh = occ.volume_of(shape, CROSS_CHECK_EPS), node.volume
    bound = max(3.0 * node.area * chordal, 0.005 * abs(mesh))
    if abs(exact - mesh) > bound:
        raise KernelError(
            f"the B-rep of the {type(node).__name__.lower()} has {exact:.6g} mm^3 where the mesh "
            f"has {mesh:.6g} mm^3 (allowed {bound:.3g}); export .stl or .3mf"
        )
    return shape


def _register() -> None:
    from dqcad.kernels.brep import brep_handler, evaluate
    from dqcad.kernels.brep_nodes import record
    from dqcad.parts.threads import Bolt, Nut, Thread

    @brep_handler.register(Bolt)
    def _bolt(node: Bolt, chordal: float, angular: float) -> Any:
        shank = node.shank
        stations = [(z - node.length, k) for z, k in shank.stations]
        threaded = screw_thread_solid(
            shank.d, shank.d1, shank.pitch, shank.offset, stations, chordal, "the bolt's thread"
        )
        head = evaluate(node.head, chordal, angular)
        exact = len(occ.subshapes(head, "face")) + 1  # the head's planes and cones, the tip
        record(node, chordal, exact, threaded.faces, threaded.deviation)
        return _checked(node, joined_solid(head, threaded, {0.0: 1}, "the bolt"), chordal)

    @brep_handler.register(Nut)
    def _nut(node: Nut, chordal: float, angular: float) -> Any:
        bore = node.bore
        stations = [(0.0, 1.0), (node.height, 1.0)]
        threaded = screw_thread_solid(
            bore.d, bore.d1, bore.pitch, bore.offset, stations, chordal, "the nut's thread"
        )
        prism = evaluate(node.prism, chordal, angular)
        record(node, chordal, len(occ.subshapes(prism, "face")), threaded.faces, threaded.deviation)
        joined = joined_solid(prism, threaded, {0.0: 0, node.height: 1}, "the nut")
        return _checked(node, joined, chordal)

    @brep_handler.register(Thread)
    def _thread(node: Thread, chordal: float, angular: float) -> Any:
        if node.internal:
            # cut by a user's Boolean: OCCT's cut of the per-turn faces leaves edges that
            # FreeCAD 0.20 finds off their faces, while the fitted loft cuts cleanly
            from dqcad.bodies.sweep import Loft

            return brep_handler.dispatch(Loft)(node, chordal, angular)
        result = screw_thread_solid(
            node.d, node.d1, node.pitch, node.offset, list(node.stations), chordal, "the thread"
        )
        record(node, chordal, 2, result.faces, result.deviation)
        return _checked(node, result.shape, chordal)


_register()
