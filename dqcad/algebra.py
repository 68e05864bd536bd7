"""The batch-aware, immutable DualQuaternion value type and its array-level kernels."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from dqcad.errors import InputError

#: Below this norm of the rotation's vector part a screw is treated as a pure translation.
#: With the atan2 formulas the general path stays accurate down to |v_r| ~ 1e-14.
SMALL_ANGLE = 1e-12

#: Rotation angles below this use the series form of the SE(3) Jacobian coefficients.
SERIES_ANGLE = 1e-3

#: A real part with a norm below this cannot be normalised: it is no rigid transform.
ZERO_NORM = 1e-12

#: Largest deviation from a rigid transform accepted by :meth:`DualQuaternion.from_matrix`.
MATRIX_TOLERANCE = 1e-6


# ----------------------------------------------------------------------------------------------
# array kernels: private, trusted input, shapes (..., 4) and (..., 8), broadcasting
# ----------------------------------------------------------------------------------------------


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions ``(..., 4)`` in ``(w, x, y, z)`` order."""
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack(
        (
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ),
        axis=-1,
    )


def _qconj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _dqmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of dual quaternions ``(..., 8)``: (ar + e ad)(br + e bd)."""
    ar, ad = a[..., :4], a[..., 4:]
    br, bd = b[..., :4], b[..., 4:]
    return np.concatenate((_qmul(ar, br), _qmul(ar, bd) + _qmul(ad, br)), axis=-1)


def _dqconj(q: np.ndarray) -> np.ndarray:
    """Quaternion conjugate on both parts; the inverse of a unit dual quaternion."""
    return q * np.array([1.0, -1.0, -1.0, -1.0, 1.0, -1.0, -1.0, -1.0])


def _real_norm(q: np.ndarray) -> np.ndarray:
    return np.sqrt(np.einsum("...i,...i->...", q[..., :4], q[..., :4]))


def _normalize(q: np.ndarray) -> np.ndarray:
    """The only correct normalisation: r = qr/|qr|, d = qd/|qr|, d -= (r.d) r (keeps t)."""
    n = _real_norm(q)[..., None]
    r = q[..., :4] / n
    d = q[..., 4:] / n
    d = d - np.einsum("...i,...i->...", r, d)[..., None] * r
    return np.concatenate((r, d), axis=-1)


def _translation(q: np.ndarray) -> np.ndarray:
    """t = 2 vec(qd qr*) / |qr|^2: correct for raw (LERP) values as well as unit ones."""
    r, d = q[..., :4], q[..., 4:]
    n2 = np.einsum("...i,...i->...", r, r)
    t = 2.0 * _qmul(d, _qconj(r))[..., 1:]
    return t / n2[..., None]


def _from_rotation_translation(r: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Pose x -> R x + t with unit quaternion ``r`` (..., 4) and ``t`` (..., 3)."""
    shape = np.broadcast_shapes(r.shape[:-1], t.shape[:-1])
    r = np.broadcast_to(r, (*shape, 4))
    t = np.broadcast_to(t, (*shape, 3))
    tq = np.concatenate((np.zeros((*shape, 1)), t), axis=-1)
    return np.concatenate((r, 0.5 * _qmul(tq, r)), axis=-1)


