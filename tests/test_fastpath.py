"""The fused/chunked numpy and compiled evaluators agree with the plain numpy reference."""

from __future__ import annotations

import os
import subprocess
import sys
import tracemalloc
import warnings

import numpy as np
import pytest
import pytransform3d.trajectories as ptr
from hypothesis import given, settings
from hypothesis import strategies as st

import dqcad
from dqcad import _compiled as fp
from dqcad.curves import SignWarning
from dqcad.errors import InputError, MissingDependencyError

HAVE_NUMBA = fp.numba_available()
MODES = [
    "numpy",
    pytest.param(
        "numba",
        marks=pytest.mark.skipif(
            not HAVE_NUMBA, reason="numba (the 'fast' extra) is not installed"
        ),
    ),
]
METHODS = ["lerp", "dlb", "sclerp"]


@pytest.fixture(autouse=True)
def _auto_policy_unchanged_for_other_tests():
    """Restore the loading state of the "auto" policy afterwards (tests here force paths)."""
    saved = fp._kernels, fp._loader, fp._spent, fp._break_even
    yield
    fp._kernels, fp._loader, fp._spent, fp._break_even = saved


# ---- references that share no code with dqcad: pytransform3d's ScLERP, textbook algebra -------


def ref_normalize(q):
    r, d = q[..., :4], q[..., 4:]
    n = np.linalg.norm(r, axis=-1, keepdims=True)
    r, d = r / n, d / n
    return np.concatenate((r, d - np.sum(r * d, axis=-1, keepdims=True) * r), axis=-1)


def ref_qmul(p, q):
    """Hamilton product of quaternions (..., 4), (w, x, y, z)."""
    pw, pv, qw, qv = p[..., :1], p[..., 1:], q[..., :1], q[..., 1:]
    w = pw * qw - np.sum(pv * qv, axis=-1, keepdims=True)
    return np.concatenate((w, pw * qv + qw * pv + np.cross(pv, qv)), axis=-1)


def ref_dqmul(a, b):
    """Dual-quaternion product (r_a + eps d_a)(r_b + eps d_b) on (..., 8)."""
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    ra, da, rb, db = a[..., :4], a[..., 4:], b[..., :4], b[..., 4:]
    return np.concatenate((ref_qmul(ra, rb), ref_qmul(ra, db) + ref_qmul(da, rb)), axis=-1)


CONJUGATE = np.array([1.0, -1.0, -1.0, -1.0, 1.0, -1.0, -1.0, -1.0])  # the inverse of a unit


def ref_screw_power(rel, t):
    """``rel**t`` of unit dual quaternions whose rotation is not small, from the screw form
    ``cos(H) + sin(H) L`` with dual half-angle ``H = h + eps d`` and dual axis ``L = l + eps m``."""
    w, v, dw, dv = rel[..., 0], rel[..., 1:4], rel[..., 4], rel[..., 5:]
    s = np.linalg.norm(v, axis=-1)
    h, axis = np.arctan2(s, w), v / s[..., None]
    d = -dw / s
    moment = (dv - (d * w)[..., None] * axis) / s[..., None]
    c, sn = np.cos(t * h), np.sin(t * h)
    real = np.concatenate((c[..., None], sn[..., None] * axis), axis=-1)
    dual_w = -t * d * sn
    dual_v = (t * d * c)[..., None] * axis + sn[..., None] * moment
    return np.concatenate((real, dual_w[..., None], dual_v), axis=-1)


def ref_align(q, axis=0):
    """Negate elements along ``axis`` one by one so each real part has a non-negative dot with
    the (already aligned) previous one."""
    q = np.moveaxis(np.array(q, dtype=float), axis, 0)
    for i in range(1, len(q)):
        flip = np.sum(q[i, ..., :4] * q[i - 1, ..., :4], axis=-1) < 0.0
        q[i][flip] *= -1.0
    return np.moveaxis(q, 0, axis)


def ref_kernel(method, a, b, t):
    t = np.asarray(t, dtype=float)
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    shape = np.broadcast_shapes(a.shape[:-1], t.shape)
    a, b = np.broadcast_to(a, (*shape, 8)), np.broadcast_to(b, (*shape, 8))
    t = np.broadcast_to(t, shape)
    if method == "lerp":
        return a + t[..., None] * (b - a)
    # the short way: b turned towards a (pytransform3d interpolates the given signs)
    b = b * np.where(np.sum(a[..., :4] * b[..., :4], axis=-1) < 0.0, -1.0, 1.0)[..., None]
    if method == "dlb":
        return ref_normalize(a + t[..., None] * (b - a))
    flat = ptr.dual_quaternions_sclerp(a.reshape(-1, 8), b.reshape(-1, 8), t.reshape(-1))
    return ref_normalize(flat.reshape(*shape, 8))


