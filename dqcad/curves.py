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

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from dqcad.algebra import (
    DualQuaternion,
    _align_signs,
    _normalize,
    _qconj,
    _qmul,
    _translation,
    as_dual_quaternion_array,
    check_array,
)
from dqcad.errors import InputError
from dqcad.interpolation import KERNELS, check_method

#: Parameters this far outside [0, 1] are taken as rounding and clipped.
DOMAIN_SLACK = 1e-12


class SignWarning(UserWarning):
    """A LERP control net spans more than 180 degrees of rotation: the blend is ill-defined."""


def check_control(control: Any, method: str, name: str = "control frames") -> np.ndarray:
    """Validated, normalised control frames ``(n, ..., 8)``; sign-aligned along axis 0 for LERP."""
    q = _normalize(as_dual_quaternion_array(control, name))
    if q.ndim < 2:
        raise InputError(f"expected {name} with shape (n, 8), got a single frame {q.shape}")
    if q.shape[0] < 2:
        raise InputError(f"expected at least 2 {name}, got {q.shape[0]}")
    if method == "lerp":
        q = _align_signs(q, axis=0)
        for axis in range(1, q.ndim - 1):
            q = _align_signs(q, axis=axis)
        warn_if_wide(q, name)
    return q


def warn_if_wide(q: np.ndarray, name: str) -> None:
    """Warn when two sign-aligned control frames are more than 180 degrees apart."""
    flat = q.reshape(-1, 8)[:, :4]
    dots = flat @ flat.T
    if (dots < -1e-12).any():
        i, j = np.unravel_index(int(np.argmin(dots)), dots.shape)
        warnings.warn(
            f"the {name} span more than 180 degrees of rotation (frames {int(i)} and {int(j)}); "
            "LERP through them is ill-defined, use method='sclerp' or 'dlb' or add frames",
            SignWarning,
            stacklevel=3,
        )


def check_parameters(t: Any, closed: bool, name: str = "t") -> tuple[np.ndarray, bool]:
    """Parameters as a 1-D array in [0, 1] (wrapped when ``closed``) and whether t was scalar."""
    a = check_array(t, (), f"curve parameters {name}")
    scalar = a.ndim == 0
    a = np.atleast_1d(a)
    if a.ndim != 1:
        raise InputError(f"expected curve parameters {name} as a scalar or 1-D array, got {a.shape}")
    if closed:
        a = np.mod(a, 1.0)
    else:
        bad = (a < -DOMAIN_SLACK) | (a > 1.0 + DOMAIN_SLACK)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InputError(
                f"expected curve parameters {name} in [0, 1], got {a[i]!r} at index {i}"
            )
        a = np.clip(a, 0.0, 1.0)
    return a, scalar


def _de_casteljau(p: np.ndarray, t: np.ndarray, method: str) -> np.ndarray:
    """Reduce control axis 0 of ``p`` (n, *B, 8) at ``t`` (k,): result (k, *B, 8)."""
    kernel = KERNELS[method]
    batch = p.ndim - 2
    tt = t.reshape(-1, *([1] * batch))
    level = p[:, None]  # (n, 1, *B, 8): broadcasts against tt -> (n-1, k, *B, 8)
    for _ in range(p.shape[0] - 1):
        level = kernel(level[:-1], level[1:], tt)
    return np.broadcast_to(level[0], (len(t), *p.shape[1:]))


# ---- B-spline knot vectors -------------------------------------------------------------------


def check_degree(degree: Any, n: int, closed: bool, name: str = "degree") -> int:
    """The B-spline degree as an int in ``[1, n-1]``."""
    if isinstance(degree, bool) or not isinstance(degree, int | np.integer):
        raise InputError(f"expected an integer {name}, got {degree!r}")
    degree = int(degree)
    if degree < 1:
        raise InputError(f"expected {name} >= 1, got {degree}")
    if degree > n - 1:
        raise InputError(
            f"expected {name} <= {n - 1} for {n} control frames"
            f"{' on a closed curve' if closed else ''}, got {degree}; add frames or lower the degree"
        )
    return degree


