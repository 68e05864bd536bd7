"""B-rep evaluation of the sweep-like Body nodes (sweep, loft, thicken) from their samples."""

from __future__ import annotations

from typing import Any

import numpy as np

from dqcad.kernels.brep_build import LoopGrid, sweep_solid
from dqcad.tolerances import Tolerance


def _grid_for(body: Any, chordal: float) -> Any:
    """The body's own samples, or denser ones when the B-rep tolerance is finer."""
    own = getattr(body, "tolerance", None)
    if isinstance(own, Tolerance) and chordal < own.chordal:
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


def _corner_angle(body: Any) -> float | None:
    """The turn, in degrees, above which the B-rep cuts a loop at a corner, or None.

    Only a loft whose profiles differ in their edges has its loops resampled as one matched
    loop each (one smooth B-spline through a square's corners would overshoot them); other
    sweeps and lofts have one face per profile edge.
    """
    if "Loft" not in {c.__name__ for c in type(body).__mro__}:
        return None
    try:
        layouts = {tuple(len(lp.edges) for lp in p.loops) for p in body.profiles}
    except (AttributeError, TypeError):
        layouts = {None}  # raw point loops: matched by resampling
    if len(layouts) == 1 and None not in layouts:
        return None
    return LOFT_CORNER_DEGREES


def _fit(body: Any, grid: Any, chordal: float, ruled: bool | None) -> Any:
    ends = None if grid.closed_path else np.stack([grid.matrices[0], grid.matrices[-1]])
    return sweep_solid(
        _loop_grids(grid),
        chordal,
        closed_path=bool(grid.closed_path),
        end_frames=ends,
        v_params=np.asarray(grid.t, dtype=float),
        where=f"the {type(body).__name__.lower()}",
        ruled=ruled,
        corner_angle=_corner_angle(body),
    )


def _resampled(body: Any, samples: int) -> Any:
    """The section grid of the same sweep or loft with ``samples`` exact sections, or None."""
    import dqcad
    from dqcad.errors import DqcadError

    kinds = {c.__name__ for c in type(body).__mro__}
    chordal = body.tolerance.chordal
    try:
        if "Loft" in kinds:
            again = dqcad.loft(
                body.profiles, body.frames, body.closed, samples, body.segments, chordal
            )
        else:
            again = dqcad.sweep(
                body.profile,
                body.path,
                align=body.align,
                closed=body.closed,
                scale=body.scale,
                samples=samples,
                segments=body.segments,
                tolerance=chordal,
            )
    except (DqcadError, AttributeError, TypeError):
        # A per-frame scale array fixes the sample count: nothing denser can be asked for.
        return None
    grid = again.section_grid()
    if [lp.shape[1] for lp in grid.loops] != [lp.shape[1] for lp in body.section_grid().loops]:
        return None
    return grid


def _stray(result: Any, dense: Any, corner_angle: float | None = None) -> float:
    """Largest distance from the fitted faces to the exact points of a denser grid."""
    from dqcad.kernels.brep_build import _split_loop

    faces = [
        piece
        for i, lp in enumerate(_loop_grids(dense))
        for piece in _split_loop(lp, str(i), corner_angle)
    ]
    t = np.asarray(dense.t, dtype=float)
    worst = 0.0
    for surface, (points, _, _) in zip(result.surfaces, faces, strict=True):
        span = 1.0 if surface.v.periodic else t[-1] - t[0]
        fitted = surface.evaluate(surface.u_data, (t - t[0]) / span)
        worst = max(worst, float(np.linalg.norm(fitted - points, axis=2).max()))
    return worst


def sweep_shape(body: Any, chordal: float) -> Any:
    """Return the OCP solid of a Sweep or Loft: one B-spline face per profile edge + caps.

    Sections sampled from a FrameCurve are exact samples of a smooth motion and get one smooth
    fit along the path, checked against twice as many exact sections and refitted on those
    when it strays by more than the tolerance between the body's own sections.  A batch of
    frames is used as given and the mesh joins it straight: a loft through a batch is ruled,
    a sweep through one is ruled only when its frames are too sparse for a smooth fit to stay
    near those straight joins.
    """
    from dqcad.kernels.brep_exact import exact_sweep

    kinds = {c.__name__ for c in type(body).__mro__}
    if "Sweep" in kinds:
        exact = exact_sweep(body, "the sweep")
        if exact is not None:
            return exact.shape
    grid = _grid_for(body, chordal)
    path = getattr(body, "frames", None) if "Loft" in kinds else getattr(body, "path", None)
    if not hasattr(path, "sample"):
        return _fit(body, grid, chordal, True if "Loft" in kinds else None).shape
    result = _fit(body, grid, chordal, False)
    for _ in range(REFINEMENTS):
        count = len(grid.t)
        dense = _resampled(body, 2 * count if grid.closed_path else 2 * count - 1)
        if dense is None or _stray(result, dense, _corner_angle(body)) <= chordal:
            break
        grid = dense
        result = _fit(body, grid, chordal, False)
    return result.shape


