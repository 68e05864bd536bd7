"""Fast evaluation paths: fused, chunked numpy kernels, and numba kernels loaded when they pay."""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import math
import os
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

from dqcad.errors import InputError, MissingDependencyError

#: Samples per chunk of the numpy path: about forty temporaries of this many floats stay in the
#: L2 cache (measured best between 4k and 16k on the 2-core development machine).
CHUNK = 8192

#: Below this half-angle of the relative rotation (scaled by max(1, |t|)) the screw power uses
#: series for ``sin(t h) / sin h`` and the moment coefficient, whose direct forms cancel.
SERIES_HALF_ANGLE = 1e-2

#: Seconds of numpy-path evaluation in one process after which the compiled kernels start
#: loading in a background thread.  Importing numba and loading the cached kernels costs about
#: 0.5-0.7 s of a second core (compiling them without a cache ~4-10 s, once per install), so
#: a process that evaluates little never pays it, and one that evaluates much stops paying the
#: numpy rate soon after (at most about twice the better choice, the ski-rental rule).
LOAD_AFTER = 0.5

#: Smallest call handed to the compiled kernels (below it their launch overhead dominates).
MIN_COMPILED = 4096

#: Seconds per interpolation assumed on the numpy path until a call has been timed.
NUMPY_COST = 2e-7

#: ``"auto"`` (default: numba once loaded and where measured faster, when installed),
#: ``"numpy"`` (never) or ``"numba"`` (always, loaded at first use); the environment variable
#: ``DQCAD_ACCEL`` sets the initial value.
ACCEL_MODES = ("auto", "numpy", "numba")
_accel = os.environ.get("DQCAD_ACCEL", "auto").strip().lower() or "auto"

_kernels: Any = None  # the loaded numba kernel module, once ready
# numba's workqueue threading layer (used when neither OpenMP nor TBB is available) aborts the
# process on concurrent parallel launches from several Python threads
_compiled_lock = threading.Lock()
_numba_available: bool | None = None
_spent = 0.0  # seconds spent on the numpy path in "auto" mode
_numpy_cost = NUMPY_COST  # seconds per interpolation, last measured on a large numpy call
_break_even = math.inf  # interpolations per call from which the loaded kernels are faster
_loader: threading.Thread | None = None
_load_error: BaseException | None = None


_forked = False  # a forked child: "auto" stays on numpy (no loader thread, no numba pool)


def _forget_loader() -> None:
    global _loader, _kernels, _forked
    _loader, _kernels, _forked = None, None, True


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_loader)

METHOD_CODES = {"lerp": 0, "dlb": 1, "sclerp": 2}


# ---- acceleration policy -----------------------------------------------------------------------


@contextlib.contextmanager
def accel(mode: str) -> Iterator[None]:
    """Select the evaluation path ("auto", "numpy" or "numba") process-wide, for a while."""
    global _accel
    if mode not in ACCEL_MODES:
        raise InputError(f"expected an acceleration mode in {ACCEL_MODES}, got {mode!r}")
    previous = _accel
    _accel = mode
    try:
        yield
    finally:
        _accel = previous


def numba_available() -> bool:
    """Whether numba can be imported (checked without importing it)."""
    global _numba_available
    if _numba_available is None:
        try:
            _numba_available = importlib.util.find_spec("numba") is not None
        except ValueError:  # a module set to None in sys.modules: treated as absent
            _numba_available = False
    return _numba_available


