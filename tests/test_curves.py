"""Bézier and B-spline frame curves against reference evaluators written here, and MATH.md's
properties: endpoints, reversal, translation/rotation-only nets, signs, helices, drift, tangents."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pytransform3d.rotations as pr
import pytransform3d.transformations as pt
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline
from scipy.special import comb

from dqcad import DualQuaternion, InputError, bezier_curve, bspline_curve, curve_velocity
from dqcad.curves import SignWarning

METHODS = ("lerp", "dlb", "sclerp")
T = np.linspace(0.0, 1.0, 17)


# ---- reference evaluators (independent of dqcad) -------------------------------------------


def bernstein(n: int, t: np.ndarray) -> np.ndarray:
    """Bernstein basis ``(k, n + 1)`` of degree ``n``."""
    i = np.arange(n + 1)
    return comb(n, i) * t[:, None] ** i * (1 - t[:, None]) ** (n - i)


def align(q: np.ndarray) -> np.ndarray:
    """Flip each element of ``q`` (n, d) towards the previous one (consecutive dots >= 0)."""
    q = np.array(q, dtype=float)
    for i in range(1, len(q)):
        if np.dot(q[i, :4], q[i - 1, :4]) < 0:
            q[i] = -q[i]
    return q


def step_sclerp(a, b, t):
    return pt.dual_quaternion_sclerp(a, b, t)


def make_step_dlb(normalize):
    def step(a, b, t):
        if np.dot(a[:4], b[:4]) < 0:
            b = -b
        return normalize((1 - t) * a + t * b)

    return step


def de_casteljau(points: np.ndarray, t: float, step) -> np.ndarray:
    level = list(points)
    while len(level) > 1:
        level = [step(level[i], level[i + 1], t) for i in range(len(level) - 1)]
    return level[0]


def de_boor(points: np.ndarray, knots: np.ndarray, degree: int, t: float, step) -> np.ndarray:
    """de Boor's triangle with ``step`` as the blend; ``t`` in [0, 1] maps onto the knot domain."""
    n = len(points)
    u = knots[degree] + t * (knots[n] - knots[degree])
    k = int(np.searchsorted(knots, u, side="right") - 1)
    k = min(max(k, degree), n - 1)
    d = [points[j + k - degree] for j in range(degree + 1)]
    for r in range(1, degree + 1):
        for j in range(degree, r - 1, -1):
            left = knots[j + k - degree]
            alpha = (u - left) / (knots[j + 1 + k - r] - left)
            d[j] = step(d[j - 1], d[j], alpha)
    return d[degree]