def thicken_shape(body: Any, chordal: float) -> Any:
    """Return the OCP solid of a thickened net: two fitted sheets joined by ruled walls.

    A net closed in one direction has walls only along its open ends (a tube); closed in both,
    the inner sheet bounds a void.  ``bottom=True`` adds the plate of a vase, fused on.
    """
    from dqcad.kernels import brep_occ as occ

    grid = _grid_for(body, chordal)
    surfaces = _fit_sheets(grid, chordal)
    if hasattr(body.net, "sample"):
        # A FrameNet: check the sheets against twice as many exact samples in each direction
        # and refit on those while the fit strays between the body's own samples.
        for _ in range(REFINEMENTS):
            dense = _resampled_net(body, grid)
            if dense is None or _sheet_stray(surfaces, dense) <= chordal:
                break
            grid = dense
            surfaces = _fit_sheets(grid, chordal)
    closed_u, closed_v = (bool(c) for c in grid.closed)
    outer = np.asarray(grid.outer, dtype=float)
    inner = np.asarray(grid.inner, dtype=float)
    geoms = [occ.bspline_surface(s) for s in surfaces]
    sheets = [occ.face_of_surface(g) for g in geoms]
    walls = []
    if not closed_u:
        walls += [occ.ruled_face(geoms[0].VIso(v), geoms[1].VIso(v)) for v in (0.0, 1.0)]
    if not closed_v:
        walls += [occ.ruled_face(geoms[0].UIso(u), geoms[1].UIso(u)) for u in (0.0, 1.0)]
    size = max(1.0, float(np.abs(outer).max()), float(np.abs(inner).max()))
    tolerance = 1e-7 * size
    groups = [sheets + walls] if walls else [[sheets[0]], [sheets[1]]]
    solid = occ.sew_solid(groups, tolerance, "the thickened net")
    if getattr(body, "bottom", False):
        solid = _with_bottom(solid, grid, float(body.thickness), chordal, closed_u)
    return solid


def _fit_sheets(grid: Any, chordal: float) -> list:
    """Fit the outer and inner sheets, sharing one layout along the net's u."""
    from dqcad.kernels.brep_fit import fit_faces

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


def _resampled_net(body: Any, grid: Any) -> Any:
    """The thickened net's grid with about twice the samples in each direction, or None."""
    import dqcad
    from dqcad.errors import DqcadError

    ku, kv = np.asarray(grid.points).shape[:2]
    closed_u, closed_v = (bool(c) for c in grid.closed)
    samples = (2 * ku if closed_u else 2 * ku - 1, 2 * kv if closed_v else 2 * kv - 1)
    try:
        again = dqcad.thicken(
            body.net,
            None if getattr(body, "varying", False) else body.thickness,
            side=body.side,
            bottom=body.bottom,
            samples=samples,
            closed=getattr(body, "closed", None),
            tolerance=body.tolerance,
        )
    except (DqcadError, AttributeError, TypeError):
        return None
    return again.section_grid()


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


def _with_bottom(solid: Any, grid: Any, thickness: float, chordal: float, closed_u: bool) -> Any:
    """Fuse the vase's bottom plate: the mid-wall ring at the open start, extruded inward."""
    from dqcad.errors import GeometryError
    from dqcad.kernels import brep_occ as occ
    from dqcad.kernels.brep import _boolean
    from dqcad.kernels.brep_fit import fit_direction

    mid = 0.5 * (np.asarray(grid.outer) + np.asarray(grid.inner))
    ring, following = (mid[:, 0], mid[:, 1]) if closed_u else (mid[0], mid[1])
    centre = ring.mean(axis=0)
    axis = np.linalg.svd(ring - centre)[2][2]
    if float(np.dot(following.mean(axis=0) - centre, axis)) < 0.0:
        axis = -axis
    flatness = float(np.abs((ring - centre) @ axis).max())
    if flatness > chordal:
        raise GeometryError(
            f"expected a planar rim at the start of the vase for its B-rep bottom, got one "
            f"{flatness:.3g} mm out of plane (tolerance {chordal:g} mm)"
        )
    flat_ring = ring - np.outer((ring - centre) @ axis, axis)
    params = np.linspace(0.0, 1.0, len(ring), endpoint=False)
    poles, spline_axis, _ = fit_direction(flat_ring[None], params, True, chordal / 2.0, 3)
    curve = occ.bspline_curve(poles[0], spline_axis)
    face = occ.planar_face(centre, axis, occ.wire_of_edges([occ.edge_of_curve(curve)]))
    plate = occ.prism(face, axis * thickness)
    return _boolean("Union", [solid, plate])