def compiled_for(work: int) -> Any:
    """The compiled-kernel module when ``work`` interpolations should use it, else ``None``.

    In ``"auto"`` mode the kernels are used once a background thread has loaded them and only
    for calls of at least the measured break-even size; the thread starts when the numpy time
    spent in this process (plus the estimate for this call) reaches :data:`LOAD_AFTER`.
    """
    global _kernels, _numba_available, _load_error
    if _accel == "numpy":
        return None
    if _accel not in ACCEL_MODES:
        raise InputError(
            f"expected the environment variable DQCAD_ACCEL in {ACCEL_MODES}, got {_accel!r}"
        )
    if _accel == "auto":
        if _forked:
            return None
        if _kernels is not None:
            return _kernels if work >= _break_even else None
        if _load_error is not None:
            exc, _load_error, _numba_available = _load_error, None, False
            warnings.warn(
                f"numba is installed but failed to load ({exc}); using the numpy path",
                RuntimeWarning,
                stacklevel=3,
            )
        elif _loader is None and _spent + work * _numpy_cost >= LOAD_AFTER and numba_available():
            _start_loader()
        return None
    if not numba_available():
        raise MissingDependencyError(
            "expected numba for DQCAD_ACCEL=numba, got no numba installed; "
            "install the extra: pip install 'dqcad[fast]'"
        )
    if _kernels is None:
        if _loader is not None:
            _loader.join()
        if _kernels is None:
            try:
                module = importlib.import_module("dqcad._compiled._numba")
            except ImportError as exc:  # e.g. a numba built for another numpy
                raise MissingDependencyError(
                    f"expected a working numba for DQCAD_ACCEL=numba, got an import error: {exc}"
                ) from exc
            _kernels = module
    return _kernels


def _start_loader() -> None:
    global _loader
    _loader = threading.Thread(target=_load, name="dqcad-numba-loader", daemon=True)
    _loader.start()


def _load() -> None:
    """Import, warm up and time the compiled kernels (the background thread's work)."""
    global _kernels, _break_even, _load_error
    try:
        module = importlib.import_module("dqcad._compiled._numba")
        with _compiled_lock:
            module.warm_up()
            _break_even = _measure_break_even(module)
        _kernels = module
    except Exception as exc:  # an import or compile failure: reported at the next call
        _load_error = exc


def _measure_break_even(module: Any) -> float:
    """Interpolations per call from which the compiled ScLERP beats the measured numpy rate."""
    n = 32768
    a = np.zeros((n, 8))
    a[:, 0] = 1.0
    b = a.copy()
    b[:, 3], b[:, 7] = 0.6, 1.0
    t = np.full(n, 0.5)
    out = np.empty((n, 8))

    def timed(size: int) -> float:
        best = math.inf
        for _ in range(3):
            start = time.perf_counter()
            module.sclerp_flat(a[:size], b[:size], t[:size], out[:size], True)
            best = min(best, time.perf_counter() - start)
        return best

    overhead = timed(1)
    per_item = max(0.0, timed(n) - overhead) / n
    if per_item >= _numpy_cost:
        return math.inf
    return max(float(MIN_COMPILED), overhead / (_numpy_cost - per_item))


def _note_numpy(work: int, seconds: float, method: str) -> None:
    """Account a numpy-path call of ``work`` interpolations that took ``seconds``.

    Every call counts towards the load budget; ScLERP calls (what the break-even compares)
    also update the measured cost per interpolation.
    """
    global _spent, _numpy_cost
    if _accel == "auto":
        _spent += seconds
        if method == "sclerp" and work >= CHUNK:
            _numpy_cost = seconds / work


# ---- component kernels: q is a sequence of 8 broadcastable arrays (structure of arrays) --------


