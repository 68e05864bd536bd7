"""lerp, dlb and sclerp against pytransform3d and closed-form screw motions; known pitfalls."""

from __future__ import annotations

import numpy as np
import pytest
import pytransform3d.transformations as pt
from hypothesis import given, settings
from hypothesis import strategies as st

from dqcad import DualQuaternion, InputError, dlb, lerp, sclerp
from tests.test_algebra import screw_matrix

METHODS = {"lerp": lerp, "dlb": dlb, "sclerp": sclerp}
T = np.linspace(0.0, 1.0, 11)


def reference_dlb(a, b, t, normalize):
    """Kavan's DLB written out: flip b towards a, blend linearly, normalise fully."""
    a, b = normalize(a), normalize(b)
    b = b * np.where(np.sum(a[..., :4] * b[..., :4], axis=-1) < 0, -1.0, 1.0)[..., None]
    return normalize((1 - t)[..., None] * a + t[..., None] * b)


# ---- against pytransform3d ---------------------------------------------------------------------


def test_sclerp_matches_pytransform3d_on_random_frames(rng, oracle):
    a = oracle.random_frames(rng, 40, scale=100)
    b = oracle.random_frames(rng, 40, scale=100)
    t = rng.uniform(0.0, 1.0, size=40)
    ours = sclerp(a, b, t)
    assert ours.shape == (40,)
    expected = [pt.dual_quaternion_sclerp(a[i], b[i], t[i]) for i in range(40)]
    assert oracle.same_transform(ours, expected) < 1e-12 * 100


@pytest.mark.parametrize(
    "angle",
    [0.0, 1e-9, 1e-6, 0.0199, 0.0201, 0.4, 2.5, np.deg2rad(179.999), np.pi - 1e-9],
    ids=lambda a: f"{a:.4g}",
)
@pytest.mark.parametrize("lift", [0.0, 300.0])
def test_sclerp_is_the_screw_motion_between_frames(rng, oracle, angle, lift):
    start = DualQuaternion(oracle.random_frames(rng, scale=1e3))
    point = rng.normal(size=3) * 1e3
    direction = rng.normal(size=3)
    relative = screw_matrix(point, direction, angle, lift)
    end = start * DualQuaternion.from_matrix(relative)
    frames = sclerp(start, end, T)
    for k, tk in enumerate(T):
        expected = start.as_matrix() @ screw_matrix(point, direction, tk * angle, tk * lift)
        np.testing.assert_allclose(frames[k].as_matrix(), expected, atol=1e-12 * 1e3)


def test_sclerp_pure_translation_is_linear_in_position(rng, oracle):
    start = DualQuaternion(oracle.random_frames(rng, scale=1e3))
    offset = np.array([700.0, -300.0, 20.0])
    end = DualQuaternion.from_translation(offset) * start
    for method in ("sclerp", "dlb", "lerp"):
        frames = METHODS[method](start, end, T)
        expected = start.translation + T[:, None] * offset
        np.testing.assert_allclose(frames.translation, expected, atol=1e-12 * 1e3, err_msg=method)
        np.testing.assert_allclose(
            frames.as_matrix()[:, :3, :3],
            np.broadcast_to(start.as_rotation_matrix(), (len(T), 3, 3)),
            atol=1e-14,
            err_msg=method,
        )


def test_sclerp_at_exactly_180_degrees_returns_one_of_the_two_screws():
    start = DualQuaternion.from_translation([5.0, 0.0, 0.0])
    end = start * DualQuaternion.from_matrix(screw_matrix([0.0, 1.0, 0.0], [0, 0, 1.0], np.pi, 4.0))
    for t in (0.25, 0.5, 0.75):
        got = sclerp(start, end, t).as_matrix()
        candidates = [
            start.as_matrix()
            @ screw_matrix([0.0, 1.0, 0.0], [0, 0, 1.0], sign * t * np.pi, 4.0 * t)
            for sign in (1.0, -1.0)
        ]
        assert min(np.abs(got - c).max() for c in candidates) < 1e-12


def test_dlb_matches_the_written_out_formula(rng, oracle):
    a = oracle.random_frames(rng, 30, scale=50)
    b = oracle.random_frames(rng, 30, scale=50)
    t = rng.uniform(0.0, 1.0, size=30)
    expected = reference_dlb(a, b, t, oracle.normalize)
    np.testing.assert_allclose(np.asarray(dlb(a, b, t)), expected, atol=1e-13 * 50)


def test_lerp_is_the_raw_linear_blend_without_sign_flip(rng, oracle):
    a = oracle.random_frames(rng, 10)
    b = -oracle.random_frames(rng, 10)
    t = rng.uniform(size=(10,))
    np.testing.assert_allclose(
        np.asarray(lerp(a, b, t)), (1 - t)[:, None] * a + t[:, None] * b, atol=1e-15
    )


