"""How profiles check their input: sizes, polygon points, corner radii, loop validity, thickness.

The checks behind :class:`~dqcad.dsl.profiles.Profile` and its constructors;
:mod:`dqcad.dsl.profiles` re-exports the public ones.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from dqcad.dsl.edges import ArcEdge, Loop
from dqcad.dsl.planar import point_in_polygon, segments_intersect
from dqcad.errors import GeometryError, InputError
from dqcad.tolerances import check_segments

if TYPE_CHECKING:
    from dqcad.dsl.profiles import Profile


def _check_size(value: object, name: str) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"expected a positive size for {name}, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise InputError(f"expected a positive finite size for {name} (mm), got {value!r}")
    return v


def _check_segments(segments: object) -> int | None:
    return check_segments(segments, "the profile")


#: Thinnest profile accepted, as a fraction of its size: float32 files (STL, 3MF) resolve
#: about 6e-8 of a coordinate, so walls thinner than this merge in the file.
THIN_RATIO = 1e-6


def check_thickness(profile: Profile, where: str) -> Profile:
    """Refuse a profile thinner than :data:`THIN_RATIO` of its size; return it unchanged.

    The thickness is the mean width ``2 area / perimeter`` (a strip of width t gives t, an
    annulus its wall), the size the largest side of the bounding box.

    Parameters
    ----------
    profile : Profile
    where : str
        What made it, for the message (``"annulus(5, 4.999999999)"``).

    Returns
    -------
    Profile

    Raises
    ------
    GeometryError
        When the mean width is below ``THIN_RATIO`` times the size.

    Examples
    --------
    >>> import dqcad
    >>> from dqcad.dsl.profiles import check_thickness
    >>> check_thickness(dqcad.annulus(5, 4), "annulus(5, 4)").area > 0
    True
    """
    lo, hi = profile.bounds
    size = float(np.max(hi - lo))
    perimeter = sum(loop.length for loop in profile.loops)
    width = 2.0 * profile.area / perimeter if perimeter > 0 else 0.0
    if not width >= THIN_RATIO * size:
        raise GeometryError(
            f"expected a profile at least {THIN_RATIO:g} of its size thick, got {where}: about "
            f"{width:.3g} mm wide (twice its area over its perimeter) across {size:.6g} mm, which "
            f"no float32 file (STL, 3MF) can keep apart; make it at least "
            f"{THIN_RATIO * size:.3g} mm thick"
        )
    return profile


def _check_polygon_points(points: object, where: str) -> np.ndarray:
    try:
        p = np.array(points, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected (n, 2) polygon points for {where}, got {points!r}") from None
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError(f"expected (n, 2) polygon points for {where}, got shape {p.shape}")
    bad = ~np.all(np.isfinite(p), axis=1)
    if np.any(bad):
        raise InputError(
            f"expected finite polygon points for {where}, got {p[bad][0].tolist()} at point "
            f"{int(np.flatnonzero(bad)[0])}"
        )
    if len(p) > 1:
        scale = max(1.0, float(np.abs(p).max()))
        # Drop repeated consecutive points (and a repeated closing point): zero-length edges.
        keep = np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1) > 1e-12 * scale
        p = p[keep]
    if len(p) < 3:
        raise GeometryError(
            f"expected at least 3 distinct polygon points for {where}, got {len(p)}"
        )
    return p


# Coarse discretisation used only to check validity (self-intersections, holes inside).
_CHECK_TOLERANCE_FRACTION = 1e-3


_CHECK_ANGLE = math.radians(10.0)


def _validate_loops(loops: tuple[Loop, ...]) -> tuple[Loop, ...]:
    """Orient the loops (outer CCW, holes CW) and check the profile is a valid region."""
    lo, hi = loops[0].bounds()
    size = float(np.max(hi - lo))
    areas = [lp.signed_area for lp in loops]
    oriented = tuple(
        lp if (area > 0) == (i == 0) else lp.reversed()
        for i, (lp, area) in enumerate(zip(loops, areas, strict=True))
    )
    if len(oriented) > 1 and all(_circle_of(lp) is not None for lp in oriented):
        _validate_circles([_circle_of(lp) for lp in oriented])
        return oriented
    chord = max(size * _CHECK_TOLERANCE_FRACTION, 1e-9)
    polys = [lp.discretize(chord, _CHECK_ANGLE)[0] for lp in oriented]
    segs, nxt, owner, first = [], [], [], 0
    for k, p in enumerate(polys):
        n = len(p)
        segs.append(np.stack([p, np.roll(p, -1, axis=0)], axis=1))
        nxt.append(first + (np.arange(n) + 1) % n)
        owner.append(np.stack([np.full(n, k), np.arange(n)], axis=1))
        first += n
    hit = segments_intersect(np.concatenate(segs), np.concatenate(nxt))
    if hit is not None:
        owner_all = np.concatenate(owner)
        (la, sa), (lb, sb) = owner_all[hit[0]], owner_all[hit[1]]
        name = ["outer loop" if k == 0 else f"hole {k - 1}" for k in (la, lb)]
        at = _crossing_point(np.concatenate(segs)[hit[0]], np.concatenate(segs)[hit[1]])
        where = f"at ({at[0]:.4g}, {at[1]:.4g})"
        if la == lb:
            raise GeometryError(
                f"the {name[0]} of the profile intersects itself {where} (segments {sa} and "
                f"{sb} of the discretised loop)"
            )
        raise GeometryError(f"the {name[0]} and the {name[1]} of the profile intersect {where}")
    for i, (lp, area) in enumerate(zip(loops, areas, strict=True)):
        lo_i, hi_i = lp.bounds()
        if not abs(area) > 1e-12 * max(float(np.max(hi_i - lo_i)), 1e-300) ** 2:
            what = "outer loop" if i == 0 else f"hole {i - 1}"
            raise GeometryError(f"the {what} of the profile has zero area")
    for k in range(1, len(polys)):
        if not point_in_polygon(polys[k][0], polys[0]):
            raise GeometryError(f"hole {k - 1} of the profile lies outside the outer loop")
        for m in range(1, len(polys)):
            if m != k and point_in_polygon(polys[k][0], polys[m]):
                raise GeometryError(f"hole {k - 1} of the profile lies inside hole {m - 1}")
    return oriented


def _crossing_point(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Where segments ``p`` and ``q`` (each (2, 2)) meet; for overlapping collinear ones, a
    shared point."""
    d, e = p[1] - p[0], q[1] - q[0]
    den = d[0] * e[1] - d[1] * e[0]
    w = q[0] - p[0]
    if abs(den) > 1e-12 * max(float(np.abs(d).max() * np.abs(e).max()), 1e-300):
        s = (w[0] * e[1] - w[1] * e[0]) / den
        return p[0] + min(max(s, 0.0), 1.0) * d
    # Parallel: the end point of one that lies nearest the other is on both (they touch).
    ends = np.array([p[0], p[1], q[0], q[1]])
    other = [q, q, p, p]
    dist = [float(np.linalg.norm(x - _nearest_on(o, x))) for x, o in zip(ends, other, strict=True)]
    return ends[int(np.argmin(dist))]


