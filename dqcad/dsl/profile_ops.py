"""Profile Booleans (``+ - &``) through manifold3d's CrossSection, keeping the exact edges.

The profiles are discretised, combined by CrossSection (Clipper2), and every piece of the
result that runs along one original edge is given that edge back: a whole line or arc that the
Boolean did not touch is the original edge, and a cut one keeps its exact sub-edge. Where two
lines or circular arcs cross, the crossing point is computed exactly, so the result is exact
(its area to rounding). Only next to crossings involving an ellipse or another curve (a
spiral) do the short pieces from the last surviving discretisation point to the crossing stay
straight, within the chordal tolerance of the true curve.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

import numpy as np

from dqcad.dsl.edges import TAU, ArcEdge, Edge, LineEdge, Loop
from dqcad.dsl.planar import carrier_crossing
from dqcad.errors import GeometryError, InputError

#: A result vertex within this fraction of the operands' size of an original point is that
#: point (Clipper2 rounds coordinates to about 1e-8 mm).
_MATCH = 1e-7


def _loops_of(
    profiles: list[Any], tol: Any
) -> list[tuple[Any, np.ndarray, np.ndarray, np.ndarray]]:
    """(loop, points, edge_index, edge_parameter) for every loop of every profile."""
    out = []
    for prof in profiles:
        polys = prof.polygons(tol)
        for lp, p, i, s in zip(
            prof.loops, polys, polys.edge_index, polys.edge_parameter, strict=True
        ):
            out.append((lp, np.asarray(p, dtype=float), np.asarray(i), np.asarray(s)))
    return out


def _match(vertices: np.ndarray, originals: np.ndarray, eps: float) -> np.ndarray:
    """Index into ``originals`` of each vertex within ``eps``, or -1."""
    out = np.full(len(vertices), -1, dtype=np.int64)
    for start in range(0, len(vertices), 256):
        v = vertices[start : start + 256]
        d = np.linalg.norm(v[:, None, :] - originals[None, :, :], axis=2)
        best = np.argmin(d, axis=1)
        ok = d[np.arange(len(v)), best] <= eps
        out[start : start + 256] = np.where(ok, best, -1)
    return out


def _segment_on_edge(
    a: tuple[int, int], b: tuple[int, int], loops: list
) -> tuple[int, int, float, float] | None:
    """``(loop, edge, s_from, s_to)`` when result vertices a -> b are neighbouring points of one
    original edge (either direction), else None."""
    la, ia = a
    lb, ib = b
    if la != lb or la < 0:
        return None
    _, pts, idx, par = loops[la]
    n = len(pts)
    if ib == (ia + 1) % n:
        e = int(idx[ia])
        s_to = float(par[ib]) if (idx[ib] == e and ib > ia) else 1.0
        return la, e, float(par[ia]), s_to
    if ia == (ib + 1) % n:
        e = int(idx[ib])
        s_from = float(par[ia]) if (idx[ia] == e and ia > ib) else 1.0
        return la, e, s_from, float(par[ib])
    return None


def _piece(edge: Edge, s0: float, s1: float, p0: np.ndarray, p1: np.ndarray) -> Edge:
    """The part of ``edge`` from parameter s0 to s1 (either order), from p0 to p1."""
    if isinstance(edge, LineEdge):
        return LineEdge(tuple(p0), tuple(p1))
    arc: ArcEdge = edge  # type: ignore[assignment]
    if (s0, s1) == (0.0, 1.0):
        return arc
    if (s0, s1) == (1.0, 0.0):
        return arc.reversed()
    a0 = arc.start_angle + s0 * arc.sweep
    return ArcEdge(arc.center, arc.axes, a0, (s1 - s0) * arc.sweep)


def _loop_of_runs(seg: list, points: Any, loops: list, joins: Callable[[int], bool]) -> Loop:
    """One result contour as edges: each run of segments along one original edge becomes that
    edge's piece, every other segment a line from ``points[k]`` to ``points[k + 1]``.

    ``seg[k]`` is ``(loop, edge, s0, s1)`` for a segment on an original edge, else None;
    ``joins(k)`` tells whether segment k continues the run of segment k - 1. A contour whose
    segments all join is one whole closed original edge (a circle or an ellipse).
    """
    m = len(seg)
    start = next((k for k in range(m) if not joins(k)), None)
    if start is None:
        la, e, s0, s1 = seg[0]
        edge = loops[la][0].edges[e]
        return Loop((edge if s1 > s0 else edge.reversed(),))
    order = [(start + k) % m for k in range(m)]
    edges: list[Edge] = []
    k = 0
    while k < m:
        i = order[k]
        if seg[i] is None:
            edges.append(LineEdge(tuple(points[i]), tuple(points[(i + 1) % m])))
            k += 1
            continue
        j = k
        while j + 1 < m and joins(order[j + 1]):
            j += 1
        last = order[j]
        la, e, s0, _ = seg[i]
        s1 = seg[last][3]
        edges.append(_piece(loops[la][0].edges[e], s0, s1, points[i], points[(last + 1) % m]))
        k = j + 1
    return Loop(tuple(edges))


def _rebuild(contour: np.ndarray, match: np.ndarray, owner: np.ndarray, loops: list) -> Loop:
    """Edges of one result contour: original (sub-)edges where it follows them, lines elsewhere."""
    m = len(contour)
    tags = [tuple(owner[k]) if match[k] >= 0 else (-1, -1) for k in range(m)]
    pts = [loops[t[0]][1][t[1]] if t[0] >= 0 else contour[k] for k, t in enumerate(tags)]
    seg = [_segment_on_edge(tags[k], tags[(k + 1) % m], loops) for k in range(m)]

    def joins(k: int) -> bool:
        """Segment k continues the run of segment k - 1 along the same edge."""
        a, b = seg[k - 1], seg[k]
        return a is not None and b is not None and a[:2] == b[:2] and a[3] == b[2]

    return _loop_of_runs(seg, pts, loops, joins)


def _sources(contour: np.ndarray, loops: list, eps: float) -> list[tuple[int, int] | None]:
    """For each result segment k -> k + 1, the original polygon segment (loop, j) holding it."""
    starts, ends, owners = [], [], []
    for li, (_, pts, _, _) in enumerate(loops):
        starts.append(pts)
        ends.append(np.roll(pts, -1, axis=0))
        owners += [(li, j) for j in range(len(pts))]
    a, b = np.concatenate(starts), np.concatenate(ends)
    d = b - a
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)

    def distance(p: np.ndarray) -> np.ndarray:
        t = np.clip(np.einsum("ij,ij->i", p - a, d) / dd, 0.0, 1.0)
        return np.linalg.norm(a + t[:, None] * d - p, axis=1)

    near = [distance(p) <= eps for p in contour]
    out: list[tuple[int, int] | None] = []
    m = len(contour)
    for k in range(m):
        both = np.flatnonzero(near[k] & near[(k + 1) % m])
        out.append(owners[int(both[0])] if len(both) else None)
    return out


def _edge_param(edge: Edge, p: np.ndarray, estimate: float) -> float | None:
    """Parameter of the point ``p`` (on the edge) in [0, 1], nearest ``estimate``."""
    if isinstance(edge, LineEdge):
        a, b = np.array(edge.p0), np.array(edge.p1)
        d = b - a
        return float(np.dot(p - a, d) / np.dot(d, d))
    if isinstance(edge, ArcEdge) and edge.is_circular:
        u = np.linalg.solve(np.array(edge.axes), p - np.array(edge.center))
        theta = np.arctan2(u[1], u[0])
        k = np.round((edge.start_angle + estimate * edge.sweep - theta) / TAU)
        return float((theta + k * TAU - edge.start_angle) / edge.sweep)
    return None


def _circle(edge: Edge) -> tuple[np.ndarray, float] | None:
    if isinstance(edge, ArcEdge) and edge.is_circular:
        return np.array(edge.center), float(edge.radius)
    return None


def _crossing(e1: Edge, e2: Edge, near: np.ndarray) -> np.ndarray | None:
    """The exact crossing of two line / circular edges nearest ``near``, or None."""
    carriers = []
    for e in (e1, e2):
        if isinstance(e, LineEdge):
            carriers.append(("line", e.p0, np.subtract(e.p1, e.p0)))
        elif (circle := _circle(e)) is not None:
            carriers.append(("circle", *circle))
        else:
            return None
    return carrier_crossing(carriers[0], carriers[1], near)


def _rebuild_exact(
    contour: np.ndarray, match: np.ndarray, owner: np.ndarray, loops: list, chordal: float
) -> Loop:
    """Like :func:`_rebuild`, and the crossings of two line or circular edges are computed
    exactly, so a cut edge keeps its exact (sub-)edge right up to the crossing point."""
    m = len(contour)
    size = max(float(np.ptp(contour, axis=0).max()), 1e-300)
    src = _sources(contour, loops, max(2.0 * chordal, 1e-7 * size))
    point = [contour[k].copy() for k in range(m)]
    params: list[dict[tuple[int, int], list[float]]] = [{} for _ in range(m)]
    for k in range(m):
        if match[k] < 0:
            continue
        li, i = (int(x) for x in owner[k])
        _, pts, idx, par = loops[li]
        point[k] = pts[i]
        params[k].setdefault((li, int(idx[i])), []).append(float(par[i]))
        if par[i] == 0.0:
            params[k].setdefault((li, int(idx[i - 1])), []).append(1.0)

    def edge_of(source: tuple[int, int]) -> tuple[int, int, float, float]:
        li, j = source
        _, pts, idx, par = loops[li]
        n = len(pts)
        e = int(idx[j])
        s_b = float(par[(j + 1) % n]) if (j + 1 < n and idx[j + 1] == e) else 1.0
        return li, e, float(par[j]), s_b

    for k in range(m):
        before, after = src[k - 1], src[k]
        if before is None or after is None or before[0] == after[0]:
            continue  # not where the boundary passes from one operand's loop to another's
        l1, e1, a1, b1 = edge_of(before)
        l2, e2, a2, b2 = edge_of(after)
        edge1, edge2 = loops[l1][0].edges[e1], loops[l2][0].edges[e2]
        exact = _crossing(edge1, edge2, contour[k])
        if exact is None or np.linalg.norm(exact - contour[k]) > 4.0 * chordal + 1e-7 * size:
            continue
        s1 = _edge_param(edge1, exact, 0.5 * (a1 + b1))
        s2 = _edge_param(edge2, exact, 0.5 * (a2 + b2))
        if s1 is None or s2 is None:
            continue
        point[k] = exact
        params[k] = {(l1, e1): [min(max(s1, 0.0), 1.0)], (l2, e2): [min(max(s2, 0.0), 1.0)]}

    def on_edge(k: int) -> tuple[int, int, float, float] | None:
        if src[k] is None:
            return None
        li, e, s_a, s_b = edge_of(src[k])
        lo, hi = min(s_a, s_b), max(s_a, s_b)
        ends = []
        for v in (k, (k + 1) % m):
            ok = [x for x in params[v].get((li, e), []) if lo - 1e-9 <= x <= hi + 1e-9]
            if not ok:
                return None
            ends.append(ok)
        if len(ends[0]) == 1 and len(ends[1]) == 1 and ends[0][0] == ends[1][0]:
            return None
        # the run's direction follows the contour; pick the distinct end parameters
        s0 = ends[0][0] if len(ends[0]) == 1 else (hi if ends[1][0] <= lo + 1e-9 else lo)
        s1 = ends[1][0] if len(ends[1]) == 1 else (hi if s0 <= lo + 1e-9 else lo)
        return li, e, s0, s1

    seg = [on_edge(k) for k in range(m)]

    def joins(k: int) -> bool:
        a, b = seg[k - 1], seg[k]
        return a is not None and b is not None and a[:2] == b[:2] and abs(a[3] - b[2]) < 1e-12

    return _loop_of_runs(seg, point, loops, joins)


def _check_operand(other: Any, op: str) -> Any:
    from dqcad.dsl.profiles import Profile

    if isinstance(other, Profile):
        return other
    try:
        return Profile(other)
    except (InputError, GeometryError) as exc:
        raise InputError(
            f"expected a Profile (or polygon points) on both sides of '{op}' between profiles, "
            f"got {type(other).__name__}: {exc}"
        ) from None


def boolean(a: Any, b: Any, op: str, tolerance: Any = None) -> Any:
    """``a + b``, ``a - b`` or ``a & b`` of two profiles: a new Profile.

    Parameters
    ----------
    a, b : Profile (``b`` may be polygon points)
    op : {"+", "-", "&"}
    tolerance : Tolerance, float (chordal mm) or None for the tolerance in force
        How finely curved edges are discretised for the Boolean; the result keeps every
        original edge, or exact sub-arc, that it follows.

    Returns
    -------
    Profile
        One outer loop with its holes.

    Raises
    ------
    GeometryError
        When the result is empty or falls apart into several separate regions (a profile has
        one outer loop: combine the pieces as bodies instead).
    """
    from dqcad.dsl.profiles import Profile, resolve_tolerance

    b = _check_operand(b, op)
    tol = resolve_tolerance(tolerance)
    manifold3d = importlib.import_module("manifold3d")
    loops = _loops_of([a, b], tol)
    n_a = len(a.loops)
    sections = [
        manifold3d.CrossSection([p for _, p, _, _ in loops[:n_a]]),
        manifold3d.CrossSection([p for _, p, _, _ in loops[n_a:]]),
    ]
    result = {"+": sections[0] + sections[1], "-": sections[0] - sections[1]}.get(op)
    if result is None:
        result = sections[0] ^ sections[1]
    contours = [np.asarray(c, dtype=float) for c in result.to_polygons()]
    contours = [c for c in contours if len(c) >= 3]
    areas = [
        0.5 * float(np.sum(c[:, 0] * np.roll(c[:, 1], -1) - np.roll(c[:, 0], -1) * c[:, 1]))
        for c in contours
    ]
    what = {"+": "union", "-": "difference", "&": "intersection"}[op]
    outers = [k for k, ar in enumerate(areas) if ar > 0]
    if not outers:
        raise GeometryError(f"the {what} of the two profiles is empty")
    if len(outers) > 1:
        raise GeometryError(
            f"the {what} of the two profiles falls apart into {len(outers)} separate regions; a "
            "profile has one outer loop (build the pieces as separate bodies and add those)"
        )
    originals = np.concatenate([p for _, p, _, _ in loops])
    owner = np.concatenate(
        [
            np.stack([np.full(len(p), li), np.arange(len(p))], axis=1)
            for li, (_, p, _, _) in enumerate(loops)
        ]
    )
    size = max(float(np.ptp(originals, axis=0).max()), 1e-300)
    rebuilt = []
    for k in [outers[0]] + [k for k in range(len(contours)) if k not in outers]:
        c = contours[k]
        match = _match(c, originals, _MATCH * size)
        own = owner[np.maximum(match, 0)]
        try:
            rebuilt.append(_rebuild_exact(c, match, own, loops, tol.chordal))
        except (GeometryError, InputError, ValueError, np.linalg.LinAlgError):
            rebuilt.append(_rebuild(c, match, own, loops))  # polygonal crossings
    segments = a.segments if a.segments is not None else b.segments
    return Profile(rebuilt[0], rebuilt[1:], segments=segments)
