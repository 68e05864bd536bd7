"""Plane helpers shared by profiles, their offsets and Booleans, sections and the kernels."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["carrier_crossing", "point_in_polygon", "segments_intersect", "signed_area"]


def signed_area(points: np.ndarray) -> float:
    """Shoelace signed area of a closed polygon: positive when counter-clockwise.

    Parameters
    ----------
    points : (n, 2) float
        The corners in order, in mm; the last joins the first (not repeated).

    Returns
    -------
    float
        The area in mm^2, negative for a clockwise polygon.

    Examples
    --------
    >>> import numpy as np
    >>> from dqcad.dsl.planar import signed_area
    >>> signed_area(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]))
    2.0
    """
    p = np.asarray(points, dtype=np.float64)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def carrier_crossing(a: tuple[str, Any, Any], b: tuple[str, Any, Any], near: Any) -> Any:
    """Where two carriers (lines or circles) cross, the crossing nearest ``near``; or None.

    The one home of the exact line-line, line-circle and circle-circle crossings that the
    profile offsets (corners of offset edges) and the profile Booleans (where the boundary
    passes from one operand to the other) compute.

    Parameters
    ----------
    a, b : tuple
        ``("line", point (2,), direction (2,))`` (mm; the direction need not be unit) or
        ``("circle", centre (2,), radius)`` (mm).
    near : array_like, shape (2,), mm
        Of two crossings, the one nearer this point is returned.

    Returns
    -------
    ndarray, shape (2,), mm, or None
        None for parallel lines, concentric circles and carriers that do not meet.

    Examples
    --------
    >>> from dqcad.dsl.planar import carrier_crossing
    >>> carrier_crossing(("line", (0, 0), (1, 0)), ("circle", (0, 0), 2.0), (3, 0)).tolist()
    [2.0, 0.0]
    """
    if a[0] != "line" and b[0] == "line":
        a, b = b, a
    pa, qa = np.asarray(a[1], dtype=float), a[2]
    pb, qb = np.asarray(b[1], dtype=float), b[2]
    if a[0] == "line" and b[0] == "line":
        qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
        den = float(qa[0] * qb[1] - qa[1] * qb[0])
        if abs(den) <= 1e-12 * float(np.linalg.norm(qa) * np.linalg.norm(qb)):
            return None
        w = pb - pa
        return pa + float(w[0] * qb[1] - w[1] * qb[0]) / den * qa
    if a[0] == "line":
        q, r = np.asarray(qa, dtype=float), float(qb)
        qq = float(q @ q)
        w = pa - pb
        half = float(w @ q) / qq
        disc = half * half - (float(w @ w) - r * r) / qq
        if disc < 0.0:
            return None
        root = math.sqrt(disc)
        points = [pa + (-half + root) * q, pa + (-half - root) * q]
    else:
        ra, rb = float(qa), float(qb)
        gap = pb - pa
        dist = float(np.linalg.norm(gap))
        if dist <= 1e-12 * max(ra, rb) or dist > ra + rb or dist < abs(ra - rb):
            return None
        along = (dist * dist + ra * ra - rb * rb) / (2.0 * dist)
        h = math.sqrt(max(ra * ra - along * along, 0.0))
        mid = pa + along / dist * gap
        perp = np.array([-gap[1], gap[0]]) / dist
        points = [mid + h * perp, mid - h * perp]
    return min(points, key=lambda x: float(np.linalg.norm(x - np.asarray(near, dtype=float))))


def segments_intersect(segments: np.ndarray, adjacent_ok: np.ndarray) -> tuple[int, int] | None:
    """First pair of crossing or touching segments, or ``None``.

    Parameters
    ----------
    segments : (N, 2, 2) float, segment ``k`` runs from ``segments[k, 0]`` to ``segments[k, 1]``.
    adjacent_ok : (N,) int, for each segment the index of the segment that follows it in its loop
        (their shared end point is not an intersection).
    """
    n = len(segments)
    a, b = segments[:, 0], segments[:, 1]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    scale = max(1.0, float(np.abs(segments).max()))
    slack = 1e-12 * scale
    eps = slack * scale
    # Sweep along x: in x-sorted order segment k can only meet the ones that start before it ends.
    order = np.argsort(lo[:, 0], kind="stable")
    x_start = lo[order, 0]
    stop = np.searchsorted(x_start, hi[order, 0] + slack, side="right")
    counts = np.maximum(stop - np.arange(n) - 1, 0)
    budget = 2_000_000
    first = 0
    while first < n:
        total = np.cumsum(counts[first:])
        last = first + max(1, int(np.searchsorted(total, budget, side="right")))
        c = counts[first:last]
        if c.sum() == 0:
            first = last
            continue
        owner = np.repeat(np.arange(first, last), c)
        offset = np.arange(len(owner)) - np.repeat(np.cumsum(c) - c, c)
        ii, jj = order[owner], order[owner + 1 + offset]
        keep = np.all(lo[ii] <= hi[jj] + slack, axis=-1) & np.all(lo[jj] <= hi[ii] + slack, axis=-1)
        keep &= (jj != adjacent_ok[ii]) & (ii != adjacent_ok[jj])
        ii, jj = ii[keep], jj[keep]
        pa, pb, qa, qb = a[ii], b[ii], a[jj], b[jj]
        d1 = _cross(pb - pa, qa - pa)
        d2 = _cross(pb - pa, qb - pa)
        d3 = _cross(qb - qa, pa - qa)
        d4 = _cross(qb - qa, pb - qa)
        hit = (d1 * d2 <= eps) & (d3 * d4 <= eps)
        if np.any(hit):
            k = int(np.flatnonzero(hit)[0])
            return (int(ii[k]), int(jj[k])) if ii[k] < jj[k] else (int(jj[k]), int(ii[k]))
        first = last
    return None


def point_in_polygon(point: np.ndarray, polygon: np.ndarray) -> bool:
    """Crossing-number test of one point (2,) against a polygon (n, 2).

    Parameters
    ----------
    point : ndarray, shape (2,)
    polygon : ndarray, shape (n, 2)
        Corners in order (closed implicitly).

    Returns
    -------
    bool
        True when the point is inside.

    Examples
    --------
    >>> import numpy as np
    >>> from dqcad.dsl.planar import point_in_polygon
    >>> square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    >>> point_in_polygon(np.array([0.5, 0.5]), square)
    True
    >>> point_in_polygon(np.array([2.0, 0.5]), square)
    False
    """
    x, y = point
    p, q = polygon, np.roll(polygon, -1, axis=0)
    straddle = (p[:, 1] > y) != (q[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xs = p[:, 0] + (y - p[:, 1]) * (q[:, 0] - p[:, 0]) / (q[:, 1] - p[:, 1])
    return bool(np.count_nonzero(straddle & (xs > x)) % 2)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