def bspline_knots(n: int, degree: int, knots: Any = None, closed: bool = False) -> np.ndarray:
    """Full knot vector for ``n`` control frames (``n + degree`` extended ones when closed).

    Open curves: ``knots`` is ``None`` (clamped uniform) or ``n + degree + 1`` non-decreasing
    values.  Closed curves: ``None`` (uniform) or ``n + 1`` increasing breakpoints of one period.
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
            raise InputError(f"expected strictly increasing breakpoints, got {k[i]} then {k[i + 1]}")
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


def _de_boor(
    p: np.ndarray, knots: np.ndarray, degree: int, t: np.ndarray, method: str
) -> np.ndarray:
    """Reduce control axis 0 of ``p`` (n_ext, *B, 8) at ``t`` (k,) in [0, 1]: (k, *B, 8)."""
    kernel = KERNELS[method]
    n_ext = p.shape[0]
    lo, hi = knots[degree], knots[n_ext]
    u = lo + t * (hi - lo)
    span = np.clip(np.searchsorted(knots, u, side="right") - 1, degree, n_ext - 1)
    j = np.arange(degree + 1)
    d = p[span[:, None] - degree + j]  # (k, degree+1, *B, 8)
    trail = (1,) * (p.ndim - 2)
    for r in range(1, degree + 1):
        jj = j[r:]
        left = knots[span[:, None] - degree + jj]
        right = knots[span[:, None] + 1 + jj - r]
        alpha = ((u[:, None] - left) / (right - left)).reshape(len(t), len(jj), *trail)
        d = np.concatenate((d[:, :r], kernel(d[:, r - 1 : degree], d[:, r:], alpha)), axis=1)
    return d[:, degree]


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
        ``n >= 2`` control frames; the degree is ``n - 1``.
    t : float or array_like, shape (k,)
        Parameters in ``[0, 1]``.
    method : {"lerp", "dlb", "sclerp"}
        The interpolation used at every De Casteljau step.

    Returns
    -------
    DualQuaternion, shape (k,) (or () for scalar ``t``)
    """
    method = check_method(method)
    q = check_control(control, method)
    if q.ndim != 2:
        raise InputError(f"expected control frames with shape (n, 8), got {q.shape}")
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
    """
    method = check_method(method)
    q = check_control(control, method)
    if q.ndim != 2:
        raise InputError(f"expected control frames with shape (n, 8), got {q.shape}")
    degree = check_degree(degree, q.shape[0], closed)
    full = bspline_knots(q.shape[0], degree, knots, closed)
    if closed:
        q = _periodic_extension(q, degree, method)
    tt, scalar = check_parameters(t, closed=closed)
    return _result(_de_boor(q, full, degree, tt, method), scalar)


def curve_velocity(
    evaluate: Callable[[np.ndarray], DualQuaternion],
    t: Any,
    closed: bool = False,
    step: float = 1e-4,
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
        Difference step in parameter units.

    Returns
    -------
    linear : ndarray, shape (k, 3)
        ``dc/dt`` of the frame origin ``c``.
    angular : ndarray, shape (k, 3)
        World-frame angular velocity ``w`` with ``dR/dt = [w]x R``.

    Notes
    -----
    Central differences ``(-f(t+2h) + 8f(t+h) - 8f(t-h) + f(t-2h)) / 12h`` inside the domain
    and the 4th-order one-sided formula within ``2h`` of an open end.  Truncation error is
    ``O(h^4)`` and rounding about ``1e-16 L / h``: relative accuracy near 1e-10 for h = 1e-4.
    """
    tt = np.atleast_1d(check_array(t, (), "curve parameters t"))
    h = float(step)
    offsets = np.arange(-2, 5, dtype=float)  # -2h .. +4h covers both stencils
    samples = tt[:, None] + h * offsets[None, :]
    if closed:
        samples = np.mod(samples, 1.0)
        use_forward = np.zeros(len(tt), dtype=bool)
        use_backward = np.zeros(len(tt), dtype=bool)
    else:
        use_forward = tt < 2 * h
        use_backward = tt > 1.0 - 2 * h
        samples = np.where(use_forward[:, None], tt[:, None] + h * (offsets + 2)[None, :], samples)
        samples = np.where(use_backward[:, None], tt[:, None] - h * (offsets + 2)[None, :], samples)
        samples = np.clip(samples, 0.0, 1.0)
    values = np.asarray(evaluate(samples.reshape(-1))).reshape(len(tt), len(offsets), 8)
    central = np.array([1.0, -8.0, 0.0, 8.0, -1.0, 0.0, 0.0]) / (12 * h)
    one_sided = np.array([-25.0, 48.0, -36.0, 16.0, -3.0, 0.0, 0.0]) / (12 * h)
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
