"""The public boundary of the algebra: checked arrays, and the constructors' conversions.

Every function here validates what a user passes (shapes, finiteness, zero norms, rigidity) and
raises :class:`~dqcad.errors.InputError` naming the first bad index; the conversions return
``(..., 8)`` arrays that :class:`~dqcad.algebra.DualQuaternion` wraps.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from dqcad.algebra._kernels import (
    MATRIX_TOLERANCE,
    SMALL_ANGLE,
    ZERO_NORM,
    _exp,
    _from_rotation_translation,
    _qmul,
    _quaternion_from_rotation_matrix,
    _real_norm,
)
from dqcad.errors import InputError


def _finite_result(a: np.ndarray, what: str = "dual quaternion") -> np.ndarray:
    """``a`` when every component is finite; else InputError: the arithmetic overflowed.

    Every result of the algebra passes here, so huge inputs (translations of 1e200 mm,
    exponents of 1e300) never come back as inf or NaN.
    """
    if np.isfinite(a).all():
        return a
    flat = int(np.argmax(~np.isfinite(a).reshape(-1)))
    raise InputError(
        f"the {what} result overflowed to inf or NaN (component {flat} of a {a.shape} array): "
        "the inputs are too large for float64 arithmetic (translations, exponents or twists "
        "beyond about 1e150); keep translations well below 1e12 mm and exponents moderate"
    )


def _index_text(flat_index: int, shape: tuple[int, ...]) -> str:
    if not shape:
        return ""
    idx = np.unravel_index(flat_index, shape)
    return " at index " + (str(int(idx[0])) if len(idx) == 1 else str(tuple(int(i) for i in idx)))


def _numbers(x: Any, name: str, shape: str) -> np.ndarray:
    """``x`` as a float64 array, or InputError: ``name`` expected as numbers of ``shape``."""
    try:
        return np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"expected {name} as numbers with shape {shape}, got {type(x).__name__}: {exc}"
        ) from None


def check_array(x: Any, last: tuple[int, ...], name: str) -> np.ndarray:
    """Return ``x`` as a float64 array whose trailing dimensions are ``last``, all finite.

    Parameters
    ----------
    x : DualQuaternion or array_like, shape (..., *last)
        The values to check (a DualQuaternion gives its ``(..., 8)`` components).
    last : tuple of int
        The required trailing shape, e.g. ``(3,)`` for points or ``(4, 4)`` for matrices.
    name : str
        What the values are, for the error message.

    Returns
    -------
    ndarray, shape (..., *last)
        A float64 array (not copied when ``x`` already is one).

    Raises
    ------
    InputError
        When ``x`` is not numeric, its trailing shape is not ``last``, or it holds NaN or
        infinity (the message names the first bad index).
    """
    # A DualQuaternion gives its stored (..., 8) array through ``__array__``.
    a = _numbers(x, name, f"(..., {', '.join(map(str, last))})")
    if a.ndim < len(last) or a.shape[a.ndim - len(last) :] != last:
        raise InputError(
            f"expected {name} with shape (..., {', '.join(map(str, last))}), got {a.shape}"
        )
    finite = np.isfinite(a).all(axis=tuple(range(a.ndim - len(last), a.ndim)))
    if not finite.all():
        bad = int(np.flatnonzero(~finite.reshape(-1))[0])
        raise InputError(
            f"expected finite {name}, got NaN or infinity{_index_text(bad, finite.shape)}"
        )
    return a


def check_dual_quaternions(x: Any, name: str = "dual quaternions") -> np.ndarray:
    """Return ``x`` as a finite float64 array of shape ``(..., 8)`` with non-zero real parts.

    Parameters
    ----------
    x : array_like, shape (..., 8)
        Dual-quaternion components ``(w, x, y, z, dw, dx, dy, dz)``.
    name : str
        What the values are, for the error message.

    Returns
    -------
    ndarray, shape (..., 8)

    Raises
    ------
    InputError
        As :func:`check_array`, or when a rotation part ``(w, x, y, z)`` is zero (the message
        names its index and norm).
    """
    a = check_array(x, (8,), name)
    n = _real_norm(a)
    _refuse_zero(
        n, f"expected {name} with a non-zero rotation part, got a zero quaternion", show_norm=True
    )
    return a


def _broadcast_batch(*named: tuple[str, tuple[int, ...]]) -> tuple[int, ...]:
    """The broadcast of several batch shapes, or an error naming each input's shape."""
    try:
        return np.broadcast_shapes(*(shape for _, shape in named))
    except ValueError:
        listing = ", ".join(f"{name} {shape}" for name, shape in named)
        raise InputError(f"expected broadcastable batch shapes, got {listing}") from None


