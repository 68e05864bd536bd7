"""Curves through given poses: interpolation and least-squares fitting of control frames.

A LERP curve is linear in its control dual quaternions (De Casteljau and de Boor with LERP only
form linear combinations), so interpolation is one linear solve on the sign-aligned poses and a
least-squares fit is one regularised solve. ScLERP and DLB curves are not linear in their
controls: they start from the LERP answer and are corrected by Newton-like steps in which every
control moves by the screw that the basis-weighted pose errors ask of it.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.algebra import DualQuaternion
from dqcad.algebra._kernels import _align_signs, _qconj, _qmul
from dqcad.curves import SignWarning, bspline_knots
from dqcad.dsl.basis import bspline_matrix
from dqcad.dsl.framecurve import FrameCurve
from dqcad.dsl.frames import frames as stack_frames
from dqcad.errors import GeometryError, InputError
from dqcad.interpolation import check_method

#: Default agreement asked of ``through`` (mm in position, radians in rotation).
THROUGH_TOLERANCE = 1e-10

#: Most correction steps for ScLERP / DLB curves.
MAX_ITERATIONS = 60


class InterpolationWarning(UserWarning):
    """A ScLERP/DLB curve through poses did not reach the asked tolerance."""


@dataclass(frozen=True)
class PoseError:
    """How far a curve is from the poses it was made for, at ``curve.pose_params``.

    Attributes
    ----------
    position : float
        Largest distance in mm between a pose's origin and the curve's frame origin.
    angle : float
        Largest rotation in degrees between a pose and the curve's frame.
    iterations : int
        Correction steps used (0 for LERP).
    """

    position: float
    angle: float
    iterations: int = 0


def _check_poses(poses: Any, minimum: int) -> np.ndarray:
    q = np.asarray(stack_frames(poses), dtype=float)
    if q.ndim != 2:
        raise InputError(f"expected a sequence (n,) of poses, got batch shape {q.shape[:-1]}")
    if len(q) < minimum:
        raise InputError(f"expected at least {minimum} poses, got {len(q)}")
    return _align_signs(q, axis=0)


def _angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation angles (k,) in radians between unit dual quaternions a and b (k, 8)."""
    r = _qmul(_qconj(a[:, :4]), b[:, :4])
    return 2.0 * np.arctan2(np.linalg.norm(r[:, 1:], axis=1), np.abs(r[:, 0]))


def pose_parameters(poses: Any, closed: bool = False) -> np.ndarray:
    """Chord-length parameters in [0, 1] of poses (n,): the default ``curve.pose_params``.

    Distances between consecutive origins, or rotation angles (radians) when every origin is
    the same; a closed curve counts the chord back to the first pose and leaves its parameter 1
    out. Raises GeometryError when two consecutive poses are equal.

    Parameters
    ----------
    poses : sequence of frames or DualQuaternion (n,)
    closed : bool

    Returns
    -------
    ndarray, shape (n,)
        From 0, increasing; ending at 1 when open, below 1 when closed.

    Raises
    ------
    GeometryError
        When two consecutive poses are equal.
    """
    q = _check_poses(poses, 2)
    dq = DualQuaternion._trusted(q)
    p = dq.translation
    nxt = np.roll(np.arange(len(q)), -1) if closed else np.arange(1, len(q))
    cur = np.arange(len(nxt))
    step = np.linalg.norm(p[nxt] - p[cur], axis=1)
    if not step.sum() > 0.0:
        step = _angles(q[cur], q[nxt])
    if not (step > 1e-12 * max(step.max(), 1e-300)).all():
        i = int(np.flatnonzero(step <= 1e-12 * max(step.max(), 1e-300))[0])
        raise GeometryError(
            f"poses {i} and {(i + 1) % len(q)} coincide: a curve cannot pass through both at "
            "different parameters (drop the repeat or give params=)"
        )
    s = np.concatenate(([0.0], np.cumsum(step)))
    s /= s[-1]
    return s[:-1] if closed else s


