"""Dual-quaternion interpolation: LERP, DLB and ScLERP, broadcasting over batches."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from dqcad._compiled import ScreenFailed, interpolate
from dqcad.algebra import ZERO_NORM, DualQuaternion, as_dual_quaternion_array, check_array
from dqcad.errors import InputError

Method = Literal["lerp", "dlb", "sclerp"]
METHODS: tuple[str, ...] = ("lerp", "dlb", "sclerp")


def check_method(method: Any) -> str:
    """Return ``method`` when it names an interpolation, else raise listing the choices."""
    if method not in METHODS:
        raise InputError(f"expected method one of {', '.join(map(repr, METHODS))}, got {method!r}")
    return method


# The public functions validate once, then hand whole batches to dqcad._compiled.interpolate:
# its chunked numpy component kernels (which also run every level of the curve and surface
# evaluators' de_casteljau and de_boor), or for ScLERP the numba kernels once loaded.


#: Arrays from this many numbers have their check deferred to a screen inside the evaluation.
_SCREEN_SIZE = 4096


def _deferred(x: Any) -> bool:
    """Whether ``x`` is a large float (..., 8) array whose validity the kernels screen."""
    return (
        isinstance(x, np.ndarray)
        and x.dtype == np.float64
        and x.ndim >= 1
        and x.shape[-1] == 8
        and x.size >= _SCREEN_SIZE
    )


def _check_frames(x: Any, name: str, defer: bool = False) -> np.ndarray:
    """``as_dual_quaternion_array``, or ``x`` itself when ``defer`` and it is :func:`_deferred`."""
    return x if defer and _deferred(x) else as_dual_quaternion_array(x, name)


_NAMES = ("first dual quaternions (a)", "second dual quaternions (b)")


def _prepare(
    a: Any, b: Any, t: Any, defer: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a = _check_frames(a, _NAMES[0], defer)
    b = _check_frames(b, _NAMES[1], defer)
    t = check_array(t, (), "interpolation parameters t")
    try:
        np.broadcast_shapes(a.shape[:-1], b.shape[:-1], t.shape)
    except ValueError:
        raise InputError(
            f"expected a, b and t with broadcastable batch shapes, got {a.shape[:-1]}, "
            f"{b.shape[:-1]} and {t.shape}"
        ) from None
    return a, b, t


def _unit_interpolation(a: Any, b: Any, t: Any, method: str) -> DualQuaternion:
    """DLB or ScLERP of inputs normalised first; large arrays are screened inside the kernels
    (two passes: a failed screen runs the full check, which says what is wrong and where)."""
    a, b, t = _prepare(a, b, t, defer=True)
    screened = _deferred(a) or _deferred(b)
    try:
        out = interpolate(a, b, t, method, normalize=True, screen=ZERO_NORM if screened else None)
    except ScreenFailed:
        a, b = as_dual_quaternion_array(a, _NAMES[0]), as_dual_quaternion_array(b, _NAMES[1])
        out = interpolate(a, b, t, method, normalize=True)  # valid after all: unscreened
    return DualQuaternion._trusted(out)


def lerp(a: Any, b: Any, t: Any) -> DualQuaternion:
    """The paper's LERP: the raw linear blend ``(1 - t) a + t b`` in R^8.

    The result is generally not a unit dual quaternion; every geometric accessor of
    :class:`~dqcad.DualQuaternion` normalises it.  LERP is sign-sensitive: ``b`` is *not*
    flipped towards ``a`` (the curve evaluators align the signs of a control net once).

    Parameters
    ----------
    a, b : DualQuaternion or array_like, shape (..., 8)
    t : float or array_like, broadcasting against the batch shapes of ``a`` and ``b``

    Returns
    -------
    DualQuaternion
    """
    a, b, t = _prepare(a, b, t)
    return DualQuaternion._trusted(interpolate(a, b, t, "lerp"))


def dlb(a: Any, b: Any, t: Any) -> DualQuaternion:
    """Dual-quaternion linear blending (Kavan et al.): ``N((1 - t) a + t b')``.

    ``b'`` is ``b`` or ``-b``, whichever is nearer ``a`` (the shortest path); ``N`` is the full
    normalisation.  Inputs are normalised first.  Returns unit dual quaternions.
    """
    return _unit_interpolation(a, b, t, "dlb")


def sclerp(a: Any, b: Any, t: Any) -> DualQuaternion:
    """Screw linear interpolation ``a (a^-1 b)^t`` along the shortest screw.

    Constant linear and angular speed along one screw axis; negating ``a`` or ``b`` changes
    nothing.  At exactly 180 degrees of relative rotation two screws are equally short and
    either may be returned.  Inputs are normalised first.  Returns unit dual quaternions.
    """
    return _unit_interpolation(a, b, t, "sclerp")
