"""Tensor-product frame surfaces: Bézier and B-spline nets with dual-quaternion interpolation.

Evaluation contract
-------------------
``u`` (length ``ku``) and ``v`` (length ``kv``) are *grid* parameters in ``[0, 1]``: the result
has shape ``(ku, kv)``.  The net ``(m, n, 8)`` has rows ``i`` (the u direction) and columns ``j``
(the v direction).  For ScLERP and DLB the tensor product depends on the order of reduction;
dqcad fixes it: **for each row i, reduce net[i, :] at v; then reduce the resulting column at u**
(the two orders agree for LERP and on the patch boundary).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dqcad.algebra import DualQuaternion
from dqcad.curves import (
    _de_boor,
    _de_casteljau,
    _periodic_extension,
    bspline_knots,
    check_bezier_size,
    check_control,
    check_degree,
    check_parameters,
    warn_if_wide,
)
from dqcad.errors import InputError
from dqcad.interpolation import check_method


def _check_net(net: Any, method: str, warn: bool = True) -> np.ndarray:
    q = check_control(net, method, "control net", warn=False)
    if warn and method == "lerp":
        # Warned here, not in check_control, so the warning points at the caller of the
        # public evaluator (one frame further out than for a curve).
        warn_if_wide(q, "control net", stacklevel=4)
    if q.ndim != 3:
        raise InputError(f"expected a control net with shape (m, n, 8), got {q.shape}")
    if q.shape[1] < 2:
        raise InputError(f"expected at least 2 columns in the control net, got {q.shape[1]}")
    return q


def _warn_if_wide_locally(
    q: np.ndarray, degrees: tuple[int, int], closed: tuple[bool, bool]
) -> None:
    """SignWarning for LERP nets whose (du+1) x (dv+1) blocks span more than 180 degrees."""
    ext = q
    for axis in (1, 0):
        if closed[axis]:
            ext = np.moveaxis(
                _periodic_extension(np.moveaxis(ext, axis, 0), degrees[axis], "lerp"), 0, axis
            )
    window = (degrees[0] + 1, degrees[1] + 1)
    warn_if_wide(ext, "control net", window=window, shape=q.shape[:2], stacklevel=4)


def _pair(value: Any, name: str) -> tuple[Any, Any]:
    if isinstance(value, tuple | list) and len(value) == 2:
        return value[0], value[1]
    if isinstance(value, tuple | list):
        raise InputError(f"expected {name} as one value or a pair (u, v), got {value!r}")
    return value, value


def bezier_surface(net: Any, u: Any, v: Any, method: str = "sclerp") -> DualQuaternion:
    """Evaluate a tensor-product Bézier surface of control frames on a ``u`` x ``v`` grid.

    Parameters
    ----------
    net : DualQuaternion or array_like, shape (m, n, 8) or (m, n, 4, 4)
    u, v : array_like, shapes (ku,) and (kv,), in [0, 1]
    method : {"lerp", "dlb", "sclerp"}

    Returns
    -------
    DualQuaternion, shape (ku, kv)

    Raises
    ------
    InputError
        An invalid net or parameters, or more than 64 rows or columns for ScLERP or DLB
        (:data:`~dqcad.curves.MAX_SCREW_BEZIER_FRAMES`; the message names ``kind='bspline'``).
    """
    method = check_method(method)
    q = _check_net(net, method)
    check_bezier_size(q.shape[0], method, "rows of the control net")
    check_bezier_size(q.shape[1], method, "columns of the control net")
    uu, _ = check_parameters(u, closed=False, name="u")
    vv, _ = check_parameters(v, closed=False, name="v")
    rows = _de_casteljau(np.swapaxes(q, 0, 1), vv, method)  # (kv, m, 8)
    grid = _de_casteljau(np.swapaxes(rows, 0, 1), uu, method)  # (ku, kv, 8)
    return DualQuaternion._trusted(grid)


def bspline_surface(
    net: Any,
    u: Any,
    v: Any,
    degree: Any = 3,
    knots: Any = (None, None),
    closed: Any = (False, False),
    method: str = "sclerp",
) -> DualQuaternion:
    """Evaluate a tensor-product B-spline surface of control frames on a ``u`` x ``v`` grid.

    Parameters
    ----------
    net : DualQuaternion or array_like, shape (m, n, 8) or (m, n, 4, 4)
    u, v : array_like, shapes (ku,) and (kv,), in [0, 1] (wrapped in a closed direction)
    degree : int or (int, int)
        Degrees in u and v.
    knots : (array_like or None, array_like or None)
        Per direction, as for :func:`~dqcad.bspline_curve`.
    closed : bool or (bool, bool)
        Periodic in u and/or v: a net closed in one direction is a tube.
    method : {"lerp", "dlb", "sclerp"}

    Returns
    -------
    DualQuaternion, shape (ku, kv)
    """
    method = check_method(method)
    q = _check_net(net, method, warn=False)
    m, n = q.shape[:2]
    du, dv = _pair(degree, "degree")
    ku, kv = (knots, knots) if knots is None else _pair(knots, "knots")
    cu, cv = _pair(closed, "closed")
    du = check_degree(du, m, bool(cu), "u degree")
    dv = check_degree(dv, n, bool(cv), "v degree")
    knots_u = bspline_knots(m, du, ku, bool(cu))
    knots_v = bspline_knots(n, dv, kv, bool(cv))
    uu, _ = check_parameters(u, closed=bool(cu), name="u")
    vv, _ = check_parameters(v, closed=bool(cv), name="v")
    if method == "lerp":
        _warn_if_wide_locally(q, (du, dv), (bool(cu), bool(cv)))
    cols = np.swapaxes(q, 0, 1)  # (n, m, 8): control axis first for the row reduction
    if cv:
        cols = _periodic_extension(cols, dv, method)
    rows = np.swapaxes(_de_boor(cols, knots_v, dv, vv, method), 0, 1)  # (m, kv, 8)
    if cu:
        rows = _periodic_extension(rows, du, method)
    return DualQuaternion._trusted(_de_boor(rows, knots_u, du, uu, method))
