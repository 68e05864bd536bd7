"""Profile Booleans (``+ - &``) through manifold3d's CrossSection, keeping the exact edges.

The profiles are discretised, combined by CrossSection (Clipper2), and every piece of the
result that runs along consecutive points of one original edge is given that edge back: a
whole line or arc that the Boolean did not touch is the original edge, and an arc that was cut
keeps its exact sub-arc between the surviving discretisation points. Only the short pieces
from the last surviving point of a cut curve to the crossing point, and the crossing points
themselves, are polygonal (straight segments within the chordal tolerance of the true curve).
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np

from dqcad.dsl.edges import ArcEdge, Edge, LineEdge, Loop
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

    if all(s is not None for s in seg) and all(joins(k) for k in range(m)):
        # The contour is one closed original edge (a circle or an ellipse), whole.
        la, e, s0, s1 = seg[0]
        edge = loops[la][0].edges[e]
        return Loop((edge if s1 > s0 else edge.reversed(),))
    start = next((k for k in range(m) if not joins(k)), 0)
    order = [(start + k) % m for k in range(m)]
    edges: list[Edge] = []
    k = 0
    while k < m:
        i = order[k]
        s = seg[i]
        if s is None:
            edges.append(LineEdge(tuple(pts[i]), tuple(pts[(i + 1) % m])))
            k += 1
            continue
        j = k
        while j + 1 < m and joins(order[j + 1]):
            j += 1
        last = order[j]
        la, e, s0, _ = s
        s1 = seg[last][3]
        edges.append(_piece(loops[la][0].edges[e], s0, s1, pts[i], pts[(last + 1) % m]))
        k = j + 1
    return Loop(tuple(edges))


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
        rebuilt.append(_rebuild(c, match, owner[np.maximum(match, 0)], loops))
    segments = a.segments if a.segments is not None else b.segments
    return Profile(rebuilt[0], rebuilt[1:], segments=segments)