def ref_de_casteljau(p, t, method):
    """(n, *B, 8) at (k,) -> (k, *B, 8), every level on the whole grid."""
    tt = t.reshape(-1, *([1] * (p.ndim - 2)))
    level = p[:, None]
    for _ in range(p.shape[0] - 1):
        level = ref_kernel(method, level[:-1], level[1:], tt)
    return np.broadcast_to(level[0], (len(t), *p.shape[1:]))


def ref_de_boor(p, knots, degree, t, method):
    n_ext = p.shape[0]
    u = knots[degree] + t * (knots[n_ext] - knots[degree])
    span = np.clip(np.searchsorted(knots, u, side="right") - 1, degree, n_ext - 1)
    out = np.empty((len(t), *p.shape[1:]))
    for i, (ui, s) in enumerate(zip(u, span, strict=True)):  # one sample at a time, textbook
        d = [p[s - degree + j] for j in range(degree + 1)]
        for r in range(1, degree + 1):
            for j in range(degree, r - 1, -1):
                left, right = knots[s - degree + j], knots[s + 1 + j - r]
                d[j] = ref_kernel(method, d[j - 1], d[j], (ui - left) / (right - left))
        out[i] = d[degree]
    return out


def ref_knots(n, p, knots, closed):
    """The knot vectors of dqcad's documented contract, built here from their definitions."""
    if not closed:
        if knots is None:  # clamped uniform: p + 1 zeros, n - p - 1 even inner knots, p + 1 ones
            return np.r_[np.zeros(p), np.linspace(0.0, 1.0, n - p + 1), np.ones(p)]
        return np.asarray(knots, dtype=float)
    breaks = np.linspace(0.0, 1.0, n + 1) if knots is None else np.asarray(knots, dtype=float)
    period = breaks[-1] - breaks[0]  # one period, extended by p spans periodically each side
    return np.r_[breaks[-1 - p : -1] - period, breaks, breaks[1 : p + 1] + period]


def ref_bspline(q, t, degree, knots, closed, method):
    full = ref_knots(q.shape[0], degree, knots, closed)
    if closed:
        q = np.concatenate((q, q[:degree]), axis=0)
        t = np.mod(t, 1.0)
        if method == "lerp":  # the periodic extension is sign-aligned again
            q = ref_align(q, axis=0)
    return ref_de_boor(q, full, degree, t, method)


def same(a, b):
    """Largest component difference up to the sign of each dual quaternion."""
    a, b = np.asarray(a), np.asarray(b)
    return float(np.minimum(np.abs(a - b).max(axis=-1), np.abs(a + b).max(axis=-1)).max())


def scale(*qs):
    """L = max(1, max |t|) of the inputs: tolerances carry length units."""
    return max(1.0, *(float(np.abs(dqcad.DualQuaternion(q).translation).max()) for q in qs))


# ---- input families --------------------------------------------------------------------------


def frames(rng, n, translation=10.0, spread=None):
    """Random unit frames; ``spread`` limits how far the rotations are from the identity."""
    r = rng.normal(size=(n, 4))
    if spread is not None:
        r[:, 0] = 1.0 / spread
    return dqcad.DualQuaternion.from_quaternion(r, rng.normal(size=(n, 3)) * translation)._data


def relative(rng, a, angle, translation):
    n = len(a)
    step = dqcad.DualQuaternion.from_axis_angle(
        rng.normal(size=(n, 3)),
        np.full(n, angle),
        translation=rng.normal(size=(n, 3)) * translation,
    )._data
    return ref_dqmul(a, step)


