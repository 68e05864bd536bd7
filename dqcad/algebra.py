"""The batch-aware, immutable DualQuaternion value type and its array-level kernels."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from dqcad.errors import InputError

#: Below this norm of the rotation's vector part a screw is treated as a pure translation.
#: With the atan2 formulas the general path stays accurate down to |v_r| ~ 1e-14 (MATH.md).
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
    """Unit quaternions ``(..., 4)`` from rotation matrices (Shepperd's branch selection)."""
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    tr = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    diag = np.stack((tr, m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]), axis=-1)
    branch = np.argmax(diag, axis=-1)
    q = np.empty((m.shape[0], 4))
    # Each branch divides by the largest component, which is never small.
    b = branch == 0
    s = np.sqrt(1.0 + tr[b]) * 2.0
    q[b] = np.stack(
        (0.25 * s, (m[b, 2, 1] - m[b, 1, 2]) / s, (m[b, 0, 2] - m[b, 2, 0]) / s,
         (m[b, 1, 0] - m[b, 0, 1]) / s),
        axis=-1,
    )
    b = branch == 1
    s = np.sqrt(1.0 + m[b, 0, 0] - m[b, 1, 1] - m[b, 2, 2]) * 2.0
    q[b] = np.stack(
        ((m[b, 2, 1] - m[b, 1, 2]) / s, 0.25 * s, (m[b, 0, 1] + m[b, 1, 0]) / s,
         (m[b, 0, 2] + m[b, 2, 0]) / s),
        axis=-1,
    )
    b = branch == 2
    s = np.sqrt(1.0 + m[b, 1, 1] - m[b, 0, 0] - m[b, 2, 2]) * 2.0
    q[b] = np.stack(
        ((m[b, 0, 2] - m[b, 2, 0]) / s, (m[b, 0, 1] + m[b, 1, 0]) / s, 0.25 * s,
         (m[b, 1, 2] + m[b, 2, 1]) / s),
        axis=-1,
    )
    b = branch == 3
    s = np.sqrt(1.0 + m[b, 2, 2] - m[b, 0, 0] - m[b, 1, 1]) * 2.0
    q[b] = np.stack(
        ((m[b, 1, 0] - m[b, 0, 1]) / s, (m[b, 0, 2] + m[b, 2, 0]) / s,
         (m[b, 1, 2] + m[b, 2, 1]) / s, 0.25 * s),
        axis=-1,
    )
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    q[q[:, 0] < 0] *= -1.0
    return q.reshape(*shape, 4)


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


def _index_text(flat_index: int, shape: tuple[int, ...]) -> str:
    if not shape:
        return ""
    idx = np.unravel_index(flat_index, shape)
    return " at index " + (str(int(idx[0])) if len(idx) == 1 else str(tuple(int(i) for i in idx)))


def check_array(x: Any, last: tuple[int, ...], name: str) -> np.ndarray:
    """Return ``x`` as a float64 array whose trailing dimensions are ``last``, all finite."""
    if isinstance(x, DualQuaternion):
        x = x._data
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"expected {name} as numbers with shape (..., "
                         f"{', '.join(map(str, last))}), got {type(x).__name__}: {exc}") from None
    if a.ndim < len(last) or a.shape[a.ndim - len(last):] != last:
        raise InputError(
            f"expected {name} with shape (..., {', '.join(map(str, last))}), got {a.shape}"
        )
    finite = np.isfinite(a).reshape(*a.shape[: a.ndim - len(last)], -1).all(axis=-1)
    if not finite.all():
        bad = int(np.flatnonzero(~finite.reshape(-1))[0])
        raise InputError(
            f"expected finite {name}, got NaN or infinity{_index_text(bad, finite.shape)}"
        )
    return a


def check_dual_quaternions(x: Any, name: str = "dual quaternions") -> np.ndarray:
    """Return ``x`` as a finite float64 array of shape ``(..., 8)`` with non-zero real parts."""
    a = check_array(x, (8,), name)
    n = _real_norm(a)
    if (n < ZERO_NORM).any():
        bad = int(np.flatnonzero(n.reshape(-1) < ZERO_NORM)[0])
        raise InputError(
            f"expected {name} with a non-zero rotation part, got a zero quaternion"
            f"{_index_text(bad, n.shape)} (|q_r| = {n.reshape(-1)[bad]:.3g})"
        )
    return a


def check_unit_dual_quaternions(x: Any, name: str = "dual quaternions") -> np.ndarray:
    """Validate and normalise: non-unit frames are normalised (documented), zero ones rejected."""
    return _normalize(check_dual_quaternions(x, name))


