"""Frame curves: De Casteljau (Bézier) and de Boor (B-spline) with dual-quaternion interpolation.

Evaluation contract
-------------------
Every curve is parametrised over ``t`` in ``[0, 1]`` whatever its kind (a B-spline's knot domain
is mapped onto ``[0, 1]``).  ``t`` is a scalar or a 1-D array of ``k`` *paired* parameters and the
result is a :class:`~dqcad.DualQuaternion` of shape ``(k,)`` (``()`` for a scalar).  Parameters
outside ``[0, 1]`` are an error for open curves and wrap around for closed (periodic) ones.

Control frames are normalised on input (a zero or non-finite frame is an error naming its
index).  For ``method="lerp"`` the control net is sign-aligned once before evaluation, since LERP
is sign-sensitive, and the raw (non-unit) Bernstein blend is returned: its geometric accessors
normalise.  ScLERP and DLB flip signs per step and renormalise every step.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from dqcad._compiled import de_boor, de_casteljau
from dqcad.algebra import DualQuaternion, as_dual_quaternion_array, check_array
from dqcad.algebra._kernels import _align_signs, _normalize, _qconj, _qmul, _translation
from dqcad.errors import InputError
from dqcad.interpolation import check_method

#: Parameters this far outside [0, 1] are taken as rounding and clipped.
DOMAIN_SLACK = 1e-12


class SignWarning(UserWarning):
    """A LERP control net spans more than 180 degrees of rotation: the blend is ill-defined."""


def check_control(
    control: Any, method: str, name: str = "control frames", warn: bool = True
) -> np.ndarray:
    """Validated, normalised control frames ``(n, ..., 8)``; sign-aligned along axis 0 for LERP.

    Parameters
    ----------
    control : DualQuaternion, (n, ..., 8) or (n, ..., 4, 4) array_like
        At least 2 control frames along the first axis.
    method : {"lerp", "dlb", "sclerp"}
        For ``"lerp"`` the signs are aligned along every batch axis (LERP is sign-sensitive).
    name : str
        What the frames are, for messages.
    warn : bool
        Warn (:class:`SignWarning`) when a LERP net spans more than 180 degrees. B-splines pass
        ``False`` and check their local windows with :func:`warn_if_wide`.

    Returns
    -------
    ndarray, shape (n, ..., 8)
        Unit dual quaternions.

    Raises
    ------
    InputError
        A single frame, fewer than 2 frames, or invalid frames.
    """
    q = _normalize(as_dual_quaternion_array(control, name))
    if q.ndim < 2:
        raise InputError(f"expected {name} with shape (n, 8), got a single frame {q.shape}")
    if q.shape[0] < 2:
        raise InputError(f"expected at least 2 {name}, got {q.shape[0]}")
    if method == "lerp":
        q = _align_signs(q, axis=0)
        for axis in range(1, q.ndim - 1):
            q = _align_signs(q, axis=axis)
        if warn:
            warn_if_wide(q, name)
    return q


def warn_if_wide(
    q: np.ndarray,
    name: str,
    window: tuple[int, ...] | None = None,
    shape: tuple[int, ...] | None = None,
    stacklevel: int = 3,
) -> None:
    """Warn when two sign-aligned control frames that blend together are over 180 degrees apart.

    Parameters
    ----------
    q : ndarray, shape (n, ..., 8)
        Sign-aligned unit control frames.
    name : str
        What the frames are, for the warning.
    window : tuple of int, optional
        Without it every pair of frames counts (a Bézier blends them all; the message gives
        flat frame indices). With it only pairs inside each block of ``window`` consecutive
        frames along the leading axes count (the local support of a B-spline).
    shape : tuple of int, optional
        For the periodically extended net of a closed B-spline: the original batch shape,
        onto which the reported indices wrap.
    stacklevel : int
        Passed to :func:`warnings.warn`.

    Warns
    -----
    SignWarning
        Naming the two frames and the fixes (``method='sclerp'`` or ``'dlb'``, more frames).
    """
    if window is None:
        flat = np.ascontiguousarray(q.reshape(-1, 8)[:, :4])  # BLAS needs contiguous rows
        worst, pair = -1e-12, None
        step = max(1, 2**18 // len(flat))  # blocks of rows: memory linear in the frames
        for start in range(0, len(flat), step):
            dots = flat[start : start + step] @ flat.T
            k = int(np.argmin(dots))
            if dots.flat[k] < worst:
                i, j = np.unravel_index(k, dots.shape)
                worst, pair = float(dots.flat[k]), (start + int(i), int(j))
        if pair is not None:
            _sign_warning(name, str(min(pair)), str(max(pair)), stacklevel + 1)
        return
    axes = q.ndim - 1
    real = q[..., :4]
    window = tuple(min(w, size) for w, size in zip(window, real.shape[:-1], strict=True))
    shape = real.shape[:-1] if shape is None else shape
    blocks = np.lib.stride_tricks.sliding_window_view(real, window, axis=tuple(range(axes)))
    starts = blocks.shape[:axes]  # blocks: (*starts, 4, *window)
    flat = np.moveaxis(blocks.reshape(*starts, 4, -1), -2, -1).reshape(-1, math.prod(window), 4)
    dots = np.einsum("kiw,kjw->kij", flat, flat)
    if (dots < -1e-12).any():
        k, i, j = np.unravel_index(int(np.argmin(dots)), dots.shape)
        origin = np.unravel_index(int(k), starts)

        def frame(index: int) -> str:
            offset = np.unravel_index(index, window)
            where = tuple(int(o + d) % n for o, d, n in zip(origin, offset, shape, strict=True))
            return str(where[0]) if axes == 1 else str(where)

        _sign_warning(name, frame(int(i)), frame(int(j)), stacklevel + 1)


def _sign_warning(name: str, first: str, second: str, stacklevel: int) -> None:
    warnings.warn(
        f"the {name} span more than 180 degrees of rotation (frames {first} and {second}); "
        "LERP through them is ill-defined, use method='sclerp' or 'dlb' or add frames",
        SignWarning,
        stacklevel=stacklevel,
    )


def check_parameters(t: Any, closed: bool, name: str = "t") -> tuple[np.ndarray, bool]:
    """Parameters as a 1-D array in [0, 1] (wrapped when ``closed``) and whether t was scalar.

    Parameters
    ----------
    t : float or array_like, shape (k,)
        Curve parameters; values within :data:`DOMAIN_SLACK` of ``[0, 1]`` are clipped.
    closed : bool
        Wrap ``t`` modulo 1 (a periodic curve) instead of refusing values outside ``[0, 1]``.
    name : str
        The parameter's name in messages.

    Returns
    -------
    t : ndarray, shape (k,)
    scalar : bool
        Whether ``t`` was a scalar.

    Raises
    ------
    InputError
        Non-finite values, more than one dimension, or values outside ``[0, 1]`` on an open
        curve (the message names the first).
    """
    a = check_array(t, (), f"curve parameters {name}")
    scalar = a.ndim == 0
    a = np.atleast_1d(a)
    if a.ndim != 1:
        raise InputError(
            f"expected curve parameters {name} as a scalar or 1-D array, got {a.shape}"
        )
    if closed:
        a = np.mod(a, 1.0)
    else:
        bad = (a < -DOMAIN_SLACK) | (a > 1.0 + DOMAIN_SLACK)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InputError(
                f"expected curve parameters {name} in [0, 1], got {float(a[i])!r} at index {i}"
            )
        a = np.clip(a, 0.0, 1.0)
    return a, scalar


#: Most control frames (per direction of a net) of a ScLERP or DLB Bézier: De Casteljau costs
#: ``n (n - 1) / 2`` interpolations per sample (2,016 at 64 frames, about 0.3 ms on the numpy
#: path), so beyond this a sampled curve takes seconds to minutes.  LERP Béziers have no limit
#: (their Bernstein form costs ``n`` per sample); B-splines cost ``degree (degree + 1) / 2``.
MAX_SCREW_BEZIER_FRAMES = 64


@functools.lru_cache(maxsize=16)
def _log_binomials(deg: int) -> np.ndarray:
    """``log C(deg, i)`` for ``i = 0 .. deg`` (read-only, cached)."""
    out = math.lgamma(deg + 1.0) - np.array(
        [math.lgamma(j + 1.0) + math.lgamma(deg - j + 1.0) for j in range(deg + 1)]
    )
    out.flags.writeable = False
    return out


def bernstein_weights(n: int, t: np.ndarray) -> np.ndarray:
    """Bernstein basis of degree ``n - 1`` at ``t``, evaluated in log space.

    Parameters
    ----------
    n : int
        Number of control points (``n >= 1``).
    t : ndarray, shape (k,)
        Parameters in ``[0, 1]``.

    Returns
    -------
    ndarray, shape (k, n)
        ``C(n-1, i) t**i (1-t)**(n-1-i)``: non-negative, each row sums to 1 (to rounding).

    Notes
    -----
    ``log C + i log t + (n-1-i) log(1-t)`` is exponentiated and each row divided by its sum,
    so no binomial overflows and no power underflows before the product does: the relative
    error of a weight is about ``n`` units in the last place at any degree (the direct product
    overflows past degree ~1,030 and loses the tails long before).
    """
    return _bernstein_at(n, np.asarray(t, dtype=float), np.arange(n)[None, :])


def _bernstein_at(n: int, t: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Bernstein weights of degree ``n - 1`` at ``t`` (k,) for ``index`` (k, w) or (1, w).

    Each row is divided by its sum: pass every index whose weight is not negligible.
    """
    deg = n - 1
    i = index.astype(float)
    tt = t[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):  # t = 0 or 1: rows replaced below
        w = i * np.log(tt)
        w += (deg - i) * np.log1p(-tt)
        w += _log_binomials(deg)[index]
        np.exp(w, out=w)
    w[t <= 0.0] = 0.0
    w[t >= 1.0] = 0.0
    w[(t <= 0.0)[:, None] & (index == 0)] = 1.0
    w[(t >= 1.0)[:, None] & (index == deg)] = 1.0
    # the rounding of log C(deg, i) (~1e-13 at degree 1,000) is mostly common to a row: dividing
    # by the row sum removes it and keeps the partition of unity (LERP's affine invariance)
    w /= w.sum(axis=1, keepdims=True)
    return w