CASES = {
    "random": lambda rng, a: frames(rng, len(a)),
    "tiny angle 1e-9": lambda rng, a: relative(rng, a, 1e-9, 10.0),
    "small angle 1e-4": lambda rng, a: relative(rng, a, 1e-4, 10.0),
    "series edge below": lambda rng, a: relative(rng, a, 0.0199, 10.0),
    "series edge above": lambda rng, a: relative(rng, a, 0.0201, 10.0),
    "pure translation": lambda rng, a: ref_dqmul(
        a, dqcad.DualQuaternion.from_translation(rng.normal(size=(len(a), 3)) * 10)._data
    ),
    "identity": lambda rng, a: a.copy(),
    "near 180": lambda rng, a: relative(rng, a, np.pi - 1e-7, 10.0),
    "beyond 180 (short way)": lambda rng, a: relative(rng, a, np.pi + 0.3, 10.0),
    "large translation 1e3": lambda rng, a: relative(rng, a, 1.0, 1e3),
}


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("case", list(CASES))
def test_sclerp_matches_reference(rng, case, mode):
    a = frames(rng, 3000, translation=100.0 if "1e3" in case else 10.0)
    b = CASES[case](rng, a)
    t = np.r_[0.0, 1.0, 0.5, rng.random(len(a) - 3)]
    with fp.accel(mode):
        got = fp.interpolate(a, b, t, "sclerp")
    tol = 1e-12 * scale(a, b)
    assert same(got, ref_kernel("sclerp", a, b, t)) < tol
    assert same(got[:2], np.stack((a[0], b[1]))) < tol  # endpoints interpolate
    rn = np.linalg.norm(got[:, :4], axis=-1)
    assert np.abs(rn - 1.0).max() < 1e-15 * 4
    assert np.abs(np.sum(got[:, :4] * got[:, 4:], axis=-1)).max() < 1e-15 * scale(a, b) * 4


@settings(max_examples=60, deadline=None)
@given(
    # At 180 degrees two screws are equally short and rounding picks either (its own test covers
    # that), so the angles stop a millionth short of it.
    log_angle=st.floats(-12.0, np.log10(np.pi * (1.0 - 1e-6))),
    log_length=st.floats(-3.0, 3.0),
    t=st.floats(-0.5, 1.5),
    seed=st.integers(0, 2**32 - 1),
)
def test_sclerp_matches_reference_across_scales(log_angle, log_length, t, seed):
    rng = np.random.default_rng(seed)
    a = frames(rng, 8, translation=10.0**log_length)
    b = relative(rng, a, 10.0**log_angle, 10.0**log_length)
    tt = np.full(8, t)
    with fp.accel("numpy"):
        got = fp.interpolate(a, b, tt, "sclerp")
    assert same(got, ref_kernel("sclerp", a, b, tt)) < 1e-12 * scale(a, b)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("method", ["dlb", "sclerp"])
def test_exactly_180_degrees_takes_the_reference_choice(method, mode):
    # Two screws are equally short (MATH.md): either is right, but every path picks the same.
    a = dqcad.DualQuaternion.from_translation([[1.0, 2.0, 3.0]] * 4)._data
    b = np.zeros((4, 8))
    b[:, 3] = [1.0, -1.0, 1.0, -1.0]  # 180 degrees about z: w = 0 exactly
    b[:, 0] = [0.0, 0.0, -0.0, -0.0]
    b = ref_dqmul(dqcad.DualQuaternion.from_translation([[0.0, 5.0, 0.0]] * 4)._data, b)
    t = np.array([0.25, 0.5, 0.75, 0.3])
    with fp.accel(mode):
        got = np.asarray(getattr(dqcad, method)(a, b, t))
    if method == "dlb":
        want = ref_kernel(method, a, b, t)
    else:  # the screw of a* b as given (w = +-0 is not turned); pytransform3d may pick the other
        want = ref_dqmul(a, ref_screw_power(ref_dqmul(a * CONJUGATE, b), t))
    assert np.abs(got - want).max() < 1e-12 * 10


def pt_sclerp(a, b, t):
    import pytransform3d.transformations as pt

    b = b if a[:4] @ b[:4] >= 0.0 else -b  # pytransform3d does not take the short way itself
    return pt.dual_quaternion_sclerp(a, b, t)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(
    "case",
    [
        "random",
        "tiny angle 1e-9",
        "small angle 1e-4",
        "near 180",
        "large translation 1e3",
        "pure translation",
    ],
)
def test_sclerp_matches_pytransform3d(rng, case, mode):
    a = frames(rng, 60, translation=100.0 if "1e3" in case else 10.0)
    b = CASES[case](rng, a)
    t = rng.uniform(-0.25, 1.25, len(a))  # extrapolation too
    with fp.accel(mode):
        got = fp.interpolate(a, b, t, "sclerp")
    want = np.array([pt_sclerp(a[i], b[i], t[i]) for i in range(len(a))])
    assert same(got, want) < 1e-12 * scale(a, b)