def test_lerp_accessors_normalise_the_raw_value(rng, oracle):
    a = oracle.random_frames(rng, 10, max_angle=1.0, scale=30)
    b = oracle.random_frames(rng, 10, max_angle=1.0, scale=30)
    b = b * np.where(np.sum(a[:, :4] * b[:, :4], axis=1) < 0, -1.0, 1.0)[:, None]
    raw = lerp(a, b, 0.5)
    unit = oracle.normalize(np.asarray(raw))
    assert np.abs(np.linalg.norm(np.asarray(raw)[:, :4], axis=1) - 1).max() > 1e-3
    np.testing.assert_allclose(raw.as_matrix(), oracle.matrices(unit), atol=1e-12 * 30)
    np.testing.assert_allclose(raw.translation, oracle.matrices(unit)[:, :3, 3], atol=1e-12 * 30)
    points = rng.normal(size=(10, 3))
    m = oracle.matrices(unit)
    np.testing.assert_allclose(
        raw.transform_points(points),
        np.einsum("kij,kj->ki", m[:, :3, :3], points) + m[:, :3, 3],
        atol=1e-12 * 30,
    )


# ---- properties and pitfalls -------------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_endpoints_interpolate(rng, oracle, method):
    a = oracle.random_frames(rng, 12, scale=1e3)
    b = oracle.random_frames(rng, 12, scale=1e3)
    assert oracle.same_transform(METHODS[method](a, b, 0.0), a) < 1e-12 * 1e3
    assert oracle.same_transform(METHODS[method](a, b, 1.0), b) < 1e-12 * 1e3


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_results_are_unit_dual_quaternions(rng, oracle, method):
    a = oracle.random_frames(rng, 50, scale=1e3) * 3.0
    b = oracle.random_frames(rng, 50, scale=1e3)
    size, dot = METHODS[method](a, b, rng.uniform(size=50)).norm_defects()
    assert size.max() < 1e-14
    assert dot.max() < 1e-12 * 1e3


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_negating_either_input_changes_nothing(rng, oracle, method):
    a = oracle.random_frames(rng, 20, scale=100)
    b = oracle.random_frames(rng, 20, scale=100)
    t = rng.uniform(size=20)
    reference = METHODS[method](a, b, t).as_matrix()
    for aa, bb in ((-a, b), (a, -b), (-a, -b)):
        np.testing.assert_allclose(
            METHODS[method](aa, bb, t).as_matrix(), reference, atol=1e-12 * 100
        )


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_antipodal_inputs_are_the_same_frame(rng, oracle, method):
    a = oracle.random_frames(rng, scale=100)
    frames = METHODS[method](a, -a, T)
    np.testing.assert_allclose(
        frames.as_matrix(), np.broadcast_to(oracle.matrices(a), (11, 4, 4)), atol=1e-12 * 100
    )


def test_lerp_of_antipodal_inputs_has_no_transform_at_the_midpoint(rng, oracle):
    a = oracle.random_frames(rng)
    middle = lerp(a, -a, 0.5)
    with pytest.raises(InputError, match="rotation part vanishes"):
        middle.as_matrix()


@pytest.mark.parametrize("method", METHODS)
def test_symmetry_swapping_ends_reverses_t(rng, oracle, method):
    a = oracle.random_frames(rng, 15, scale=100)
    b = oracle.random_frames(rng, 15, scale=100)
    if method == "lerp":
        b = b * np.where(np.sum(a[:, :4] * b[:, :4], axis=1) < 0, -1.0, 1.0)[:, None]
    t = rng.uniform(size=15)
    forward = METHODS[method](a, b, t).as_matrix()
    backward = METHODS[method](b, a, 1.0 - t).as_matrix()
    np.testing.assert_allclose(forward, backward, atol=1e-12 * 100)


def test_sclerp_has_constant_screw_velocity(rng, oracle):
    a = DualQuaternion(oracle.random_frames(rng, scale=100))
    b = DualQuaternion(oracle.random_frames(rng, scale=100))
    frames = sclerp(a, b, T)
    steps = frames[:-1].inv() * frames[1:]
    twists = steps.log()
    np.testing.assert_allclose(twists, np.broadcast_to(twists[0], twists.shape), atol=1e-12 * 100)
    np.testing.assert_allclose(twists[0] * 10, (a.inv() * b).log(), atol=1e-11 * 100)


@pytest.mark.parametrize("method", METHODS)
def test_bi_invariance(rng, oracle, method):
    a = oracle.random_frames(rng, 10, max_angle=2.0, scale=50)
    b = oracle.random_frames(rng, 10, max_angle=2.0, scale=50)
    if method == "lerp":
        b = b * np.where(np.sum(a[:, :4] * b[:, :4], axis=1) < 0, -1.0, 1.0)[:, None]
    c = DualQuaternion(oracle.random_frames(rng, scale=50))
    d = DualQuaternion(oracle.random_frames(rng, scale=50))
    t = rng.uniform(size=10)
    left = (c * METHODS[method](a, b, t) * d).as_matrix()
    right = METHODS[method](c * DualQuaternion(a) * d, c * DualQuaternion(b) * d, t).as_matrix()
    np.testing.assert_allclose(left, right, atol=1e-12 * 150)


