"""Sweep-like solids as B-rep: one fitted B-spline face per profile edge, planar caps, sewn."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dqcad.errors import GeometryError, InputError
from dqcad.kernels import brep_occ as occ
from dqcad.kernels.brep_fit import SplineSurface, fit_faces

#: Sewing tolerance relative to the model size: the faces' shared boundary curves are built
#: from identical poles, so they coincide to rounding; this only absorbs float noise.
SEWING_RELATIVE: float = 1e-7

#: Above this many sections a batch of frames is fitted smoothly, never ruled: a ruled face is
#: one flat strip per pair of sections, and CAD systems call more than a few of them faceted.
SMOOTH_ABOVE: int = 8


@dataclass(frozen=True)
class LoopGrid:
    """The exact points of one profile loop at every section of a sweep.

    Attributes
    ----------
    points : ndarray, shape (k, n, 3)
        ``k`` sections, ``n`` points around the loop (the first is not repeated at the end).
    edge_index : ndarray of int, shape (n,)
        The profile edge each point lies on (the edge it starts); edges run in order, so
        points of one edge are consecutive.
    edge_parameter : ndarray, shape (n,), optional
        Each point's parameter in [0, 1) on its edge; chord length is used when absent.
    """

    points: np.ndarray
    edge_index: np.ndarray
    edge_parameter: np.ndarray | None = None


@dataclass(frozen=True)
class SweepSolid:
    """The result of :func:`sweep_solid`: the OCP solid and its fitted faces.

    Attributes
    ----------
    shape : OCP TopoDS_Solid
    surfaces : tuple of SplineSurface
        The fitted side faces, one per profile edge (or corner-cut piece of one).
    """

    shape: object
    surfaces: tuple[SplineSurface, ...]

    @property
    def max_error(self) -> float:
        """Largest distance from a fitted face to its exact points, in mm."""
        return max(s.max_error for s in self.surfaces)


def split_loop(
    loop: LoopGrid, where: str, corner_angle: float | None = None
) -> list[tuple[np.ndarray, bool, np.ndarray | None]]:
    """Cut a loop's grid into per-edge grids; neighbours share their corner column.

    With ``corner_angle`` (degrees), edges are also cut where the loop turns by more than that
    in some section: one smooth B-spline through a corner would overshoot it.

    Returns (grid (k, m, 3), periodic, parameters (m,) or None) per edge.

    Parameters
    ----------
    loop : LoopGrid
    where : str
        What the loop belongs to, for messages.
    corner_angle : float, degrees, optional
        Also cut where the loop turns by more than this.

    Returns
    -------
    list of (ndarray (k, m, 3), bool, ndarray (m,) or None)
        Per piece: its points (mm), whether it is periodic (one closed edge without corners) and
        its points' edge parameters.

    Raises
    ------
    InputError
        For points not shaped (k, n, 3), an edge index or edge parameters not one per point, or
        an edge whose points are not consecutive.
    """
    points = np.asarray(loop.points, dtype=float)
    index = np.asarray(loop.edge_index)
    if points.ndim != 3 or points.shape[2] != 3:
        raise InputError(
            f"expected loop points with shape (k, n, 3) for {where}, got {points.shape}"
        )
    if index.shape != (points.shape[1],):
        raise InputError(
            f"expected one edge index per loop point for {where}, got {index.shape} for "
            f"{points.shape[1]} points"
        )
    starts = np.flatnonzero(np.r_[True, index[1:] != index[:-1]])
    if len(np.unique(index)) != len(starts):
        raise InputError(f"expected the points of each edge to be consecutive for {where}")
    params = None if loop.edge_parameter is None else np.asarray(loop.edge_parameter, float)
    if params is not None and params.shape != index.shape:
        raise InputError(f"expected one edge parameter per loop point for {where}")
    n = points.shape[1]
    corners = np.flatnonzero(_corners(points, corner_angle))
    if len(starts) == 1:
        if len(corners) == 0:
            return [(points, True, params)]
        # One closed edge with corners: start the loop at a corner, cut it at every corner
        # (and half-way round when there is only one, so no face closes on itself).
        points = np.roll(points, -corners[0], axis=1)
        cuts = np.mod(corners - corners[0], n)
        starts = np.unique(np.r_[cuts, n // 2] if len(cuts) == 1 else cuts)
        edge_starts: set[int] = set()
    else:
        edge_starts = {int(c) for c in starts}
        starts = np.union1d(starts, corners)
    pieces = []
    bounds = np.r_[starts, n]
    for e in range(len(starts)):
        columns = np.r_[np.arange(bounds[e], bounds[e + 1]), bounds[e + 1] % n]
        whole_edge = int(bounds[e]) in edge_starts and int(bounds[e + 1]) % n in edge_starts
        if params is None or not whole_edge:
            u = None  # chord length across a piece of an edge
        else:
            u = np.r_[params[bounds[e] : bounds[e + 1]], 1.0]
        pieces.append((points[:, columns], False, u))
    return pieces


def _corners(points: np.ndarray, corner_angle: float | None) -> np.ndarray:
    """Whether the closed loop turns by more than ``corner_angle`` degrees at each point.

    ``points`` is (k, n, 3); a point is a corner when it is one in any section; repeated points
    turn by nothing.  Returns (n,) bool, all False when ``corner_angle`` is None.
    """
    if corner_angle is None:
        return np.zeros(points.shape[1], dtype=bool)
    before = points - np.roll(points, 1, axis=1)
    after = np.roll(points, -1, axis=1) - points
    lengths = np.linalg.norm(before, axis=2) * np.linalg.norm(after, axis=2)
    dot = np.einsum("kni,kni->kn", before, after)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = np.where(lengths > 0.0, dot / np.where(lengths > 0.0, lengths, 1.0), 1.0)
    return (cosine < np.cos(np.radians(corner_angle))).any(axis=0)


def _plane(points: np.ndarray, frame: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Return (origin, normal) of the end section: the end frame's XY plane when given."""
    if frame is not None:
        return frame[:3, 3], frame[:3, 2]
    centre = points.mean(axis=0)
    normal = np.linalg.svd(points - centre)[2][-1]
    return centre, normal


