"""Profiles as sections: discretised loops (outer CCW, holes CW) with their edge bookkeeping."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.dsl.planar import signed_area
from dqcad.dsl.profiles import Profile, validate_polygon_loops
from dqcad.errors import GeometryError, InputError
from dqcad.tolerances import Tolerance

__all__ = [
    "Section",
    "is_profile",
    "matched_sections",
    "section_of",
    "seam_permutation",
    "split_segments",
    "symmetry_turns",
    "twist_pieces",
]

#: Share of the chordal tolerance a twisted quad's diagonal split may use: the path's own
#: sampling already spends most of the tolerance on the chords of the point paths, and the two
#: deviations can add at a quad's centre.
TWIST_SHARE: float = 0.5

#: Most pieces one straight segment is cut into for the twist of a sweep (a bound on the mesh
#: size for frames far too sparse for their twist).
MAX_PIECES: int = 4096


@dataclass(frozen=True)
class Section:
    """A discretised profile.

    Attributes
    ----------
    points : tuple of (n_i, 2) float arrays
        One closed polygon per loop (last point not repeated); ``points[0]`` is the outer boundary
        (counter-clockwise), the others are holes (clockwise).
    edge_index : tuple of (n_i,) int arrays
        For each point, the index of the profile edge it starts (its loop's edge numbering).
    edge_parameter : tuple of (n_i,) float arrays
        The point's parameter in [0, 1) on that edge.
    straight : tuple of (n_i,) bool arrays
        For each point, whether the segment from it to the next point of its loop lies on a
        straight profile edge (exact, so it can be cut into pieces without leaving the profile).
        Empty when unknown: then no segment counts as straight.
    """

    points: tuple[np.ndarray, ...]
    edge_index: tuple[np.ndarray, ...]
    edge_parameter: tuple[np.ndarray, ...]
    straight: tuple[np.ndarray, ...] = ()

    def straight_segments(self) -> tuple[np.ndarray, ...]:
        """The ``straight`` flags per loop, all False when they are unknown."""
        if len(self.straight) == len(self.points):
            return self.straight
        return tuple(np.zeros(len(p), dtype=bool) for p in self.points)

    @property
    def counts(self) -> tuple[int, ...]:
        """Points per loop."""
        return tuple(len(p) for p in self.points)

    @property
    def area(self) -> float:
        """Area of the polygons in mm^2 (outer minus holes)."""
        return float(sum(signed_area(p) for p in self.points))

    @property
    def extent(self) -> float:
        """Largest distance of a section point from the frame origin, in mm."""
        return float(max(np.linalg.norm(p, axis=1).max() for p in self.points))


def is_profile(profile: Any) -> bool:
    """True for a dqcad :class:`~dqcad.Profile` (loops of edges), False for raw polygons."""
    return isinstance(profile, Profile)


def _check_polygon(points: Any, where: str, index: int) -> np.ndarray:
    try:
        p = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"expected (n, 2) profile points for {where}, got {points!r}") from None
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError(
            f"expected (n, 2) profile points for {where} (loop {index}), got shape {p.shape}"
        )
    if not np.isfinite(p).all():
        raise InputError(f"expected finite profile points for {where} (loop {index}), got NaN/inf")
    if len(p) > 3 and np.allclose(p[0], p[-1]):
        p = p[:-1]
    if len(p) < 3:
        raise GeometryError(
            f"expected a profile loop with at least 3 points for {where}, got {len(p)} "
            f"(loop {index})"
        )
    return p


def _polygon_loops(profile: Any, where: str) -> list[np.ndarray]:
    a = None
    try:
        a = np.asarray(profile, dtype=np.float64)
    except (TypeError, ValueError):
        pass
    if a is not None and a.ndim == 2:
        loops = [_check_polygon(a, where, 0)]
    elif isinstance(profile, list | tuple) and len(profile) > 0:
        loops = [_check_polygon(p, where, i) for i, p in enumerate(profile)]
    else:
        raise InputError(
            f"expected a Profile (dqcad.circle, rect, polygon, ...), an (n, 2) array or a list "
            f"of (n_i, 2) loops for {where}, got {type(profile).__name__}"
        )
    # Orientation is fixed here, not guessed later: outer counter-clockwise, holes clockwise.
    out = []
    for i, p in enumerate(loops):
        ccw = signed_area(p) > 0.0
        if ccw != (i == 0):
            p = p[::-1].copy()
        out.append(p)
    validate_polygon_loops(out, where)
    return out


def section_of(profile: Any, tol: Tolerance, segments: int | None, where: str) -> Section:
    """Discretise ``profile`` for ``where`` with the tolerance, or ``segments`` per full turn.

    Parameters
    ----------
    profile : Profile, (n, 2) array_like or list of (n_i, 2) array_like
        A dqcad profile or raw polygons (outer first, then holes; orientation is fixed here).
    tol : Tolerance
        Chordal and angular tolerance of the discretisation.
    segments : int or None
        Segments per full turn of curved edges (overrides the tolerance).
    """
    if is_profile(profile):
        polys = profile.polygons(tol, segments)
        raw = zip(polys, polys.edge_index, polys.edge_parameter, strict=True)
        pts, idx, par = [], [], []
        for p, i, s in raw:
            pts.append(np.asarray(p, dtype=np.float64))
            idx.append(np.asarray(i, dtype=np.int64))
            par.append(np.asarray(s, dtype=np.float64))
        straight = tuple(_line_flags(lp, i) for lp, i in zip(profile.loops, idx, strict=True))
        for k, p in enumerate(pts):
            if len(p) < 3:
                raise GeometryError(
                    f"expected a profile loop with at least 3 points for {where}, got {len(p)} "
                    f"(loop {k})"
                )
    else:
        pts = _polygon_loops(profile, where)
        idx = [np.arange(len(p), dtype=np.int64) for p in pts]
        par = [np.zeros(len(p)) for p in pts]
        # Raw polygons are made of straight segments only.
        straight = tuple(np.ones(len(p), dtype=bool) for p in pts)
    section = Section(tuple(pts), tuple(idx), tuple(par), straight)
    _check_area(section, where)
    return section


def _line_flags(loop: Any, edge_index: np.ndarray) -> np.ndarray:
    """Whether each discretised point starts a segment of a straight edge of ``loop``."""
    edges = getattr(loop, "edges", None)
    if edges is None:
        return np.zeros(len(edge_index), dtype=bool)
    line = np.array([getattr(e, "kind", None) == "line" for e in edges], dtype=bool)
    return line[edge_index]


def split_segments(
    points: tuple[np.ndarray, ...],
    edge_index: tuple[np.ndarray, ...],
    edge_parameter: tuple[np.ndarray, ...],
    pieces: tuple[np.ndarray, ...],
) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """Cut segment ``i`` of every loop (point ``i`` to the next) into ``pieces[i]`` equal parts.

    Parameters
    ----------
    points : tuple of (..., n_i, 2) float
        Loop points, with any leading axes (one per section); the cuts are the same in all.
    edge_index, edge_parameter : tuple of (n_i,)
        The bookkeeping of :class:`Section`; new points inherit their segment's edge and get
        parameters spaced evenly up to the next point's (1 at the edge's end).
    pieces : tuple of (n_i,) int >= 1
        Parts per segment.

    Returns
    -------
    points, edge_index, edge_parameter
        The loops with the new points inserted after each segment's start.
    """
    out_pts, out_idx, out_par = [], [], []
    for p, idx, par, count in zip(points, edge_index, edge_parameter, pieces, strict=True):
        count = np.asarray(count, dtype=np.int64)
        n = len(idx)
        if (count == 1).all():
            out_pts.append(p)
            out_idx.append(idx)
            out_par.append(par)
            continue
        src = np.repeat(np.arange(n), count)
        first = np.repeat(np.cumsum(count) - count, count)
        frac = (np.arange(len(src)) - first) / count[src]
        nxt = (src + 1) % n
        a = p[..., src, :]
        out_pts.append(a + frac[:, None] * (p[..., nxt, :] - a))
        end = np.where(idx[nxt] == idx[src], par[nxt], 1.0)
        out_idx.append(idx[src])
        out_par.append(par[src] + frac * (end - par[src]))
    return tuple(out_pts), tuple(out_idx), tuple(out_par)


def twist_pieces(
    rings: list[np.ndarray],
    following: list[np.ndarray],
    straight: tuple[np.ndarray, ...],
    chordal: float,
) -> tuple[np.ndarray, ...]:
    """Pieces each straight segment needs so its twisted quads stay within ``chordal``.

    A straight segment (ends ``A``, ``A + e``) carried from one section to the next (``A + f``,
    ``A + f + e + g``) sweeps a bilinear quad, which the mesh splits along one diagonal. Its
    largest distance from the two triangles is at the centre, ``|g . N| / 4`` with ``N`` the unit
    normal ``e x f(s)`` (``f(s) = f + s g`` the motion of the point at ``s``); ``g . (e x f(s))``
    does not depend on ``s``, so the deviation is ``|g . (e x f)| / (4 |e x f(s)|)``, largest
    where ``|e x f(s)|`` is smallest. ``g`` is the edge turned by the relative rotation of the two
    frames (its part about the edge's own direction and any turn keeping the face planar give
    ``g . N = 0``). Cutting the segment into ``m`` pieces divides the deviation by ``m``; it is
    kept within :data:`TWIST_SHARE` of the chordal tolerance.

    Parameters
    ----------
    rings : list of (k, n_i, 3) float
        World points of each loop in every section.
    following : list of (steps, n_i, 3) float
        The points each ring's points join (see :func:`~dqcad.bodies.paths.following_rings`).
    straight : tuple of (n_i,) bool
        Which segments (point ``i`` to ``i + 1``) lie on straight profile edges.
    chordal : float
        Chordal tolerance in mm.

    Returns
    -------
    tuple of (n_i,) int
        Pieces per segment: 1 for curved segments and for untwisted straight ones.
    """
    out = []
    for ring, nxt_ring, line in zip(rings, following, straight, strict=True):
        n = ring.shape[1]
        pieces = np.ones(n, dtype=np.int64)
        cols = np.flatnonzero(line)
        if len(cols) == 0 or len(nxt_ring) == 0:
            out.append(pieces)
            continue
        ends = (cols + 1) % n
        here = ring[: len(nxt_ring)]
        a0, a1 = here[:, cols], nxt_ring[:, cols]
        e = here[:, ends] - a0
        g = nxt_ring[:, ends] - a1 - e
        ef = np.cross(e, a1 - a0)
        eg = np.cross(e, g)
        twist = np.abs(np.einsum("kci,kci->kc", g, ef))
        # |e x f(s)|^2 = A + 2 B s + C s^2 on s in [0, 1]: its smallest value.
        qa = np.einsum("kci,kci->kc", ef, ef)
        qb = np.einsum("kci,kci->kc", ef, eg)
        qc = np.einsum("kci,kci->kc", eg, eg)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.clip(np.where(qc > 0.0, -qb / qc, 0.0), 0.0, 1.0)
        least = np.minimum(np.minimum(qa, qa + 2.0 * qb + qc), qa + 2.0 * qb * s + qc * s * s)
        width = np.sqrt(np.maximum(least, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            deviation = np.where(twist > 0.0, twist / (4.0 * width), 0.0)
        # A collapsed quad (zero width) is a fold, which the fold check reports.
        deviation = np.where(np.isfinite(deviation), deviation, 0.0).max(axis=0)
        need = np.ceil(deviation / (TWIST_SHARE * chordal) * (1.0 - 1e-9))
        pieces[cols] = np.clip(need, 1, MAX_PIECES).astype(np.int64)
        out.append(pieces)
    return tuple(out)


def _turned(points: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return points @ np.array([[c, s], [-s, c]])


def seam_permutation(
    points: tuple[np.ndarray, ...], angle: float, tolerance: float
) -> np.ndarray | None:
    """The point map taking the section onto itself turned by ``angle``, or None.

    Parameters
    ----------
    points : tuple of (n_i, 2) float
        The section loops (outer first).
    angle : float
        Turn about the frame origin in radians.
    tolerance : float
        Largest distance, in mm, between a turned point and the point it lands on.

    Returns
    -------
    (sum n_i,) int or None
        Over the stacked loops: point ``p`` turned lands on point ``perm[p]``. Each loop goes
        onto a loop of the same kind and size with a cyclic shift (holes may trade places).
    """
    starts = np.concatenate([[0], np.cumsum([len(p) for p in points])])
    perm = np.empty(int(starts[-1]), dtype=np.int64)
    taken: set[int] = set()
    for a, p in enumerate(points):
        q = _turned(p, angle)
        found = False
        for b, target in enumerate(points):
            if b in taken or len(target) != len(p) or (a == 0) != (b == 0):
                continue
            shift = int(np.argmin(np.linalg.norm(target - q[0], axis=1)))
            rolled = np.roll(target, -shift, axis=0)
            if float(np.linalg.norm(rolled - q, axis=1).max()) <= tolerance:
                perm[starts[a] : starts[a + 1]] = starts[b] + (np.arange(len(p)) + shift) % len(p)
                taken.add(b)
                found = True
                break
        if not found:
            return None
    return perm


def symmetry_turns(points: tuple[np.ndarray, ...], tolerance: float) -> list[float]:
    """Turns in degrees, in [0, 360), that map the section onto itself (0 always does)."""
    outer = points[0]
    centred = outer[0]
    turns = {0.0}
    for q in outer[1:]:
        if abs(np.linalg.norm(q) - np.linalg.norm(centred)) > tolerance:
            continue
        angle = math.atan2(q[1], q[0]) - math.atan2(centred[1], centred[0])
        if seam_permutation(points, angle, tolerance) is not None:
            turns.add(round(math.degrees(angle) % 360.0, 6) % 360.0)
    return sorted(turns)


def _check_area(section: Section, where: str) -> None:
    extent = max(section.extent, 1e-300)
    if not section.area > 1e-12 * extent * extent:
        raise GeometryError(
            f"expected a profile with positive area for {where}, got area {section.area:.3g} "
            f"mm^2 (are the points collinear, or do the holes cover the outer loop?)"
        )


def _start_on_x_ray(points: np.ndarray) -> np.ndarray:
    """The polygon re-started where the ray from its centroid along +X first leaves it.

    The crossing becomes the first point (inserted on its edge unless a vertex is there).
    """
    centre = points.mean(axis=0)
    a = points - centre
    b = np.roll(a, -1, axis=0)
    crosses = (a[:, 1] < 0.0) != (b[:, 1] < 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = a[:, 1] / (a[:, 1] - b[:, 1])
    x = a[:, 0] + s * (b[:, 0] - a[:, 0])
    hits = np.flatnonzero(crosses & (x > 0.0))
    if len(hits) == 0:
        return points
    i = int(hits[np.argmax(x[hits])])
    start = centre + a[i] + s[i] * (b[i] - a[i])
    rolled = np.roll(points, -(i + 1), axis=0)
    size = max(float(np.abs(a).max()), 1e-300)
    if np.linalg.norm(rolled[0] - start) <= 1e-12 * size:
        return rolled
    if np.linalg.norm(rolled[-1] - start) <= 1e-12 * size:
        return np.roll(rolled, 1, axis=0)
    return np.vstack([start, rolled])


def _resample_loop(points: np.ndarray, n: int, corner_turn: float) -> np.ndarray:
    """``n`` points equally spaced in arc length from the first point, corners kept exactly.

    A vertex where the polygon turns by more than ``corner_turn`` radians is a corner: the
    sample nearest to it along the loop moves onto it, so corners stay sharp while point ``i``
    stays near the fraction ``i / n`` of the perimeter on every loop.
    """
    closed = np.vstack([points, points[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    total = float(cum[-1])
    s = np.arange(n) * (total / n)
    incoming = points - np.roll(points, 1, axis=0)
    outgoing = np.roll(points, -1, axis=0) - points
    cos = np.einsum("ki,ki->k", incoming, outgoing) / np.maximum(
        np.linalg.norm(incoming, axis=1) * np.linalg.norm(outgoing, axis=1), 1e-300
    )
    corners = np.flatnonzero(np.arccos(np.clip(cos, -1.0, 1.0)) > corner_turn)
    taken = set()
    for c in corners:
        j = int(round(cum[c] / total * n)) % n
        if j not in taken and (j != 0 or c == 0):
            s[j] = cum[c] if j != 0 else 0.0
            taken.add(j)
    return np.column_stack([np.interp(s, cum, closed[:, 0]), np.interp(s, cum, closed[:, 1])])


def matched_sections(
    profiles: list[Any], tol: Tolerance, segments: int | None, where: str
) -> list[Section]:
    """Discretise several profiles so that point ``i`` of every loop corresponds across them.

    Profiles with the same edge structure (loops and edges per loop) are sampled edge by edge
    with the largest count any of them needs, so edge starts match edge starts. Otherwise every
    loop starts where the ray from its centroid along +X leaves it (so a square and a circle
    start on the same side) and is resampled to a common count equally spaced in arc length,
    with each corner (a turn above the angular tolerance) taken by its nearest sample so corners
    stay sharp. The correspondence is fixed by this rule; nothing is searched for.
    """
    sections = [
        section_of(p, tol, segments, f"{where} profile {i}") for i, p in enumerate(profiles)
    ]
    loops = {len(s.points) for s in sections}
    if len(loops) != 1:
        counts = [len(s.points) for s in sections]
        raise GeometryError(
            f"expected the same number of loops (outer + holes) in every profile for {where}, "
            f"got {counts}"
        )
    if all(s.counts == sections[0].counts for s in sections) and all(
        all(np.array_equal(a, b) for a, b in zip(s.edge_index, sections[0].edge_index, strict=True))
        for s in sections
    ):
        # A segment is straight in the blend only when it is straight in every profile.
        line = tuple(
            np.logical_and.reduce([s.straight_segments()[li] for s in sections])
            for li in range(len(sections[0].points))
        )
        return [Section(s.points, s.edge_index, s.edge_parameter, line) for s in sections]
    structured = all(is_profile(p) for p in profiles)
    if structured:
        edge_counts = [[len(lp.edges) for lp in p.loops] for p in profiles]
        structured = all(c == edge_counts[0] for c in edge_counts)
    out_pts: list[list[np.ndarray]] = [[] for _ in sections]
    out_idx: list[list[np.ndarray]] = [[] for _ in sections]
    out_par: list[list[np.ndarray]] = [[] for _ in sections]
    out_line: list[np.ndarray] = []
    for li in range(len(sections[0].points)):
        if structured:
            n_edges = len(profiles[0].loops[li].edges)
            need = [
                max(int(np.count_nonzero(s.edge_index[li] == e)) for s in sections)
                for e in range(n_edges)
            ]
            for si, p in enumerate(profiles):
                pts, idx, par = [], [], []
                for e, edge in enumerate(p.loops[li].edges):
                    s = np.arange(need[e]) / need[e]
                    pts.append(np.asarray(edge.evaluate(s), dtype=np.float64))
                    idx.append(np.full(need[e], e, dtype=np.int64))
                    par.append(s)
                out_pts[si].append(np.concatenate(pts))
                out_idx[si].append(np.concatenate(idx))
                out_par[si].append(np.concatenate(par))
            # A segment is straight in the blend only when it is straight in every profile.
            out_line.append(
                np.logical_and.reduce(
                    [_line_flags(p.loops[li], out_idx[si][-1]) for si, p in enumerate(profiles)]
                )
            )
        else:
            starts = [_start_on_x_ray(s.points[li]) for s in sections]
            n = max(len(p) for p in starts)
            corner = 1.01 * math.radians(tol.angular)
            for si, p in enumerate(starts):
                out_pts[si].append(_resample_loop(p, n, corner))
                out_idx[si].append(np.zeros(n, dtype=np.int64))
                out_par[si].append(np.arange(n) / n)
            # Resampled points need not lie on one straight edge between two samples.
            out_line.append(np.zeros(n, dtype=bool))
    result = [
        Section(tuple(p), tuple(i), tuple(s), tuple(out_line))
        for p, i, s in zip(out_pts, out_idx, out_par, strict=True)
    ]
    for i, s in enumerate(result):
        _check_area(s, f"{where} profile {i}")
    return result