def _bernstein_blend(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``sum_i B_i(t) p_i`` for ``p`` (n, m) at ``t`` (k,): (k, m), in blocks of samples.

    Beyond ten standard deviations ``sqrt(deg t (1 - t))`` (plus ten) of its mean ``t deg`` a
    weight is below ``exp(-50)`` of the largest: at high degree only that window is blended.
    """
    n, k = p.shape[0], len(t)
    deg = n - 1
    out = np.empty((k, p.shape[1]))
    widest = 2 * (int(np.ceil(5.0 * np.sqrt(deg))) + 10) + 1  # the window at t = 1/2
    rows = max(1, _BERNSTEIN_BLOCK // min(n, widest))  # a block's weights stay in cache
    for i in range(0, k, rows):
        tb = t[i : i + rows]
        half = int(np.ceil(10.0 * np.sqrt(deg * (tb * (1.0 - tb)).max(initial=0.0)))) + 10
        width = 2 * half + 1
        if 2 * width > n:
            np.matmul(_bernstein_at(n, tb, np.arange(n)[None, :]), p, out=out[i : i + rows])
            continue
        first = np.clip(np.rint(tb * deg).astype(np.int64) - half, 0, n - width)
        index = first[:, None] + np.arange(width)
        w = _bernstein_at(n, tb, index)
        out[i : i + rows] = np.einsum("kw,kwm->km", w, p[index])
    return out


def check_bezier_size(n: int, method: str, what: str = "control frames") -> None:
    """Refuse a ScLERP/DLB Bézier of more than :data:`MAX_SCREW_BEZIER_FRAMES` frames.

    Parameters
    ----------
    n : int
        Control frames along the direction checked.
    method : {"lerp", "dlb", "sclerp"}
    what : str
        How the message names the frames (e.g. "columns of the control net").

    Raises
    ------
    InputError
        For DLB or ScLERP with ``n > MAX_SCREW_BEZIER_FRAMES``, naming ``kind='bspline'`` and
        ``method='lerp'`` as the fixes.
    """
    if method != "lerp" and n > MAX_SCREW_BEZIER_FRAMES:
        raise InputError(
            f"expected at most {MAX_SCREW_BEZIER_FRAMES} {what} for a {method} Bézier "
            f"(De Casteljau costs n(n-1)/2 = {n * (n - 1) // 2:,} interpolations per sample), "
            f"got {n}; use kind='bspline' (dqcad.bspline_curve / bspline_surface: local "
            "control, cost independent of the frame count) or method='lerp' (its Bernstein "
            "form costs n per sample)"
        )


def _de_casteljau(p: np.ndarray, t: np.ndarray, method: str) -> np.ndarray:
    """Reduce control axis 0 of ``p`` (n, *B, 8) at ``t`` (k,): result (k, *B, 8).

    LERP's De Casteljau is linear in the control frames, so it is evaluated in Bernstein form
    ``sum_i B_i(t) p_i`` (cost linear in n); ScLERP and DLB run De Casteljau level by level.
    """
    if method == "lerp":
        return _bernstein_blend(p.reshape(p.shape[0], -1), t).reshape(len(t), *p.shape[1:])
    return de_casteljau(p, t, method)


#: Bernstein weights computed at a time (samples x control points) by :func:`_de_casteljau`.
_BERNSTEIN_BLOCK = 65536


# ---- B-spline knot vectors -------------------------------------------------------------------


def check_degree(degree: Any, n: int, closed: bool, name: str = "degree") -> int:
    """The B-spline degree as an int in ``[1, n-1]``.

    Parameters
    ----------
    degree : int
    n : int
        Number of control frames.
    closed : bool
        For the message only.
    name : str
        The argument's name in messages.

    Returns
    -------
    int

    Raises
    ------
    InputError
        A non-integer (a bool counts as one), below 1, or above ``n - 1`` (the message says to
        add frames or lower the degree).
    """
    if isinstance(degree, bool) or not isinstance(degree, int | np.integer):
        raise InputError(f"expected an integer {name}, got {degree!r}")
    degree = int(degree)
    if degree < 1:
        raise InputError(f"expected {name} >= 1, got {degree}")
    if degree > n - 1:
        raise InputError(
            f"expected {name} <= {n - 1} for {n} control frames"
            f"{' on a closed curve' if closed else ''}, got {degree}; "
            "add frames or lower the degree"
        )
    return degree


def bspline_knots(n: int, degree: int, knots: Any = None, closed: bool = False) -> np.ndarray:
    """Full knot vector for ``n`` control frames (``n + degree`` extended ones when closed).

    Parameters
    ----------
    n : int
        Number of control frames.
    degree : int
    knots : array_like, optional
        Open curves: ``None`` (clamped uniform) or ``n + degree + 1`` non-decreasing values.
        Closed curves: ``None`` (uniform) or ``n + 1`` increasing breakpoints of one period.
    closed : bool

    Returns
    -------
    ndarray, shape (n + degree + 1,) open, (n + 2 degree + 1,) closed

    Raises
    ------
    InputError
        A knot vector of the wrong length, not 1-D, decreasing (open) or not strictly
        increasing (closed breakpoints).

    Examples
    --------
    >>> from dqcad.curves import bspline_knots
    >>> bspline_knots(4, 2).tolist()
    [0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]
    """
    p = degree
    if knots is None:
        if closed:
            return (np.arange(n + 2 * p + 1, dtype=float) - p) / n
        inner = np.arange(1, n - p, dtype=float) / (n - p)
        return np.concatenate((np.zeros(p + 1), inner, np.ones(p + 1)))
    k = check_array(knots, (), "knots")
    if k.ndim != 1:
        raise InputError(f"expected a 1-D knot vector, got shape {k.shape}")
    if closed:
        if len(k) != n + 1:
            raise InputError(
                f"expected {n + 1} breakpoints for a closed B-spline of {n} control frames, "
                f"got {len(k)}"
            )
        if (np.diff(k) <= 0).any():
            i = int(np.flatnonzero(np.diff(k) <= 0)[0])
            raise InputError(
                f"expected strictly increasing breakpoints, got {k[i]} then {k[i + 1]}"
            )
        period = k[-1] - k[0]
        before = k[n - p : n] - period
        after = k[1 : p + 1] + period
        return np.concatenate((before, k, after))
    if len(k) != n + p + 1:
        raise InputError(
            f"expected {n + p + 1} knots for {n} control frames of degree {p}, got {len(k)}"
        )
    if (np.diff(k) < 0).any():
        i = int(np.flatnonzero(np.diff(k) < 0)[0])
        raise InputError(f"expected non-decreasing knots, got {k[i]} then {k[i + 1]} at index {i}")
    if k[n] <= k[p]:
        raise InputError(f"expected a knot domain of positive length, got [{k[p]}, {k[n]}]")
    interior = k[p + 1 : n]
    if len(interior):
        _, counts = np.unique(interior, return_counts=True)
        if counts.max() > p:
            raise InputError(
                f"expected interior knot multiplicities <= degree {p}, got {counts.max()}"
            )
    return k


def bspline_basis_local(
    knots: np.ndarray, degree: int, x: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The ``degree + 1`` non-zero B-spline basis functions at each parameter, by Cox-de Boor.

    Parameters
    ----------
    knots : ndarray, shape (n + degree + 1,)
        A full non-decreasing knot vector (multiplicities written out, a periodic one
        unwrapped); interior multiplicities at most ``degree + 1``.
    degree : int
        ``>= 0``.
    x : ndarray, shape (k,)
        Parameters in the knot domain ``[knots[degree], knots[n]]`` (clipped onto it); the
        right end belongs to the last non-empty span.

    Returns
    -------
    first : ndarray of int, shape (k,)
        Index of the first non-zero function at each parameter (``span - degree``).
    values : ndarray, shape (k, degree + 1)
        Functions ``first .. first + degree`` there; each row sums to 1.
    """
    p = degree
    n = len(knots) - p - 1
    u = np.clip(np.asarray(x, dtype=float), knots[p], knots[n])
    # The last knot <= u starts a non-empty span; the right end is clipped into the last one.
    span = np.clip(np.searchsorted(knots, u, side="right") - 1, p, n - 1)
    k = len(u)
    values = np.empty((k, p + 1))
    values[:, 0] = 1.0
    left = np.empty((k, p + 1))
    right = np.empty((k, p + 1))
    for j in range(1, p + 1):
        left[:, j] = u - knots[span + 1 - j]
        right[:, j] = knots[span + j] - u
        saved = np.zeros(k)
        for r in range(j):
            den = right[:, r + 1] + left[:, j - r]
            temp = values[:, r] / np.where(den != 0.0, den, 1.0)
            temp[den == 0.0] = 0.0
            values[:, r] = saved + right[:, r + 1] * temp
            saved = left[:, j - r] * temp
        values[:, j] = saved
    return span - p, values


def bspline_basis(knots: np.ndarray, degree: int, x: np.ndarray) -> np.ndarray:
    """The B-spline basis matrix on a full knot vector (see :func:`bspline_basis_local`).

    Parameters
    ----------
    knots : ndarray, shape (n + degree + 1,)
    degree : int
    x : ndarray, shape (k,)
        Parameters in the knot domain (clipped onto it).

    Returns
    -------
    ndarray, shape (k, n)
        Row ``i`` holds the ``n`` basis functions at ``x[i]``; rows sum to 1.

    Examples
    --------
    >>> import numpy as np
    >>> from dqcad.curves import bspline_basis
    >>> bspline_basis(np.array([0, 0, 0, 1, 1, 1.0]), 2, np.array([0.5])).tolist()
    [[0.25, 0.5, 0.25]]
    """
    first, values = bspline_basis_local(knots, degree, x)
    out = np.zeros((len(first), len(knots) - degree - 1))
    out[np.arange(len(first))[:, None], first[:, None] + np.arange(degree + 1)] = values
    return out


def _de_boor(
    p: np.ndarray, knots: np.ndarray, degree: int, t: np.ndarray, method: str
) -> np.ndarray:
    """Reduce control axis 0 of ``p`` (n_ext, *B, 8) at ``t`` (k,) in [0, 1]: (k, *B, 8).

    LERP's de Boor is linear in the control frames: it is evaluated as ``sum_i N_i(t) p_i``
    with the ``degree + 1`` non-zero basis values per sample (one product per basis function
    for all samples at once); ScLERP and DLB run de Boor's triangle.
    """
    if method != "lerp":
        return de_boor(p, knots, degree, t, method)
    n_ext, k = p.shape[0], len(t)
    lo, hi = knots[degree], knots[n_ext]
    first, values = bspline_basis_local(knots, degree, lo + t * (hi - lo))
    flat = p.reshape(n_ext, -1)
    out = values[:, :1] * flat[first]
    for j in range(1, degree + 1):
        out += values[:, j : j + 1] * flat[first + j]
    return out.reshape(k, *p.shape[1:])


def _periodic_extension(q: np.ndarray, degree: int, method: str) -> np.ndarray:
    ext = np.concatenate((q, q[:degree]), axis=0)
    if method == "lerp":
        ext = _align_signs(ext, axis=0)
    return ext


# ---- public evaluators -----------------------------------------------------------------------


def _result(values: np.ndarray, scalar: bool) -> DualQuaternion:
    return DualQuaternion._trusted(values[0] if scalar else values)


def bezier_curve(control: Any, t: Any, method: str = "sclerp") -> DualQuaternion:
    """Evaluate a Bézier curve of control frames by De Casteljau.

    Parameters
    ----------
    control : DualQuaternion or array_like, shape (n, 8) or (n, 4, 4)
        ``n >= 2`` control frames; the degree is ``n - 1``.  At most
        :data:`MAX_SCREW_BEZIER_FRAMES` (64) for ScLERP and DLB, any number for LERP.
    t : float or array_like, shape (k,)
        Parameters in ``[0, 1]``.
    method : {"lerp", "dlb", "sclerp"}
        The interpolation used at every De Casteljau step.

    Returns
    -------
    DualQuaternion, shape (k,) (or () for scalar ``t``)

    Raises
    ------
    InputError
        Invalid frames or parameters, or a ScLERP/DLB net of more than 64 frames (its
        ``n (n - 1) / 2`` interpolations per sample): the message names ``kind='bspline'``.

    Notes
    -----
    LERP De Casteljau is linear in the control frames and is evaluated in its Bernstein form
    ``sum_i B_i(t) q_i`` (see :func:`bernstein_weights`): ``n`` blends per sample.

    Examples
    --------
    >>> import dqcad
    >>> ends = dqcad.frames([dqcad.frame(), dqcad.frame((10, 0, 0), rotate=(0, 0, 90))])
    >>> dqcad.bezier_curve(ends, [0.0, 1.0]).translation.round(9).tolist()
    [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]]
    """
    method = check_method(method)
    q = check_control(control, method)
    if q.ndim != 2:
        raise InputError(f"expected control frames with shape (n, 8), got {q.shape}")
    check_bezier_size(q.shape[0], method)
    tt, scalar = check_parameters(t, closed=False)
    return _result(_de_casteljau(q, tt, method), scalar)


def bspline_curve(
    control: Any,
    t: Any,
    degree: int = 3,
    knots: Any = None,
    closed: bool = False,
    method: str = "sclerp",
) -> DualQuaternion:
    """Evaluate a B-spline curve of control frames by de Boor's algorithm.

    Parameters
    ----------
    control : DualQuaternion or array_like, shape (n, 8) or (n, 4, 4)
    t : float or array_like, shape (k,)
        Parameters in ``[0, 1]`` (the knot domain mapped onto it); wrapped when ``closed``.
    degree : int
        ``1 <= degree <= n - 1``.
    knots : array_like, optional
        Open: ``n + degree + 1`` non-decreasing knots (default clamped uniform: the curve starts
        at the first and ends at the last frame).  Closed: ``n + 1`` increasing breakpoints of the
        period (default uniform).
    closed : bool
        A periodic B-spline: the curve closes on itself exactly with continuous derivatives.
    method : {"lerp", "dlb", "sclerp"}

    Returns
    -------
    DualQuaternion, shape (k,)

    Notes
    -----
    Each sample depends on ``degree + 1`` control frames only (local control).

    Examples
    --------
    A clamped B-spline starts and ends on its end control frames:

    >>> import dqcad
    >>> control = dqcad.frames([dqcad.frame((x, x % 2, 0)) for x in range(5)])
    >>> dqcad.bspline_curve(control, [0.0, 1.0]).translation.round(9).tolist()
    [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0]]
    """
    method = check_method(method)
    q = check_control(control, method, warn=False)
    if q.ndim != 2:
        raise InputError(f"expected control frames with shape (n, 8), got {q.shape}")
    n = q.shape[0]
    degree = check_degree(degree, n, closed)
    full = bspline_knots(n, degree, knots, closed)
    if closed:
        q = _periodic_extension(q, degree, method)
    if method == "lerp":  # only the degree + 1 frames of one span blend together
        warn_if_wide(q, "control frames", window=(degree + 1,), shape=(n,), stacklevel=3)
    tt, scalar = check_parameters(t, closed=closed)
    return _result(_de_boor(q, full, degree, tt, method), scalar)


#: Largest finite-difference step: the one-sided stencils reach 4 steps into [0, 1].
MAX_STEP = 0.25


def check_step(step: Any) -> float:
    """The finite-difference step as a float in ``(0, MAX_STEP]``.

    Parameters
    ----------
    step : float
        Step in the curve parameter.

    Returns
    -------
    float

    Raises
    ------
    InputError
        A non-number, NaN, or a value outside ``(0, MAX_STEP]``.
    """
    if isinstance(step, bool) or not isinstance(step, int | float | np.integer | np.floating):
        raise InputError(f"expected a finite-difference step as a number, got {step!r}")
    h = float(step)
    if not (0.0 < h <= MAX_STEP):  # also rejects NaN
        raise InputError(f"expected a finite-difference step in (0, {MAX_STEP}], got {h!r}")
    return h


def check_breaks(breaks: Any, closed: bool) -> np.ndarray:
    """Sorted unique break parameters in ``[0, 1)`` (closed) or ``(0, 1)`` (open).

    Parameters
    ----------
    breaks : array_like, shape (b,), or None
        Parameters in ``[0, 1]`` where the curve may have a corner; None for none.
    closed : bool
        Wrap the values modulo 1 (1 becomes 0); open curves drop the ends 0 and 1.

    Returns
    -------
    ndarray, shape (b',)

    Raises
    ------
    InputError
        Non-finite values, more than one dimension, or values outside ``[0, 1]``.
    """
    if breaks is None:
        return np.zeros(0)
    b = check_array(breaks, (), "break parameters")
    b = np.atleast_1d(b)
    if b.ndim != 1:
        raise InputError(f"expected break parameters as a 1-D array, got shape {b.shape}")
    bad = (b < -DOMAIN_SLACK) | (b > 1.0 + DOMAIN_SLACK)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"expected break parameters in [0, 1], got {float(b[i])!r} at index {i}")
    b = np.unique(np.mod(b, 1.0) if closed else np.clip(b, 0.0, 1.0))
    return b if closed else b[(b > 0.0) & (b < 1.0)]