def test_non_unit_inputs_are_normalised_on_input(rng, oracle):
    a = oracle.random_frames(rng, 5, scale=20)
    b = oracle.random_frames(rng, 5, scale=20)
    raw_a = a * 2.5
    raw_a[:, 4:] += 0.05 * raw_a[:, :4]  # an orthogonality defect too
    for method in ("sclerp", "dlb"):
        np.testing.assert_allclose(
            np.asarray(METHODS[method](raw_a, b, 0.3)),
            np.asarray(METHODS[method](a, b, 0.3)),
            atol=1e-13 * 20,
        )


def test_tiny_rotation_keeps_perpendicular_translation(rng):
    # theta = 1e-9 with a large perpendicular offset: acos-based formulas lose |t| here.
    start = DualQuaternion.identity()
    end = DualQuaternion.from_axis_angle([0.0, 0.0, 1.0], 1e-9, translation=[1e3, 0.0, 0.0])
    frames = sclerp(start, end, T)
    np.testing.assert_allclose(frames.translation[:, 0], T * 1e3, atol=1e-12 * 1e3)
    np.testing.assert_allclose(frames.translation[:, 1], 0.0, atol=1e-6)


# ---- broadcasting and bad input ----------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_broadcasting(rng, oracle, method):
    a = oracle.random_frames(rng, 5, max_angle=1.0)
    b = oracle.random_frames(rng, max_angle=1.0)
    t = np.linspace(0, 1, 3)[:, None]
    out = METHODS[method](a, b, t)
    assert out.shape == (3, 5)
    single = METHODS[method](a[4], b, float(t[2, 0]))
    assert single.shape == ()
    np.testing.assert_allclose(out[2, 4].as_matrix(), single.as_matrix(), atol=1e-13)
    assert METHODS[method](DualQuaternion(a), DualQuaternion(b), 0.5).shape == (5,)


@pytest.mark.parametrize("method", METHODS)
def test_bad_input(method):
    f = METHODS[method]
    one = np.eye(8)[0]
    with pytest.raises(InputError, match="broadcastable"):
        f(np.tile(one, (3, 1)), np.tile(one, (4, 1)), 0.5)
    with pytest.raises(InputError, match=r"shape \(\.\.\., 8\), got \(7,\)"):
        f(one[:7], one, 0.5)
    bad = np.tile(one, (4, 1))
    bad[3, 6] = np.nan
    with pytest.raises(InputError, match=r"finite first dual quaternions.*index 3"):
        f(bad, one, 0.5)
    bad[3] = 0.0
    with pytest.raises(InputError, match=r"second dual quaternions.*zero quaternion at index 3"):
        f(one, bad, 0.5)
    with pytest.raises(InputError, match="interpolation parameters t"):
        f(one, one, np.nan)
    with pytest.raises(InputError, match="interpolation parameters t"):
        f(one, one, "half")


# ---- property tests ---------------------------------------------------------------------------

angle = st.floats(-3.1, 3.1, allow_nan=False)
coordinate = st.floats(-1e3, 1e3, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(
    axis=st.sampled_from([(1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0), (1.0, 2.0, -0.5)]),
    theta=angle,
    point=st.tuples(coordinate, coordinate, coordinate),
    lift=coordinate,
    t=st.floats(0.0, 1.0),
)
def test_property_sclerp_from_identity_is_the_screw(axis, theta, point, lift, t):
    end = DualQuaternion.from_matrix(screw_matrix(point, axis, theta, lift))
    got = sclerp(DualQuaternion.identity(), end, t).as_matrix()
    scale = max(1.0, float(np.abs(np.r_[point, lift]).max()))
    np.testing.assert_allclose(
        got, screw_matrix(point, axis, t * theta, t * lift), atol=1e-11 * scale
    )


def test_sclerp_extrapolates_along_the_same_screw(rng, oracle):
    a = oracle.random_frames(rng, 6, max_angle=1.0, scale=50)
    b = oracle.random_frames(rng, 6, max_angle=1.0, scale=50)
    for t in (-0.5, 1.5, 2.0):
        expected = [pt.dual_quaternion_sclerp(a[i], b[i], t) for i in range(6)]
        assert oracle.same_transform(sclerp(a, b, t), expected) < 1e-12 * 100


@pytest.mark.parametrize("method", METHODS)
def test_large_batches_equal_small_ones(rng, oracle, method):
    # Larger than the evaluators' chunk size, so chunk boundaries are crossed.
    a = oracle.random_frames(rng, 7, max_angle=1.0, scale=100)
    b = oracle.random_frames(rng, 7, max_angle=1.0, scale=100)
    t = rng.uniform(0.0, 1.0, size=(3000, 7))
    big = np.asarray(METHODS[method](a, b, t))
    assert big.shape == (3000, 7, 8)
    rows = [0, 1169, 1170, 1171, 2340, 2999]  # around 8192 / 7 = 1170.3
    small = np.stack([np.asarray(METHODS[method](a, b, t[r])) for r in rows])
    np.testing.assert_allclose(big[rows], small, atol=1e-13 * 100)
