"""B-rep evaluation of the sweep-like Body nodes (sweep, loft, thicken) from their samples."""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from dqcad.bodies.nodes import Loft, SectionGrid, Sweep, Thicken, ThickenGrid
from dqcad.errors import DqcadError
from dqcad.kernels import brep_occ as occ
from dqcad.kernels.brep_build import LoopGrid, split_loop, sweep_solid
from dqcad.kernels.brep_fit import fit_faces
from dqcad.tolerances import Tolerance

__all__ = ["LOFT_CORNER_DEGREES", "REFINEMENTS", "FaceReport", "sweep_shape", "thicken_shape"]


@dataclass(frozen=True)
class FaceReport:
    """What a node's B-rep faces are: how many exact, how many fitted, and how far off.

    Attributes
    ----------
    exact : int
        Faces that are the exact surfaces (rational faces of LERP motions, planes, primitives).
    fitted : int
        Faces fitted to the exact evaluation within the B-rep tolerance.
    deviation : float
        Largest distance (mm) measured between the faces and the exact evaluation.
    """

    exact: int
    fitted: int
    deviation: float


def record(body: Any, chordal: float, exact: int, fitted: int, deviation: float) -> None:
    """Keep a node's :class:`FaceReport` with the node, under the B-rep tolerance used.

    Parameters
    ----------
    body : Body
    chordal : float, mm
        The B-rep tolerance the faces were built for (the cache key).
    exact, fitted : int
        Numbers of exact and fitted faces.
    deviation : float, mm
        Largest distance measured between the faces and the exact evaluation.
    """
    body.cached(("brep-report", chordal), lambda: FaceReport(exact, fitted, float(deviation)))


def _grid_for(body: Sweep | Loft | Thicken, chordal: float) -> Any:
    """The body's own samples, or denser ones when the B-rep tolerance is finer.

    A node sampled from a FrameCurve or FrameNet keeps its own samples: its fit is checked
    against exact points between them and refined where it strays, so the mesh's samples are
    a start, not a limit.
    """
    own = body.tolerance
    exact = body.frame_net if isinstance(body, Thicken) else body.frame_curve
    if exact is not None:
        return body.section_grid()
    if chordal < own.chordal:
        return body.section_grid(Tolerance(chordal, own.angular))
    return body.section_grid()


#: How many times the B-rep of a curve-based sweep may be refitted on doubled samples when
#: the fit strays from exact evaluations between the body's own sections.
REFINEMENTS: int = 3


def _loop_grids(grid: Any) -> list[LoopGrid]:
    return [
        LoopGrid(points, index, parameter)
        for points, index, parameter in zip(
            grid.loops, grid.edge_index, grid.edge_parameter, strict=True
        )
    ]


#: The turn, in degrees, at which a loop resampled by a loft counts as a corner for the B-rep.
#: The resampling keeps the profiles' corners as sample points but spaces the others evenly,
#: so a rounded corner's arc can turn by a few times the angular tolerance per point; a square
#: turns 90 degrees, a hexagon 60, an octagon 45.
LOFT_CORNER_DEGREES: float = 30.0


def _corner_angle(body: Sweep | Loft) -> float | None:
    """The turn, in degrees, above which the B-rep cuts a loop at a corner, or None.

    Only a loft whose profiles differ in their edges has its loops resampled as one matched
    loop each (one smooth B-spline through a square's corners would overshoot them); other
    sweeps and lofts have one face per profile edge.
    """
    if isinstance(body, Loft) and body.matched_by_resampling:
        return LOFT_CORNER_DEGREES
    return None


def _fit(body: Sweep | Loft, grid: SectionGrid, chordal: float, ruled: bool | None) -> Any:
    ends = None if grid.closed_path else np.stack([grid.matrices[0], grid.matrices[-1]])
    # A batch of frames has no parameter of its own (its t is the index): chord length then.
    sampled = body.frame_curve is not None
    return sweep_solid(
        _loop_grids(grid),
        chordal,
        closed_path=bool(grid.closed_path),
        end_frames=ends,
        v_params=np.asarray(grid.t, dtype=float) if sampled else None,
        where=f"the {type(body).__name__.lower()}",
        ruled=ruled,
        corner_angle=_corner_angle(body),
    )


def _resampled(body: Sweep | Loft, samples: int) -> SectionGrid | None:
    """The section grid of the same sweep or loft with ``samples`` exact sections, or None."""
    try:
        grid = body.section_grid(samples=samples)
    except DqcadError:
        # A per-frame scale array fixes the sample count: nothing denser can be asked for.
        return None
    if [lp.shape[1] for lp in grid.loops] != [lp.shape[1] for lp in body.grid.loops]:
        return None
    return grid