def _nearest_on(seg: np.ndarray, x: np.ndarray) -> np.ndarray:
    d = seg[1] - seg[0]
    s = float(np.dot(x - seg[0], d)) / max(float(np.dot(d, d)), 1e-300)
    return seg[0] + min(max(s, 0.0), 1.0) * d


def _circle_of(loop: Loop) -> tuple[np.ndarray, float] | None:
    """``(centre, radius)`` when the loop is one full circle, else None."""
    if len(loop.edges) != 1:
        return None
    e = loop.edges[0]
    if not (isinstance(e, ArcEdge) and e.closed and e.is_circular):
        return None
    return np.array(e.center), float(e.radius)


def _validate_circles(circles: list[tuple[np.ndarray, float]]) -> None:
    """Exact checks for an outer circle with circular holes."""
    (c0, r0), holes = circles[0], circles[1:]
    for k, (c, r) in enumerate(holes):
        gap = r0 - float(np.linalg.norm(c - c0)) - r
        if gap <= 1e-12 * r0:
            if float(np.linalg.norm(c - c0)) - r >= r0:
                raise GeometryError(f"hole {k} of the profile lies outside the outer loop")
            raise GeometryError(f"the outer loop and the hole {k} of the profile intersect")
        for m in range(k):
            cm, rm = holes[m]
            dist = float(np.linalg.norm(c - cm))
            if dist <= r + rm:
                if dist + min(r, rm) <= max(r, rm):
                    inner, outer = (k, m) if r < rm else (m, k)
                    raise GeometryError(f"hole {inner} of the profile lies inside hole {outer}")
                raise GeometryError(f"the hole {m} and the hole {k} of the profile intersect")


def _check_radii(radius: object, n: int) -> np.ndarray:
    try:
        r = np.array(radius, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected a corner radius or one per point, got {radius!r}") from None
    if r.ndim == 0:
        r = np.full(n, float(r))
    if r.shape != (n,):
        raise InputError(f"expected a corner radius or {n} of them (one per point), got {r.shape}")
    bad = ~np.isfinite(r) | (r < 0.0)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"expected corner radii >= 0 (mm), got {r[i]} at point {i}")
    return r