@pytest.mark.parametrize("mode", MODES)
def test_sclerp_is_sign_invariant_and_broadcasts(rng, mode):
    a = frames(rng, 5).reshape(5, 1, 8)
    b = frames(rng, 4).reshape(1, 4, 8)
    t = rng.random((5, 4))
    with fp.accel(mode):
        got = np.asarray(dqcad.sclerp(a, b, t))
        flipped = np.asarray(dqcad.sclerp(-a, -b, t))
        scalar_t = np.asarray(dqcad.sclerp(a[0, 0], b, 0.3))
    assert got.shape == (5, 4, 8)
    want = ref_kernel("sclerp", *np.broadcast_arrays(a, b), t)
    assert same(got, want) < 1e-12 * scale(a, b)
    assert same(flipped, got) < 1e-12 * scale(a, b)
    assert scalar_t.shape == (1, 4, 8)
    assert same(scalar_t, ref_kernel("sclerp", a[0, 0], b, np.full((1, 4), 0.3))) < 1e-11


@pytest.mark.parametrize("method", METHODS)
def test_chunk_boundaries_do_not_matter(rng, monkeypatch, method):
    a, b = frames(rng, 101), frames(rng, 101)
    t = rng.random(101)
    whole = fp.interpolate(a, b, t, method)
    monkeypatch.setattr(fp, "CHUNK", 7)
    with fp.accel("numpy"):
        tiled = fp.interpolate(a, b, t, method)
        curve = fp.de_casteljau(frames(rng, 5)[:, None].repeat(13, axis=1), t[:17], method)
    np.testing.assert_array_equal(tiled, whole)
    assert curve.shape == (17, 13, 8)


def test_empty_batches(rng):
    a = frames(rng, 3)
    assert fp.interpolate(a[:0], a[:0], np.zeros(0), "sclerp").shape == (0, 8)
    assert fp.de_casteljau(a, np.zeros(0), "sclerp").shape == (0, 8)
    assert fp.de_casteljau(a[:, None].repeat(2, axis=1), np.zeros(0), "dlb").shape == (0, 2, 8)
    knots = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])  # clamped, degree 2, 3 frames
    assert fp.de_boor(a[:, None][:, :0], knots, 2, np.zeros(4), "sclerp").shape == (4, 0, 8)


# ---- evaluators ----------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("method", METHODS)
def test_bezier_curve_matches_reference(rng, method, mode):
    control = frames(rng, 6, translation=50.0, spread=0.2 if method == "lerp" else None)
    t = np.r_[0.0, 1.0, rng.random(300)]
    with fp.accel(mode):
        got = np.asarray(dqcad.bezier_curve(control, t, method=method))
    want = ref_de_casteljau(ref_normalize(control), t, method)
    tol = 1e-12 * scale(control)
    assert (np.abs(got - want).max() if method == "lerp" else same(got, want)) < tol


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(
    "degree, knots, closed",
    [
        (3, None, False),
        (2, [0, 0, 0, 0.1, 0.5, 0.5, 0.9, 1, 1, 1], False),
        (3, None, True),
        (1, None, False),
        (2, [0.0, 0.5, 1.0, 2.0, 2.5, 4.0, 4.5, 5.0], True),
    ],
)
def test_bspline_curve_matches_reference(rng, method, mode, degree, knots, closed):
    control = frames(rng, 7, translation=50.0, spread=0.2 if method == "lerp" else None)
    t = np.r_[0.0, 1.0, 0.5, rng.random(200)]
    with fp.accel(mode):
        got = np.asarray(
            dqcad.bspline_curve(
                control, t, degree=degree, knots=knots, closed=closed, method=method
            )
        )
    want = ref_bspline(ref_normalize(control), t, degree, knots, closed, method)
    assert same(got, want) < 1e-12 * scale(control)