def _stray(result: Any, dense: SectionGrid, corner_angle: float | None = None) -> float:
    """Largest distance from the fitted faces to the exact points of a denser grid."""
    faces = [
        piece
        for i, lp in enumerate(_loop_grids(dense))
        for piece in split_loop(lp, str(i), corner_angle)
    ]
    t = np.asarray(dense.t, dtype=float)
    worst = 0.0
    for surface, (points, _, _) in zip(result.surfaces, faces, strict=True):
        span = 1.0 if surface.v.periodic else t[-1] - t[0]
        fitted = surface.evaluate(surface.u_data, (t - t[0]) / span)
        worst = max(worst, float(np.linalg.norm(fitted - points, axis=2).max()))
    return worst


def sweep_shape(body: Sweep | Loft, chordal: float) -> Any:
    """Return the OCP solid of a Sweep or Loft: one B-spline face per profile edge + caps.

    Sections sampled from a FrameCurve are exact samples of a smooth motion and get one smooth
    fit along the path, checked against twice as many exact sections and refitted on those
    when it strays by more than the tolerance between the body's own sections.  A batch of
    frames is used as given and the mesh joins it straight: a loft through a batch is ruled,
    a sweep through one is ruled only when its frames are too sparse for a smooth fit to stay
    near those straight joins.

    A sweep through a LERP FrameCurve is exact instead (:func:`brep_exact.exact_sweep`), so is
    a loft along one whose profiles match edge for edge (:func:`brep_loft.exact_loft`), and a
    Möbius-like seam is sewn across (:func:`brep_build.seam_solid`).  Any other sweep or loft
    through a FrameCurve gets bounded faces from the curve's structure and dqcad's exact
    evaluation, never from these samples (:func:`brep_bounded_nodes.bounded_sweep`); the sampled
    fit below is left for frame batches, per-frame scale arrays and loops a loft resampled.

    Parameters
    ----------
    body : Sweep or Loft
    chordal : float
        The B-rep tolerance, mm.

    Returns
    -------
    TopoDS_Solid
    """
    if isinstance(body, Sweep):
        from dqcad.kernels.brep_exact import exact_sweep

        exact = exact_sweep(body, "the sweep")
        if exact is not None:
            record(body, chordal, exact.faces + 2 * (not body.grid.closed_path), 0, exact.deviation)
            return exact.shape
        if body.grid.seam is not None:
            from dqcad.kernels.brep_build import seam_solid

            result = seam_solid(_loop_grids(body.grid), body.grid.seam, chordal)
            record(body, chordal, 0, len(result.surfaces), result.max_error)
            return result.shape
    if isinstance(body, Loft) and body.frame_curve is not None:
        from dqcad.kernels.brep_loft import exact_loft

        exact = exact_loft(body, "the loft")
        if exact is not None:
            record(body, chordal, exact.faces, 0, exact.deviation)
            return exact.shape
    from dqcad.kernels.brep_bounded_nodes import bounded_sweep

    bounded = bounded_sweep(body, chordal, f"the {type(body).__name__.lower()}")
    if bounded is not None:
        record(body, chordal, bounded.caps, bounded.faces, bounded.deviation)
        return bounded.shape
    grid = _grid_for(body, chordal)
    if body.frame_curve is None:
        result = _fit(body, grid, chordal, True if isinstance(body, Loft) else None)
        record(body, chordal, 2 * (not grid.closed_path), len(result.surfaces), result.max_error)
        return result.shape
    result = _fit(body, grid, chordal, False)
    deviation = result.max_error
    for _ in range(REFINEMENTS):
        count = len(grid.t)
        dense = _resampled(body, 2 * count if grid.closed_path else 2 * count - 1)
        stray = None if dense is None else _stray(result, dense, _corner_angle(body))
        deviation = max(result.max_error, stray or 0.0)
        if stray is None or stray <= chordal:
            break
        grid = dense
        result = _fit(body, grid, chordal, False)
        deviation = result.max_error
    record(body, chordal, 2 * (not grid.closed_path), len(result.surfaces), deviation)
    return result.shape