def _refuse_zero(norms: np.ndarray, message: str, show_norm: bool = False, then: str = "") -> None:
    """InputError when a norm is below ZERO_NORM: ``message``, the first such index, ``then``.

    With ``show_norm`` the message also gives that norm as ``|q_r|``.
    """
    if (norms < ZERO_NORM).any():
        bad = int(np.flatnonzero(norms.reshape(-1) < ZERO_NORM)[0])
        value = f" (|q_r| = {norms.reshape(-1)[bad]:.3g})" if show_norm else ""
        raise InputError(f"{message}{_index_text(bad, norms.shape)}{value}{then}")


def _translations(translation: Any) -> np.ndarray:
    """``translation`` checked as ``(..., 3)``, or the zero translation for None."""
    return np.zeros(3) if translation is None else check_array(translation, (3,), "translations")


def identity_array(shape: int | Sequence[int]) -> np.ndarray:
    """Identity dual quaternions ``shape + (8,)``; InputError for a bad batch shape."""
    dims = (shape,) if isinstance(shape, int | np.integer) else shape
    try:
        dims = tuple(dims)
    except TypeError:
        dims = (shape,)
    if any(isinstance(d, bool) or not isinstance(d, int | np.integer) or d < 0 for d in dims):
        raise InputError(f"expected a batch shape of non-negative ints, got {shape!r}")
    a = np.zeros((*dims, 8))
    a[..., 0] = 1.0
    return a


def quaternion_array(quaternion: Any, translation: Any) -> np.ndarray:
    """Unit dual quaternions of rotation quaternions ``(w, x, y, z)`` then translations."""
    q = check_array(quaternion, (4,), "quaternions (w, x, y, z)")
    n = np.linalg.norm(q, axis=-1)
    _refuse_zero(n, "expected non-zero quaternions, got a zero quaternion")
    q = q / n[..., None]
    t = _translations(translation)
    _broadcast_batch(("quaternions", q.shape[:-1]), ("translations", t.shape[:-1]))
    return _from_rotation_translation(q, t)


def axis_angle_array(axis: Any, angle: Any, degrees: bool, translation: Any) -> np.ndarray:
    """Unit dual quaternions of rotations about axes through the origin, then translations."""
    ax = check_array(axis, (3,), "rotation axes")
    n = np.linalg.norm(ax, axis=-1)
    _refuse_zero(n, "expected a non-zero rotation axis, got a zero vector")
    ang = check_array(angle, (), "rotation angles")
    t = _translations(translation)
    shape = _broadcast_batch(
        ("rotation axes", n.shape),
        ("rotation angles", ang.shape),
        ("translations", t.shape[:-1]),
    )
    if degrees:
        ang = np.deg2rad(ang)
    half = 0.5 * np.broadcast_to(ang, shape)
    unit = np.broadcast_to(ax / n[..., None], (*shape, 3))
    q = np.concatenate((np.cos(half)[..., None], np.sin(half)[..., None] * unit), axis=-1)
    return _from_rotation_translation(q, t)