@pytest.mark.parametrize("chunk", [None, 50])
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("method", METHODS)
def test_bezier_surface_matches_reference(rng, monkeypatch, method, mode, chunk):
    if chunk is not None:
        monkeypatch.setattr(fp, "CHUNK", chunk)  # tiles narrower than a grid row
    spread = 0.2 if method == "lerp" else None
    net = frames(rng, 12, translation=20.0, spread=spread).reshape(4, 3, 8)
    u, v = rng.random(33), np.r_[0.0, rng.random(70), 1.0]
    with fp.accel(mode):
        got = np.asarray(dqcad.bezier_surface(net, u, v, method=method))
    q = ref_normalize(net)
    if method == "lerp":
        q = ref_align(ref_align(q, axis=0), axis=1)
    rows = ref_de_casteljau(np.swapaxes(q, 0, 1), v, method)
    want = ref_de_casteljau(np.swapaxes(rows, 0, 1), u, method)
    assert got.shape == (33, 72, 8)
    assert same(got, want) < 1e-12 * scale(net)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("closed", [(False, False), (True, False), (False, True)])
def test_bspline_surface_matches_reference(rng, method, mode, closed):
    spread = 0.2 if method == "lerp" else None
    net = frames(rng, 30, translation=20.0, spread=spread).reshape(5, 6, 8)
    u, v = rng.random(9), rng.random(11)
    with fp.accel(mode):
        got = np.asarray(
            dqcad.bspline_surface(net, u, v, degree=(2, 3), closed=closed, method=method)
        )
    q = ref_normalize(net)
    if method == "lerp":
        q = ref_align(ref_align(q, axis=0), axis=1)
    cols = np.swapaxes(q, 0, 1)
    rows = np.swapaxes(ref_bspline(cols, v, 3, None, closed[1], method), 0, 1)
    want = ref_bspline(rows, u, 2, None, closed[0], method)
    assert same(got, want) < 1e-12 * scale(net)


def test_degree_31_stays_unit(rng):
    """Every level renormalises: no drift even at high degree, on both paths."""
    control = frames(rng, 32, translation=10.0)
    t = rng.random(64)
    for mode in ["numpy", "numba"] if HAVE_NUMBA else ["numpy"]:
        with fp.accel(mode):
            got = np.asarray(dqcad.bezier_curve(control, t))
        assert np.abs(np.linalg.norm(got[:, :4], axis=-1) - 1).max() < 1e-14
        assert np.abs(np.sum(got[:, :4] * got[:, 4:], axis=-1)).max() < 1e-13
        assert same(got, ref_de_casteljau(control, t, "sclerp")) < 1e-11 * scale(control)


# ---- memory ----------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
def test_memory_beyond_the_output_is_bounded(rng, mode):
    n = 200_000
    a, b, t = rng.normal(size=(n, 8)), rng.normal(size=(n, 8)), rng.random(n)  # not unit
    net = frames(rng, 16).reshape(4, 4, 8)
    u = np.linspace(0.0, 1.0, 400)
    with fp.accel(mode):
        dqcad.sclerp(a[:5000], b[:5000], t[:5000])  # load the compiled kernels first
        tracemalloc.start()
        dqcad.sclerp(a, b, t)
        _, peak_pairs = tracemalloc.get_traced_memory()
        tracemalloc.reset_peak()
        dqcad.bezier_surface(net, u, u)
        _, peak_grid = tracemalloc.get_traced_memory()
        tracemalloc.stop()
    # no normalised copies of the inputs (128 bytes per sample): chunks of constant size only
    assert (peak_pairs - 64 * n) / n < 50
    assert (peak_grid - 64 * u.size**2) / u.size**2 < 100


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("method", ["dlb", "sclerp"])
def test_large_public_calls_normalise_their_inputs(rng, method, mode):
    a, b = frames(rng, 6000), frames(rng, 6000)
    t = rng.random(6000)
    with fp.accel(mode):
        got = np.asarray(getattr(dqcad, method)(a * 3.0, -0.5 * b, t))
    assert same(got, ref_kernel(method, a, b, t)) < 1e-12 * scale(a, b)


@pytest.mark.parametrize(
    "index, value, match",
    [
        ((4321, 1), np.nan, "finite first dual quaternions.*index 4321"),
        ((17, 6), -np.inf, "finite first dual quaternions.*index 17"),
        ((999, slice(0, 4)), 0.0, "zero quaternion at index 999"),
    ],
)
def test_large_bad_inputs_are_located(rng, index, value, match):
    a = frames(rng, 5000).copy()
    a[index] = value
    with pytest.raises(InputError, match=match):
        dqcad.sclerp(a, frames(rng, 5000), 0.5)


# ---- dispatch policy -------------------------------------------------------------------------


