"""Numba kernels of the evaluators for large batches (the optional extra ``fast``)."""

from __future__ import annotations

import math

import numba
import numpy as np

from dqcad._compiled import SERIES_HALF_ANGLE

_jit = numba.njit(cache=True, fastmath=False, nogil=True)

# One eager signature per kernel, inputs typed read-only (writable arrays convert to it): the
# immutable DualQuaternion's read-only arrays would otherwise compile a second specialisation.
_f8 = numba.types.float64
_RO1, _RO2, _RO3 = (numba.types.Array(_f8, n, "C", readonly=True) for n in (1, 2, 3))
_W2, _W3 = numba.types.Array(_f8, 2, "C"), numba.types.Array(_f8, 3, "C")
_I8, _RI1 = numba.types.int64, numba.types.Array(numba.types.int64, 1, "C", readonly=True)


def _pjit(*signature):
    return numba.njit(
        [numba.types.void(*signature)], cache=True, fastmath=False, nogil=True, parallel=True
    )


#: Samples per parallel task: large enough to amortise the scratch buffer and task overhead.
_TASK = 512


@_jit
def _sclerp8(a0, a1, a2, a3, a4, a5, a6, a7, b0, b1, b2, b3, b4, b5, b6, b7, t):
    # rel = conj(a) b, turned the short way
    w = a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3
    x = a0 * b1 - a1 * b0 - a2 * b3 + a3 * b2
    y = a0 * b2 + a1 * b3 - a2 * b0 - a3 * b1
    z = a0 * b3 - a1 * b2 + a2 * b1 - a3 * b0
    dw = a0 * b4 + a1 * b5 + a2 * b6 + a3 * b7 + a4 * b0 + a5 * b1 + a6 * b2 + a7 * b3
    dx = a0 * b5 - a1 * b4 - a2 * b7 + a3 * b6 + a4 * b1 - a5 * b0 - a6 * b3 + a7 * b2
    dy = a0 * b6 + a1 * b7 - a2 * b4 - a3 * b5 + a4 * b2 + a5 * b3 - a6 * b0 - a7 * b1
    dz = a0 * b7 - a1 * b6 + a2 * b5 - a3 * b4 + a4 * b3 - a5 * b2 + a6 * b1 - a7 * b0
    if w < 0.0:
        w, x, y, z, dw, dx, dy, dz = -w, -x, -y, -z, -dw, -dx, -dy, -dz
    s = math.sqrt(x * x + y * y + z * z)
    h = math.atan2(s, w)
    th = t * h
    st = math.sin(th)
    ct = math.cos(th)
    if h * max(abs(t), 1.0) < SERIES_HALF_ANGLE:
        h2 = h * h
        t2 = t * t
        p = t * (t2 - 1.0)
        k = t - p * h2 * (1.0 / 6.0) + p * (3.0 * t2 - 7.0) * (h2 * h2) * (1.0 / 360.0)
        q = p * (t2 - 4.0)
        c = p * (1.0 / 3.0) - q * h2 * (1.0 / 30.0) + q * (3.0 * t2 - 20.0) * (h2 * h2) / 2520.0
    else:
        k = st / s
        c = (k * w - t * ct) / (s * s)
    cdw = c * dw
    p0, p1, p2, p3 = ct, k * x, k * y, k * z
    p4, p5, p6, p7 = t * k * dw, k * dx + cdw * x, k * dy + cdw * y, k * dz + cdw * z
    # a * p
    r0 = a0 * p0 - a1 * p1 - a2 * p2 - a3 * p3
    r1 = a0 * p1 + a1 * p0 + a2 * p3 - a3 * p2
    r2 = a0 * p2 - a1 * p3 + a2 * p0 + a3 * p1
    r3 = a0 * p3 + a1 * p2 - a2 * p1 + a3 * p0
    d0 = a0 * p4 - a1 * p5 - a2 * p6 - a3 * p7 + a4 * p0 - a5 * p1 - a6 * p2 - a7 * p3
    d1 = a0 * p5 + a1 * p4 + a2 * p7 - a3 * p6 + a4 * p1 + a5 * p0 + a6 * p3 - a7 * p2
    d2 = a0 * p6 - a1 * p7 + a2 * p4 + a3 * p5 + a4 * p2 - a5 * p3 + a6 * p0 + a7 * p1
    d3 = a0 * p7 + a1 * p6 - a2 * p5 + a3 * p4 + a4 * p3 + a5 * p2 - a6 * p1 + a7 * p0
    return _normalize8(r0, r1, r2, r3, d0, d1, d2, d3)


@_jit
def _normalize8(r0, r1, r2, r3, d0, d1, d2, d3):
    inv = 1.0 / math.sqrt(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3)
    r0, r1, r2, r3 = r0 * inv, r1 * inv, r2 * inv, r3 * inv
    d0, d1, d2, d3 = d0 * inv, d1 * inv, d2 * inv, d3 * inv
    dot = r0 * d0 + r1 * d1 + r2 * d2 + r3 * d3
    return r0, r1, r2, r3, d0 - dot * r0, d1 - dot * r1, d2 - dot * r2, d3 - dot * r3