def curve_velocity(
    evaluate: Callable[[np.ndarray], DualQuaternion],
    t: Any,
    closed: bool = False,
    step: float = 1e-4,
    breaks: Any = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Linear and angular velocity of a frame curve by 4th-order finite differences.

    Parameters
    ----------
    evaluate : callable
        Maps parameters ``(k,)`` in ``[0, 1]`` to a DualQuaternion ``(k,)``.
    t : array_like, shape (k,)
    closed : bool
        Periodic curve: differences wrap around instead of turning one-sided at the ends.
    step : float
        Difference step in parameter units, in ``(0, 0.25]``; reduced to an eighth of the
        smallest gap between breaks when that is smaller.
    breaks : array_like, optional
        Parameters where a higher derivative may jump (a B-spline's knots, mapped onto
        ``[0, 1]``).  No stencil straddles a break: a sample within ``2h`` of one uses the
        one-sided formula on its own side (the forward one at the break itself).

    Returns
    -------
    linear : ndarray, shape (k, 3)
        ``dc/dt`` of the frame origin ``c``.
    angular : ndarray, shape (k, 3)
        World-frame angular velocity ``w`` with ``dR/dt = [w]x R``.

    Notes
    -----
    Central differences ``(-f(t+2h) + 8f(t+h) - 8f(t-h) + f(t-2h)) / 12h`` where the curve is
    smooth over the stencil, and the 4th-order one-sided formula within ``2h`` of an open end
    or a break.  Truncation error is ``O(h^4)`` and rounding about ``1e-16 L / h``: relative
    accuracy near 1e-10 for h = 1e-4 on a curve that is smooth across each stencil.  Without
    ``breaks``, a stencil straddling a B-spline knot is only as accurate as the jump in the
    curve's higher derivatives allows (about 1e-4 relative for degree 2).

    Examples
    --------
    A quarter turn about Z per unit t, rising 2 mm:

    >>> import numpy as np
    >>> import dqcad
    >>> a, b = dqcad.frame((10, 0, 0)), dqcad.screw(90, 2) * dqcad.frame((10, 0, 0))
    >>> linear, angular = dqcad.curve_velocity(lambda t: dqcad.sclerp(a, b, t), [0.5])
    >>> bool(np.allclose(angular, [[0, 0, np.pi / 2]], atol=1e-6))
    True
    """
    tt, _ = check_parameters(t, closed=closed)
    h = check_step(step)
    b = check_breaks(breaks, closed)
    # The ends of an open curve are breaks as well; a closed curve wraps around.
    edges = np.concatenate(([0.0], b, [1.0])) if not closed else b
    if len(edges) >= 2:
        gaps = np.diff(np.concatenate((edges, edges[:1] + 1.0)) if closed else edges)
        gaps = gaps[gaps > 0]
        if len(gaps):
            h = min(h, float(gaps.min()) / 8.0)
    # -2h .. +2h: the central stencil, and shifted by +-2h the one-sided ones (0 .. +-4h).
    offsets = np.arange(-2, 3, dtype=float)
    if len(edges):
        if closed:
            ext = np.concatenate((edges - 1.0, edges, edges + 1.0))
        else:
            ext = edges
        right_index = np.searchsorted(ext, tt, side="right")
        left = ext[np.clip(right_index - 1, 0, len(ext) - 1)]
        right = ext[np.clip(right_index, 0, len(ext) - 1)]
        after_left = tt - left
        before_right = right - tt
        use_forward = (after_left >= 0.0) & (after_left < 2 * h)
        use_backward = ~use_forward & (before_right > 0.0) & (before_right < 2 * h)
        if not closed:
            at_end = tt >= 1.0
            use_forward &= ~at_end
            use_backward |= at_end
    else:
        use_forward = np.zeros(len(tt), dtype=bool)
        use_backward = np.zeros(len(tt), dtype=bool)
    samples = tt[:, None] + h * offsets[None, :]
    samples = np.where(use_forward[:, None], tt[:, None] + h * (offsets + 2)[None, :], samples)
    samples = np.where(use_backward[:, None], tt[:, None] - h * (offsets + 2)[None, :], samples)
    samples = np.mod(samples, 1.0) if closed else np.clip(samples, 0.0, 1.0)
    values = np.asarray(evaluate(samples.reshape(-1))).reshape(len(tt), len(offsets), 8)
    central = np.array([1.0, -8.0, 0.0, 8.0, -1.0]) / (12 * h)
    one_sided = np.array([-25.0, 48.0, -36.0, 16.0, -3.0]) / (12 * h)
    weights = np.where(
        use_forward[:, None], one_sided, np.where(use_backward[:, None], -one_sided, central)
    )
    # Angular velocity from unit quaternions sign-aligned to the sample's own rotation.
    r = values[..., :4] / np.linalg.norm(values[..., :4], axis=-1, keepdims=True)
    centre_index = np.where(use_forward | use_backward, 0, 2)
    centre = r[np.arange(len(tt)), centre_index]
    r = r * np.where(np.einsum("kij,kj->ki", r, centre) < 0.0, -1.0, 1.0)[..., None]
    dr = np.einsum("ki,kij->kj", weights, r)
    angular = 2.0 * _qmul(dr, _qconj(centre))[:, 1:]
    positions = _translation(values)
    linear = np.einsum("ki,kij->kj", weights, positions)
    return linear, angular