def sweep_solid(
    loops: Sequence[LoopGrid],
    tolerance: float,
    closed_path: bool = False,
    end_frames: np.ndarray | None = None,
    v_params: np.ndarray | None = None,
    where: str = "sweep",
    ruled: bool | None = False,
    corner_angle: float | None = None,
) -> SweepSolid:
    """Build the B-rep solid swept by profile loops through a sequence of sections.

    Parameters
    ----------
    loops : sequence of LoopGrid
        The outer loop first, then the holes; each holds the (k, n_i, 3) exact points.
    tolerance : float
        Largest distance, in mm, from every fitted face to its exact points.
    closed_path : bool
        Whether the last section joins the first (no caps, no seam gap).
    end_frames : ndarray, shape (2, 4, 4), optional
        First and last frames; the caps lie in their XY planes.  Fitted planes otherwise.
    v_params : ndarray, shape (k,), optional
        Path parameters of the sections.
    where : str
        What to name in error messages.
    ruled : bool or None
        Join consecutive sections by straight lines instead of one smooth fit.  None decides
        from the sections: ruled when a smooth fit strays from the straight joins of some pair
        of neighbouring sections by more than twice the tolerance (sparse frames that the mesh joins
        straight), smooth otherwise (dense samples of a motion).
    corner_angle : float, optional
        Also cut the faces where a loop turns by more than this many degrees between its
        points (the corners of a profile resampled as one loop, e.g. a square lofted into a
        circle).  None: one face per profile edge, as given.

    Returns
    -------
    SweepSolid
    """
    if not loops:
        raise InputError(f"expected at least one profile loop for {where}, got none")
    end_frames = check_end_frames(end_frames, where)
    pieces = [split_loop(loop, f"{where}, loop {i}", corner_angle) for i, loop in enumerate(loops)]
    grids = [grid for loop in pieces for grid, _, _ in loop]
    periodic = [p for loop in pieces for _, p, _ in loop]
    u_params = [u for loop in pieces for _, _, u in loop]

    def fit(ruled_faces: bool) -> list:
        return fit_faces(
            grids,
            periodic,
            tolerance,
            closed_path,
            v_params=v_params,
            u_params=u_params,
            ruled=ruled_faces,
        )

    surfaces = fit(bool(ruled))
    sections = grids[0].shape[0]
    if (
        ruled is None
        and sections <= SMOOTH_ABOVE
        and _strays_from_chords(surfaces, grids, tolerance)
    ):
        surfaces = fit(True)
    geoms = [occ.bspline_surface(s) for s in surfaces]
    faces = [_strips(s, g) for s, g in zip(surfaces, geoms, strict=True)]
    if closed_path:
        groups, start = [], 0
        for loop in pieces:
            groups.append([f for face in faces[start : start + len(loop)] for f in face])
            start += len(loop)
    else:
        groups = [[f for face in faces for f in face] + _caps(pieces, geoms, end_frames)]
    size = max(1.0, float(np.abs(np.concatenate([g.reshape(-1, 3) for g in grids])).max()))
    shape = occ.sew_solid(groups, SEWING_RELATIVE * size, where)
    return SweepSolid(shape, tuple(surfaces))


def _strips(surface: SplineSurface, geom) -> list:
    """The faces of a fitted surface: one, or one per strip when it is ruled between sections.

    A degree-1 direction with interior knots is only C0 there, and CAD checks refuse C0 faces
    (and call many flat strips in one face faceted): each strip becomes its own face, its
    poles the surface's, so neighbouring strips share their section curves exactly.
    """
    from dqcad.kernels.brep_fit import SplineAxis

    count = surface.v.pole_count
    if surface.v.degree != 1 or count <= 2:
        return [occ.face_of_surface(geom)]
    line = SplineAxis(1, np.array([0.0, 1.0]), np.array([2, 2]), False)
    steps = count if surface.v.periodic else count - 1
    faces = []
    for k in range(steps):
        poles = surface.poles[:, [k, (k + 1) % count]]
        strip = SplineSurface(poles, surface.u, line, surface.max_error)
        faces.append(occ.face_of_surface(occ.bspline_surface(strip)))
    return faces