def _qmul(a: Sequence[Any], b: Sequence[Any]) -> tuple[Any, Any, Any, Any]:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def _qcmul(a: Sequence[Any], b: Sequence[Any]) -> tuple[Any, Any, Any, Any]:
    """``conj(a) b`` without forming the conjugate."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw + ax * bx + ay * by + az * bz,
        aw * bx - ax * bw - ay * bz + az * by,
        aw * by + ax * bz - ay * bw - az * bx,
        aw * bz - ax * by + ay * bx - az * bw,
    )


def _add4(p: Sequence[Any], q: Sequence[Any]) -> tuple[Any, ...]:
    return tuple(x + y for x, y in zip(p, q, strict=True))


def _normalize(q: Sequence[Any], out: np.ndarray | None = None) -> Any:
    """The full normalisation r = qr/|qr|, d = qd/|qr| - (r.d) r, on components.

    Returns the 8 components, or writes them into the rows of ``out`` (8, ...) and returns it.
    """
    rw, rx, ry, rz, dw, dx, dy, dz = q
    inv = 1.0 / np.sqrt(rw * rw + rx * rx + ry * ry + rz * rz)
    if out is None:
        rw, rx, ry, rz = rw * inv, rx * inv, ry * inv, rz * inv
    else:
        rw, rx, ry, rz = (np.multiply(c, inv, out=out[i]) for i, c in enumerate(q[:4]))
    dw, dx, dy, dz = dw * inv, dx * inv, dy * inv, dz * inv
    dot = rw * dw + rx * dx + ry * dy + rz * dz
    if out is None:
        return rw, rx, ry, rz, dw - dot * rw, dx - dot * rx, dy - dot * ry, dz - dot * rz
    for i, (d, r) in enumerate(zip((dw, dx, dy, dz), (rw, rx, ry, rz), strict=True)):
        np.subtract(d, dot * r, out=out[4 + i])
    return out


def _dot4(p: Sequence[Any], q: Sequence[Any]) -> Any:
    return p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3]


def _series(t: Any, h: Any) -> tuple[Any, Any]:
    """``sin(t h)/sin h`` and ``(sin(t h) cos h - t cos(t h) sin h)/sin^3 h`` to O(h^6)."""
    h2 = h * h
    t2 = t * t
    a = t * (t2 - 1.0)
    k = t - a * h2 * (1.0 / 6.0) + a * (3.0 * t2 - 7.0) * (h2 * h2) * (1.0 / 360.0)
    b = a * (t2 - 4.0)
    c = a * (1.0 / 3.0) - b * h2 * (1.0 / 30.0) + b * (3.0 * t2 - 20.0) * (h2 * h2) / 2520.0
    return k, c


def _coefficients(t: Any, h: Any, s: Any, w: Any, st: Any, ct: Any) -> tuple[Any, Any]:
    """``k = sin(t h) / s`` and ``c = (k w - t cos(t h)) / s**2`` given ``sin``/``cos(t h)``.

    ``s = sin h`` and ``w = cos h``; below :data:`SERIES_HALF_ANGLE` (scaled by ``1 + |t|``) both
    switch to series, since their direct forms cancel.
    """
    small = h * (1.0 + np.abs(t)) < SERIES_HALF_ANGLE
    if small.all():
        return _series(t, h)
    # s < 1e-100 means h < 1e-100: a series element, replaced below (no overflow meanwhile)
    inv = 1.0 / np.maximum(s, 1e-100)
    k = st * inv
    c = (k * w - t * ct) * (inv * inv)
    if small.any():
        ks, cs = _series(t, h)
        k = np.where(small, ks, k)
        c = np.where(small, cs, c)
    return k, c


def sclerp_c(a: Sequence[Any], b: Sequence[Any], t: Any, out: np.ndarray | None = None) -> Any:
    """ScLERP of unit ``a``, ``b`` (8 component arrays) at ``t`` along the shortest screw.

    The dual form of the slerp identity: with the dual half-angle ``h + eps d`` of ``a* b``
    (``cos h = |a_r . b_r|``, ``d = -(a* b)_dw / sin h``), ``a (a* b)**t`` equals
    ``(sin((1 - t) H) a + sin(t H) b) / sin H`` for ``H = h + eps d``.  Each dual coefficient
    ``sin(t H) / sin H`` is ``k + eps c dw`` (see :func:`_coefficients`), so the result is a
    blend of ``a`` and ``b`` with no quaternion product; it is renormalised so that the
    orthogonality defect cannot grow from level to level inside De Casteljau.
    """
    ar, ad, br, bd = a[:4], a[4:], b[:4], b[4:]
    w = _dot4(ar, br)
    dw = _dot4(ar, bd) + _dot4(ad, br)
    # the short way: b is negated where w < 0 (w = -0.0 does not flip: as the numba kernel)
    sign = (w >= 0.0) * 2.0 - 1.0
    wa = w * sign
    e = [y - w * x for x, y in zip(ar, br, strict=True)]  # b_r without its a_r component
    s = np.sqrt(_dot4(e, e))  # sin h
    h = np.arctan2(s, wa)
    u = 1.0 - t
    th = t * h
    st, ct = np.sin(th), np.cos(th)
    su, cu = s * ct - wa * st, wa * ct + s * st  # sin and cos of (1 - t) h
    kt, ckt = _coefficients(t, h, s, wa, st, ct)
    ku, cku = _coefficients(u, h, s, wa, su, cu)
    dws = dw * sign  # the dual part of cos H for the turned b
    kb = kt * sign
    ea, eb = cku * dws, ckt * dw
    real = [ku * x + kb * y for x, y in zip(ar, br, strict=True)]
    dual = [
        ku * x + kb * y + ea * xr + eb * yr for x, y, xr, yr in zip(ad, bd, ar, br, strict=True)
    ]
    return _normalize((*real, *dual), out)


def dlb_c(a: Sequence[Any], b: Sequence[Any], t: Any) -> tuple[Any, ...]:
    sign = np.where(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] < 0.0, -1.0, 1.0)
    ts = t * sign
    u = 1.0 - t
    return _normalize(tuple(u * x + ts * y for x, y in zip(a, b, strict=True)))


def lerp_c(a: Sequence[Any], b: Sequence[Any], t: Any) -> tuple[Any, ...]:
    return tuple(x + t * (y - x) for x, y in zip(a, b, strict=True))


COMPONENT_KERNELS = {"lerp": lerp_c, "dlb": dlb_c, "sclerp": sclerp_c}


def _pairs(level: Sequence[np.ndarray]) -> tuple[tuple[Any, ...], tuple[Any, ...]]:
    """Consecutive elements along axis 0 of each component array."""
    return tuple(c[:-1] for c in level), tuple(c[1:] for c in level)


# ---- drivers on (..., 8) arrays -----------------------------------------------------------------


class ScreenFailed(ValueError):
    """An input of :func:`interpolate` failed its screen: some frame may be invalid."""


def _screen(x: np.ndarray, min_norm: float) -> None:
    """Raise :class:`ScreenFailed` unless ``x`` (..., 8) is finite with real norms >= min_norm."""
    if (
        x.size
        and not (
            np.isfinite(np.sum(x))  # any NaN or infinity makes the sum non-finite
            and np.einsum("...i,...i->...", x[..., :4], x[..., :4]).min() >= min_norm * min_norm
        )
    ):
        raise ScreenFailed


def _normalize_screened(q: Sequence[Any], min_norm: float | None) -> tuple[Any, ...]:
    """:func:`_normalize` that, given ``min_norm``, also screens the components it reads.

    Raises :class:`ScreenFailed` when a real part is shorter than ``min_norm`` or any
    component is not finite (a NaN or infinity reaches the squared norm or ``r . d``).
    """
    if min_norm is None:
        return _normalize(q)
    rw, rx, ry, rz, dw, dx, dy, dz = q
    with np.errstate(all="ignore"):  # an invalid frame fails the screen below
        n2 = rw * rw + rx * rx + ry * ry + rz * rz
        inv = 1.0 / np.sqrt(n2)
        rw, rx, ry, rz = rw * inv, rx * inv, ry * inv, rz * inv
        dw, dx, dy, dz = dw * inv, dx * inv, dy * inv, dz * inv
        dot = rw * dw + rx * dx + ry * dy + rz * dz
        if not (
            n2.min() >= min_norm * min_norm and np.isfinite(n2.max()) and np.isfinite(np.sum(dot))
        ):
            raise ScreenFailed
    return rw, rx, ry, rz, dw - dot * rw, dx - dot * rx, dy - dot * ry, dz - dot * rz


def interpolate(
    a: np.ndarray,
    b: np.ndarray,
    t: np.ndarray,
    method: str,
    normalize: bool = False,
    screen: float | None = None,
) -> np.ndarray:
    """``method``-interpolation of ``a``, ``b`` (..., 8) at ``t``, broadcasting.

    ``a`` and ``b`` must be unit for DLB and ScLERP, or ``normalize`` asks for their full
    normalisation chunk by chunk (no normalised copies of the inputs are made).  With
    ``screen`` (a smallest real-part norm; DLB and ScLERP with ``normalize`` only) unchecked
    inputs are screened on the way, raising :class:`ScreenFailed` for the caller's full check.
    """
    shape = np.broadcast_shapes(a.shape[:-1], b.shape[:-1], t.shape)
    size = math.prod(shape)
    out = np.empty((*shape, 8))
    if size == 0:
        return out
    af = np.broadcast_to(a, (*shape, 8)).reshape(size, 8)
    bf = np.broadcast_to(b, (*shape, 8)).reshape(size, 8)
    tf = np.broadcast_to(t, shape).reshape(size)
    of = out.reshape(size, 8)
    unit = normalize and method != "lerp"
    if screen is not None and not unit:
        raise ValueError("screen= needs normalize=True and DLB or ScLERP")
    fast = compiled_for(size) if method == "sclerp" else None
    if fast is not None:
        _sclerp_compiled(fast, af, bf, tf, of, normalize, screen)
        return out
    kernel = COMPONENT_KERNELS[method]
    start = time.perf_counter()
    for i in range(0, size, CHUNK):
        if method == "sclerp" and _loader is not None and i:
            # kernels loaded meanwhile in the background: hand them the rest of a large call
            fast = compiled_for(size - i)
            if fast is not None:
                _sclerp_compiled(fast, af[i:], bf[i:], tf[i:], of[i:], normalize, screen)
                return out
        j = min(size, i + CHUNK)
        ca, cb = af[i:j].T.copy(), bf[i:j].T.copy()
        if unit:
            ca, cb = _normalize_screened(ca, screen), _normalize_screened(cb, screen)
        if method == "sclerp":
            sclerp_c(ca, cb, tf[i:j], of[i:j].T)
        else:
            np.stack(kernel(ca, cb, tf[i:j]), axis=-1, out=of[i:j])
    _note_numpy(size, time.perf_counter() - start, method)
    return out


def _sclerp_compiled(
    fast: Any,
    a: np.ndarray,
    b: np.ndarray,
    t: np.ndarray,
    out: np.ndarray,
    normalize: bool,
    screen: float | None,
) -> None:
    if screen is not None:
        _screen(a, screen)
        _screen(b, screen)
    with _compiled_lock:
        fast.sclerp_flat(
            np.ascontiguousarray(a),
            np.ascontiguousarray(b),
            np.ascontiguousarray(t),
            out,
            normalize,
        )


def _chunks(k: int, nb: int) -> Iterator[tuple[slice, slice]]:
    """Tiles of a (k, nb) sample grid holding about ``CHUNK`` samples each."""
    cb = min(nb, CHUNK)
    ck = max(1, CHUNK // cb)
    for i in range(0, k, ck):
        for j in range(0, nb, cb):
            yield slice(i, min(k, i + ck)), slice(j, min(nb, j + cb))


def _grid_evaluation(
    p: np.ndarray,
    k: int,
    method: str,
    work: int,
    compiled: Callable[[Any, np.ndarray, np.ndarray], None],
    tile: Callable[[tuple[np.ndarray, ...], Any, slice, slice], np.ndarray],
) -> np.ndarray:
    """The one evaluation policy of the two curve evaluators: compiled or chunked numpy.

    ``p`` is (n, *B, 8); the result is (k, *B, 8). Above the compiled break-even,
    ``compiled(module, p3, out)`` fills ``out`` (k, nb, 8) from ``p3`` (n, nb, 8); otherwise each
    tile of the (k, nb) grid is ``tile(soa, kernel, rows, cols)`` with the controls as eight
    component arrays ``soa`` (n, nb) and the method's component kernel, and the numpy time is
    noted for the policy.
    """
    n, batch = p.shape[0], p.shape[1:-1]
    nb = math.prod(batch)
    out = np.empty((k, nb, 8))
    if k == 0 or nb == 0:
        return out.reshape(k, *batch, 8)
    p3 = p.reshape(n, nb, 8)
    fast = compiled_for(work)
    if fast is not None:
        with _compiled_lock:
            compiled(fast, np.ascontiguousarray(p3), out)
        return out.reshape(k, *batch, 8)
    start = time.perf_counter()
    soa = tuple(np.ascontiguousarray(np.moveaxis(p3, -1, 0)))  # 8 x (n, nb)
    kernel = COMPONENT_KERNELS[method]
    for rows, cols in _chunks(k, nb):
        out[rows, cols] = tile(soa, kernel, rows, cols)
    _note_numpy(work, time.perf_counter() - start, method)
    return out.reshape(k, *batch, 8)


def de_casteljau(p: np.ndarray, t: np.ndarray, method: str) -> np.ndarray:
    """Reduce control axis 0 of ``p`` (n, *B, 8) at ``t`` (k,): result (k, *B, 8)."""
    n, k = p.shape[0], len(t)
    work = (n - 1) * n // 2 * k * math.prod(p.shape[1:-1])

    def compiled(fast: Any, p3: np.ndarray, out: np.ndarray) -> None:
        fast.de_casteljau_grid(p3, np.ascontiguousarray(t, dtype=float), METHOD_CODES[method], out)

    def tile(soa: tuple[np.ndarray, ...], kernel: Any, rows: slice, cols: slice) -> np.ndarray:
        tt = t[rows, None]  # (ck, 1) against (pairs, ck, cb)
        level = kernel(*_pairs(tuple(c[:, None, cols] for c in soa)), tt)
        for _ in range(n - 2):
            level = kernel(*_pairs(level), tt)
        return np.stack([np.broadcast_to(c[0], tt.shape[:1] + c.shape[2:]) for c in level], axis=-1)

    return _grid_evaluation(p, k, method, work, compiled, tile)


def de_boor(
    p: np.ndarray, knots: np.ndarray, degree: int, t: np.ndarray, method: str
) -> np.ndarray:
    """Reduce control axis 0 of ``p`` (n_ext, *B, 8) at ``t`` (k,) in [0, 1]: (k, *B, 8)."""
    n_ext, k = p.shape[0], len(t)
    lo, hi = knots[degree], knots[n_ext]
    u = lo + t * (hi - lo)
    span = np.clip(np.searchsorted(knots, u, side="right") - 1, degree, n_ext - 1)
    work = degree * (degree + 1) // 2 * k * math.prod(p.shape[1:-1])
    j = np.arange(degree + 1)

    def compiled(fast: Any, p3: np.ndarray, out: np.ndarray) -> None:
        fast.de_boor_grid(
            p3,
            np.ascontiguousarray(knots, dtype=float),
            degree,
            np.ascontiguousarray(u, dtype=float),
            span.astype(np.int64),
            METHOD_CODES[method],
            out,
        )

    def tile(soa: tuple[np.ndarray, ...], kernel: Any, rows: slice, cols: slice) -> np.ndarray:
        sp, uu = span[rows], u[rows]
        first = sp[None, :] - degree + j[:, None]  # (degree+1, ck): control indices
        level = None
        for r in range(1, degree + 1):
            jj = j[r:, None]
            left = knots[sp[None, :] - degree + jj]
            right = knots[sp[None, :] + 1 + jj - r]
            alpha = ((uu[None, :] - left) / (right - left))[..., None]  # (pairs, ck, 1)
            if r == 1:
                a = tuple(soa[c][:, cols][first[:-1]] for c in range(8))
                b = tuple(soa[c][:, cols][first[1:]] for c in range(8))
                level = kernel(a, b, alpha)
            else:
                level = kernel(*_pairs(level), alpha)
        return np.stack([c[0] for c in level], axis=-1)

    return _grid_evaluation(p, k, method, work, compiled, tile)
