"""Frames from geometry: moving frames along points or a curve (rotation-minimising, Frenet, up)."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from dqcad.algebra import DualQuaternion
from dqcad.dsl.frames import check_vector
from dqcad.errors import GeometryError, InputError
from dqcad.limits import count

FrameMode = Literal["rmf", "frenet", "up"]

#: Points closer than this fraction of the path's size count as repeated.
_REPEAT = 1e-12

#: Curvature vectors shorter than this fraction of 1 / size leave the Frenet normal undefined.
_STRAIGHT = 1e-9


def _numbers(value: Any, expected: str) -> np.ndarray:
    """``value`` as a float array, or InputError naming what was ``expected``."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected {expected}, got {type(value).__name__}") from None


def _check_points(points: Any) -> np.ndarray:
    p = _numbers(points, "(n, 3) points or a FrameCurve for frames_along")
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(f"expected (n, 3) points for frames_along, got shape {p.shape}")
    if len(p) < 2:
        raise InputError(f"expected at least 2 points for frames_along, got {len(p)}")
    count("samples", len(p), f"frames_along of {len(p):,} points", "give fewer points")
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        raise InputError(
            f"expected finite points for frames_along, got {p[bad][0].tolist()} at point "
            f"{int(np.flatnonzero(bad)[0])}"
        )
    size = max(float(np.ptp(p, axis=0).max()), 1e-300)
    step = np.linalg.norm(np.diff(p, axis=0), axis=1)
    if not (step > _REPEAT * size).all():
        i = int(np.flatnonzero(step <= _REPEAT * size)[0])
        raise GeometryError(
            f"points {i} and {i + 1} passed to frames_along coincide at {p[i].tolist()}: a "
            "moving frame needs distinct consecutive points (drop the repeat)"
        )
    return p


def _check_tangents(tangents: Any, p: np.ndarray) -> np.ndarray:
    try:
        t = np.asarray(tangents, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected (n, 3) tangents for frames_along, got {tangents!r}") from None
    if t.shape != p.shape:
        raise InputError(
            f"expected one tangent per point, shape {p.shape}, for frames_along, got {t.shape}"
        )
    norm = np.linalg.norm(t, axis=1)
    bad = ~np.isfinite(norm) | (norm <= 0.0)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"expected finite non-zero tangents, got {t[i].tolist()} at point {i}")
    return t / norm[:, None]


def _point_tangents(p: np.ndarray) -> np.ndarray:
    """Unit tangents of a point polyline: the derivative of the chord-length quadratic through
    each point and its neighbours (one-sided at the ends)."""
    n = len(p)
    if n == 2:
        t = np.repeat((p[1] - p[0])[None], 2, axis=0)
    else:
        h = np.linalg.norm(np.diff(p, axis=0), axis=1)
        t = np.empty_like(p)
        a, b = h[:-1, None], h[1:, None]
        d0, d1 = (p[1:-1] - p[:-2]) / a, (p[2:] - p[1:-1]) / b
        t[1:-1] = (b * d0 + a * d1) / (a + b)
        t[0] = 2.0 * (p[1] - p[0]) / h[0] - t[1]
        t[-1] = 2.0 * (p[-1] - p[-2]) / h[-1] - t[-2]
    return t / np.linalg.norm(t, axis=1, keepdims=True)


def _of_curve(curve: Any, samples: int | None) -> tuple[np.ndarray, np.ndarray]:
    s = curve.sample(samples)
    lin = np.asarray(s.linear, dtype=float)
    speed = np.linalg.norm(lin, axis=1)
    if not (speed > 0.0).all():
        i = int(np.flatnonzero(speed <= 0.0)[0])
        raise GeometryError(
            f"the curve passed to frames_along stops at t = {s.t[i]:.6g}: its tangent is "
            "undefined there"
        )
    return np.asarray(s.positions, dtype=float), lin / speed[:, None]


def _perpendicular(t: np.ndarray, hint: np.ndarray | None) -> np.ndarray:
    """A unit vector perpendicular to the unit ``t``: ``hint`` projected, else a world axis."""
    for h in ([hint] if hint is not None else []) + [np.eye(3)[int(np.argmin(np.abs(t)))]]:
        r = h - float(h @ t) * t
        n = float(np.linalg.norm(r))
        if n > 1e-9 * max(1.0, float(np.linalg.norm(h))):
            return r / n
    raise GeometryError(f"expected an up vector not parallel to the start tangent {t.tolist()}")


