"""B-rep evaluation of the sweep-like Body nodes (sweep, loft, thicken) from their samples."""

from __future__ import annotations

from typing import Any

import numpy as np

from dqcad.kernels.brep_build import LoopGrid, sweep_solid
from dqcad.tolerances import Tolerance


def _grid_for(body: Any, chordal: float) -> Any:
    """The body's own samples, or denser ones when the B-rep tolerance is finer."""
    own = getattr(body, "tolerance", None)
    sources = [getattr(body, name, None) for name in ("net", "path", "frames")]
    if any(hasattr(source, "sample") for source in sources):
        # Sampled from a FrameCurve/FrameNet: the fit is checked against exact samples between
        # these and refined where it strays, so the mesh's own samples are a start, not a limit.
        return body.section_grid()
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
    # A batch of frames has no parameter of its own (its t is the index): chord length then.
    sampled = any(hasattr(getattr(body, n, None), "sample") for n in ("path", "frames"))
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
        if getattr(body.grid, "seam", None) is not None:
            from dqcad.kernels.brep_build import seam_solid

            return seam_solid(_loop_grids(body.grid), body.grid.seam, chordal).shape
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
    the inner sheet bounds a void.  ``bottom=True`` closes the open start with a floor of the
    thickness, sewn from planar faces bounded by the sheets' own start curves (no Boolean).
    A FrameNet's sheets are fitted to exact offsets of the net (see :mod:`brep_sheets`).
    """
    from dqcad.kernels import brep_occ as occ

    bottom = bool(getattr(body, "bottom", False))
    # A vase's sheets are trimmed to its floor and re-fitted: each fit gets half the tolerance.
    # The fit aims at 80 % of its share at the samples, so that between them, where the stray
    # is checked against exact points, it keeps to its share without doubling the samples.
    share = chordal / 2.0 if bottom else chordal
    fit_tolerance = 0.8 * share

    def oriented(raw: Any) -> Any:
        return _transposed(raw) if bottom and raw.closed[0] else raw

    raw = _grid_for(body, chordal)
    grid = oriented(raw)
    if hasattr(body.net, "evaluate"):
        from dqcad.kernels.brep_sheets import fit_net_sheets

        surfaces, _ = fit_net_sheets(body, share, bottom and bool(raw.closed[0]))
    else:
        surfaces = _fit_sheets(grid, fit_tolerance)
    if hasattr(body.net, "sample") and not hasattr(body.net, "evaluate"):
        # A FrameNet: check the sheets against twice as many exact samples in each direction
        # and refit on those while the fit strays between the body's own samples.
        for _ in range(REFINEMENTS):
            dense = _resampled_net(body, raw)
            if dense is None or _sheet_stray(surfaces, oriented(dense)) <= share:
                break
            raw, grid = dense, oriented(dense)
            surfaces = _fit_sheets(grid, fit_tolerance)
    if bottom:
        from dqcad.kernels.brep_floor import floor_solid

        return floor_solid(surfaces, float(body.thickness), chordal).shape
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
    return solid


def _transposed(grid: Any) -> Any:
    """The same thickened grid with its two net directions swapped (the closed one second)."""
    from types import SimpleNamespace

    return SimpleNamespace(
        u=grid.v,
        v=grid.u,
        outer=np.swapaxes(np.asarray(grid.outer), 0, 1),
        inner=np.swapaxes(np.asarray(grid.inner), 0, 1),
        points=np.swapaxes(np.asarray(grid.points), 0, 1),
        closed=(grid.closed[1], grid.closed[0]),
    )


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