def euler_array(seq: str, angles: Any, degrees: bool) -> np.ndarray:
    """Unit dual quaternions of Euler angles in scipy's convention (no translation)."""
    if (
        not isinstance(seq, str)
        or not 1 <= len(seq) <= 3
        or not (seq.islower() or seq.isupper())
        or set(seq.lower()) - set("xyz")
    ):
        raise InputError(
            f"expected an Euler sequence of up to 3 axes from 'xyz' (extrinsic) or 'XYZ' "
            f"(intrinsic), got {seq!r}"
        )
    if len(seq) == 1 and not isinstance(angles, str):
        # As in scipy, one axis takes angles (...) as well as (..., 1).
        shape = np.shape(angles)
        if not shape or shape[-1] != 1:
            angles = np.expand_dims(angles, -1)
    a = check_array(angles, (len(seq),), f"Euler angles for {seq!r}")
    if degrees:
        a = np.deg2rad(a)
    unit = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
    q = np.zeros((*a.shape[:-1], 4))
    q[..., 0] = 1.0
    for i, axis_name in enumerate(seq.lower()):
        half = 0.5 * a[..., i]
        qi = np.concatenate(
            (np.cos(half)[..., None], np.sin(half)[..., None] * np.array(unit[axis_name])),
            axis=-1,
        )
        q = _qmul(qi, q) if seq.islower() else _qmul(q, qi)
    return _from_rotation_translation(q, np.zeros(3))


#: What to do instead of placing a body by a non-rigid matrix (part of every such message).
RIGID_FIX = (
    "a placement must be rigid (rotation and translation only): for a scaled copy use "
    "Body.scaled(s), for a mirror image Body.mirrored(normal), and to scale a section the "
    "profile or the sweep's scale="
)


def rigid_defect(matrices: np.ndarray) -> tuple[int, str] | None:
    """The first matrix of a ``(..., 4, 4)`` stack that is not a rigid motion, and why.

    Parameters
    ----------
    matrices : ndarray of float, shape (..., 4, 4)
        Finite homogeneous matrices.

    Returns
    -------
    (int, str) or None
        The flat index of the first bad matrix and what is wrong with it (the last row, a
        reflection, a scale, or a shear), or None when all are rigid within
        :data:`MATRIX_TOLERANCE`.
    """
    flat = np.asarray(matrices, dtype=float).reshape(-1, 4, 4)
    rot = flat[:, :3, :3]
    gram = np.einsum("kji,kjl->kil", rot, rot)
    err = np.abs(gram - np.eye(3)).max(axis=(-2, -1), initial=0.0)
    det = np.linalg.det(rot) if len(rot) else np.ones(0)
    last = np.abs(flat[:, 3, :] - np.array([0.0, 0.0, 0.0, 1.0])).max(axis=-1, initial=0.0)
    bad = (err > MATRIX_TOLERANCE) | (det < 0.0) | (last > MATRIX_TOLERANCE)
    if not bad.any():
        return None
    i = int(np.flatnonzero(bad)[0])
    diagonal = np.diag(gram[i])
    lengths = np.sqrt(np.clip(diagonal, 0.0, None))
    off = np.abs(gram[i] - np.diag(diagonal)).max()
    if last[i] > MATRIX_TOLERANCE:
        why = "its last row is not (0, 0, 0, 1) (a projection)"
    elif off > MATRIX_TOLERANCE * max(1.0, float(lengths.max()) ** 2):
        why = f"its rotation block shears (not orthonormal: |R^T R - I| = {err[i]:.3g})"
    elif np.abs(diagonal - 1.0).max() > MATRIX_TOLERANCE:  # the same measure as ``err``
        why = "it scales (not orthonormal: axis lengths " + ", ".join(f"{x:.9g}" for x in lengths)
        why += ")"
    else:
        why = "its rotation is a reflection (det < 0)"
    if det[i] < 0.0 and "reflection" not in why:
        why += " and reflects (det < 0)"
    return i, why


def matrix_array(matrix: Any) -> np.ndarray:
    """Unit dual quaternions of rigid homogeneous matrices ``(..., 4, 4)``.

    A matrix that is not rigid within MATRIX_TOLERANCE is an InputError naming its index and
    why (see :func:`rigid_defect`) and pointing at ``Body.scaled`` and ``Body.mirrored``.
    """
    m = check_array(matrix, (4, 4), "homogeneous matrices")
    rot = m[..., :3, :3]
    defect = rigid_defect(m)
    if defect is not None:
        i, why = defect
        raise InputError(
            f"expected rigid homogeneous matrices, got one that is not rigid"
            f"{_index_text(i, rot.shape[:-2])}: {why}; {RIGID_FIX}"
        )
    q = _quaternion_from_rotation_matrix(rot)
    return _from_rotation_translation(q, m[..., :3, 3])