def _double_reflection(p: np.ndarray, t: np.ndarray, r0: np.ndarray) -> np.ndarray:
    """Reference vectors (n, 3) by the double reflection method of Wang, Jüttler, Zheng and Liu
    (ACM TOG 27(1), 2008): reflect in the bisector plane of each chord, then in the plane that
    maps the reflected tangent onto the next tangent."""
    r = np.empty_like(p)
    r[0] = r0
    for i in range(len(p) - 1):
        v1 = p[i + 1] - p[i]
        c1 = float(v1 @ v1)
        r_l = r[i] - (2.0 / c1) * float(v1 @ r[i]) * v1
        t_l = t[i] - (2.0 / c1) * float(v1 @ t[i]) * v1
        v2 = t[i + 1] - t_l
        c2 = float(v2 @ v2)
        ri = r_l if c2 <= 1e-300 else r_l - (2.0 / c2) * float(v2 @ r_l) * v2
        ri = ri - float(ri @ t[i + 1]) * t[i + 1]  # rounding only: the reflections keep it
        r[i + 1] = ri / np.linalg.norm(ri)
    return r


def _frenet_normals(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    size = max(float(np.ptp(p, axis=0).max()), 1e-300)
    s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))))
    dt = np.gradient(t, s, axis=0)
    k = dt - np.sum(dt * t, axis=1, keepdims=True) * t
    norm = np.linalg.norm(k, axis=1)
    straight = norm <= _STRAIGHT / size
    if straight.any():
        i = int(np.flatnonzero(straight)[0])
        raise GeometryError(
            f"the Frenet frame is undefined at point {i} ({p[i].tolist()}): the path does not "
            "curve there; use mode='rmf' or mode='up'"
        )
    return k / norm[:, None]


def frames_along(
    points_or_curve: Any,
    mode: FrameMode = "rmf",
    up: Any = None,
    samples: int | None = None,
    tangents: Any = None,
) -> DualQuaternion:
    """Moving frames along a path: each frame's Z axis is the path's tangent.

    Parameters
    ----------
    points_or_curve : (n, 3) array_like of points in mm (n >= 2), or a FrameCurve
        Points are taken in order; their tangents are the derivatives of the chord-length
        quadratic through each point and its neighbours. A curve is sampled (adaptively, or at
        ``samples`` uniform parameters) and its exact velocity gives the tangents; only the
        frames' origins and tangents are used, not their orientation.
    mode : {"rmf", "frenet", "up"}
        ``"rmf"``: rotation-minimising frames by the double reflection method (Wang, Jüttler,
        Zheng and Liu, "Computation of rotation minimizing frames", ACM TOG 27(1), 2008): the
        frames turn about no axis along the tangent (to fourth order in the point spacing).
        The first frame's X axis is ``up`` made perpendicular to the tangent (default: the
        world axis most perpendicular to it). ``"frenet"``: X is the principal normal (towards
        the centre of curvature); an error where the path is straight. ``"up"``: Y is ``up``
        (default world +Z) made perpendicular to the tangent, as :func:`dqcad.look_at`.
    up : (3,) array_like, optional
        See ``mode``.
    samples : int, optional
        Uniform samples of a FrameCurve (ignored for points).
    tangents : (n, 3) array_like, optional
        Exact tangent directions at the points (any non-zero length), instead of the
        second-order estimate from the points; with them the rotation-minimising frames are
        fourth-order accurate.

    Returns
    -------
    DualQuaternion, shape (n,)
        Unit frames at the points (X, Y across the path, Z along it): pass them to
        :func:`dqcad.sweep` as the path.

    Raises
    ------
    InputError
        Points that are not (n >= 2, 3) finite, an unknown ``mode``, a bad ``up``.
    GeometryError
        Repeated consecutive points, an up vector along the tangent, a Frenet frame on a
        straight stretch.

    Examples
    --------
    >>> import numpy as np, dqcad
    >>> s = np.linspace(0, 4 * np.pi, 200)
    >>> helix = np.stack([10 * np.cos(s), 10 * np.sin(s), 3 * s], axis=1)
    >>> f = dqcad.frames_along(helix)
    >>> f.shape
    (200,)
    >>> tube = dqcad.sweep(dqcad.circle(1), f)
    """
    if mode not in ("rmf", "frenet", "up"):
        raise InputError(f"expected mode 'rmf', 'frenet' or 'up' for frames_along, got {mode!r}")
    hint = None if up is None else check_vector(up, "frames_along up")
    if hint is not None and not np.linalg.norm(hint) > 0.0:
        raise InputError("expected a non-zero up vector for frames_along, got (0, 0, 0)")
    if hasattr(points_or_curve, "sample") and hasattr(points_or_curve, "velocity"):
        p, t = _of_curve(points_or_curve, samples)
    else:
        p = _check_points(points_or_curve)
        t = _point_tangents(p) if tangents is None else _check_tangents(tangents, p)
    if mode == "rmf":
        x = _double_reflection(p, t, _perpendicular(t[0], hint))
    elif mode == "frenet":
        x = _frenet_normals(p, t)
    else:
        world = np.array([0.0, 0.0, 1.0]) if hint is None else hint / np.linalg.norm(hint)
        y = world[None] - (t @ world)[:, None] * t
        norm = np.linalg.norm(y, axis=1)
        bad = norm <= 1e-9
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise GeometryError(
                f"the up vector {world.tolist()} is parallel to the tangent at point {i} "
                f"({p[i].tolist()}); pass another up= or use mode='rmf'"
            )
        y = y / norm[:, None]
        x = np.cross(y, t)
    m = np.zeros((len(p), 4, 4))
    m[:, :3, 0] = x
    m[:, :3, 1] = np.cross(t, x)
    m[:, :3, 2] = t
    m[:, :3, 3] = p
    m[:, 3, 3] = 1.0
    return DualQuaternion.from_matrix(m)