def test_small_work_stays_on_numpy(monkeypatch):
    monkeypatch.setattr(fp, "_kernels", None)
    monkeypatch.setattr(fp, "_loader", None)
    monkeypatch.setattr(fp, "_spent", 0.0)
    with fp.accel("auto"):
        assert fp.compiled_for(10) is None
        # below the load budget no loader starts, however often
        for _ in range(3):
            assert fp.compiled_for(int(0.5 * fp.LOAD_AFTER / fp._numpy_cost)) is None
        assert fp._loader is None


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba (the 'fast' extra) is not installed")
def test_auto_loads_the_compiled_path_in_the_background_when_it_pays():
    code = (
        "import sys, threading, numpy as np, dqcad, dqcad._compiled as fp\n"
        "print('after import', 'numba' in sys.modules, threading.active_count())\n"
        "rng = np.random.default_rng(1)\n"
        "n = 200_000\n"
        "a, b = (dqcad.DualQuaternion.from_quaternion(rng.normal(size=(n, 4)), rng.normal(\n"
        "    size=(n, 3))) for _ in range(2))\n"
        "t = rng.random(n)\n"
        "first = dqcad.sclerp(a, b, t)\n"
        "with fp.accel('numpy'):\n"
        "    ref = dqcad.sclerp(a, b, t)\n"
        "for calls in range(1000):  # the numpy time spent reaches the load budget\n"
        "    if fp._loader is not None:\n"
        "        break\n"
        "    dqcad.sclerp(a, b, t)\n"
        "fp._loader.join()\n"
        "print('loaded', fp._kernels is not None, fp._break_even >= fp.MIN_COMPILED)\n"
        "d = np.abs(np.asarray(dqcad.sclerp(a, b, t)) - np.asarray(ref)).max()\n"
        "print('same', d < 1e-12, np.abs(np.asarray(first) - np.asarray(ref)).max() < 1e-12)\n"
    )
    result = run(code, DQCAD_ACCEL="auto")
    assert result.returncode == 0, result.stderr
    assert result.stdout.split("\n")[:3] == [
        "after import False 1",
        "loaded True True",
        "same True True",
    ]


def test_bad_accel_mode():
    with pytest.raises(InputError, match=r"acceleration mode .* got 'fastest'"):
        with fp.accel("fastest"):
            pass


def run(code, **env):
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, **env},
    )


def test_import_and_small_models_do_not_import_numba():
    code = (
        "import sys, numpy as np, dqcad\n"
        "net = dqcad.DualQuaternion.identity((4, 4))\n"
        "dqcad.bezier_surface(net, np.linspace(0, 1, 64), np.linspace(0, 1, 64))\n"
        "dqcad.sclerp(dqcad.DualQuaternion.identity(1000), dqcad.DualQuaternion.identity(1), 0.5)\n"
        "print('numba' in sys.modules)\n"
    )
    result = run(code, DQCAD_ACCEL="auto")
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "False"


def test_bad_accel_environment_variable():
    code = "import dqcad, numpy as np\ndqcad.sclerp(np.eye(8)[0], np.eye(8)[0], np.zeros(10))"
    result = run(code, DQCAD_ACCEL="gpu")
    assert result.returncode != 0
    assert "expected the environment variable DQCAD_ACCEL in" in result.stderr
    assert "got 'gpu'" in result.stderr


def test_forced_numba_without_numba_names_the_extra():
    code = (
        "import sys\nsys.modules['numba'] = None\n"
        "import dqcad, numpy as np\n"
        "from dqcad.errors import MissingDependencyError\n"
        "try:\n    dqcad.bezier_curve(np.eye(8)[[0, 0]], [0.5])\n"
        "except MissingDependencyError as e:\n    print('raised:', e)\n"
    )
    result = run(code, DQCAD_ACCEL="numba")
    assert result.returncode == 0, result.stderr
    assert "raised: expected numba for DQCAD_ACCEL=numba" in result.stdout
    assert "dqcad[fast]" in result.stdout
    assert issubclass(MissingDependencyError, ImportError)