def screw_array(direction: Any, moment: Any, angle: Any, displacement: Any) -> np.ndarray:
    """Unit dual quaternions of screw motions given by Plücker screw parameters."""
    ldir = check_array(direction, (3,), "screw directions")
    m = check_array(moment, (3,), "screw moments")
    th = check_array(angle, (), "screw angles")
    d = check_array(displacement, (), "screw displacements")
    shape = _broadcast_batch(
        ("screw directions", ldir.shape[:-1]),
        ("screw moments", m.shape[:-1]),
        ("screw angles", th.shape),
        ("screw displacements", d.shape),
    )
    n = np.linalg.norm(ldir, axis=-1)
    _refuse_zero(n, "expected a non-zero screw direction, got a zero vector")
    ldir = np.broadcast_to(ldir / n[..., None], (*shape, 3))
    m = np.broadcast_to(m, (*shape, 3))
    m = m - np.einsum("...i,...i->...", m, ldir)[..., None] * ldir
    xi = np.concatenate((th[..., None] * ldir, d[..., None] * ldir + th[..., None] * m), axis=-1)
    return _exp(xi)


def screw_parameters(
    xi: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Plücker parameters ``(direction, moment, angle, displacement)`` of twists ``(..., 6)``."""
    omega, v = xi[..., :3], xi[..., 3:]
    theta = np.linalg.norm(omega, axis=-1)
    vnorm = np.linalg.norm(v, axis=-1)
    rotating = theta > SMALL_ANGLE
    moving = vnorm > SMALL_ANGLE
    zdir = np.broadcast_to(np.array([0.0, 0.0, 1.0]), omega.shape)
    ldir = np.where(
        rotating[..., None],
        omega / np.where(rotating, theta, 1.0)[..., None],
        np.where(moving[..., None], v / np.where(moving, vnorm, 1.0)[..., None], zdir),
    )
    d = np.einsum("...i,...i->...", ldir, v)
    moment = np.where(
        rotating[..., None],
        (v - d[..., None] * ldir) / np.where(rotating, theta, 1.0)[..., None],
        0.0,
    )
    return ldir, moment, theta, d


def scipy_quaternions(rotation: Any) -> np.ndarray:
    """The ``(w, x, y, z)`` quaternions of a scipy ``Rotation``; InputError for anything else."""
    if not callable(getattr(rotation, "as_quat", None)):
        raise InputError(
            f"expected a scipy.spatial.transform.Rotation, got {type(rotation).__name__}"
        )
    xyzw = np.asarray(rotation.as_quat(), dtype=float)
    return xyzw[..., [3, 0, 1, 2]]


def concatenated(arrays: Sequence[np.ndarray]) -> np.ndarray:
    """Checked ``(..., 8)`` arrays joined along the first axis (single ones as batches of one).

    InputError for no arrays or arrays whose trailing batch shapes differ.
    """
    arrays = [np.atleast_2d(a) for a in arrays]
    if not arrays:
        raise InputError("expected at least one dual quaternion to concatenate, got none")
    for i, a in enumerate(arrays[1:], start=1):
        if a.shape[1:] != arrays[0].shape[1:]:
            raise InputError(
                f"expected items to concatenate with one trailing batch shape, got "
                f"{arrays[0].shape[1:-1]} for item 0 and {a.shape[1:-1]} for item {i}"
            )
    return np.concatenate(arrays, axis=0)


def frozen_result(a: Any) -> np.ndarray:
    """``a`` as a read-only contiguous float64 array, checked finite (see _finite_result)."""
    a = _finite_result(np.ascontiguousarray(a, dtype=float))
    if a.flags.writeable:
        a.flags.writeable = False
    return a


def transform_array(x: Any, name: str) -> np.ndarray:
    """Checked ``(..., 8)`` array of ``(..., 8)`` components or rigid ``(..., 4, 4)`` matrices."""
    a = _numbers(x, name, "(..., 8) or (..., 4, 4)")
    if a.ndim >= 2 and a.shape[-2:] == (4, 4):
        return frozen_result(matrix_array(a))
    return check_dual_quaternions(a, name)
