"""Plane helpers shared by profiles, their offsets and Booleans, sections and the kernels."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["carrier_crossing", "signed_area"]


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