@_jit
def _blend(buf, i, j, t, method):
    """``interp(buf[i], buf[j], t)`` as an 8-tuple."""
    a0, a1, a2, a3 = buf[i, 0], buf[i, 1], buf[i, 2], buf[i, 3]
    a4, a5, a6, a7 = buf[i, 4], buf[i, 5], buf[i, 6], buf[i, 7]
    b0, b1, b2, b3 = buf[j, 0], buf[j, 1], buf[j, 2], buf[j, 3]
    b4, b5, b6, b7 = buf[j, 4], buf[j, 5], buf[j, 6], buf[j, 7]
    if method == 2:
        r = _sclerp8(a0, a1, a2, a3, a4, a5, a6, a7, b0, b1, b2, b3, b4, b5, b6, b7, t)
    elif method == 1:
        ts = -t if a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3 < 0.0 else t
        u = 1.0 - t
        r = _normalize8(
            u * a0 + ts * b0,
            u * a1 + ts * b1,
            u * a2 + ts * b2,
            u * a3 + ts * b3,
            u * a4 + ts * b4,
            u * a5 + ts * b5,
            u * a6 + ts * b6,
            u * a7 + ts * b7,
        )
    else:
        r = (
            a0 + t * (b0 - a0),
            a1 + t * (b1 - a1),
            a2 + t * (b2 - a2),
            a3 + t * (b3 - a3),
            a4 + t * (b4 - a4),
            a5 + t * (b5 - a5),
            a6 + t * (b6 - a6),
            a7 + t * (b7 - a7),
        )
    return r


@_pjit(_RO2, _RO2, _RO1, _W2, numba.types.boolean)
def sclerp_flat(a, b, t, out, normalize):
    """ScLERP of rows ``a``, ``b`` (N, 8) at ``t`` (N,) into ``out`` (N, 8); the rows must be
    unit unless ``normalize``."""
    n = a.shape[0]
    for i in numba.prange(n):
        # fmt: off
        a0, a1, a2, a3, a4, a5, a6, a7 = (
            a[i, 0], a[i, 1], a[i, 2], a[i, 3], a[i, 4], a[i, 5], a[i, 6], a[i, 7]
        )
        b0, b1, b2, b3, b4, b5, b6, b7 = (
            b[i, 0], b[i, 1], b[i, 2], b[i, 3], b[i, 4], b[i, 5], b[i, 6], b[i, 7]
        )
        if normalize:
            a0, a1, a2, a3, a4, a5, a6, a7 = _normalize8(a0, a1, a2, a3, a4, a5, a6, a7)
            b0, b1, b2, b3, b4, b5, b6, b7 = _normalize8(b0, b1, b2, b3, b4, b5, b6, b7)
        r = _sclerp8(a0, a1, a2, a3, a4, a5, a6, a7, b0, b1, b2, b3, b4, b5, b6, b7, t[i])
        # fmt: on
        for c in range(8):
            out[i, c] = r[c]


@_pjit(_RO3, _RO1, _I8, _W3)
def de_casteljau_grid(p, t, method, out):
    """De Casteljau of control rows ``p`` (n, nb, 8) at ``t`` (k,) into ``out`` (k, nb, 8)."""
    n, nb = p.shape[0], p.shape[1]
    total = t.shape[0] * nb
    for task in numba.prange((total + _TASK - 1) // _TASK):
        buf = np.empty((n, 8))
        for s in range(task * _TASK, min(total, (task + 1) * _TASK)):
            i, j = s // nb, s % nb
            for r in range(n):
                for c in range(8):
                    buf[r, c] = p[r, j, c]
            for level in range(n - 1, 0, -1):
                for r in range(level):
                    v = _blend(buf, r, r + 1, t[i], method)
                    for c in range(8):
                        buf[r, c] = v[c]
            for c in range(8):
                out[i, j, c] = buf[0, c]


@_pjit(_RO3, _RO1, _I8, _RO1, _RI1, _I8, _W3)
def de_boor_grid(p, knots, degree, u, span, method, out):
    """de Boor of control rows ``p`` (n_ext, nb, 8) at knot parameters ``u`` (k,) with their
    ``span`` indices (k,) into ``out`` (k, nb, 8)."""
    nb = p.shape[1]
    total = u.shape[0] * nb
    for task in numba.prange((total + _TASK - 1) // _TASK):
        buf = np.empty((degree + 1, 8))
        for s in range(task * _TASK, min(total, (task + 1) * _TASK)):
            i, j = s // nb, s % nb
            sp = span[i]
            for r in range(degree + 1):
                for c in range(8):
                    buf[r, c] = p[sp - degree + r, j, c]
            # Level r blends d[jj-1], d[jj] into d[jj] for jj = degree .. r (descending keeps
            # the inputs of the current level intact).
            for r in range(1, degree + 1):
                for jj in range(degree, r - 1, -1):
                    left = knots[sp - degree + jj]
                    right = knots[sp + 1 + jj - r]
                    alpha = (u[i] - left) / (right - left)
                    v = _blend(buf, jj - 1, jj, alpha, method)
                    for c in range(8):
                        buf[jj, c] = v[c]
            for c in range(8):
                out[i, j, c] = buf[degree, c]


def warm_up() -> None:
    """Compile (or load from cache) every kernel on tiny inputs."""
    q = np.zeros((2, 1, 8))
    q[:, :, 0] = 1.0
    out = np.empty((1, 1, 8))
    for method in range(3):
        de_casteljau_grid(q, np.zeros(1), method, out)
        de_boor_grid(
            q, np.array([0.0, 0.0, 1.0, 1.0]), 1, np.zeros(1), np.ones(1, np.int64), method, out
        )
    sclerp_flat(q[:, 0], q[:, 0], np.zeros(2), np.empty((2, 8)), True)
