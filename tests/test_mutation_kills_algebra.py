"""Tests for mutants of the dual-quaternion algebra that survived the mutation runs.

Only public names of ``dqcad`` / ``dqcad.algebra`` are used, so these survive a split of the
module. Results are judged against pytransform3d, scipy, mpmath or closed forms; refusals by the
one message each should give.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from pytransform3d import rotations as pr
from pytransform3d import transformations as pt
from scipy.spatial.transform import Rotation

from dqcad.algebra import DualQuaternion as DQ
from dqcad.algebra._convert import RIGID_FIX
from dqcad.errors import InputError

mpmath.mp.dps = 40


def exact_screw_pose(omega, v):
    """The 4x4 pose of the twist (omega, v) over unit time, in 40-digit arithmetic.

    R = I + sin(t) K + (1 - cos t) K^2 and p = (I + (1 - cos t)/t^2 W + (t - sin t)/t^3 W^2) v,
    with W = [omega]x, K = W / t (the closed form of the SE(3) exponential).
    """
    w = mpmath.matrix([mpmath.mpf(x) for x in omega])
    vv = mpmath.matrix([mpmath.mpf(x) for x in v])
    t = mpmath.sqrt(sum(x * x for x in w))
    wx = mpmath.matrix([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    eye = mpmath.eye(3)
    rot = eye + mpmath.sin(t) / t * wx + (1 - mpmath.cos(t)) / t**2 * wx * wx
    jac = eye + (1 - mpmath.cos(t)) / t**2 * wx + (t - mpmath.sin(t)) / t**3 * wx * wx
    p = jac * vv
    out = np.eye(4)
    for i in range(3):
        for j in range(3):
            out[i, j] = float(rot[i, j])
        out[i, 3] = float(p[i])
    return out


# ---- the series branches of exp and log, just below their switch angle (1e-3) ----------------


@pytest.mark.parametrize("theta", [9.9e-4, 5e-4, 1e-6])
def test_exp_of_a_small_twist_is_the_closed_form_to_rounding(theta):
    axis = np.array([2.0, -1.0, 2.0]) / 3.0
    omega, v = theta * axis, np.array([300.0, -200.0, 100.0])
    got = DQ.exp(np.concatenate((omega, v))).as_matrix()
    want = exact_screw_pose(omega, v)
    np.testing.assert_allclose(got[:3, :3], want[:3, :3], rtol=0, atol=2e-16)
    # |t| ~ 400: rounding of the series is a few ulp of it, 1e-13; a wrong series coefficient
    # of the translation (1/24 -> 1/25) is off by theta^3 |v| / 600 ~ 1e-12 at theta = 1e-3
    np.testing.assert_allclose(got[:3, 3], want[:3, 3], rtol=0, atol=2e-13)
    # the rotation quaternion itself: cos(theta/2) and sin(theta/2) axis, to an ulp
    r = DQ.exp(np.concatenate((omega, v))).rotation
    half = mpmath.mpf(theta) / 2
    np.testing.assert_allclose(
        r, [float(mpmath.cos(half)), *(float(mpmath.sin(half)) * axis)], rtol=1e-15, atol=0
    )


@pytest.mark.parametrize("theta", [9.9e-4, 2e-4])
def test_log_of_a_small_screw_is_its_twist_to_rounding(theta):
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    omega, v = theta * axis, np.array([-500.0, 400.0, 300.0])
    pose = exact_screw_pose(omega, v)
    got = DQ.from_matrix(pose).log()
    np.testing.assert_allclose(got[:3], omega, rtol=1e-12, atol=0)
    # c = 1/12 + theta^2/720 weighs omega x (omega x t) ~ theta^2 |t|: a coefficient 1/13 is
    # off by 6e-3 theta^2 |t|, 4e-6 at theta = 1e-3, far above the 1e-11 rounding here
    np.testing.assert_allclose(got[3:], v, rtol=0, atol=1e-10)


def test_log_of_a_rotation_below_the_small_angle_is_its_angle():
    # s = sin(theta/2) < 1e-12 takes the limit 2 / w of 2 atan2(s, w) / s
    for theta in (1e-12, 5e-13, 1e-15):
        pose = np.eye(4)
        pose[:3, :3] = Rotation.from_rotvec([0.0, 0.0, theta]).as_matrix()
        twist = DQ.from_quaternion([np.cos(theta / 2), 0.0, 0.0, np.sin(theta / 2)]).log()
        assert twist[2] == pytest.approx(theta, rel=1e-9)
        assert np.abs(twist[[0, 1, 3, 4, 5]]).max() == 0.0


# ---- constructors against pytransform3d and scipy --------------------------------------------


def test_from_quaternion_without_translation_is_the_pure_rotation():
    q = np.array([0.3, -0.5, 0.2, 0.7])
    got = DQ.from_quaternion(q).as_matrix()
    want = pt.transform_from(pr.matrix_from_quaternion(q / np.linalg.norm(q)), np.zeros(3))
    np.testing.assert_allclose(got, want, atol=1e-15)
    batch = DQ.from_quaternion(np.stack([q, -q, [1.0, 0, 0, 0]]))
    assert batch.shape == (3,)
    np.testing.assert_allclose(batch.translation, 0.0, atol=0)


@pytest.mark.parametrize("seq", ["xyz", "ZYX", "zx", "Y"])
def test_batches_of_euler_angles_match_scipy(seq):
    rng = np.random.default_rng(5)
    angles = rng.uniform(-3, 3, size=(4, 2, len(seq)))
    got = DQ.from_euler(seq, angles)
    assert got.shape == (4, 2)
    np.testing.assert_allclose(
        got.as_rotation_matrix(),
        Rotation.from_euler(seq, angles.reshape(-1, len(seq))).as_matrix().reshape(4, 2, 3, 3),
        atol=1e-14,
    )
    # unit: the identity start of the product is (1, 0, 0, 0)
    np.testing.assert_allclose(np.linalg.norm(np.asarray(got)[..., :4], axis=-1), 1.0, atol=1e-15)


def test_from_translation_of_a_batch_has_one_rotation_per_translation():
    t = np.arange(24.0).reshape(2, 4, 3)
    got = DQ.from_translation(t)
    assert got.shape == (2, 4)
    np.testing.assert_allclose(got.translation, t, atol=1e-13)
    np.testing.assert_array_equal(got.rotation, np.broadcast_to([1.0, 0, 0, 0], (2, 4, 4)))


def test_from_matrix_rotation_has_a_non_negative_scalar_part():
    # 200 degrees about x: Shepperd's formula picks the x row, whose w comes out negative
    for angle in (200.0, 300.0, 359.0, 10.0):
        m = np.eye(4)
        m[:3, :3] = Rotation.from_euler("x", angle, degrees=True).as_matrix()
        data = np.asarray(DQ.from_matrix(m))
        assert data[0] >= 0.0
        assert np.linalg.norm(data[:4]) == pytest.approx(1.0, abs=1e-15)
    assert DQ.from_matrix(np.zeros((0, 4, 4)) + np.eye(4)).shape == (0,)


def test_from_screw_drops_the_moment_along_the_direction():
    # moment (1, 0, 5) about direction (0, 0, 2): the Plücker moment is (1, 0, 0), the axis the
    # vertical line through direction x moment = (0, 1, 0)
    dq = DQ.from_screw([0.0, 0.0, 2.0], [1.0, 0.0, 5.0], np.pi / 2, 3.0)
    np.testing.assert_allclose(dq.transform_points([0.0, 1.0, 0.0]), [0.0, 1.0, 3.0], atol=1e-14)
    np.testing.assert_allclose(dq.transform_points([0.0, 0.0, 0.0]), [1.0, 1.0, 3.0], atol=1e-14)


def test_as_screw_of_a_rotation_about_an_offset_axis():
    # a third of a turn about the line through (2, 0, 0) along y, sliding 4 along it
    pose = np.eye(4)
    rot = Rotation.from_rotvec([0.0, 2 * np.pi / 3, 0.0]).as_matrix()
    pose[:3, :3] = rot
    pose[:3, 3] = np.array([2.0, 0, 0]) - rot @ [2.0, 0, 0] + [0, 4.0, 0]
    direction, moment, angle, displacement = DQ.from_matrix(pose).as_screw()
    np.testing.assert_allclose(direction, [0, 1, 0], atol=1e-14)
    np.testing.assert_allclose(moment, np.cross([2.0, 0, 0], [0, 1, 0]), atol=1e-13)
    assert angle == pytest.approx(2 * np.pi / 3, abs=1e-15)
    assert displacement == pytest.approx(4.0, abs=1e-13)
    # a batch: a pure translation (direction its unit, no moment) beside a rotation
    both = DQ.concatenate([DQ.from_translation([0.0, 3.0, 4.0]), DQ.from_matrix(pose)])
    direction, moment, angle, displacement = both.as_screw()
    np.testing.assert_allclose(direction, [[0, 0.6, 0.8], [0, 1, 0]], atol=1e-14)
    np.testing.assert_allclose(moment[0], 0.0, atol=0)
    np.testing.assert_allclose(displacement, [5.0, 4.0], atol=1e-13)


# ---- the value type ---------------------------------------------------------------------------


def test_the_stored_components_are_a_read_only_copy():
    data = np.asarray(DQ.from_translation([1.0, 2.0, 3.0])).copy()
    dq = DQ(data)
    data[4] = 99.0
    assert np.asarray(dq)[4] == 0.0
    view = np.asarray(dq)
    assert view.dtype == np.float64 and not view.flags.writeable
    with pytest.raises(ValueError):
        view[0] = 2.0
    single = DQ(np.array([1, 0, 0, 0, 0, 1, 0, 0]))  # integers: stored as float64
    assert np.asarray(single).dtype == np.float64


def test_array_protocol_dtypes_and_copies():
    dq = DQ.from_translation([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    data = np.asarray(dq)
    as32 = np.asarray(dq, dtype=np.float32)
    assert as32.dtype == np.float32
    np.testing.assert_array_equal(as32, data.astype(np.float32))
    copied = np.array(dq, dtype=np.float32, copy=True)
    assert copied.dtype == np.float32 and copied.flags.writeable
    copied64 = np.array(dq, copy=True)
    assert copied64.flags.writeable and copied64.dtype == np.float64
    np.testing.assert_array_equal(copied64, data)
    with pytest.raises(ValueError) as e:
        np.asarray(dq, dtype=np.float32, copy=False)
    assert str(e.value) == "cannot give the float64 data as float32 without a copy"
    assert np.asarray(dq, dtype=np.float64, copy=False) is data


def test_repr_shows_six_digits_and_suppresses_tiny_values():
    dq = DQ(np.array([1.0, 1e-20, 0, 0, 0, 0.123456789, 0, 0]))
    assert (
        repr(dq) == "DualQuaternion([1.       0.       0.       0.       0.       0.123457"
        " 0.       0.      ])"
    )


def test_allclose_compares_each_transform_up_to_its_own_sign():
    a = DQ.from_translation([[1.0, 0, 0], [0, 2.0, 0], [0, 0, 3.0]])
    flipped = np.asarray(a).copy()
    flipped[1] *= -1.0
    assert a.allclose(flipped)
    assert a.allclose(a, atol=0.0)
    moved = np.asarray(a).copy()
    moved[2, 7] += 1e-6
    assert not a.allclose(moved)
    assert a.allclose(moved, atol=1e-6)
    assert not a.allclose(-np.asarray(a) + np.array([0, 0, 0, 0, 0, 0, 0, 1e-3]))


def test_a_vanishing_rotation_part_is_named_with_its_cause():
    # the LERP midpoint of a frame and its negation
    half = DQ._trusted(np.array([[1.0, 0, 0, 0, 0, 0, 0, 0], [1e-14, 0, 0, 0, 0, 0, 0, 0]]))
    with pytest.raises(InputError) as e:
        half.translation  # noqa: B018
    assert str(e.value) == (
        "cannot read a rigid transform from a dual quaternion whose rotation part vanishes at "
        "index 1 (|q_r| = 1e-14); a LERP blend of opposite control frames does this"
    )


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: len(DQ.identity()), "a single DualQuaternion has no len()"),
        (lambda: DQ.identity()[0], "a single DualQuaternion cannot be indexed"),
        (lambda: iter(DQ.identity()), "a single DualQuaternion is not iterable"),
        (
            lambda: DQ.identity() * np.zeros(8),
            "expected a DualQuaternion to compose with, got ndarray; "
            "wrap arrays as DualQuaternion(array) first",
        ),
    ],
)
def test_type_errors_say_what_a_single_transform_cannot_do(call, message):
    with pytest.raises(TypeError) as e:
        call()
    assert str(e.value) == message


TWO = DQ.identity(2)
THREE = DQ.identity(3)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: TWO * THREE,
            "expected broadcastable batch shapes, got left factor (2,), right factor (3,)",
        ),
        (
            lambda: DQ.from_axis_angle(np.ones((2, 3)), np.ones(3), translation=np.ones((4, 3))),
            "expected broadcastable batch shapes, got rotation axes (2,), rotation angles (3,), "
            "translations (4,)",
        ),
        (
            lambda: DQ.from_axis_angle([0, 0, 1], 1.0, translation=[1, 2]),
            "expected translations with shape (..., 3), got (2,)",
        ),
        (
            lambda: DQ.from_axis_angle([[0, 0, 1], [0, 0, 0]], 1.0),
            "expected a non-zero rotation axis, got a zero vector at index 1",
        ),
        (
            lambda: DQ.from_quaternion(np.ones((2, 4)), np.ones((3, 3))),
            "expected broadcastable batch shapes, got quaternions (2,), translations (3,)",
        ),
        (
            lambda: DQ.from_quaternion([[1, 0, 0, 0], [0, 0, 0, 0]]),
            "expected non-zero quaternions, got a zero quaternion at index 1",
        ),
        (
            lambda: DQ.from_screw(np.ones((2, 3)), np.ones((3, 3)), 1.0, 0.0),
            "expected broadcastable batch shapes, got screw directions (2,), screw moments (3,), "
            "screw angles (), screw displacements ()",
        ),
        (
            lambda: DQ.from_screw([0, 0, 1], [0, 0, 0], np.ones(2), np.ones(3)),
            "expected broadcastable batch shapes, got screw directions (), screw moments (), "
            "screw angles (2,), screw displacements (3,)",
        ),
        (
            lambda: DQ.from_screw([[0, 0, 1], [0, 0, 0]], [0, 0, 0], 1.0, 0.0),
            "expected a non-zero screw direction, got a zero vector at index 1",
        ),
        (
            lambda: DQ.from_screw([0, 0], [0, 0, 0], 1.0, 0.0),
            "expected screw directions with shape (..., 3), got (2,)",
        ),
        (
            lambda: TWO.pow(np.ones(3)),
            "expected broadcastable batch shapes, got dual quaternions (2,), exponents (3,)",
        ),
        (
            lambda: TWO.transform_points(np.ones((3, 3))),
            "expected broadcastable batch shapes, got transforms (2,), points (3,)",
        ),
        (
            lambda: TWO.transform_vectors(np.ones((3, 3))),
            "expected broadcastable batch shapes, got transforms (2,), vectors (3,)",
        ),
        (lambda: DQ.exp([1.0, 2.0]), "expected twists (omega, v) with shape (..., 6), got (2,)"),
        (
            lambda: DQ.from_matrix(np.eye(3)),
            "expected homogeneous matrices with shape (..., 4, 4), got (3, 3)",
        ),
        (
            lambda: DQ.concatenate([]),
            "expected at least one dual quaternion to concatenate, got none",
        ),
        (
            lambda: DQ.concatenate([DQ.identity((2, 3)), DQ.identity((1, 3)), DQ.identity((2, 4))]),
            "expected items to concatenate with one trailing batch shape, got (3,) for item 0 "
            "and (4,) for item 2",
        ),
        (
            lambda: DQ.from_euler("xq", [1.0, 2.0]),
            "expected an Euler sequence of up to 3 axes from 'xyz' (extrinsic) or 'XYZ' "
            "(intrinsic), got 'xq'",
        ),
        (
            lambda: DQ(np.zeros(8)),
            "expected dual quaternions with a non-zero rotation part, got a zero quaternion "
            "(|q_r| = 0)",
        ),
        (
            lambda: DQ(np.array([[1.0, 0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 1e-13, 0, 0, 0, 0]])),
            "expected dual quaternions with a non-zero rotation part, got a zero quaternion "
            "at index 1 (|q_r| = 1e-13)",
        ),
        (
            lambda: DQ(np.array([[1.0, 0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, np.nan, 0, 0]])),
            "expected finite dual quaternions, got NaN or infinity at index 1",
        ),
        (
            lambda: DQ("abc"),
            "expected dual quaternions as numbers with shape (..., 8), got str: could not "
            "convert string to float: 'abc'",
        ),
    ],
)
def test_refusals_name_the_inputs_and_their_shapes(call, message):
    with pytest.raises(InputError) as e:
        call()
    assert str(e.value) == message


def test_matrix_refusals_say_why_the_matrix_is_not_rigid():
    def refused(m):
        with pytest.raises(InputError) as e:
            DQ.from_matrix(m)
        return str(e.value)

    reflect = np.diag([1.0, 1.0, -1.0, 1.0])
    assert refused(reflect) == (
        "expected rigid homogeneous matrices, got one that is not rigid: "
        f"its rotation is a reflection (det < 0); {RIGID_FIX}"
    )
    shrunk = np.diag([0.9, 0.9, 0.9, 1.0])  # det 0.73, not a reflection
    assert refused(np.stack([np.eye(4), shrunk])) == (
        "expected rigid homogeneous matrices, got one that is not rigid at index 1: "
        f"it scales (not orthonormal: axis lengths 0.9, 0.9, 0.9); {RIGID_FIX}"
    )
    skew = np.eye(4)
    skew[3, 0] = 1e-3
    assert refused(np.stack([[np.eye(4), np.eye(4)], [np.eye(4), skew]])) == (
        "expected rigid homogeneous matrices, got one that is not rigid at index (1, 1): "
        f"its last row is not (0, 0, 0, 1) (a projection); {RIGID_FIX}"
    )
    # within the tolerance (1e-6) both are accepted and re-orthonormalised
    nearly = np.eye(4)
    nearly[0, 0] = 1.0 + 4e-7
    nearly[3, 1] = 9e-7
    np.testing.assert_allclose(np.linalg.norm(np.asarray(DQ.from_matrix(nearly))[:4]), 1.0)


def test_matrices_are_accepted_wherever_transforms_are():
    m = pt.transform_from(pr.active_matrix_from_angle(2, 0.7), [1.0, 2.0, 3.0])
    single = DQ.identity().allclose(m @ np.linalg.inv(m))
    assert single
    batch = np.stack([m, np.eye(4)])
    joined = DQ.concatenate([batch, m[None]])
    np.testing.assert_allclose(joined.as_matrix(), np.stack([m, np.eye(4), m]), atol=1e-14)
    with pytest.raises(InputError) as e:
        DQ.concatenate([np.eye(4), np.diag([1.0, 1, -1, 1])])
    assert "not rigid" in str(e.value) and "reflection" in str(e.value)


def test_an_overflowing_result_is_refused_with_the_fix():
    with pytest.raises(InputError) as e, np.errstate(over="ignore"):
        DQ.from_axis_angle([0, 0, 1], np.pi / 2, translation=[1.7e308, 1.7e308, 0])
    assert str(e.value) == (
        "the dual quaternion result overflowed to inf or NaN (component 5 of a (8,) array): the "
        "inputs are too large for float64 arithmetic (translations, exponents or twists beyond "
        "about 1e150); keep translations well below 1e12 mm and exponents moderate"
    )


def test_one_rotation_with_a_batch_of_translations_broadcasts():
    t = np.arange(18.0).reshape(2, 3, 3)
    q = np.array([np.cos(0.35), 0.0, np.sin(0.35), 0.0])  # 40.1 degrees about y
    got = DQ.from_quaternion(q, t)
    assert got.shape == (2, 3)
    want = np.broadcast_to(
        pt.transform_from(pr.matrix_from_quaternion(q), np.zeros(3)), (2, 3, 4, 4)
    ).copy()
    want[..., :3, 3] = t
    np.testing.assert_allclose(got.as_matrix(), want, atol=1e-13)