def _check_params(params: Any, n: int, closed: bool) -> np.ndarray:
    try:
        t = np.asarray(params, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected {n} pose parameters in [0, 1], got {params!r}") from None
    if t.shape != (n,):
        raise InputError(f"expected {n} pose parameters (one per pose), got shape {t.shape}")
    if not np.isfinite(t).all() or (np.diff(t) <= 0).any():
        raise InputError(f"expected strictly increasing finite pose parameters, got {t.tolist()}")
    if closed:
        if t[0] != 0.0 or t[-1] >= 1.0:
            raise InputError(f"expected closed pose parameters from 0 to below 1, got {t.tolist()}")
    elif t[0] != 0.0 or t[-1] != 1.0:
        raise InputError(f"expected pose parameters from exactly 0 to exactly 1, got {t.tolist()}")
    return t


def _averaged_knots(t: np.ndarray, n_control: int, degree: int) -> np.ndarray:
    """Clamped knots for ``n_control`` controls whose interior knots average the parameters
    (de Boor's averaging; every knot span then holds parameters, so the solve is regular)."""
    p, m = degree, len(t)
    if n_control == m:
        inner = np.array([t[j : j + p].mean() for j in range(1, m - p)])
    else:
        d = m / (n_control - p)
        inner = []
        for j in range(1, n_control - p):
            i = int(j * d)
            a = j * d - i
            inner.append((1.0 - a) * t[i - 1] + a * t[i])
        inner = np.array(inner)
    return np.concatenate((np.zeros(p + 1), inner, np.ones(p + 1)))


class PoseCurve(FrameCurve):
    """A FrameCurve made for given poses (by :func:`through` or :func:`fit`).

    A LERP pose curve keeps its control dual quaternions raw (not unit): the curve is the
    basis-weighted sum of them, normalised, exactly what De Casteljau / de Boor with LERP
    compute, and normalising the controls would move it off the poses. ``control`` returns
    them raw; everything else behaves as for any FrameCurve.
    """

    _raw_control: np.ndarray | None = None
    _wrap_sign: float = 1.0

    def _raw(self, t: np.ndarray) -> DualQuaternion:
        if self._raw_control is None:
            return super()._raw(t)
        tt = np.asarray(t, dtype=float)
        if not self._closed:
            return DualQuaternion._trusted(self.basis(np.clip(tt, 0.0, 1.0)) @ self._raw_control)
        # As the evaluator does: the periodic extension repeats the first controls with the
        # sign that keeps the extended polygon aligned (a full turn returns to -q).
        p = self._degree
        ext = np.concatenate((self._raw_control, self._wrap_sign * self._raw_control[:p]))
        return DualQuaternion._trusted(
            _unfolded_basis(len(self), p, np.mod(tt, 1.0), self._knots) @ ext
        )

    @property
    def control(self) -> DualQuaternion:
        """Control frames (n,): raw dual quaternions for a LERP pose curve, else unit."""
        if self._raw_control is None:
            return self._control
        return DualQuaternion._trusted(self._raw_control.copy())


def _unfolded_basis(n: int, degree: int, t: np.ndarray, breaks: Any) -> np.ndarray:
    """The ``n + degree`` periodic B-spline functions at ``t`` (k,), before folding onto n."""
    full = bspline_knots(n, degree, breaks, True)
    return bspline_matrix(n + degree, degree, t, full, False)


def _wrap_sign(q: np.ndarray) -> float:
    """+1 when the last aligned frame blends with the first as it is, -1 when with its negative."""
    return 1.0 if float(q[-1, :4] @ q[0, :4]) >= 0.0 else -1.0


def _curve(
    control: np.ndarray, method: str, kind: str, degree: int, knots: Any, closed: bool
) -> PoseCurve:
    unit = np.asarray(DualQuaternion._trusted(control).normalized())
    with warnings.catch_warnings():
        # A LERP pose curve never evaluates its unit copy of the controls (_raw uses the raw
        # ones), so the width warning of that copy's evaluator does not apply.
        warnings.simplefilter("ignore", SignWarning)
        curve = PoseCurve(unit, method, kind, degree, closed, knots=knots)
    if method == "lerp":
        raw = np.array(control, dtype=float)
        raw.flags.writeable = False
        curve._raw_control = raw
        curve._wrap_sign = _wrap_sign(raw)
    return curve


def _errors(curve: Any, t: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    e = np.asarray(curve.evaluate(t))
    pos = np.linalg.norm(
        DualQuaternion._trusted(e).translation - DualQuaternion._trusted(q).translation, axis=1
    )
    return pos, _angles(e, q)


def _refine(
    control: np.ndarray,
    basis: np.ndarray,
    regular: np.ndarray | None,
    make: Any,
    t: np.ndarray,
    q: np.ndarray,
    tolerance: float,
) -> tuple[Any, int]:
    """Correct unit controls by screws until the curve meets the poses (or stops improving).

    Each step asks every control for the screw that the basis-weighted pose errors need (the
    linearisation of the blend about the current curve) and halves the step while it makes the
    largest error worse.
    """
    target = DualQuaternion._trusted(q)
    solve = np.linalg.pinv(basis if regular is None else np.vstack((basis, regular)))

    def residual(c: np.ndarray) -> tuple[Any, np.ndarray, float]:
        curve = make(c)
        twist = (target * curve.evaluate(t).inv()).log()
        return curve, twist, float(np.abs(twist).max())

    curve, twist, size = residual(control)
    steps = 0
    for _ in range(MAX_ITERATIONS):
        if size <= tolerance:
            break
        rhs = twist if regular is None else np.vstack((twist, np.zeros((len(regular), 6))))
        delta = solve @ rhs
        for _ in range(12):
            trial = np.asarray(DualQuaternion.exp(delta) * DualQuaternion._trusted(control))
            new_curve, new_twist, new_size = residual(trial)
            if new_size < size:
                break
            delta = 0.5 * delta
        else:
            break  # no step improves: this is as close as the scheme gets
        control, curve, twist, size = trial, new_curve, new_twist, new_size
        steps += 1
    return curve, steps


def _finish(curve: Any, t: np.ndarray, q: np.ndarray, iterations: int) -> Any:
    pos, ang = _errors(curve, t, q)
    curve._pose_params = t
    curve._fit_error = PoseError(float(pos.max()), math.degrees(float(ang.max())), iterations)
    return curve


def _check_kind_degree(kind: Any, degree: Any, n: int, closed: bool) -> int:
    if kind not in ("bezier", "bspline"):
        raise InputError(f"expected kind 'bezier' or 'bspline', got {kind!r}")
    if kind == "bezier":
        if closed:
            raise InputError("a closed curve through poses must be kind='bspline'")
        return n - 1
    if degree is None:
        return min(3, n - 1)
    if isinstance(degree, bool) or not isinstance(degree, int | np.integer) or degree < 1:
        raise InputError(f"expected an integer degree >= 1, got {degree!r}")
    if degree >= n:
        raise InputError(f"expected a degree below the {n} control frames, got {degree}")
    return int(degree)


def through(
    poses: Any,
    params: Any = None,
    kind: str = "bspline",
    method: str = "lerp",
    degree: int | None = None,
    closed: bool = False,
    tolerance: float = THROUGH_TOLERANCE,
) -> Any:
    """A FrameCurve that passes exactly through every pose.

    Parameters
    ----------
    poses : sequence of frames or DualQuaternion (n,)
        n >= 2 poses (signs are aligned first, so ``q`` and ``-q`` are the same pose).
    params : (n,) array_like, optional
        Curve parameters of the poses, strictly increasing from 0 to 1 (to below 1 when
        closed). Default: chord length of the origins (:func:`pose_parameters`).
    kind : {"bspline", "bezier"}
        A B-spline of ``degree`` (default cubic) with knots averaged from the parameters, or a
        Bézier curve of degree n - 1.
    method : {"lerp", "sclerp", "dlb"}
        ``"lerp"`` is one linear solve and exact (the control frames it returns are raw dual
        quaternions, not unit: the LERP curve is linear in them). ``"sclerp"`` and ``"dlb"``
        iterate from the LERP answer; ``curve.fit_error`` says how close they got, with an
        :class:`InterpolationWarning` when not within ``tolerance``.
    degree : int, optional
        B-spline degree.
    closed : bool
        A periodic B-spline through the poses cyclically (breakpoints at the parameters).
    tolerance : float
        Agreement asked of ScLERP/DLB (mm and radians, on the twist between pose and curve).

    Returns
    -------
    FrameCurve
        With ``pose_params`` (n,) (where the poses are met) and ``fit_error`` (:class:`PoseError`).

    Raises
    ------
    InputError
        Too few poses, bad parameters, kind, degree or method.
    GeometryError
        Coincident consecutive poses; LERP poses so far apart in rotation that the control
        polygon needs a sign flip (add poses in between).

    Examples
    --------
    >>> import dqcad
    >>> poses = [dqcad.frame((0, 0, 0)), dqcad.frame((20, 5, 10), rotate=(0, 30, 0)),
    ...          dqcad.frame((40, 0, 30), rotate=(0, 80, 20))]
    >>> c = dqcad.FrameCurve.through(poses)
    >>> c.evaluate(c.pose_params[1]).translation.round(9).tolist()
    [20.0, 5.0, 10.0]
    """
    method = check_method(method)
    q = _check_poses(poses, 2 if not closed else 3)
    n = len(q)
    if not isinstance(closed, bool):
        raise InputError(f"expected closed to be True or False, got {closed!r}")
    p = _check_kind_degree(kind, degree, n, closed)
    t = pose_parameters(q, closed) if params is None else _check_params(params, n, closed)
    if closed:
        knots = np.concatenate((t, [1.0]))
    elif kind == "bspline":
        knots = _averaged_knots(t, n, p)
    else:
        knots = None
    probe = _curve(q, method, kind, p, knots, closed)
    basis = probe.basis(t)
    if closed and method == "lerp":
        full = _unfolded_basis(n, p, t, knots)
        lerp_basis = full[:, :n].copy()
        lerp_basis[:, :p] += _wrap_sign(q) * full[:, n:]
    else:
        lerp_basis = basis
    control = np.linalg.solve(lerp_basis, q)
    if closed and method == "lerp" and _wrap_sign(control) != _wrap_sign(q):
        raise GeometryError(
            "the closed LERP curve through these poses would need its control frames to change "
            "sign across the seam; add poses near the seam or use method='sclerp'"
        )
    if method == "lerp":
        return _finish(_curve(control, "lerp", kind, p, knots, closed), t, q, 0)
    start = np.asarray(DualQuaternion._trusted(_align_signs(control, axis=0)).normalized())

    def make(c: np.ndarray) -> Any:
        return _curve(c, method, kind, p, knots, closed)

    curve, steps = _refine(start, basis, None, make, t, q, tolerance)
    curve = _finish(curve, t, q, steps)
    _warn_if_short(curve, tolerance, "through")
    return curve


def _warn_if_short(curve: Any, tolerance: float, what: str) -> None:
    err = curve.fit_error
    if err.position > tolerance * 10 or math.radians(err.angle) > tolerance * 10:
        warnings.warn(
            f"FrameCurve.{what} with method={curve.method!r} reached {err.position:.3g} mm and "
            f"{err.angle:.3g} deg after {err.iterations} steps, not the asked {tolerance:g}; "
            "method='lerp' is exact",
            InterpolationWarning,
            stacklevel=3,
        )


def _second_differences(n: int) -> np.ndarray:
    d = np.zeros((max(n - 2, 0), n))
    for i in range(n - 2):
        d[i, i : i + 3] = (1.0, -2.0, 1.0)
    return d


def fit(
    poses: Any,
    n_control: int,
    fairness: float = 1e-3,
    params: Any = None,
    method: str = "lerp",
    degree: int = 3,
) -> Any:
    """A B-spline FrameCurve of ``n_control`` frames fitted to the poses by least squares.

    Minimises ``sum_i |C(t_i) - q_i|^2 + fairness * sum_j |c_(j-1) - 2 c_j + c_(j+1)|^2`` over
    the control dual quaternions ``c_j`` (a LERP curve is linear in them), with ``t_i`` the
    parameters of the poses; the second term keeps the control polygon fair (smooth) where
    the poses are noisy or sparse. ScLERP/DLB curves refine the LERP fit with screw
    corrections under the same fairness.

    Parameters
    ----------
    poses : sequence of frames or DualQuaternion (n,), n >= n_control
    n_control : int
        Control frames, ``degree < n_control <= n``.
    fairness : float >= 0
        Weight of the second differences against the pose residuals (both in dual-quaternion
        coordinates: rotation parts are unitless, dual parts half a translation in mm).
    params : (n,) array_like, optional
        Parameters of the poses (default chord length).
    method : {"lerp", "sclerp", "dlb"}
    degree : int
        B-spline degree.

    Returns
    -------
    FrameCurve
        With ``pose_params`` and ``fit_error`` (the largest residuals, :class:`PoseError`).

    Examples
    --------
    >>> import numpy as np, dqcad
    >>> a = np.linspace(0, 3, 40)
    >>> poses = [dqcad.frame((10 * np.cos(s), 10 * np.sin(s), 2 * s)) for s in a]
    >>> c = dqcad.FrameCurve.fit(poses, n_control=8)
    >>> c.fit_error.position < 0.05
    True
    """
    method = check_method(method)
    q = _check_poses(poses, 2)
    n = len(q)
    if isinstance(n_control, bool) or not isinstance(n_control, int | np.integer):
        raise InputError(f"expected an integer n_control, got {n_control!r}")
    p = _check_kind_degree("bspline", degree, n_control, False) if n_control >= 2 else 1
    if not 2 <= n_control <= n or n_control <= p:
        raise InputError(
            f"expected degree {degree} < n_control <= {n} (the number of poses), got {n_control}"
        )
    try:
        lam = float(fairness)
    except (TypeError, ValueError):
        raise InputError(f"expected a fairness weight >= 0, got {fairness!r}") from None
    if not math.isfinite(lam) or lam < 0.0:
        raise InputError(f"expected a finite fairness weight >= 0, got {fairness!r}")
    t = pose_parameters(q) if params is None else _check_params(params, n, False)
    knots = _averaged_knots(t, int(n_control), p)
    probe = _curve(q[: int(n_control)], "lerp", "bspline", p, knots, False)
    basis = probe.basis(t)
    regular = math.sqrt(lam) * _second_differences(int(n_control))
    system = np.vstack((basis, regular))
    control = np.linalg.lstsq(system, np.vstack((q, np.zeros((len(regular), 8)))), rcond=None)[0]
    control = _align_signs(control, axis=0)
    if method == "lerp":
        return _finish(_curve(control, "lerp", "bspline", p, knots, False), t, q, 0)
    start = np.asarray(DualQuaternion._trusted(control).normalized())

    def make(c: np.ndarray) -> Any:
        return _curve(c, method, "bspline", p, knots, False)

    curve, steps = _refine(start, basis, regular, make, t, q, 0.0)
    return _finish(curve, t, q, steps)