def periodic(points: np.ndarray, degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Uniform periodic B-spline as an open one: wrapped control points and extended knots."""
    n = len(points)
    ext = np.array([points[i % n] for i in range(n + degree)])
    knots = (np.arange(n + 2 * degree + 1) - degree) / n
    return ext, knots


def positions(dq) -> np.ndarray:
    return DualQuaternion(dq).translation


def curve_frames(control, t, method, kind="bezier", **kw):
    if kind == "bezier":
        return bezier_curve(control, t, method=method)
    return bspline_curve(control, t, method=method, **kw)


def twist_rate(frame0: DualQuaternion, evaluate, t0: float, sign: float) -> np.ndarray:
    """Body twist d/dt log(P(t0)^-1 P(t)) at ``t0`` from one side, Richardson-extrapolated."""

    def quotient(h):
        return (frame0.inv() * evaluate(t0 + sign * h)).log() / (sign * h)

    h = 1e-4
    return 2.0 * quotient(h / 2) - quotient(h)  # the error is O(h): one Richardson step


# ---- against reference De Casteljau / de Boor -----------------------------------------------


@pytest.mark.parametrize("n", [3, 4, 6])
def test_bezier_sclerp_matches_pytransform3d_de_casteljau(rng, oracle, n):
    control = oracle.random_frames(rng, n, scale=100)
    got = bezier_curve(control, T, method="sclerp")
    expected = [de_casteljau(control, t, step_sclerp) for t in T]
    assert oracle.same_transform(got, expected) < 1e-12 * 100


@pytest.mark.parametrize("n", [3, 4, 6])
def test_bezier_dlb_matches_reference(rng, oracle, n):
    control = oracle.random_frames(rng, n, scale=100)
    got = bezier_curve(control, T, method="dlb")
    step = make_step_dlb(oracle.normalize)
    expected = [de_casteljau(control, t, step) for t in T]
    assert oracle.same_transform(got, expected) < 1e-12 * 100

    # Dividing by |q_r| alone (MATH.md pitfall 7) gives another curve: the check discriminates.
    def divide_only(a, b, t):
        blend = (1 - t) * a + t * (b if np.dot(a[:4], b[:4]) >= 0 else -b)
        return blend / np.linalg.norm(blend[:4])

    wrong = [de_casteljau(control, t, divide_only) for t in T]
    assert np.abs(oracle.matrices(oracle.normalize(wrong)) - got.as_matrix()).max() > 1e-4


def test_bezier_lerp_is_the_bernstein_sum_of_the_aligned_net(rng, oracle):
    control = oracle.random_frames(rng, 4, max_angle=1.2, scale=100)
    control[2] *= -1.0
    aligned = align(oracle.normalize(control))
    expected = bernstein(3, T) @ aligned
    got = np.asarray(bezier_curve(control, T, method="lerp"))
    sign = np.sign(np.sum(got[:, :4] * expected[:, :4], axis=1))[:, None]
    np.testing.assert_allclose(got * sign, expected, atol=1e-13 * 100)
    np.testing.assert_allclose(
        bezier_curve(control, T, method="lerp").as_matrix(),
        oracle.matrices(oracle.normalize(expected)),
        atol=1e-12 * 100,
    )


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("degree", [1, 2, 3])
def test_bspline_matches_reference_de_boor_with_non_uniform_knots(rng, oracle, method, degree):
    n = 6
    control = oracle.random_frames(rng, n, max_angle=1.5, scale=50)
    if method == "lerp":
        control = align(control)
    inner = np.sort(rng.uniform(0.0, 3.0, size=n - degree - 1))
    # A domain of [5, 8], not [0, 1]: the evaluators map it onto t in [0, 1].
    knots = 5.0 + np.r_[np.zeros(degree + 1), inner, np.full(degree + 1, 3.0)]
    got = bspline_curve(control, T, degree=degree, knots=knots, method=method)
    step = {
        "sclerp": step_sclerp,
        "dlb": make_step_dlb(oracle.normalize),
        "lerp": lambda a, b, t: (1 - t) * a + t * b,
    }[method]
    expected = [de_boor(control, knots, degree, t, step) for t in T]
    assert oracle.same_transform(got, expected) < 1e-12 * 50


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_closed_bspline_matches_periodic_reference(rng, oracle, method):
    control = oracle.random_frames(rng, 5, max_angle=1.5, scale=50)
    ext, knots = periodic(control, 3)
    step = {"sclerp": step_sclerp, "dlb": make_step_dlb(oracle.normalize)}[method]
    ts = np.linspace(0.0, 0.999, 13)
    got = bspline_curve(control, ts, degree=3, closed=True, method=method)
    expected = [de_boor(ext, knots, 3, t, step) for t in ts]
    assert oracle.same_transform(got, expected) < 1e-12 * 50


# ---- MATH.md properties --------------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", ["bezier", "bspline"])
def test_endpoints_interpolate(rng, oracle, method, kind):
    control = oracle.random_frames(rng, 6, max_angle=2.0, scale=1e3)
    frames = curve_frames(control, [0.0, 1.0], method, kind)
    assert oracle.same_transform(frames[0], control[0]) < 1e-12 * 1e3
    assert oracle.same_transform(frames[1], control[-1]) < 1e-12 * 1e3


@pytest.mark.parametrize("method", METHODS)
def test_two_point_curve_is_the_interpolant(rng, oracle, method):
    import dqcad

    a, b = oracle.random_frames(rng, 2, max_angle=2.5, scale=100)
    if method == "lerp" and np.dot(a[:4], b[:4]) < 0:
        b = -b
    interpolant = getattr(dqcad, method)(a, b, T)
    curve = bezier_curve(np.stack((a, b)), T, method=method)
    np.testing.assert_allclose(curve.as_matrix(), interpolant.as_matrix(), atol=1e-12 * 100)
    spline = bspline_curve(np.stack((a, b)), T, degree=1, method=method)
    np.testing.assert_allclose(spline.as_matrix(), interpolant.as_matrix(), atol=1e-12 * 100)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", ["bezier", "bspline"])
def test_reversing_the_control_points_reverses_t(rng, oracle, method, kind):
    control = oracle.random_frames(rng, 5, max_angle=1.5, scale=100)
    forward = curve_frames(control, T, method, kind).as_matrix()
    backward = curve_frames(control[::-1], 1.0 - T, method, kind).as_matrix()
    np.testing.assert_allclose(forward, backward, atol=1e-12 * 100)


@pytest.mark.parametrize("method", METHODS)
def test_translation_only_net_is_the_ordinary_bezier_of_positions(rng, method):
    rotation = DualQuaternion.from_axis_angle([1.0, 2.0, 3.0], 0.8)
    points = rng.normal(size=(5, 3)) * 100
    control = DualQuaternion.from_translation(points) * rotation
    frames = bezier_curve(control, T, method=method)
    np.testing.assert_allclose(frames.translation, bernstein(4, T) @ points, atol=1e-12 * 100)
    np.testing.assert_allclose(
        frames.as_rotation_matrix(),
        np.broadcast_to(rotation.as_rotation_matrix(), (len(T), 3, 3)),
        atol=1e-14,
    )


@pytest.mark.parametrize("method", METHODS)
def test_translation_only_bspline_is_scipys_bspline(rng, method):
    points = rng.normal(size=(7, 3)) * 100
    control = DualQuaternion.from_translation(points)
    knots = np.r_[0, 0, 0, 0, 0.5, 0.5, 1.5, 4.0, 4, 4, 4]
    frames = bspline_curve(control, T, degree=3, knots=knots, method=method)
    np.testing.assert_allclose(
        frames.translation, BSpline(knots, points, 3)(T * 4.0), atol=1e-12 * 100
    )
    ext, full = periodic(points, 2)
    ts = np.linspace(0.0, 1.0, 23)
    closed = bspline_curve(control, ts, degree=2, closed=True, method=method)
    np.testing.assert_allclose(
        closed.translation, BSpline(full, ext, 2, extrapolate="periodic")(ts), atol=1e-12 * 100
    )


def slerp_de_casteljau(quaternions, t):
    return de_casteljau(quaternions, t, lambda a, b, s: pr.quaternion_slerp(a, b, s, True))


def nlerp_de_casteljau(quaternions, t):
    def step(a, b, s):
        b = -b if np.dot(a, b) < 0 else b
        blend = (1 - s) * a + s * b
        return blend / np.linalg.norm(blend)

    return de_casteljau(quaternions, t, step)


@pytest.mark.parametrize(
    "method, reference", [("sclerp", slerp_de_casteljau), ("dlb", nlerp_de_casteljau)]
)
def test_rotation_only_net_about_origin_is_the_quaternion_de_casteljau(rng, method, reference):
    quaternions = rng.normal(size=(5, 4))
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    control = DualQuaternion.from_quaternion(quaternions)
    frames = bezier_curve(control, T, method=method)
    np.testing.assert_allclose(frames.translation, 0.0, atol=1e-14)
    expected = np.array([reference(quaternions, t) for t in T])
    expected *= np.where(expected[:, :1] < 0, -1.0, 1.0)
    np.testing.assert_allclose(frames.rotation, expected, atol=1e-13)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", ["bezier", "bspline"])
def test_negating_control_points_changes_nothing(rng, oracle, method, kind):
    # For LERP this holds because the net is sign-aligned once before evaluation.
    control = oracle.random_frames(rng, 6, max_angle=1.0, scale=100)
    flipped = control * np.array([1, -1, -1, 1, -1, 1])[:, None]
    np.testing.assert_allclose(
        curve_frames(flipped, T, method, kind).as_matrix(),
        curve_frames(control, T, method, kind).as_matrix(),
        atol=1e-12 * 100,
    )


def test_lerp_warns_when_the_net_spans_more_than_180_degrees():
    control = DualQuaternion.from_axis_angle([0.0, 0.0, 1.0], np.deg2rad([0.0, 100.0, 200.0]))
    with pytest.warns(SignWarning, match="180 degrees"):
        bezier_curve(control, T, method="lerp")


@pytest.mark.parametrize("method", METHODS)
def test_bspline_with_bezier_knots_is_the_bezier_curve(rng, oracle, method):
    control = oracle.random_frames(rng, 5, max_angle=1.5, scale=100)
    bezier = bezier_curve(control, T, method=method).as_matrix()
    knots = np.r_[np.zeros(5), np.ones(5)] * 2.0
    explicit = bspline_curve(control, T, degree=4, knots=knots, method=method).as_matrix()
    default = bspline_curve(control, T, degree=4, method=method).as_matrix()
    np.testing.assert_allclose(explicit, bezier, atol=1e-12 * 100)
    np.testing.assert_allclose(default, bezier, atol=1e-12 * 100)


@pytest.mark.parametrize("kind", ["bezier", "bspline"])
def test_two_frame_large_angle_sclerp_is_a_helix(kind):
    # 170 degrees about the z axis through (3, 4, 0), rising 50: a helix of constant pitch.
    axis_point = np.array([3.0, 4.0, 0.0])
    start = DualQuaternion.from_translation([10.0, 4.0, -5.0])
    rotate = DualQuaternion.from_axis_angle([0.0, 0.0, 1.0], np.deg2rad(170.0))
    end = (
        DualQuaternion.from_translation(axis_point + [0, 0, 50.0])
        * rotate
        * DualQuaternion.from_translation(-axis_point)
        * start
    )
    control = DualQuaternion.concatenate([start, end])
    frames = curve_frames(control, T, "sclerp", kind, degree=1)
    for offset in ([0.0, 0.0, 0.0], [1.0, -2.0, 3.0]):
        p = frames.transform_points(offset)
        radial = p[:, :2] - axis_point[:2]
        radius = np.linalg.norm(radial, axis=1)
        np.testing.assert_allclose(radius, radius[0], atol=1e-12 * 50)
        phase = np.unwrap(np.arctan2(radial[:, 1], radial[:, 0]))
        np.testing.assert_allclose(phase - phase[0], T * np.deg2rad(170.0), atol=1e-12)
        np.testing.assert_allclose(p[:, 2] - p[0, 2], T * 50.0, atol=1e-12 * 50)


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_drift_stays_tiny_at_degree_31(rng, oracle, method):
    control = oracle.random_frames(rng, 32, scale=1e3)
    ts = np.linspace(0.0, 1.0, 5)
    frames = bezier_curve(control, ts, method=method)
    size, dot = frames.norm_defects()
    assert size.max() < 1e-14
    assert dot.max() < 1e-12 * 1e3
    step = step_sclerp if method == "sclerp" else make_step_dlb(oracle.normalize)
    expected = [de_casteljau(control, t, step) for t in ts]
    assert oracle.same_transform(frames, expected) < 1e-10 * 1e3


@pytest.mark.parametrize("n", [2, 4, 7])
def test_sclerp_end_tangent_is_n_times_log_of_the_first_step(rng, oracle, n):
    control = DualQuaternion(oracle.random_frames(rng, n, max_angle=2.0, scale=20))
    degree = n - 1

    def evaluate(t):
        return bezier_curve(control, t, method="sclerp")

    start_rate = twist_rate(control[0], evaluate, 0.0, +1.0)
    np.testing.assert_allclose(
        start_rate, degree * (control[0].inv() * control[1]).log(), atol=1e-6 * 20
    )
    end_rate = twist_rate(control[-1], evaluate, 1.0, -1.0)
    np.testing.assert_allclose(
        end_rate, degree * (control[-2].inv() * control[-1]).log(), atol=1e-6 * 20
    )
    # The same through curve_velocity: world rates are the body twist rotated by R_0.
    linear, angular = curve_velocity(evaluate, [0.0])
    omega, v = np.split(degree * (control[0].inv() * control[1]).log(), 2)
    rotation = control[0].as_rotation_matrix()
    np.testing.assert_allclose(angular[0], rotation @ omega, atol=1e-6 * 20)
    np.testing.assert_allclose(linear[0], rotation @ v, atol=1e-6 * 20)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", ["bezier", "bspline"])
def test_bi_invariance_of_whole_curves(rng, oracle, method, kind):
    control = DualQuaternion(oracle.random_frames(rng, 5, max_angle=1.5, scale=50))
    c = DualQuaternion(oracle.random_frames(rng, scale=50))
    d = DualQuaternion(oracle.random_frames(rng, scale=50))
    left = (c * curve_frames(control, T, method, kind) * d).as_matrix()
    right = curve_frames(c * control * d, T, method, kind).as_matrix()
    np.testing.assert_allclose(left, right, atol=1e-12 * 150)


# ---- closed B-splines ------------------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("degree", [2, 3])
def test_closed_bspline_closes_exactly_with_continuous_derivative(rng, oracle, method, degree):
    control = oracle.random_frames(rng, 6, max_angle=1.0, scale=50)

    def evaluate(t):
        return bspline_curve(control, t, degree=degree, closed=True, method=method)

    ends = evaluate([0.0, 1.0])
    assert oracle.same_transform(ends[0], ends[1]) < 1e-12 * 50
    # One-sided derivatives at the seam, from after t = 0 and from before t = 1.
    after = curve_velocity(lambda t: evaluate(np.minimum(t, 0.5)), [0.0])
    before = curve_velocity(lambda t: evaluate(np.maximum(t, 0.5)), [1.0])
    np.testing.assert_allclose(after[0], before[0], atol=1e-6 * 50)
    np.testing.assert_allclose(after[1], before[1], atol=1e-6)
    assert np.linalg.norm(after[0]) > 1.0  # the check is not vacuous


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_closed_bspline_with_breakpoints_matches_periodic_reference(rng, oracle, method):
    control = oracle.random_frames(rng, 5, max_angle=1.5, scale=50)
    breaks = np.r_[0.0, np.sort(rng.uniform(0.0, 2.0, size=4)), 2.0]
    degree = 2
    ext = np.array([control[i % 5] for i in range(5 + degree)])
    knots = np.r_[breaks[5 - degree : 5] - 2.0, breaks, breaks[1 : degree + 1] + 2.0]
    step = {"sclerp": step_sclerp, "dlb": make_step_dlb(oracle.normalize)}[method]
    ts = np.linspace(0.0, 0.999, 13)
    got = bspline_curve(control, ts, degree=degree, knots=breaks, closed=True, method=method)
    expected = [de_boor(ext, knots, degree, t, step) for t in ts]
    assert oracle.same_transform(got, expected) < 1e-12 * 50


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("degree", [2, 3])
def test_closed_ring_of_frames_turning_a_full_circle(method, degree):
    # Twelve frames around a circle of radius 20, each turned by its angle about z: the path of a
    # torus sweep.  Consecutive frames are 30 degrees apart, so no method is ill-defined even
    # though the whole ring turns 360 degrees (the quaternions end at -q_0): no SignWarning.
    angles = np.arange(12) * 2 * np.pi / 12
    control = DualQuaternion.from_axis_angle(
        [0.0, 0.0, 1.0],
        angles,
        translation=np.c_[20 * np.cos(angles), 20 * np.sin(angles), np.zeros(12)],
    )
    ts = np.linspace(0.0, 1.0, 49)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        frames = bspline_curve(control, ts, degree=degree, closed=True, method=method)
    m = frames.as_matrix()
    np.testing.assert_allclose(m[0], m[-1], atol=1e-12 * 20)
    # By symmetry every sample lies in the XY plane, its x axis points radially outwards.
    np.testing.assert_allclose(m[:, 2, 3], 0.0, atol=1e-12 * 20)
    radial = m[:, :2, 3] / np.linalg.norm(m[:, :2, 3], axis=1, keepdims=True)
    np.testing.assert_allclose(m[:, :2, 0], radial, atol=1e-12)
    # Shifting the parameter by one control spacing maps the ring onto itself rotated by 30 deg.
    turn = DualQuaternion.from_axis_angle([0.0, 0.0, 1.0], 2 * np.pi / 12)
    shifted = bspline_curve(control, ts + 1 / 12, degree=degree, closed=True, method=method)
    np.testing.assert_allclose(shifted.as_matrix(), (turn * frames).as_matrix(), atol=1e-12 * 20)


@pytest.mark.parametrize("method", METHODS)
def test_closed_bspline_is_periodic_and_shift_invariant(rng, oracle, method):
    control = oracle.random_frames(rng, 5, max_angle=1.0, scale=50)
    ts = np.linspace(0.0, 1.0, 11)
    base = bspline_curve(control, ts, closed=True, method=method).as_matrix()
    shifted = bspline_curve(np.roll(control, 1, axis=0), ts + 1 / 5, closed=True, method=method)
    np.testing.assert_allclose(shifted.as_matrix(), base, atol=1e-12 * 50)
    wrapped = bspline_curve(control, ts - 2.0, closed=True, method=method)
    np.testing.assert_allclose(wrapped.as_matrix(), base, atol=1e-12 * 50)


@pytest.mark.parametrize("method", METHODS)
def test_bspline_local_control(rng, oracle, method):
    control = oracle.random_frames(rng, 8, max_angle=1.0, scale=50)
    moved = control.copy()
    moved[0] = oracle.random_frames(rng, max_angle=1.0, scale=50)
    # With clamped uniform knots (5 spans), frame 0 only influences the first span.
    ts = np.linspace(0.21, 1.0, 9)
    np.testing.assert_allclose(
        bspline_curve(moved, ts, method=method).as_matrix(),
        bspline_curve(control, ts, method=method).as_matrix(),
        atol=1e-12 * 50,
    )
    assert (
        oracle.same_transform(
            bspline_curve(moved, 0.1, method=method), bspline_curve(control, 0.1, method=method)
        )
        > 1e-3
    )


# ---- curve_velocity ---------------------------------------------------------------------------


def test_curve_velocity_of_a_screw_motion_is_analytic(rng, oracle):
    start = DualQuaternion(oracle.random_frames(rng, scale=100))
    end = DualQuaternion(oracle.random_frames(rng, scale=100))
    omega, v = np.split((start.inv() * end).log(), 2)

    def evaluate(t):
        return bezier_curve(DualQuaternion.concatenate([start, end]), t, method="sclerp")

    ts = np.array([0.0, 1e-5, 0.3, 0.5, 0.99999, 1.0])
    linear, angular = curve_velocity(evaluate, ts)
    rotation = start.as_rotation_matrix()
    # X(t) = exp(t xi): its origin p(t) moves with omega x p + v; the world sees R_start of it.
    relative = DualQuaternion.exp(ts[:, None] * np.r_[omega, v]).translation
    expected_linear = (rotation @ (np.cross(omega, relative) + v).T).T
    np.testing.assert_allclose(angular, np.broadcast_to(rotation @ omega, (6, 3)), atol=1e-7)
    np.testing.assert_allclose(linear, expected_linear, atol=1e-7 * 100)


def test_curve_velocity_wraps_around_on_closed_curves():
    # One full turn about the z axis through (2, 0, 0) while staying level: periodic and smooth.
    centre = np.array([2.0, 0.0, 0.0])

    def evaluate(t):
        turn = DualQuaternion.from_axis_angle([0.0, 0.0, 1.0], 2 * np.pi * np.asarray(t))
        return (
            DualQuaternion.from_translation(centre)
            * turn
            * DualQuaternion.from_translation(-centre)
        )

    ts = np.array([0.0, 1e-5, 0.5, 1.0 - 1e-5, 1.0])
    linear, angular = curve_velocity(evaluate, ts, closed=True)
    origin = evaluate(ts).translation
    omega = np.array([0.0, 0.0, 2 * np.pi])
    np.testing.assert_allclose(angular, np.broadcast_to(omega, (5, 3)), atol=1e-8)
    np.testing.assert_allclose(linear, np.cross(omega, origin - centre), atol=1e-8)


def test_curve_velocity_of_a_translation_bezier_is_the_hodograph(rng):
    points = rng.normal(size=(4, 3)) * 10
    control = DualQuaternion.from_translation(points)
    linear, angular = curve_velocity(lambda t: bezier_curve(control, t), T)
    np.testing.assert_allclose(linear, 3 * bernstein(2, T) @ np.diff(points, axis=0), atol=1e-7)
    np.testing.assert_allclose(angular, 0.0, atol=1e-9)


def test_curve_velocity_bad_input():
    control = DualQuaternion.from_translation([[0.0, 0, 0], [1.0, 0, 0]])

    def evaluate(t):
        return bezier_curve(control, t)

    with pytest.raises(InputError, match="finite curve parameters t.*index 1"):
        curve_velocity(evaluate, [0.0, np.nan])
    # Outside [0, 1] an open curve has no velocity: an error, not a silent zero.
    with pytest.raises(InputError, match=r"in \[0, 1\], got 1.5 at index 1"):
        curve_velocity(evaluate, [0.5, 1.5])
    with pytest.raises(InputError, match=r"in \[0, 1\], got -0.2 at index 0"):
        curve_velocity(evaluate, [-0.2])
    with pytest.raises(InputError, match="scalar or 1-D"):
        curve_velocity(evaluate, [[0.5]])


@pytest.mark.parametrize("step", [0.0, -1e-4, np.nan, np.inf, 0.5, "small"])
def test_curve_velocity_rejects_bad_steps(step):
    # A zero step divides by zero, a negative one flips the stencil, and 4 * 0.5 exceeds [0, 1].
    control = DualQuaternion.from_translation([[0.0, 0, 0], [1.0, 0, 0]])
    with pytest.raises(InputError, match="step"):
        curve_velocity(lambda t: bezier_curve(control, t), [0.5], step=step)


# ---- shapes, accepted inputs and bad input ----------------------------------------------------


def test_shapes_and_accepted_control_forms(rng, oracle):
    control = oracle.random_frames(rng, 4)
    as_matrices = oracle.matrices(control)
    assert bezier_curve(control, 0.5).shape == ()
    assert bezier_curve(control, [0.5]).shape == (1,)
    for form in (control, DualQuaternion(control), as_matrices, control.tolist()):
        np.testing.assert_allclose(
            bezier_curve(form, T).as_matrix(), bezier_curve(control, T).as_matrix(), atol=1e-12 * 10
        )
        np.testing.assert_allclose(
            bspline_curve(form, T).as_matrix(),
            bspline_curve(control, T).as_matrix(),
            atol=1e-12 * 10,
        )


GOOD = np.tile(np.eye(8)[0], (4, 1)) + np.c_[np.zeros((4, 5)), np.arange(12.0).reshape(4, 3)]


def with_value(index, value):
    control = GOOD.copy()
    control[index] = value
    return control


@pytest.mark.parametrize(
    "control, match",
    [
        (GOOD[:, :7], r"shape \(\.\.\., 8\), got \(4, 7\)"),
        (GOOD[0], r"shape \(n, 8\), got a single frame"),
        (GOOD[:1], "at least 2 control frames, got 1"),
        (GOOD.reshape(2, 2, 8), r"shape \(n, 8\), got \(2, 2, 8\)"),
        (with_value((2, 3), np.nan), "finite control frames.*index 2"),
        (with_value((3, 6), np.inf), "finite control frames.*index 3"),
        (with_value((1, slice(0, 4)), 0.0), "zero quaternion at index 1"),
        ("frames", "control frames"),
    ],
)
@pytest.mark.parametrize("evaluator", [bezier_curve, bspline_curve])
def test_bad_control_frames(control, match, evaluator):
    with pytest.raises(InputError, match=match):
        evaluator(control, T) if evaluator is bezier_curve else evaluator(control, T, degree=2)


def test_non_unit_control_frames_are_normalised(rng, oracle):
    control = oracle.random_frames(rng, 4, max_angle=1.0, scale=10)
    scaled = control * np.array([2.0, 0.5, 3.0, 1.0])[:, None]
    for method in METHODS:
        np.testing.assert_allclose(
            bezier_curve(scaled, T, method=method).as_matrix(),
            bezier_curve(control, T, method=method).as_matrix(),
            atol=1e-12 * 10,
        )


@pytest.mark.parametrize(
    "t, match",
    [
        ([0.5, 1.5], r"in \[0, 1\], got 1.5 at index 1"),
        ([-0.1], r"in \[0, 1\], got -0.1 at index 0"),
        ([[0.1, 0.2]], "scalar or 1-D"),
        ([0.2, np.nan], "finite curve parameters"),
        ("half", "curve parameters"),
    ],
)
@pytest.mark.parametrize("evaluator", [bezier_curve, bspline_curve])
def test_bad_parameters(t, match, evaluator):
    with pytest.raises(InputError, match=match):
        evaluator(GOOD, t)


@pytest.mark.parametrize("evaluator", [bezier_curve, bspline_curve])
def test_bad_method(evaluator):
    with pytest.raises(InputError, match=r"method one of 'lerp', 'dlb', 'sclerp', got 'slerp'"):
        evaluator(GOOD, T, method="slerp")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"degree": 4}, "degree <= 3 for 4 control frames, got 4"),
        ({"degree": 0}, "degree >= 1, got 0"),
        ({"degree": 2.0}, "integer degree"),
        ({"degree": True}, "integer degree"),
        ({"degree": 2, "knots": [0, 0, 0, 1, 1, 1]}, "expected 7 knots .* got 6"),
        ({"degree": 2, "knots": [0, 0, 0, 0.6, 0.4, 1, 1]}, "non-decreasing knots"),
        ({"degree": 1, "knots": [0, 0, 0.5, 0.5, 0.5, 1]}, "multiplicities <= degree 1"),
        ({"degree": 2, "knots": [[0, 0, 0, 0.5, 1, 1, 1]]}, "1-D knot vector"),
        ({"degree": 2, "knots": [0, 0, 0, 0.5, 1, 1, np.nan]}, "finite knots"),
        ({"degree": 2, "knots": [1, 1, 1, 1, 1, 1, 1]}, "positive length"),
        ({"degree": 2, "closed": True, "knots": [0, 1, 2]}, "5 breakpoints .* got 3"),
        ({"degree": 2, "closed": True, "knots": [0, 1, 1, 2, 3]}, "strictly increasing"),
    ],
)
def test_bad_bspline_parameters(kwargs, match):
    with pytest.raises(InputError, match=match):
        bspline_curve(GOOD, T, **kwargs)


# ---- property tests ---------------------------------------------------------------------------

coordinate = st.floats(-1e3, 1e3, allow_nan=False)
frame_parameters = st.tuples(
    st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 4).filter(
        lambda q: np.linalg.norm(q) > 1e-2
    ),
    st.tuples(coordinate, coordinate, coordinate),
)


@settings(max_examples=40, deadline=None)
@given(
    frames=st.lists(frame_parameters, min_size=2, max_size=5),
    method=st.sampled_from(METHODS),
    kind=st.sampled_from(["bezier", "bspline"]),
    t=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=4),
)
def test_property_endpoints_and_rigid_samples(frames, method, kind, t):
    quaternions = np.array([q for q, _ in frames])
    translations = np.array([p for _, p in frames])
    control = DualQuaternion.from_quaternion(quaternions, translations)
    scale = max(1.0, float(np.abs(translations).max()))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SignWarning)
        kwargs = {} if kind == "bezier" else {"degree": min(3, len(frames) - 1)}
        ends = curve_frames(control, [0.0, 1.0], method, kind, **kwargs)
        samples = curve_frames(control, t, method, kind, **kwargs)
    np.testing.assert_allclose(ends.as_matrix(), control[[0, -1]].as_matrix(), atol=1e-12 * scale)
    r = samples.as_rotation_matrix()
    np.testing.assert_allclose(
        np.einsum("kji,kjl->kil", r, r), np.broadcast_to(np.eye(3), r.shape), atol=1e-13
    )
    np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=1e-13)
    if method != "lerp":
        size, dot = samples.norm_defects()
        assert size.max() < 1e-14 and dot.max() < 1e-12 * scale


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", ["bezier", "bspline"])
def test_many_samples_equal_few(rng, oracle, method, kind):
    # More samples than the evaluators' chunk size: chunk boundaries must not show.
    control = oracle.random_frames(rng, 5, max_angle=1.0, scale=100)
    t = np.sort(rng.uniform(0.0, 1.0, size=9000))
    big = np.asarray(curve_frames(control, t, method, kind))
    picks = [0, 4095, 4096, 8191, 8192, 8193, 8999]
    small = np.asarray(curve_frames(control, t[picks], method, kind))
    np.testing.assert_allclose(big[picks], small, atol=1e-13 * 100)


def test_parameters_within_rounding_of_the_domain_are_clipped(rng, oracle):
    control = oracle.random_frames(rng, 4, max_angle=1.0, scale=10)
    for evaluate in (bezier_curve, bspline_curve):
        ends = evaluate(control, [-1e-13, 1.0 + 1e-13])
        np.testing.assert_allclose(
            ends.as_matrix(), evaluate(control, [0.0, 1.0]).as_matrix(), atol=1e-12 * 10
        )


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_bspline_at_exact_knots_and_with_full_multiplicity(rng, oracle, method):
    control = oracle.random_frames(rng, 7, max_angle=1.5, scale=50)
    degree = 3
    # A triple interior knot at 1 makes the curve pass through control frame 3 there.
    knots = np.r_[0.0, 0, 0, 0, 1, 1, 1, 2, 2, 2, 2]
    ts = np.r_[0.0, 0.25, 0.5, 0.75, 1.0]
    got = bspline_curve(control, ts, degree=degree, knots=knots, method=method)
    step = step_sclerp if method == "sclerp" else make_step_dlb(oracle.normalize)
    expected = [de_boor(control, knots, degree, t, step) for t in ts]
    assert oracle.same_transform(got, expected) < 1e-12 * 50
    assert oracle.same_transform(got[2], control[3]) < 1e-12 * 50
    uniform = bspline_curve(control, [0.25, 0.5, 0.75], degree=2, method=method)  # knot hits
    full = np.r_[0, 0, 0, 0.2, 0.4, 0.6, 0.8, 1, 1, 1]
    expected = [de_boor(control, full, 2, t, step) for t in (0.25, 0.5, 0.75)]
    assert oracle.same_transform(uniform, expected) < 1e-12 * 50


def one_sided_rate(positions, t0: float, sign: float, h: float = 1e-4) -> np.ndarray:
    """4th-order one-sided difference of ``positions(t) (k, 3)`` at ``t0`` towards ``sign``."""
    f = positions(t0 + sign * h * np.arange(5))
    return (-25 * f[0] + 48 * f[1] - 36 * f[2] + 16 * f[3] - 3 * f[4]) / (12 * sign * h)


@pytest.mark.parametrize("degree", [2, 3])
def test_curve_velocity_is_accurate_at_b_spline_knots(rng, oracle, degree):
    # curve_velocity documents ~1e-10 relative accuracy; a central stencil that straddles a
    # knot (where the degree-th derivative jumps) loses it, also at the seam of a closed curve.
    # The reference is the one-sided limit from each side (they agree: the curve is C^1).
    control = oracle.random_frames(rng, 6, max_angle=1.0, scale=50)

    def evaluate(t):
        return bspline_curve(control, t, degree=degree, closed=True)

    def positions(t):
        return evaluate(np.mod(t, 1.0)).translation

    for knot in (2.0 / 6.0, 0.0):  # uniform closed knots sit at multiples of 1/6
        right = one_sided_rate(positions, knot, +1.0)
        left = one_sided_rate(positions, knot, -1.0)
        np.testing.assert_allclose(right, left, rtol=1e-7)
        got = curve_velocity(evaluate, [knot], closed=True, breaks=np.arange(6) / 6)[0][0]
        np.testing.assert_allclose(got, right, rtol=1e-7, err_msg=f"at the knot t = {knot}")
        # Just either side of the knot, too (the stencil must stay on the sample's side).
        for side in (+1.0, -1.0):
            near = np.mod(knot + side * 1e-5, 1.0)
            exact = one_sided_rate(positions, near, side)
            got = curve_velocity(evaluate, [near], closed=True, breaks=np.arange(6) / 6)[0][0]
            np.testing.assert_allclose(got, exact, rtol=1e-6, err_msg=f"near the knot {knot}")


def test_lerp_point_paths_are_rational_of_degree_2n(rng, oracle):
    # The LERP value q(t) is a polynomial of degree n in R^8, so |q_r|^2 (R p + t) is a
    # polynomial of degree 2n in t for every body point p (MATH.md pitfall 6).
    n = 3
    control = oracle.random_frames(rng, n + 1, max_angle=1.0, scale=20)
    body_point = np.array([1.0, -2.0, 0.5])
    fit_t = np.linspace(0.0, 1.0, 2 * n + 1)
    check_t = np.linspace(0.03, 0.97, 9)

    def weighted_path(t):
        raw = bezier_curve(control, t, method="lerp")
        weight = np.sum(np.asarray(raw)[:, :4] ** 2, axis=1)
        return weight[:, None] * raw.transform_points(body_point)

    coefficients = np.polynomial.polynomial.polyfit(fit_t, weighted_path(fit_t), 2 * n)
    np.testing.assert_allclose(
        np.polynomial.polynomial.polyval(check_t, coefficients).T,
        weighted_path(check_t),
        atol=1e-9 * 20,
    )
    # Degree 2n is needed: one degree less does not reproduce the path.
    lower = np.polynomial.polynomial.polyfit(fit_t, weighted_path(fit_t), 2 * n - 1)
    residual = np.polynomial.polynomial.polyval(check_t, lower).T - weighted_path(check_t)
    assert np.abs(residual).max() > 1e-6


@pytest.mark.parametrize("spread", [1e-9, 1e-4, 0.02, 1.0, 2.9])
def test_coaxial_sclerp_net_is_the_bezier_of_angle_and_lift(rng, spread):
    # Screws about one fixed axis commute: ScLERP De Casteljau then blends the angles and the
    # lifts linearly, i.e. the curve is the ordinary Bezier of (angle, lift).  The axis passes
    # through an offset point, the lifts are large; neighbouring angles differ by < spread.
    point = np.array([300.0, -200.0, 50.0])
    direction = np.array([1.0, 2.0, 2.0]) / 3.0
    angles = np.cumsum(rng.uniform(-spread, spread, size=5))
    lifts = rng.uniform(-1e3, 1e3, size=5)
    moment = np.cross(point, direction)
    control = DualQuaternion.from_screw(direction, moment, angles, lifts)
    frames = bezier_curve(control, T)
    basis = bernstein(4, T)
    expected = DualQuaternion.from_screw(direction, moment, basis @ angles, basis @ lifts)
    np.testing.assert_allclose(frames.as_matrix(), expected.as_matrix(), atol=1e-12 * 1e3)


def test_empty_parameter_arrays_give_empty_curves(rng, oracle):
    control = oracle.random_frames(rng, 4, max_angle=1.0)
    for method in METHODS:
        assert bezier_curve(control, [], method=method).shape == (0,)
        assert bspline_curve(control, np.zeros(0), method=method).shape == (0,)
        assert bspline_curve(control, [], closed=True, method=method).shape == (0,)


# ---- Bernstein-form LERP and the size limit of screw Béziers ----------------------------------


def lerp_de_casteljau(points: np.ndarray, t: np.ndarray) -> np.ndarray:
    """LERP De Casteljau of ``points`` (n, 8) at every ``t`` (k,) at once: (k, 8)."""
    level = np.broadcast_to(points, (len(t), *points.shape)).copy()
    tt = t[:, None, None]
    while level.shape[1] > 1:
        level = (1 - tt) * level[:, :-1] + tt * level[:, 1:]
    return level[:, 0]


@pytest.mark.parametrize("degree", range(1, 31))
def test_bezier_lerp_bernstein_form_equals_de_casteljau(rng, oracle, degree):
    control = oracle.random_frames(rng, degree + 1, max_angle=1.2, scale=100)
    control[::3] *= -1.0  # signs the evaluator aligns
    t = np.r_[0.0, 1.0, 0.5, rng.random(40)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SignWarning)  # a random net may span > 180 degrees
        got = np.asarray(bezier_curve(control, t, method="lerp"))
    want = lerp_de_casteljau(align(oracle.normalize(control)), t)
    # rounding of either form: a few ulps of the largest coordinate (|dual part| <= 100 / 2)
    assert np.abs(got - want).max() < 1e-12 * 100


@pytest.mark.parametrize("n", [2, 31, 1000, 5000])
def test_bernstein_weights_are_the_binomial_pmf(n):
    from scipy.stats import binom

    from dqcad.curves import bernstein_weights

    t = np.r_[0.0, 1.0, 1e-9, 1 - 1e-9, np.linspace(0.01, 0.99, 25)]
    got = bernstein_weights(n, t)
    want = binom.pmf(np.arange(n)[None, :], n - 1, t[:, None])
    # relative error ~ n ulps in log space; weights below 1e-250 are zero to any use
    big = want > 1e-250
    assert np.abs(got[big] / want[big] - 1).max() < 1e-13 * n
    assert np.abs(got[~big]).max(initial=0.0) < 1e-240
    np.testing.assert_array_equal(got[:2], np.eye(n)[[0, n - 1]])
    assert np.abs(got.sum(axis=1) - 1).max() < 1e-13


def test_a_1000_frame_lerp_bezier_framecurve_samples_and_is_right(rng):
    import dqcad

    n, length, height = 1000, 400.0, 30.0
    s = np.arange(n) / (n - 1)
    # one rotation for every frame (40 degrees about (1, 1, 1)) and positions on a parabola:
    # LERP blends d_i = p_i r / 2 linearly, so the origin is the Bernstein mean of the points,
    # sum_i B_i(t) (s_i L, s_i^2 H) = (t L, (t^2 + t (1 - t) / (n - 1)) H) (binomial moments)
    rotation = pr.quaternion_from_axis_angle(np.r_[np.ones(3) / np.sqrt(3), np.deg2rad(40)])
    points = np.c_[s * length, s**2 * height, np.zeros(n)]
    control = np.array([pt.dual_quaternion_from_pq(np.r_[p, rotation]) for p in points])
    curve = dqcad.FrameCurve(control, method="lerp")
    samples = curve.sample()
    assert len(samples.t) > 10
    t = np.array([0.0, 0.1, 0.37, 0.5, 0.999, 1.0])
    got = curve.evaluate(t)
    want = np.c_[t * length, (t**2 + t * (1 - t) / (n - 1)) * height, np.zeros(len(t))]
    np.testing.assert_allclose(got.translation, want, atol=1e-9 * length)
    want_r = pt.transform_from_dual_quaternion(control[0])[:3, :3]
    np.testing.assert_allclose(
        got.as_matrix()[:, :3, :3], np.repeat([want_r], len(t), 0), atol=1e-13
    )


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_a_screw_bezier_beyond_the_limit_names_the_fix(rng, oracle, method):
    import dqcad
    from dqcad.curves import MAX_SCREW_BEZIER_FRAMES

    n = MAX_SCREW_BEZIER_FRAMES + 1
    control = oracle.random_frames(rng, n, max_angle=0.5, scale=10)
    with pytest.raises(InputError, match=rf"at most 64 control frames for a {method} Bézier"):
        bezier_curve(control, [0.5], method=method)
    curve = dqcad.FrameCurve(control, method=method)  # the default kind is "bezier"
    with pytest.raises(InputError, match=r"got 65; use kind='bspline'"):
        curve.sample()
    # at the limit it still evaluates, and the B-spline the message names works at any size
    assert bezier_curve(control[:-1], [0.5], method=method).shape == (1,)
    assert len(dqcad.FrameCurve(control, method=method, kind="bspline").sample(samples=9).t) == 9