def _rotation_matrix(r: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of quaternions ``(..., 4)`` (any non-zero norm)."""
    n2 = np.einsum("...i,...i->...", r, r)
    s = 2.0 / n2
    w, x, y, z = r[..., 0], r[..., 1], r[..., 2], r[..., 3]
    m = np.empty((*r.shape[:-1], 3, 3))
    m[..., 0, 0] = 1.0 - s * (y * y + z * z)
    m[..., 0, 1] = s * (x * y - w * z)
    m[..., 0, 2] = s * (x * z + w * y)
    m[..., 1, 0] = s * (x * y + w * z)
    m[..., 1, 1] = 1.0 - s * (x * x + z * z)
    m[..., 1, 2] = s * (y * z - w * x)
    m[..., 2, 0] = s * (x * z - w * y)
    m[..., 2, 1] = s * (y * z + w * x)
    m[..., 2, 2] = 1.0 - s * (x * x + y * y)
    return m


def _quaternion_from_rotation_matrix(m: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(..., 4)``, ``w >= 0``, of rotation matrices ``(..., 3, 3)``.

    Shepperd's method: of four formulas for ``4 q_k q`` (one per component) use the one whose
    ``q_k`` is largest, so that the division is never by a small number.
    """
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    a, b, c = m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]
    d, e, f = m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1]
    candidates = np.stack(
        (
            np.stack((1.0 + m00 + m11 + m22, a, b, c), axis=-1),
            np.stack((a, 1.0 + m00 - m11 - m22, d, e), axis=-1),
            np.stack((b, d, 1.0 - m00 + m11 - m22, f), axis=-1),
            np.stack((c, e, f, 1.0 - m00 - m11 + m22), axis=-1),
        ),
        axis=-2,
    )  # row k is 4 q_k q; its diagonal entry is 4 q_k^2
    k = np.argmax(np.diagonal(candidates, axis1=-2, axis2=-1), axis=-1)
    q = np.take_along_axis(candidates, k[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0.0, -q, q)


def _log(q: np.ndarray) -> np.ndarray:
    """Twist ``(..., 6)`` = (omega, v) of unit dual quaternions, taking the shortest screw.

    ``omega = theta * axis`` and ``v`` is the velocity of the origin, so that ``exp(s * log(q))``
    is the screw motion ``q**s``.  Sign-invariant: q and -q give the same twist.
    """
    r, d = q[..., :4], q[..., 4:]
    sign = np.where(r[..., :1] < 0.0, -1.0, 1.0)
    r = r * sign
    d = d * sign
    w = r[..., 0]
    vec = r[..., 1:]
    s = np.sqrt(np.einsum("...i,...i->...", vec, vec))
    half = np.arctan2(s, w)  # theta / 2, in [0, pi/2]
    small = s < SMALL_ANGLE
    safe_s = np.where(small, 1.0, s)
    # 2*atan2(s, w)/s is smooth through s = 0 where it tends to 2/w.
    f = np.where(small, 2.0 / w, 2.0 * half / safe_s)
    omega = vec * f[..., None]
    t = 2.0 * _qmul(d, _qconj(r))[..., 1:]
    theta = 2.0 * half
    # v = J^-1(omega) t with J^-1 = I - [w]x/2 + c [w]x^2, c = 1/theta^2 - cot(theta/2)/(2 theta).
    series = theta < SERIES_ANGLE
    safe_theta = np.where(series, 1.0, theta)
    c = np.where(
        series,
        1.0 / 12.0 + theta * theta / 720.0,
        1.0 / safe_theta**2 - w / (2.0 * safe_theta * np.where(series, 1.0, s)),
    )
    wxt = np.cross(omega, t)
    v = t - 0.5 * wxt + c[..., None] * np.cross(omega, wxt)
    return np.concatenate((omega, v), axis=-1)


def _exp(xi: np.ndarray) -> np.ndarray:
    """Unit dual quaternions of twists ``(..., 6)`` = (omega, v); inverse of :func:`_log`."""
    omega, v = xi[..., :3], xi[..., 3:]
    theta = np.sqrt(np.einsum("...i,...i->...", omega, omega))
    series = theta < SERIES_ANGLE
    safe = np.where(series, 1.0, theta)
    half = 0.5 * theta
    sinc_half = np.where(series, 0.5 - theta * theta / 48.0, np.sin(half) / safe)
    r = np.concatenate((np.cos(half)[..., None], omega * sinc_half[..., None]), axis=-1)
    t2 = theta * theta
    a = np.where(series, 0.5 - t2 / 24.0, (1.0 - np.cos(theta)) / safe**2)
    b = np.where(series, 1.0 / 6.0 - t2 / 120.0, (theta - np.sin(theta)) / safe**3)
    wxv = np.cross(omega, v)
    t = v + a[..., None] * wxv + b[..., None] * np.cross(omega, wxv)
    return _from_rotation_translation(r, t)


def _align_signs(q: np.ndarray, axis: int = 0) -> np.ndarray:
    """Flip elements along ``axis`` so that consecutive real parts have non-negative dots."""
    q = np.moveaxis(np.array(q, dtype=float), axis, 0)
    dots = np.einsum("i...j,i...j->i...", q[1:, ..., :4], q[:-1, ..., :4])
    flips = np.cumprod(np.where(dots < 0.0, -1.0, 1.0), axis=0)
    q[1:] *= flips[..., None]
    return np.moveaxis(q, 0, axis)


# ----------------------------------------------------------------------------------------------
# validation at the public boundary
# ----------------------------------------------------------------------------------------------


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
    lengths = np.sqrt(np.clip(np.diag(gram[i]), 0.0, None))
    off = np.abs(gram[i] - np.diag(np.diag(gram[i]))).max()
    if last[i] > MATRIX_TOLERANCE:
        why = "its last row is not (0, 0, 0, 1) (a projection)"
    elif off > MATRIX_TOLERANCE * max(1.0, float(lengths.max()) ** 2):
        why = f"its rotation block shears (not orthonormal: |R^T R - I| = {err[i]:.3g})"
    elif np.abs(lengths - 1.0).max() > MATRIX_TOLERANCE:
        why = "it scales (not orthonormal: axis lengths " + ", ".join(f"{x:.6g}" for x in lengths)
        why += ")"
    else:
        why = "its rotation is a reflection (det < 0)"
    if det[i] < 0.0 and "reflection" not in why:
        why += " and reflects (det < 0)"
    return i, why


def _index_text(flat_index: int, shape: tuple[int, ...]) -> str:
    if not shape:
        return ""
    idx = np.unravel_index(flat_index, shape)
    return " at index " + (str(int(idx[0])) if len(idx) == 1 else str(tuple(int(i) for i in idx)))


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
    if isinstance(x, DualQuaternion):
        x = x._data
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"expected {name} as numbers with shape (..., "
            f"{', '.join(map(str, last))}), got {type(x).__name__}: {exc}"
        ) from None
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
    if (n < ZERO_NORM).any():
        bad = int(np.flatnonzero(n.reshape(-1) < ZERO_NORM)[0])
        raise InputError(
            f"expected {name} with a non-zero rotation part, got a zero quaternion"
            f"{_index_text(bad, n.shape)} (|q_r| = {n.reshape(-1)[bad]:.3g})"
        )
    return a