def _axis_tangents(p: np.ndarray, axis: int, closed: bool) -> np.ndarray:
    """Derivatives (unnormalised directions) of a point grid along ``axis``: chord-length
    central differences inside (periodic when closed), one-sided at open ends."""
    a = np.moveaxis(p, axis, 0)
    if closed:
        prev, nxt = np.roll(a, 1, axis=0), np.roll(a, -1, axis=0)
        h0 = np.linalg.norm(a - prev, axis=-1, keepdims=True)
        h1 = np.linalg.norm(nxt - a, axis=-1, keepdims=True)
        d = h1 * (a - prev) / np.maximum(h0, 1e-300) + h0 * (nxt - a) / np.maximum(h1, 1e-300)
        d = d / np.maximum(h0 + h1, 1e-300)
    else:
        d = np.gradient(a, axis=0)
    return np.moveaxis(d, 0, axis)


def frames_on_points(grid: Any, closed: Any = (False, False), flip: bool = False) -> DualQuaternion:
    """Frames on a grid of surface points: Z along the surface normal, X along the u rows.

    Parameters
    ----------
    grid : (m, n, 3) array_like, mm
        Points of a surface, rows along u, columns along v (m, n >= 2).
    closed : bool or (bool, bool)
        Whether u and/or v wrap around (the last row/column neighbours the first).
    flip : bool
        Turn every normal round (Z = dv x du instead of du x dv).

    Returns
    -------
    DualQuaternion, shape (m, n)
        Unit frames at the points: Z = the unit normal ``du x dv`` (differences of the
        neighbouring points), X = the u direction made perpendicular to it.

    Raises
    ------
    InputError
        A grid that is not (m >= 2, n >= 2, 3) finite numbers.
    GeometryError
        A point where the normal is undefined (a collapsed row or column, a fold).

    Examples
    --------
    >>> import numpy as np, dqcad
    >>> u, v = np.meshgrid(np.linspace(0, 40, 5), np.linspace(0, 30, 4), indexing="ij")
    >>> f = dqcad.dsl.moving_frames.frames_on_points(np.stack([u, v, 0 * u], axis=-1))
    >>> f.as_matrix()[0, 0, :3, 2].round(9).tolist()
    [0.0, 0.0, 1.0]
    """
    p = _numbers(grid, "an (m, n, 3) grid of points")
    if p.ndim != 3 or p.shape[2] != 3 or p.shape[0] < 2 or p.shape[1] < 2:
        raise InputError(f"expected an (m >= 2, n >= 2, 3) grid of points, got shape {p.shape}")
    what = f"a net of {p.shape[0]:,} x {p.shape[1]:,} points"
    count("samples", p.shape[0] * p.shape[1], what, "give fewer points")
    if not np.isfinite(p).all():
        i = np.argwhere(~np.isfinite(p).all(axis=2))[0]
        raise InputError(f"expected finite points, got {p[i[0], i[1]].tolist()} at {tuple(i)}")
    cu, cv = (closed, closed) if isinstance(closed, bool | np.bool_) else tuple(closed)
    du = _axis_tangents(p, 0, bool(cu))
    dv = _axis_tangents(p, 1, bool(cv))
    z = np.cross(dv, du) if flip else np.cross(du, dv)
    norm = np.linalg.norm(z, axis=2)
    size = max(float(np.ptp(p.reshape(-1, 3), axis=0).max()), 1e-300)
    scale = np.linalg.norm(du, axis=2) * np.linalg.norm(dv, axis=2)
    bad = ~(norm > 1e-9 * np.maximum(scale, 1e-300 * size))
    if bad.any():
        i, j = (int(x) for x in np.argwhere(bad)[0])
        raise GeometryError(
            f"the surface normal is undefined at grid point ({i}, {j}) {p[i, j].tolist()}: "
            "its row and column directions are parallel or a neighbour coincides with it"
        )
    z = z / norm[..., None]
    x = du - np.sum(du * z, axis=2, keepdims=True) * z
    x = x / np.linalg.norm(x, axis=2, keepdims=True)
    m = np.zeros(p.shape[:2] + (4, 4))
    m[..., :3, 0], m[..., :3, 1], m[..., :3, 2], m[..., :3, 3] = x, np.cross(z, x), z, p
    m[..., 3, 3] = 1.0
    return DualQuaternion.from_matrix(m)