def as_dual_quaternion_array(x: Any, name: str = "dual quaternions") -> np.ndarray:
    """Array ``(..., 8)`` of a DualQuaternion, ``(..., 8)`` array or ``(..., 4, 4)`` matrices."""
    if isinstance(x, DualQuaternion):
        return x._data
    a = np.asarray(x, dtype=float) if not isinstance(x, np.ndarray) else x
    if a.ndim >= 2 and a.shape[-2:] == (4, 4):
        return DualQuaternion.from_matrix(a)._data
    return check_dual_quaternions(a, name)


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
        given (a LERP blend is not unit); every geometric accessor normalises.

    Notes
    -----
    ``a * b`` composes like matrices: apply ``b`` first, then ``a``.  ``np.asarray(dq)`` returns
    the ``(..., 8)`` array (read-only).  Indexing, ``len`` and iteration act on the leading axes.

    References
    ----------
    B. Kenwright, "Dual-Quaternion Surfaces and Curves"; L. Kavan et al., "Geometric Skinning
    with Approximate Dual Quaternion Blending", ACM TOG 2008.
    """

    __slots__ = ("_data",)
    __array_priority__ = 20

    def __init__(self, data: Any) -> None:
        a = check_dual_quaternions(data)
        a = np.array(a, dtype=float, copy=True)
        a.flags.writeable = False
        self._data = a

    @classmethod
    def _trusted(cls, a: np.ndarray) -> DualQuaternion:
        obj = cls.__new__(cls)
        a = np.ascontiguousarray(a, dtype=float)
        if a.flags.writeable:
            a.flags.writeable = False
        obj._data = a
        return obj

    # ---- constructors ------------------------------------------------------------------------

    @classmethod
    def identity(cls, shape: int | Sequence[int] = ()) -> DualQuaternion:
        """Identity transforms of the given batch ``shape``."""
        shape = (shape,) if isinstance(shape, int) else tuple(shape)
        a = np.zeros((*shape, 8))
        a[..., 0] = 1.0
        return cls._trusted(a)

    @classmethod
    def from_translation(cls, translation: Any) -> DualQuaternion:
        """Pure translations ``(..., 3)``."""
        t = check_array(translation, (3,), "translations")
        r = np.zeros((*t.shape[:-1], 4))
        r[..., 0] = 1.0
        return cls._trusted(_from_rotation_translation(r, t))

    @classmethod
    def from_quaternion(cls, quaternion: Any, translation: Any = None) -> DualQuaternion:
        """Rotations by quaternions ``(..., 4)`` in ``(w, x, y, z)`` order, then ``translation``.

        The quaternion is normalised; a zero quaternion is an error.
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
        return cls._trusted(_from_rotation_translation(q, t))

    @classmethod
    def from_axis_angle(
        cls, axis: Any, angle: Any, degrees: bool = False, translation: Any = None
    ) -> DualQuaternion:
        """Rotations by ``angle`` about ``axis`` ``(..., 3)`` through the origin, then ``translation``."""
        ax = check_array(axis, (3,), "rotation axes")
        n = np.linalg.norm(ax, axis=-1)
        if (n < ZERO_NORM).any():
            bad = int(np.flatnonzero(n.reshape(-1) < ZERO_NORM)[0])
            raise InputError(
                f"expected a non-zero rotation axis, got a zero vector{_index_text(bad, n.shape)}"
            )
        ang = check_array(angle, (), "rotation angles")
        if degrees:
            ang = np.deg2rad(ang)
        half = 0.5 * ang
        q = np.concatenate(
            (np.cos(half)[..., None] * np.ones((*n.shape, 1)),
             np.sin(half)[..., None] * ax / n[..., None]),
            axis=-1,
        )
        t = np.zeros(3) if translation is None else check_array(translation, (3,), "translations")
        return cls._trusted(_from_rotation_translation(q, t))

    @classmethod
    def from_euler(cls, seq: str, angles: Any, degrees: bool = False) -> DualQuaternion:
        """Rotations from Euler angles, scipy's convention.

        ``seq`` is three axes from ``xyz``: lower case extrinsic (about the fixed axes, first
        letter applied first), upper case intrinsic (about the moving axes).  ``angles`` has
        shape ``(..., len(seq))``.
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
        a = check_array(angles, (len(seq),) if np.ndim(angles) else (), "Euler angles")
        a = a.reshape(*a.shape[:-1], len(seq)) if a.ndim else a.reshape(1)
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
        """Rigid transforms from homogeneous matrices ``(..., 4, 4)``.

        Matrices must be rigid within ``MATRIX_TOLERANCE`` (orthonormal rotation with
        determinant +1, last row ``0 0 0 1``); the rotation is re-orthonormalised.
        """
        m = check_array(matrix, (4, 4), "homogeneous matrices")
        rot = m[..., :3, :3]
        flat_r = rot.reshape(-1, 3, 3)
        gram = np.einsum("kji,kjl->kil", flat_r, flat_r) - np.eye(3)
        err = np.abs(gram).reshape(len(flat_r), -1).max(axis=-1) if len(flat_r) else gram
        det = np.linalg.det(flat_r) if len(flat_r) else np.ones(0)
        last = np.abs(m[..., 3, :] - np.array([0.0, 0.0, 0.0, 1.0])).reshape(len(flat_r), -1)
        bad = (err > MATRIX_TOLERANCE) | (det < 0.0) | (last.max(axis=-1) > MATRIX_TOLERANCE)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            why = (
                "its last row is not (0, 0, 0, 1)"
                if last[i].max() > MATRIX_TOLERANCE
                else "its rotation is a reflection (det < 0)"
                if det[i] < 0.0
                else f"its rotation is not orthonormal (|R^T R - I| = {err[i]:.3g})"
            )
            raise InputError(
                f"expected rigid homogeneous matrices, got one that is not rigid"
                f"{_index_text(i, rot.shape[:-2])}: {why}"
            )
        q = _quaternion_from_rotation_matrix(rot)
        return cls._trusted(_from_rotation_translation(q, m[..., :3, 3]))

    @classmethod
    def from_scipy(cls, rotation: Any, translation: Any = None) -> DualQuaternion:
        """From a ``scipy.spatial.transform.Rotation`` (one or many) and translations ``(..., 3)``."""
        xyzw = np.asarray(rotation.as_quat(), dtype=float)
        return cls.from_quaternion(xyzw[..., [3, 0, 1, 2]], translation)

    @classmethod
    def from_screw(
        cls, direction: Any, moment: Any, angle: Any, displacement: Any
    ) -> DualQuaternion:
        """Screw motions: rotate by ``angle`` (radians) about the line with unit ``direction``
        and moment ``moment = p x direction`` (p any point on the line) while translating by
        ``displacement`` along it."""
        ldir = check_array(direction, (3,), "screw directions")
        m = check_array(moment, (3,), "screw moments")
        th = check_array(angle, (), "screw angles")
        d = check_array(displacement, (), "screw displacements")
        n = np.linalg.norm(ldir, axis=-1)
        if (n < ZERO_NORM).any():
            raise InputError("expected a non-zero screw direction, got a zero vector")
        ldir = ldir / n[..., None]
        # Remove any component of the moment along the direction (Plucker condition).
        m = m - np.einsum("...i,...i->...", m, ldir)[..., None] * ldir
        xi = np.concatenate(
            (th[..., None] * ldir, d[..., None] * ldir + th[..., None] * m), axis=-1
        )
        return cls._trusted(_exp(xi))

    @classmethod
    def exp(cls, twist: Any) -> DualQuaternion:
        """Unit dual quaternions from twists ``(..., 6)`` = (omega, v), inverse of :meth:`log`."""
        return cls._trusted(_exp(check_array(twist, (6,), "twists (omega, v)")))

    @classmethod
    def concatenate(cls, items: Sequence[DualQuaternion]) -> DualQuaternion:
        """Join batches along the first axis (single transforms count as batches of one)."""
        arrays = [np.atleast_2d(as_dual_quaternion_array(x)) for x in items]
        if not arrays:
            raise InputError("expected at least one dual quaternion to concatenate, got none")
        return cls._trusted(np.concatenate(arrays, axis=0))

    # ---- array protocol, indexing -----------------------------------------------------------

    @property
    def shape(self) -> tuple[int, ...]:
        """The batch shape (the array's shape without the trailing 8)."""
        return self._data.shape[:-1]

    @property
    def ndim(self) -> int:
        return self._data.ndim - 1

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        if copy:
            return np.array(self._data, dtype=dtype)
        return self._data if dtype is None else self._data.astype(dtype)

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
        for i in range(self.shape[0]):
            yield self[i]

    def reshape(self, *shape: int) -> DualQuaternion:
        """The same transforms with another batch shape."""
        if len(shape) == 1 and not isinstance(shape[0], int):
            shape = tuple(shape[0])
        return DualQuaternion._trusted(self._data.reshape(*shape, 8))

    def __repr__(self) -> str:
        body = np.array2string(self._data, precision=6, suppress_small=True)
        return f"DualQuaternion({body})"

    __hash__ = None  # type: ignore[assignment]

    # ---- algebra -----------------------------------------------------------------------------

    def __mul__(self, other: Any) -> DualQuaternion:
        if not isinstance(other, DualQuaternion):
            return NotImplemented
        return DualQuaternion._trusted(_dqmul(self._data, other._data))

    def inv(self) -> DualQuaternion:
        """Inverse transforms (exact for any non-zero real part, not only unit values)."""
        q = _normalize(self._data)
        return DualQuaternion._trusted(_dqconj(q))

    def quaternion_conjugate(self) -> DualQuaternion:
        """Quaternion conjugate of both parts ``(w,-x,-y,-z, dw,-dx,-dy,-dz)``; = inverse if unit."""
        return DualQuaternion._trusted(_dqconj(self._data))

    def dual_conjugate(self) -> DualQuaternion:
        """Dual-number conjugate ``q_r - eps q_d``."""
        return DualQuaternion._trusted(self._data * np.array([1.0] * 4 + [-1.0] * 4))

    def combined_conjugate(self) -> DualQuaternion:
        """Both conjugates ``(w,-x,-y,-z, -dw,dx,dy,dz)``; ``q p q̄*`` transforms points."""
        return DualQuaternion._trusted(
            self._data * np.array([1.0, -1.0, -1.0, -1.0, -1.0, 1.0, 1.0, 1.0])
        )

    def normalized(self) -> DualQuaternion:
        """Unit dual quaternions of the same transforms (r = q_r/|q_r|, d orthogonalised)."""
        return DualQuaternion._trusted(_normalize(self._data))

    def norm_defects(self) -> tuple[np.ndarray, np.ndarray]:
        """``(| |q_r| - 1 |, |q_r . q_d|)``: how far each value is from a unit dual quaternion."""
        n = _real_norm(self._data)
        dot = np.einsum("...i,...i->...", self._data[..., :4], self._data[..., 4:])
        return np.abs(n - 1.0), np.abs(dot)

    def log(self) -> np.ndarray:
        """Twists ``(..., 6)`` = (theta * axis, v) of the shortest screw to each transform.

        ``v`` is the velocity of the origin under the unit-time screw motion, so
        ``DualQuaternion.exp(s * dq.log())`` equals ``dq.pow(s)``.  Sign-invariant.
        """
        return _log(_normalize(self._data))

    def pow(self, exponent: Any) -> DualQuaternion:
        """Screw-motion powers ``q**s`` along the shortest screw; ``exponent`` broadcasts."""
        s = check_array(exponent, (), "exponents")
        return DualQuaternion._trusted(_exp(s[..., None] * _log(_normalize(self._data))))

    def __pow__(self, exponent: Any) -> DualQuaternion:
        return self.pow(exponent)

    def allclose(self, other: Any, atol: float = 1e-9) -> bool:
        """True when every transform equals ``other``'s up to the sign of the dual quaternion."""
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
        """Translations ``(..., 3)``: ``t = 2 vec(q_d q_r*) / |q_r|^2``."""
        self._checked_rotation_part()
        return _translation(self._data)

    def as_rotation_matrix(self) -> np.ndarray:
        """Rotation matrices ``(..., 3, 3)``."""
        self._checked_rotation_part()
        return _rotation_matrix(self._data[..., :4])

    def as_matrix(self) -> np.ndarray:
        """Homogeneous matrices ``(..., 4, 4)`` (normalising raw LERP values)."""
        self._checked_rotation_part()
        m = np.zeros((*self.shape, 4, 4))
        m[..., :3, :3] = _rotation_matrix(self._data[..., :4])
        m[..., :3, 3] = _translation(self._data)
        m[..., 3, 3] = 1.0
        return m

    def as_scipy(self) -> tuple[Any, np.ndarray]:
        """``(scipy Rotation, translations (..., 3))``; needs scipy."""
        from scipy.spatial.transform import Rotation

        r = self.rotation
        return Rotation.from_quat(r[..., [1, 2, 3, 0]]), self.translation

    def as_screw(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Screw parameters ``(direction (...,3), moment (...,3), angle (...,), displacement (...,))``.

        The shortest screw (angle in [0, pi]).  A pure translation has angle 0 and the unit
        direction of the translation; the identity has direction (0, 0, 1) and displacement 0.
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
        """``R p + t`` for points ``(..., 3)``, broadcasting against the batch."""
        p = check_array(points, (3,), "points")
        self._checked_rotation_part()
        r = _rotation_matrix(self._data[..., :4])
        return np.einsum("...ij,...j->...i", r, p) + _translation(self._data)

    def transform_vectors(self, vectors: Any) -> np.ndarray:
        """``R v`` for directions or normals ``(..., 3)`` (no translation)."""
        v = check_array(vectors, (3,), "vectors")
        self._checked_rotation_part()
        return np.einsum("...ij,...j->...i", _rotation_matrix(self._data[..., :4]), v)