def as_dual_quaternion_array(x: Any, name: str = "dual quaternions") -> np.ndarray:
    """Array ``(..., 8)`` of a DualQuaternion, ``(..., 8)`` array or ``(..., 4, 4)`` matrices.

    Parameters
    ----------
    x : DualQuaternion, array_like (..., 8) or array_like (..., 4, 4)
        Transforms in any of dqcad's three forms; matrices must be rigid.
    name : str
        What the values are, for the error message.

    Returns
    -------
    ndarray, shape (..., 8)
        Not normalised (a DualQuaternion's stored values are returned as they are).

    Raises
    ------
    InputError
        Non-numeric input, a wrong shape, NaN/inf, a zero rotation part or a non-rigid matrix.
    """
    if isinstance(x, DualQuaternion):
        return x._data
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"expected {name} as numbers with shape (..., 8) or (..., 4, 4), "
            f"got {type(x).__name__}: {exc}"
        ) from None
    if a.ndim >= 2 and a.shape[-2:] == (4, 4):
        return DualQuaternion.from_matrix(a)._data
    return check_dual_quaternions(a, name)


def _broadcast_batch(*named: tuple[str, tuple[int, ...]]) -> tuple[int, ...]:
    """The broadcast of several batch shapes, or an error naming each input's shape."""
    try:
        return np.broadcast_shapes(*(shape for _, shape in named))
    except ValueError:
        listing = ", ".join(f"{name} {shape}" for name, shape in named)
        raise InputError(f"expected broadcastable batch shapes, got {listing}") from None


# ----------------------------------------------------------------------------------------------
# the value type
# ----------------------------------------------------------------------------------------------


