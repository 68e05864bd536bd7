"""Array kernels of the dual-quaternion algebra: private, trusted input, broadcasting.

Shapes ``(..., 4)`` for quaternions and ``(..., 8)`` for dual quaternions; no validation
(the public boundary in :mod:`dqcad.algebra` checks first).
"""

from __future__ import annotations

import numpy as np

#: Below this norm of the rotation's vector part a screw is treated as a pure translation.
#: With the atan2 formulas the general path stays accurate down to |v_r| ~ 1e-14.
SMALL_ANGLE = 1e-12

#: Rotation angles below this use the series form of the SE(3) Jacobian coefficients.
SERIES_ANGLE = 1e-3

#: A real part with a norm below this cannot be normalised: it is no rigid transform.
ZERO_NORM = 1e-12

#: Largest deviation from a rigid transform accepted by :meth:`DualQuaternion.from_matrix`.
MATRIX_TOLERANCE = 1e-6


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


def _homogeneous(q: np.ndarray) -> np.ndarray:
    """Homogeneous matrices ``(..., 4, 4)`` of dual quaternions ``(..., 8)`` (normalising)."""
    m = np.zeros((*q.shape[:-1], 4, 4))
    m[..., :3, :3] = _rotation_matrix(q[..., :4])
    m[..., :3, 3] = _translation(q)
    m[..., 3, 3] = 1.0
    return m


def _same_transforms(a: np.ndarray, b: np.ndarray, atol: float) -> bool:
    """True when ``a`` and ``b`` (broadcast) are the same transforms up to sign, within ``atol``."""
    a, b = np.broadcast_arrays(_normalize(a), _normalize(b))
    same = np.abs(a - b).max(axis=-1) <= atol
    flipped = np.abs(a + b).max(axis=-1) <= atol
    return bool(np.all(same | flipped))