def _strays_from_chords(surfaces, grids, tolerance: float) -> bool:
    """Whether a smooth fit leaves the straight joins of neighbouring sections by > 2 tolerances.

    Frames sampled densely enough for a mesh within the tolerance have chords within the
    tolerance of the smooth motion; twice that separates them from sparse frames safely.
    """
    for surface, grid in zip(surfaces, grids, strict=True):
        v = surface.v_data
        periodic = surface.v.periodic
        following = np.append(v[1:], v[0] + 1.0) if periodic else v[1:]
        middle = 0.5 * ((v if periodic else v[:-1]) + following)
        fitted = surface.evaluate(surface.u_data, np.mod(middle, 1.0) if periodic else middle)
        chords = 0.5 * (grid + np.roll(grid, -1, axis=0))
        chords = chords if periodic else chords[:-1]
        if float(np.linalg.norm(fitted - chords, axis=2).max()) > 2.0 * tolerance:
            return True
    return False


def _caps(pieces, geoms, end_frames) -> list:
    """Planar caps bounded by the side faces' end curves, outer loop and holes."""
    caps = []
    for end, v in ((0, 0.0), (-1, 1.0)):
        wires, all_points = [], []
        start = 0
        for loop in pieces:
            edges = []
            for grid, _, _ in loop:
                curve = geoms[start].VIso(v)
                edges.append(occ.edge_of_curve(curve))
                all_points.append(grid[end])
                start += 1
            wires.append(occ.wire_of_edges(edges))
        frame = None if end_frames is None else np.asarray(end_frames)[end]
        origin, normal = _plane(np.concatenate(all_points), frame)
        caps.append(occ.planar_face(origin, normal, wires[0], wires[1:]))
    return caps


def check_end_frames(end_frames: object, where: str) -> np.ndarray | None:
    """Return end frames as (2, 4, 4) float64, or None.

    Parameters
    ----------
    end_frames : array_like, shape (2, 4, 4), or None
        The start and end frames of an open sweep (its caps' planes).
    where : str
        What they belong to, for messages.

    Returns
    -------
    ndarray, shape (2, 4, 4), or None

    Raises
    ------
    InputError
        For another shape or non-finite values.
    GeometryError
        For a frame whose Z axis is zero.
    """
    if end_frames is None:
        return None
    frames = np.asarray(end_frames, dtype=float)
    if frames.shape != (2, 4, 4) or not np.all(np.isfinite(frames)):
        raise InputError(f"expected two finite (4, 4) end frames for {where}, got {frames.shape}")
    if np.any(np.linalg.norm(frames[:, :3, 2], axis=1) <= 1e-12):
        raise GeometryError(f"expected end frames with a non-zero Z axis for {where}")
    return frames


def seam_solid(
    loops: Sequence[LoopGrid], seam: np.ndarray, tolerance: float, where: str = "the sweep"
) -> SweepSolid:
    """The B-rep of a closed sweep whose last section joins the first turned onto itself.

    A Möbius-like band: point ``p`` of the last section joins point ``seam[p]`` of the first
    (over the stacked loops).  The first section, renumbered by ``seam``, is appended as the
    closing section, so each edge's face runs once round and ends on the start of the face
    the turn carries it to; sewing joins them there (no caps).

    Parameters
    ----------
    loops : sequence of LoopGrid
        Outer loop first, then holes, as for :func:`sweep_solid`.
    seam : ndarray of int, shape (sum n_i,)
    tolerance : float
        Largest distance, mm, from every fitted face to its exact points.
    where : str
        What to name in errors.
    """
    sizes = [np.asarray(lp.points).shape[1] for lp in loops]
    first = np.concatenate([np.asarray(lp.points, dtype=float)[0] for lp in loops])
    closing = first[np.asarray(seam)]
    bounds = np.cumsum([0, *sizes])
    closed_loops = [
        LoopGrid(
            np.concatenate([np.asarray(lp.points, dtype=float), closing[None, a:b]]),
            lp.edge_index,
            lp.edge_parameter,
        )
        for lp, a, b in zip(loops, bounds[:-1], bounds[1:], strict=True)
    ]
    pieces = [split_loop(lp, f"{where}, loop {i}") for i, lp in enumerate(closed_loops)]
    grids = [grid for loop in pieces for grid, _, _ in loop]
    periodic = [p for loop in pieces for _, p, _ in loop]
    u_params = [u for loop in pieces for _, _, u in loop]
    surfaces = fit_faces(grids, periodic, tolerance, False, u_params=u_params)
    faces = [occ.face_of_surface(occ.bspline_surface(s)) for s in surfaces]
    size = max(1.0, float(np.abs(first).max()))
    groups = [faces] if len(loops) == 1 else None
    if groups is None:
        groups, start = [], 0
        for loop in pieces:
            groups.append(faces[start : start + len(loop)])
            start += len(loop)
    shape = occ.sew_solid(groups, SEWING_RELATIVE * size, where)
    return SweepSolid(shape, tuple(surfaces))