@pytest.mark.parametrize("mode", ["auto", "numba"])
def test_a_broken_numba_falls_back_or_says_so(tmp_path, mode):
    broken = tmp_path / "numba"
    broken.mkdir()
    (broken / "__init__.py").write_text("raise ImportError('built for another numpy')\n")
    code = (
        "import warnings, numpy as np, dqcad, dqcad._compiled as fp\n"
        "from dqcad.errors import MissingDependencyError\n"
        "fp.LOAD_AFTER = 0.0\n"
        "net = dqcad.DualQuaternion.identity((4, 4))\n"
        "try:\n"
        "    with warnings.catch_warnings(record=True) as caught:\n"
        "        warnings.simplefilter('always')\n"
        "        dqcad.bezier_surface(net, [0.5], [0.5])  # starts the loader (auto)\n"
        "        if fp._loader is not None:\n"
        "            fp._loader.join()\n"
        "        grid = dqcad.bezier_surface(net, np.linspace(0, 1, 8), [0.5])\n"
        "    print(grid.shape, [str(w.message) for w in caught])\n"
        "except MissingDependencyError as e:\n"
        "    print('raised:', e)\n"
    )
    env = {"PYTHONPATH": f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    result = run(code, DQCAD_ACCEL=mode, **env)
    assert result.returncode == 0, result.stderr
    if mode == "auto":
        assert result.stdout.startswith("(8, 1) ")
        assert "failed to load (built for another numpy); using the numpy path" in result.stdout
    else:
        assert "raised: expected a working numba for DQCAD_ACCEL=numba" in result.stdout


# ---- LERP sign warnings look at what blends together -------------------------------------------


def turning(angles_deg, radius=20.0):
    a = np.deg2rad(np.asarray(angles_deg, dtype=float))
    positions = np.c_[radius * np.cos(a), radius * np.sin(a), np.zeros(len(a))]
    return dqcad.DualQuaternion.from_axis_angle([0.0, 0.0, 1.0], a, translation=positions)


def test_lerp_bspline_warns_only_within_a_span():
    ring = turning(np.arange(12) * 30.0)  # 330 degrees in all, 30 between neighbours
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dqcad.bspline_curve(ring, [0.0, 0.5], degree=3, closed=True, method="lerp")
        dqcad.bspline_curve(ring, [0.0, 0.5], degree=3, method="lerp")
    with pytest.warns(SignWarning, match=r"frames 0 and 11"):  # a Bézier blends them all
        dqcad.bezier_curve(ring, [0.5], method="lerp")
    wide = turning([0.0, 100.0, 200.0, 210.0, 220.0])  # frames 0..2 of one span cross 180
    with pytest.warns(SignWarning, match=r"frames 0 and 2"):
        dqcad.bspline_curve(wide, [0.5], degree=2, method="lerp")
    seam = turning([0.0, 50.0, 100.0, 150.0, 200.0])  # open spans turn 100 degrees at most
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dqcad.bspline_curve(seam, [0.5], degree=2, method="lerp")
    with pytest.warns(
        SignWarning, match=r"frames (3 and 0|4 and 1)"
    ):  # 210 degrees across the seam
        dqcad.bspline_curve(seam, [0.5], degree=2, closed=True, method="lerp")


def test_lerp_bspline_surface_warns_only_within_a_block():
    rows = [np.asarray(turning(np.arange(8) * 45.0)) for _ in range(4)]
    tube = np.stack(rows)  # closed in v, neighbours 45 degrees apart
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dqcad.bspline_surface(
            tube, [0.5], [0.5], degree=(3, 3), closed=(False, True), method="lerp"
        )
    with pytest.warns(SignWarning, match=r"frames \(\d, \d\) and \(\d, \d\)"):
        dqcad.bspline_surface(
            tube, [0.5], [0.5], degree=(3, 5), closed=(False, True), method="lerp"
        )


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba (the 'fast' extra) is not installed")
def test_a_forked_child_stays_on_numpy_in_auto_mode():
    code = (
        "import os, numpy as np, dqcad, dqcad._compiled as fp\n"
        "with fp.accel('numba'):\n"
        "    dqcad.sclerp(np.eye(8)[[0, 0]], np.eye(8)[[0, 0]], [0.5, 0.5])\n"
        "fp._break_even = 0.0  # the parent would use the loaded kernels for any call\n"
        "print('parent', fp.compiled_for(10**6) is not None, flush=True)\n"
        "pid = os.fork()\n"
        "if pid == 0:\n"
        "    ok = fp.compiled_for(10**6) is None and fp._loader is None\n"
        "    fp._spent = 1e9  # past any load budget: still no loader in the child\n"
        "    ok = ok and fp.compiled_for(10**6) is None and fp._loader is None\n"
        "    print('child', ok, flush=True)\n"
        "    os._exit(0)\n"
        "os.waitpid(pid, 0)\n"
    )
    result = run(code, DQCAD_ACCEL="auto")
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["parent", "True", "child", "True"]