class DualQuaternion:
    """One or many rigid transforms as dual quaternions, immutable, batch-aware.

    Parameters
    ----------
    data : array_like, shape (..., 8)
        Components ``(w, x, y, z, dw, dx, dy, dz)``, real part first, Hamilton product.  The pose
        ``x -> R x + t`` is ``q_r + eps q_d`` with ``q_d = 1/2 (0, t) q_r``.  Values are stored as
        given (a LERP blend is not unit); every geometric accessor normalises.  Non-finite
        values and a zero real part are errors naming the first offending index.

    Notes
    -----
    ``a * b`` composes like matrices: apply ``b`` first, then ``a``; batch shapes broadcast.
    ``np.asarray(dq)`` returns the ``(..., 8)`` array (read-only).  Indexing, ``len`` and
    iteration act on the leading batch axes.  ``q`` and ``-q`` are the same transform.

    Three conjugates are kept apart: :meth:`quaternion_conjugate` ``(w,-x,-y,-z, dw,-dx,-dy,-dz)``
    (the inverse of a unit value), :meth:`dual_conjugate` ``q_r - eps q_d`` and
    :meth:`combined_conjugate` ``(w,-x,-y,-z, -dw,dx,dy,dz)``, which transforms points:
    ``q (1 + eps p) q_combined`` has dual vector part ``R p + t``.

    References
    ----------
    B. Kenwright, "Dual-Quaternion Surfaces and Curves"; L. Kavan et al., "Geometric Skinning
    with Approximate Dual Quaternion Blending", ACM TOG 2008.
    """

    __slots__ = ("_data",)
    # Opt out of numpy's operators: ``ndarray * dq`` raises instead of silently multiplying
    # component-wise (``np.asarray(dq)`` still gives the array).
    __array_ufunc__ = None

    def __init__(self, data: Any) -> None:
        a = check_dual_quaternions(data)
        a = np.array(a, dtype=float, copy=True)
        a.flags.writeable = False
        self._data = a

    @classmethod
    def _trusted(cls, a: np.ndarray) -> DualQuaternion:
        obj = cls.__new__(cls)
        a = _finite_result(np.ascontiguousarray(a, dtype=float))
        if a.flags.writeable:
            a.flags.writeable = False
        obj._data = a
        return obj

    # ---- constructors ------------------------------------------------------------------------

    @classmethod
    def identity(cls, shape: int | Sequence[int] = ()) -> DualQuaternion:
        """Identity transforms with batch ``shape``.

        Parameters
        ----------
        shape : int or sequence of int
            The batch shape (non-negative ints); ``()`` for one transform.

        Returns
        -------
        DualQuaternion, shape ``shape``

        Raises
        ------
        InputError
            For a negative, non-integer or boolean dimension.

        Examples
        --------
        >>> from dqcad import DualQuaternion
        >>> DualQuaternion.identity(3).as_matrix().shape
        (3, 4, 4)
        """
        dims = (shape,) if isinstance(shape, int | np.integer) else shape
        try:
            dims = tuple(dims)
        except TypeError:
            dims = (shape,)
        if any(isinstance(d, bool) or not isinstance(d, int | np.integer) or d < 0 for d in dims):
            raise InputError(f"expected a batch shape of non-negative ints, got {shape!r}")
        a = np.zeros((*dims, 8))
        a[..., 0] = 1.0
        return cls._trusted(a)

    @classmethod
    def from_translation(cls, translation: Any) -> DualQuaternion:
        """Pure translations ``x -> x + t``.

        Parameters
        ----------
        translation : array_like, shape (..., 3)
            The translations ``t`` (mm in dqcad's models).

        Returns
        -------
        DualQuaternion, shape (...)

        Raises
        ------
        InputError
            For a trailing dimension other than 3 or non-finite values.

        Examples
        --------
        >>> from dqcad import DualQuaternion
        >>> DualQuaternion.from_translation([1, 2, 3]).transform_points([0, 0, 0]).tolist()
        [1.0, 2.0, 3.0]
        """
        t = check_array(translation, (3,), "translations")
        r = np.zeros((*t.shape[:-1], 4))
        r[..., 0] = 1.0
        return cls._trusted(_from_rotation_translation(r, t))

    @classmethod
    def from_quaternion(cls, quaternion: Any, translation: Any = None) -> DualQuaternion:
        """Rotations ``quaternion`` ``(..., 4)`` in ``(w, x, y, z)`` order, then ``translation``.

        Parameters
        ----------
        quaternion : array_like, shape (..., 4)
            Rotation quaternions, scalar first; normalised here.
        translation : array_like, shape (..., 3), optional
            Applied after the rotation; broadcasts against the quaternions. Default: none.

        Returns
        -------
        DualQuaternion, the broadcast batch shape; unit.

        Raises
        ------
        InputError
            A zero quaternion (the message names its index), wrong shapes, non-finite values or
            batch shapes that do not broadcast.
        """
        q = check_array(quaternion, (4,), "quaternions (w, x, y, z)")
        n = np.linalg.norm(q, axis=-1)
        if (n < ZERO_NORM).any():
            bad = int(np.flatnonzero(n.reshape(-1) < ZERO_NORM)[0])
            raise InputError(
                f"expected non-zero quaternions, got a zero quaternion{_index_text(bad, n.shape)}"
            )
        q = q / n[..., None]
        t = np.zeros(3) if translation is None else check_array(translation, (3,), "translations")
        _broadcast_batch(("quaternions", q.shape[:-1]), ("translations", t.shape[:-1]))
        return cls._trusted(_from_rotation_translation(q, t))

    @classmethod
    def from_axis_angle(
        cls, axis: Any, angle: Any, degrees: bool = False, translation: Any = None
    ) -> DualQuaternion:
        """Rotations by ``angle`` about ``axis`` through the origin, then ``translation``.

        Parameters
        ----------
        axis : array_like, shape (..., 3)
            Rotation axes of any non-zero length.
        angle : float or array_like, shape (...)
            Right-handed angles, in radians unless ``degrees``.
        degrees : bool
            Read ``angle`` in degrees.
        translation : array_like, shape (..., 3), optional
            Applied after the rotation.

        Returns
        -------
        DualQuaternion, the broadcast batch shape of the three inputs; unit.

        Raises
        ------
        InputError
            A zero axis (the message names its index), wrong shapes, non-finite values or batch
            shapes that do not broadcast.

        Examples
        --------
        >>> from dqcad import DualQuaternion
        >>> q = DualQuaternion.from_axis_angle([0, 0, 1], 90, degrees=True)
        >>> q.transform_points([1, 0, 0]).round(12).tolist()
        [0.0, 1.0, 0.0]
        """
        ax = check_array(axis, (3,), "rotation axes")
        n = np.linalg.norm(ax, axis=-1)
        if (n < ZERO_NORM).any():
            bad = int(np.flatnonzero(n.reshape(-1) < ZERO_NORM)[0])
            raise InputError(
                f"expected a non-zero rotation axis, got a zero vector{_index_text(bad, n.shape)}"
            )
        ang = check_array(angle, (), "rotation angles")
        t = np.zeros(3) if translation is None else check_array(translation, (3,), "translations")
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
        return cls._trusted(_from_rotation_translation(q, t))

    @classmethod
    def from_euler(cls, seq: str, angles: Any, degrees: bool = False) -> DualQuaternion:
        """Rotations from Euler angles in scipy's convention (no translation).

        Parameters
        ----------
        seq : str
            One to three axes from ``xyz``: lower case extrinsic (about the fixed axes, the first
            letter applied first), upper case intrinsic (about the moving axes), like
            ``scipy.spatial.transform.Rotation.from_euler``.
        angles : array_like, shape (..., len(seq))
            Radians unless ``degrees``; a one-axis ``seq`` also takes a float or ``(...)``.
        degrees : bool

        Returns
        -------
        DualQuaternion, shape (...)
        """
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
        return cls._trusted(_from_rotation_translation(q, np.zeros(3)))

    @classmethod
    def from_matrix(cls, matrix: Any) -> DualQuaternion:
        """Rigid transforms from homogeneous matrices ``(..., 4, 4)``; result shape ``(...)``.

        Parameters
        ----------
        matrix : array_like, shape (..., 4, 4)
            Homogeneous matrices ``[[R, t], [0, 1]]``; rigid within ``MATRIX_TOLERANCE``
            (orthonormal rotation with determinant +1, last row ``0 0 0 1``). The rotation is
            re-orthonormalised.

        Returns
        -------
        DualQuaternion, shape (...)
            Unit dual quaternions of the same transforms.

        Raises
        ------
        InputError
            For a matrix that is not rigid: the message names the first bad index and why (last
            row, reflection, or not orthonormal).

        Examples
        --------
        >>> import numpy as np
        >>> from dqcad import DualQuaternion
        >>> m = np.eye(4)
        >>> m[:3, 3] = (1, 2, 3)
        >>> DualQuaternion.from_matrix(m).translation.tolist()
        [1.0, 2.0, 3.0]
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
        return cls._trusted(_from_rotation_translation(q, m[..., :3, 3]))

    @classmethod
    def from_scipy(cls, rotation: Any, translation: Any = None) -> DualQuaternion:
        """From a scipy ``Rotation`` (one or many) and ``translation`` ``(..., 3)``.

        Parameters
        ----------
        rotation : scipy.spatial.transform.Rotation
            One rotation or a stack of them (batch shape ``(...)``).
        translation : array_like, shape (..., 3), optional
            Applied after the rotation.

        Returns
        -------
        DualQuaternion, the broadcast batch shape; unit.

        Raises
        ------
        InputError
            When ``rotation`` has no ``as_quat`` method (is not a scipy Rotation).
        """
        if not callable(getattr(rotation, "as_quat", None)):
            raise InputError(
                f"expected a scipy.spatial.transform.Rotation, got {type(rotation).__name__}"
            )
        xyzw = np.asarray(rotation.as_quat(), dtype=float)
        return cls.from_quaternion(xyzw[..., [3, 0, 1, 2]], translation)

    @classmethod
    def from_screw(
        cls, direction: Any, moment: Any, angle: Any, displacement: Any
    ) -> DualQuaternion:
        """Screw motions from Plücker screw parameters (the inverse of :meth:`as_screw`).

        The motion rotates by ``angle`` about the line ``L`` and slides by ``displacement``
        along it; the two commute.  ``L`` is given in Plücker coordinates: its ``direction`` and
        its ``moment = p x direction`` for any point ``p`` on it (``p = direction x moment`` is
        the point of ``L`` nearest the origin, for a unit direction).

        Parameters
        ----------
        direction : array_like, shape (..., 3)
            Non-zero; normalised here (the moment is taken relative to the unit direction).
        moment : array_like, shape (..., 3)
            Its component along ``direction`` is dropped (the Plücker condition).
        angle : float or array_like, shape (...)
            Radians, right-handed about ``direction``.
        displacement : float or array_like, shape (...)
            Length along ``direction``.

        Returns
        -------
        DualQuaternion, the broadcast batch shape; unit.

        Examples
        --------
        A quarter turn about the vertical line through (1, 0, 0), rising 2:

        >>> import numpy as np
        >>> from dqcad import DualQuaternion
        >>> dq = DualQuaternion.from_screw([0, 0, 1], np.cross([1, 0, 0], [0, 0, 1]), np.pi / 2, 2)
        >>> np.round(dq.transform_points([1.0, 0.0, 0.0]), 12) + 0.0
        array([1., 0., 2.])
        """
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
        if (n < ZERO_NORM).any():
            bad = int(np.flatnonzero(n.reshape(-1) < ZERO_NORM)[0])
            raise InputError(
                f"expected a non-zero screw direction, got a zero vector{_index_text(bad, n.shape)}"
            )
        ldir = np.broadcast_to(ldir / n[..., None], (*shape, 3))
        m = np.broadcast_to(m, (*shape, 3))
        m = m - np.einsum("...i,...i->...", m, ldir)[..., None] * ldir
        xi = np.concatenate(
            (th[..., None] * ldir, d[..., None] * ldir + th[..., None] * m), axis=-1
        )
        return cls._trusted(_exp(xi))

    @classmethod
    def exp(cls, twist: Any) -> DualQuaternion:
        """Unit dual quaternions of twists ``(..., 6)`` = ``(omega, v)``; inverse of :meth:`log`.

        ``exp(s * (omega, v))`` is the screw motion that, over unit time, turns with angular
        velocity ``omega`` (angle ``|omega|`` about the axis ``omega / |omega|``) while the point
        at the origin starts with velocity ``v`` (the spatial twist, as in pytransform3d's
        exponential coordinates).

        Parameters
        ----------
        twist : array_like, shape (..., 6)
            ``omega`` in radians (first three), ``v`` in length units (last three).

        Returns
        -------
        DualQuaternion, shape (...); unit.

        Raises
        ------
        InputError
            For a trailing dimension other than 6 or non-finite values.

        Examples
        --------
        >>> import numpy as np
        >>> from dqcad import DualQuaternion
        >>> q = DualQuaternion.exp([0, 0, np.pi / 2, 0, 0, 0])
        >>> q.transform_points([1, 0, 0]).round(12).tolist()
        [0.0, 1.0, 0.0]
        """
        return cls._trusted(_exp(check_array(twist, (6,), "twists (omega, v)")))

    @classmethod
    def concatenate(cls, items: Sequence[Any]) -> DualQuaternion:
        """Join batches along the first axis; single transforms count as batches of one.

        Parameters
        ----------
        items : sequence of DualQuaternion, (..., 8) or (..., 4, 4) array_like
            Every item needs the same trailing batch shape: ``(k_i, *B)`` items join into
            ``(sum k_i, *B)``.

        Returns
        -------
        DualQuaternion, shape (sum k_i, *B)

        Raises
        ------
        InputError
            For no items, an item that is not a transform, or items whose trailing batch shapes
            differ.

        Examples
        --------
        >>> from dqcad import DualQuaternion
        >>> pair, one = DualQuaternion.identity(2), DualQuaternion.identity()
        >>> DualQuaternion.concatenate([pair, one]).shape
        (3,)
        """
        arrays = [
            np.atleast_2d(as_dual_quaternion_array(x, f"item {i} to concatenate"))
            for i, x in enumerate(items)
        ]
        if not arrays:
            raise InputError("expected at least one dual quaternion to concatenate, got none")
        for i, a in enumerate(arrays[1:], start=1):
            if a.shape[1:] != arrays[0].shape[1:]:
                raise InputError(
                    f"expected items to concatenate with one trailing batch shape, got "
                    f"{arrays[0].shape[1:-1]} for item 0 and {a.shape[1:-1]} for item {i}"
                )
        return cls._trusted(np.concatenate(arrays, axis=0))

    # ---- array protocol, indexing -----------------------------------------------------------

    @property
    def shape(self) -> tuple[int, ...]:
        """The batch shape (the array's shape without the trailing 8)."""
        return self._data.shape[:-1]

    @property
    def ndim(self) -> int:
        """The number of batch axes."""
        return self._data.ndim - 1

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        if copy:
            return np.array(self._data, dtype=dtype)
        if dtype is None or np.dtype(dtype) == self._data.dtype:
            return self._data
        if copy is False:
            raise ValueError(f"cannot give the float64 data as {dtype} without a copy")
        return self._data.astype(dtype)

    def __len__(self) -> int:
        if not self.shape:
            raise TypeError("a single DualQuaternion has no len()")
        return self.shape[0]

    def __getitem__(self, index: Any) -> DualQuaternion:
        if not self.shape:
            raise TypeError("a single DualQuaternion cannot be indexed")
        if not isinstance(index, tuple):
            index = (index,)
        return DualQuaternion._trusted(self._data[(*index, slice(None))])

    def __iter__(self) -> Iterator[DualQuaternion]:
        if not self.shape:
            raise TypeError("a single DualQuaternion is not iterable")
        return (self[i] for i in range(self.shape[0]))

    def reshape(self, *shape: int) -> DualQuaternion:
        """The same transforms with another batch shape (``-1`` allowed once, as in numpy).

        Parameters
        ----------
        *shape : int or one tuple of int
            The new batch shape, holding as many transforms as this batch.

        Returns
        -------
        DualQuaternion, shape ``shape``

        Raises
        ------
        InputError
            When the shape holds another number of transforms.
        """
        if len(shape) == 1 and not isinstance(shape[0], int):
            shape = tuple(shape[0])
        try:
            return DualQuaternion._trusted(self._data.reshape(*shape, 8))
        except (TypeError, ValueError):
            raise InputError(
                f"expected a batch shape holding {int(np.prod(self.shape))} transforms, got {shape}"
            ) from None

    def __repr__(self) -> str:
        body = np.array2string(self._data, precision=6, suppress_small=True)
        return f"DualQuaternion({body})"

    __hash__ = None  # type: ignore[assignment]

    # ---- algebra -----------------------------------------------------------------------------

    def __mul__(self, other: Any) -> DualQuaternion:
        """Composition ``self * other``: apply ``other`` first, then ``self``; batches broadcast."""
        if not isinstance(other, DualQuaternion):
            # Refuse here: returning NotImplemented would let numpy multiply element-wise.
            raise TypeError(
                f"expected a DualQuaternion to compose with, got {type(other).__name__}; "
                "wrap arrays as DualQuaternion(array) first"
            )
        _broadcast_batch(("left factor", self.shape), ("right factor", other.shape))
        return DualQuaternion._trusted(_dqmul(self._data, other._data))

    def inv(self) -> DualQuaternion:
        """Inverse transforms, unit, shape unchanged (exact for raw non-unit values too).

        Returns
        -------
        DualQuaternion, same shape
            ``q.inv() * q`` is the identity.

        Examples
        --------
        >>> import numpy as np
        >>> import dqcad
        >>> f = dqcad.frame((1, 2, 3), rotate=(10, 20, 30))
        >>> np.allclose((f.inv() * f).as_matrix(), np.eye(4))
        True
        """
        q = _normalize(self._data)
        return DualQuaternion._trusted(_dqconj(q))

    def quaternion_conjugate(self) -> DualQuaternion:
        """Quaternion conjugate of both parts ``(w,-x,-y,-z, dw,-dx,-dy,-dz)``; inverse if unit.

        Returns
        -------
        DualQuaternion, same shape
        """
        return DualQuaternion._trusted(_dqconj(self._data))

    def dual_conjugate(self) -> DualQuaternion:
        """Dual-number conjugate ``q_r - eps q_d``: ``(w,x,y,z, -dw,-dx,-dy,-dz)``.

        Returns
        -------
        DualQuaternion, same shape
        """
        return DualQuaternion._trusted(self._data * np.array([1.0] * 4 + [-1.0] * 4))

    def combined_conjugate(self) -> DualQuaternion:
        """Both conjugates ``(w,-x,-y,-z, -dw,dx,dy,dz)``; the sandwich ``q p q̄*`` moves points.

        Returns
        -------
        DualQuaternion, same shape
        """
        return DualQuaternion._trusted(
            self._data * np.array([1.0, -1.0, -1.0, -1.0, -1.0, 1.0, 1.0, 1.0])
        )

    def normalized(self) -> DualQuaternion:
        """Unit dual quaternions of the same transforms: ``r = q_r / |q_r|``, d orthogonalised.

        ``d = q_d / |q_r|`` with its component along ``r`` removed: this keeps the translation
        ``2 d r*`` (dividing by ``|q_r|`` alone would change it).

        Returns
        -------
        DualQuaternion, same shape; unit.

        Raises
        ------
        InputError
            When a rotation part vanishes (a LERP blend of opposite frames can do this).
        """
        self._checked_rotation_part()
        return DualQuaternion._trusted(_normalize(self._data))

    def norm_defects(self) -> tuple[np.ndarray, np.ndarray]:
        """How far each value is from a unit dual quaternion.

        Returns
        -------
        norm_defect : ndarray, shape (...)
            ``abs(|q_r| - 1)``.
        orthogonality_defect : ndarray, shape (...)
            ``abs(dot(q_r, q_d))``; both are 0 for a unit dual quaternion.
        """
        n = _real_norm(self._data)
        dot = np.einsum("...i,...i->...", self._data[..., :4], self._data[..., 4:])
        return np.abs(n - 1.0), np.abs(dot)

    def log(self) -> np.ndarray:
        """Twists ``(..., 6)`` = ``(omega, v)`` of the shortest screw to each transform.

        ``omega = angle * axis`` with the angle in ``[0, pi]``; ``v`` is the velocity of the
        point at the origin under the unit-time screw motion (pytransform3d's exponential
        coordinates), so ``DualQuaternion.exp(s * dq.log())`` equals ``dq.pow(s)``.
        Sign-invariant: ``q`` and ``-q`` give the same twist. At exactly 180 degrees either
        sense of the axis is shortest; one is returned.

        Returns
        -------
        ndarray, shape (..., 6)
            ``omega`` in radians, ``v`` in length units.

        Raises
        ------
        InputError
            When a rotation part vanishes.
        """
        self._checked_rotation_part()
        return _finite_result(_log(_normalize(self._data)), "log")

    def pow(self, exponent: Any) -> DualQuaternion:
        """Screw-motion powers ``q**s`` along the shortest screw.

        Parameters
        ----------
        exponent : float or array_like, shape (...)
            Broadcasts against the batch; ``q**0`` is the identity, ``q**1`` is ``q``, and
            ``q**s`` for ``s`` in ``[0, 1]`` moves along one screw at constant speed.

        Returns
        -------
        DualQuaternion, the broadcast batch shape; unit.

        Raises
        ------
        InputError
            For non-finite exponents, shapes that do not broadcast, or a vanishing rotation part.

        Examples
        --------
        >>> import dqcad
        >>> half = dqcad.screw(90, 4).pow(0.5)
        >>> half.transform_points([1, 0, 0]).round(6).tolist()
        [0.707107, 0.707107, 2.0]
        """
        s = check_array(exponent, (), "exponents")
        _broadcast_batch(("dual quaternions", self.shape), ("exponents", s.shape))
        self._checked_rotation_part()
        return DualQuaternion._trusted(_exp(s[..., None] * _log(_normalize(self._data))))

    def __pow__(self, exponent: Any) -> DualQuaternion:
        return self.pow(exponent)

    def allclose(self, other: Any, atol: float = 1e-9) -> bool:
        """True when every transform equals ``other``'s up to the sign of the dual quaternion.

        Parameters
        ----------
        other : DualQuaternion, (..., 8) or (..., 4, 4) array_like
            Broadcasts against this batch.
        atol : float
            Largest difference allowed in any normalised component.

        Returns
        -------
        bool
        """
        a = _normalize(self._data)
        b = _normalize(as_dual_quaternion_array(other))
        a, b = np.broadcast_arrays(a, b)
        same = np.abs(a - b).max(axis=-1) <= atol
        flipped = np.abs(a + b).max(axis=-1) <= atol
        return bool(np.all(same | flipped))

    # ---- geometric accessors (normalising) ---------------------------------------------------

    def _checked_rotation_part(self) -> np.ndarray:
        n = _real_norm(self._data)
        if (n < ZERO_NORM).any():
            bad = int(np.flatnonzero(n.reshape(-1) < ZERO_NORM)[0])
            raise InputError(
                "cannot read a rigid transform from a dual quaternion whose rotation part "
                f"vanishes{_index_text(bad, n.shape)} (|q_r| = {n.reshape(-1)[bad]:.3g}); "
                "a LERP blend of opposite control frames does this"
            )
        return n

    @property
    def rotation(self) -> np.ndarray:
        """Unit quaternions ``(..., 4)`` in ``(w, x, y, z)`` order, ``w >= 0``."""
        n = self._checked_rotation_part()
        r = self._data[..., :4] / n[..., None]
        return np.where(r[..., :1] < 0.0, -r, r)

    @property
    def translation(self) -> np.ndarray:
        """Translations ``(..., 3)``: ``t = 2 vec(q_d q_r*) / |q_r|^2`` (raw values too)."""
        self._checked_rotation_part()
        return _finite_result(_translation(self._data), "translation")

    def as_rotation_matrix(self) -> np.ndarray:
        """Rotation matrices ``(..., 3, 3)``, proper orthogonal (raw values normalised).

        Returns
        -------
        ndarray, shape (..., 3, 3)

        Raises
        ------
        InputError
            When a rotation part vanishes.
        """
        self._checked_rotation_part()
        return _rotation_matrix(self._data[..., :4])

    def as_matrix(self) -> np.ndarray:
        """Homogeneous matrices ``(..., 4, 4)`` (normalising raw LERP values).

        Returns
        -------
        ndarray, shape (..., 4, 4)
            ``[[R, t], [0, 1]]`` with ``t`` in the model's length unit.

        Raises
        ------
        InputError
            When a rotation part vanishes.

        Examples
        --------
        >>> import dqcad
        >>> dqcad.frame((1, 2, 3)).as_matrix()[:3, 3].tolist()
        [1.0, 2.0, 3.0]
        """
        self._checked_rotation_part()
        m = np.zeros((*self.shape, 4, 4))
        m[..., :3, :3] = _rotation_matrix(self._data[..., :4])
        m[..., :3, 3] = _translation(self._data)
        m[..., 3, 3] = 1.0
        return m

    def as_scipy(self) -> tuple[Any, np.ndarray]:
        """The rotations as a scipy ``Rotation`` and the translations; needs scipy.

        Returns
        -------
        rotation : scipy.spatial.transform.Rotation
            Batch shape ``(...)``.
        translation : ndarray, shape (..., 3)
        """
        from scipy.spatial.transform import Rotation

        r = self.rotation
        return Rotation.from_quat(r[..., [1, 2, 3, 0]]), self.translation

    def as_screw(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Plücker screw parameters of the shortest screw; the inverse of :meth:`from_screw`.

        Returns
        -------
        direction : ndarray, shape (..., 3)
            Unit direction of the screw axis.
        moment : ndarray, shape (..., 3)
            ``p x direction`` for any point ``p`` on the axis.
        angle : ndarray, shape (...)
            Rotation about the axis in ``[0, pi]`` (radians).
        displacement : ndarray, shape (...)
            Slide along ``direction``; ``displacement / angle`` is the pitch.

        Notes
        -----
        A pure translation has angle 0, the unit direction of the translation, zero moment
        and the translation's length as displacement (its axis is any parallel line).  The
        identity has direction ``(0, 0, 1)``, zero moment and zero displacement.  At exactly 180
        degrees the direction may come out either way (with the displacement's sign to match).
        """
        xi = self.log()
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

    def transform_points(self, points: Any) -> np.ndarray:
        """``R p + t`` for points ``(..., 3)``, broadcasting against the batch.

        Parameters
        ----------
        points : array_like, shape (..., 3)

        Returns
        -------
        ndarray, shape: the broadcast batch shape + (3,)

        Raises
        ------
        InputError
            Wrong shapes, non-finite points, or a vanishing rotation part.

        Examples
        --------
        >>> import dqcad
        >>> f = dqcad.frame((10, 0, 0), rotate=(0, 0, 90))
        >>> f.transform_points([1, 0, 0]).round(12).tolist()
        [10.0, 1.0, 0.0]
        """
        p = check_array(points, (3,), "points")
        _broadcast_batch(("transforms", self.shape), ("points", p.shape[:-1]))
        self._checked_rotation_part()
        r = _rotation_matrix(self._data[..., :4])
        moved = np.einsum("...ij,...j->...i", r, p) + _translation(self._data)
        return _finite_result(moved, "transformed points")

    def transform_vectors(self, vectors: Any) -> np.ndarray:
        """``R v`` for directions or normals ``(..., 3)`` (no translation).

        Parameters
        ----------
        vectors : array_like, shape (..., 3)

        Returns
        -------
        ndarray, shape: the broadcast batch shape + (3,)

        Raises
        ------
        InputError
            Wrong shapes, non-finite vectors, or a vanishing rotation part.

        Examples
        --------
        >>> import dqcad
        >>> f = dqcad.frame((10, 0, 0), rotate=(0, 0, 90))
        >>> f.transform_vectors([1, 0, 0]).round(12).tolist()
        [0.0, 1.0, 0.0]
        """
        v = check_array(vectors, (3,), "vectors")
        _broadcast_batch(("transforms", self.shape), ("vectors", v.shape[:-1]))
        self._checked_rotation_part()
        return np.einsum("...ij,...j->...i", _rotation_matrix(self._data[..., :4]), v)