def thicken_shape(body: Thicken, chordal: float) -> Any:
    """Return the OCP solid of a thickened net: two fitted sheets joined by ruled walls.

    A net closed in one direction has walls only along its open ends (a tube); closed in both,
    the inner sheet bounds a void.  ``bottom=True`` closes the open start with a floor of the
    thickness, sewn from planar faces bounded by the sheets' own start curves (no Boolean).
    A FrameNet's sheets are fitted to exact offsets of the net (see :mod:`brep_sheets`); a
    LERP FrameNet thickened along its frames' Z has exact rational sheets instead
    (:func:`brep_net.exact_thicken`).

    Parameters
    ----------
    body : Thicken
    chordal : float, mm
        Chordal tolerance of the fitted faces.

    Returns
    -------
    OCP TopoDS_Solid

    Raises
    ------
    GeometryError
        When the faces do not close up into one valid solid.
    """
    if body.frame_net is not None:
        from dqcad.kernels.brep_net import exact_thicken

        exact = exact_thicken(body, "the thickened net")
        if exact is not None:
            record(body, chordal, exact.faces, 0, exact.deviation)
            return exact.shape
    bottom = bool(body.bottom)
    # A vase's sheets are trimmed to its floor and re-fitted: each fit gets half the tolerance.
    # The fit aims at 80 % of its share at the samples, so that between them, where the stray
    # is checked against exact points, it keeps to its share.
    share = chordal / 2.0 if bottom else chordal
    transpose = bottom and bool(body.wraps[0])
    if body.frame_net is not None:
        from dqcad.kernels.brep_net import check_sheets
        from dqcad.kernels.brep_sheets import fit_net_sheets

        # Fitted from the net itself: the mesh's samples are not needed (nor made), so the
        # wall is checked for folds and overlaps on a grid of its own.
        check_sheets(body)
        surfaces, deviation = fit_net_sheets(body, share, transpose)
        grid = SimpleNamespace(closed=body.wraps[::-1] if transpose else body.wraps)
    else:
        raw = _grid_for(body, chordal)
        grid = _transposed(raw) if transpose else raw
        surfaces = _fit_sheets(grid, 0.8 * share)
        deviation = max(s.max_error for s in surfaces)
    if bottom:
        from dqcad.kernels.brep_floor import floor_solid

        floor = floor_solid(surfaces, float(body.thickness), chordal)
        # Outside and inside sheets fitted; the rim is ruled between them; two planar floors.
        record(body, chordal, 2, 3, max(floor.deviation, deviation))
        return floor.shape
    closed_u, closed_v = (bool(c) for c in grid.closed)
    geoms = [occ.bspline_surface(s) for s in surfaces]
    sheets = [occ.face_of_surface(g) for g in geoms]
    walls = []
    if not closed_u:
        walls += [occ.ruled_face(geoms[0].VIso(v), geoms[1].VIso(v)) for v in (0.0, 1.0)]
    if not closed_v:
        walls += [occ.ruled_face(geoms[0].UIso(u), geoms[1].UIso(u)) for u in (0.0, 1.0)]
    # The faces' poles hold them (a B-spline lies in their convex hull).
    size = max(1.0, max(float(np.abs(s.poles).max()) for s in surfaces))
    tolerance = 1e-7 * size
    groups = [sheets + walls] if walls else [[sheets[0]], [sheets[1]]]
    record(body, chordal, 0, len(sheets) + len(walls), deviation)
    return occ.sew_solid(groups, tolerance, "the thickened net")


def _transposed(grid: Any) -> Any:
    """The same thickened grid with its two net directions swapped (the closed one second)."""
    return SimpleNamespace(
        u=grid.v,
        v=grid.u,
        outer=np.swapaxes(np.asarray(grid.outer), 0, 1),
        inner=np.swapaxes(np.asarray(grid.inner), 0, 1),
        points=np.swapaxes(np.asarray(grid.points), 0, 1),
        closed=(grid.closed[1], grid.closed[0]),
    )


def _fit_sheets(grid: ThickenGrid, chordal: float) -> list:
    """Fit the outer and inner sheets, sharing one layout along the net's u."""
    closed_u, closed_v = (bool(c) for c in grid.closed)
    # The net's u index runs along the fit's sections (v), its v index across them (u).
    return fit_faces(
        [np.asarray(grid.outer, dtype=float), np.asarray(grid.inner, dtype=float)],
        [closed_v, closed_v],
        chordal,
        periodic_v=closed_u,
        v_params=np.asarray(grid.u, dtype=float),
        u_params=[_unit_interval(grid.v, closed_v)] * 2,
    )


def _sheet_stray(surfaces: list, dense: Any) -> float:
    """Largest distance from the fitted sheets to the exact offset points of a denser grid."""
    closed_u, closed_v = (bool(c) for c in dense.closed)
    u = _unit_interval(dense.v, closed_v)
    v = _unit_interval(dense.u, closed_u)
    worst = 0.0
    for surface, points in zip(surfaces, (dense.outer, dense.inner), strict=True):
        fitted = surface.evaluate(u, v)
        worst = max(worst, float(np.linalg.norm(fitted - np.asarray(points), axis=2).max()))
    return worst


def _unit_interval(values: Any, periodic: bool) -> np.ndarray:
    """Map net parameters onto [0, 1] (or [0, 1) for a closed direction)."""
    values = np.asarray(values, dtype=float)
    if periodic:
        return values - values[0]
    return (values - values[0]) / (values[-1] - values[0])
