"""DualQuaternion against pytransform3d and scipy: conversions, products, screws, bad input."""

from __future__ import annotations

import numpy as np
import pytest
import pytransform3d.rotations as pr
import pytransform3d.transformations as pt
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from dqcad import DualQuaternion, InputError

ATOL = 1e-12


def screw_matrix(point, direction, angle, displacement) -> np.ndarray:
    """Closed-form matrix of a screw motion about the line through ``point`` along ``direction``."""
    u = np.asarray(direction, dtype=float)
    u = u / np.linalg.norm(u)
    rot = pr.matrix_from_axis_angle(np.r_[u, angle])
    p = np.asarray(point, dtype=float)
    return pt.transform_from(rot, p - rot @ p + displacement * u)


# Edge-case rotations: identity, 1e-9 rad, 179.999 degrees, exactly 180 degrees, and random.
EDGE_ANGLES = [0.0, 1e-9, 1e-6, 0.7, np.deg2rad(179.999), np.pi - 1e-9, np.pi]


# ---- construction and the array protocol -----------------------------------------------------


def test_constructor_stores_float64_read_only_copy():
    source = np.array([[1, 0, 0, 0, 0, 1, 2, 3], [0, 1, 0, 0, 0, 0, 0, 0]])
    dq = DualQuaternion(source)
    source[0, 0] = 7
    array = np.asarray(dq)
    assert array.dtype == np.float64
    assert array.shape == (2, 8)
    assert array[0, 0] == 1.0
    with pytest.raises(ValueError):
        array[0, 0] = 5.0


def test_shape_len_indexing_iteration():
    dq = DualQuaternion.identity((3, 2))
    assert dq.shape == (3, 2)
    assert len(dq) == 3
    assert dq[1].shape == (2,)
    assert dq[1, 0].shape == ()
    assert dq[1:].shape == (2, 2)
    items = list(dq)
    assert len(items) == 3 and all(item.shape == (2,) for item in items)
    np.testing.assert_array_equal(np.asarray(dq[2, 1]), [1, 0, 0, 0, 0, 0, 0, 0])
    assert DualQuaternion.identity(4).shape == (4,)
    assert DualQuaternion.identity().shape == ()


def test_single_value_has_no_len_index_or_iteration():
    single = DualQuaternion.identity()
    with pytest.raises(TypeError):
        len(single)
    with pytest.raises(TypeError):
        single[0]
    with pytest.raises(TypeError):
        iter(single)


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.ones(7), r"shape \(\.\.\., 8\), got \(7,\)"),
        (np.ones((3, 4)), r"shape \(\.\.\., 8\), got \(3, 4\)"),
        (1.0, r"shape \(\.\.\., 8\), got \(\)"),
        ("frame", "expected dual quaternions"),
        ([[1, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0, 0, 0]], "expected dual quaternions"),
    ],
)
def test_constructor_rejects_wrong_shapes(bad, match):
    with pytest.raises(InputError, match=match):
        DualQuaternion(bad)


def test_constructor_rejects_non_finite_naming_the_index():
    data = np.tile(np.eye(8)[0], (3, 4, 1))
    data[2, 1, 5] = np.nan
    with pytest.raises(InputError, match=r"finite.*index \(2, 1\)"):
        DualQuaternion(data)
    data[2, 1, 5] = 0.0
    data[0, 3, 0] = np.inf
    with pytest.raises(InputError, match=r"index \(0, 3\)"):
        DualQuaternion(data)


def test_constructor_rejects_zero_quaternion_naming_the_index():
    data = np.tile(np.eye(8)[0], (4, 1))
    data[2] = [0, 0, 0, 0, 0, 1, 2, 3]
    with pytest.raises(InputError, match=r"zero quaternion at index 2"):
        DualQuaternion(data)
    with pytest.raises(ValueError):  # the error family also derives from the builtin
        DualQuaternion(np.zeros(8))


def test_accessors_refuse_vanishing_rotation_part():
    # A raw LERP value can have |q_r| = 0 (opposite control frames): no transform to read.
    raw = DualQuaternion._trusted(np.zeros(8))
    for read in (
        lambda: raw.as_matrix(),
        lambda: raw.translation,
        lambda: raw.rotation,
        lambda: raw.transform_points([1.0, 2.0, 3.0]),
        lambda: raw.transform_vectors([1.0, 2.0, 3.0]),
    ):
        with pytest.raises(InputError, match="rotation part vanishes"):
            read()


def test_identity_rejects_bad_shapes():
    for bad in (-1, 2.5, (2, -3), "3", (True,)):
        with pytest.raises(InputError, match="batch shape of non-negative ints"):
            DualQuaternion.identity(bad)


def test_reshape_and_concatenate():
    dq = DualQuaternion.from_translation(np.arange(18.0).reshape(6, 3))
    assert dq.reshape(2, 3).shape == (2, 3)
    assert dq.reshape((3, -1)).shape == (3, 2)
    np.testing.assert_array_equal(dq.reshape(2, 3)[1, 0].translation, [9.0, 10.0, 11.0])
    with pytest.raises(InputError, match="holding 6 transforms"):
        dq.reshape(4)
    joined = DualQuaternion.concatenate([dq, dq[0], np.asarray(dq[:2])])
    assert joined.shape == (9,)
    np.testing.assert_array_equal(joined[6].translation, [0.0, 1.0, 2.0])
    with pytest.raises(InputError, match=r"one trailing batch shape.*item 1"):
        DualQuaternion.concatenate([dq, DualQuaternion.identity((2, 2))])
    with pytest.raises(InputError, match="at least one"):
        DualQuaternion.concatenate([])
    with pytest.raises(InputError, match="item 1 to concatenate"):
        DualQuaternion.concatenate([dq, "frame"])


def test_element_wise_array_conversion_keeps_dtype_rules():
    dq = DualQuaternion.identity(2)
    assert np.asarray(dq, dtype=np.float32).dtype == np.float32
    assert np.array(dq, copy=True).flags.writeable
    with pytest.raises(ValueError):
        np.array(dq, dtype=np.float32, copy=False)


@pytest.mark.parametrize(
    "call",
    [
        lambda: DualQuaternion.from_axis_angle(np.ones((3, 3)), np.ones(4)),
        lambda: DualQuaternion.from_quaternion(np.ones((3, 4)), np.ones((4, 3))),
        lambda: DualQuaternion.identity(3).pow(np.ones(4)),
        lambda: DualQuaternion.identity(3) * DualQuaternion.identity(4),
        lambda: DualQuaternion.from_screw(np.ones((3, 3)), np.zeros((4, 3)), 1.0, 0.0),
        lambda: DualQuaternion.identity(3).transform_points(np.ones((4, 3))),
        lambda: DualQuaternion.identity(3).transform_vectors(np.ones((4, 3))),
    ],
)
def test_batch_shapes_that_do_not_broadcast_are_named(call):
    with pytest.raises(InputError, match=r"broadcastable batch shapes.*\(3,\).*\(4,\)"):
        call()


def test_from_scipy_rejects_other_types():
    with pytest.raises(InputError, match="scipy.spatial.transform.Rotation, got str"):
        DualQuaternion.from_scipy("x")


def test_normalized_refuses_a_vanishing_rotation_part():
    with pytest.raises(InputError, match="rotation part vanishes at index 1"):
        DualQuaternion._trusted(np.r_[np.eye(8)[:1], np.zeros((1, 8))]).normalized()


# ---- conversions ----------------------------------------------------------------------------


def test_from_matrix_and_as_matrix_match_pytransform3d_in_batches(rng, oracle):
    frames = oracle.random_frames(rng, (5, 3), scale=1e3)
    matrices = oracle.matrices(frames)
    dq = DualQuaternion.from_matrix(matrices)
    assert dq.shape == (5, 3)
    assert oracle.same_transform(dq, frames) < 1e-15 * 1e3 * 10
    np.testing.assert_allclose(DualQuaternion(frames).as_matrix(), matrices, atol=1e-12 * 1e3)
    np.testing.assert_allclose(dq.as_matrix(), matrices, atol=1e-12 * 1e3)


@pytest.mark.parametrize("angle", EDGE_ANGLES)
def test_from_matrix_edge_angles(rng, angle):
    axis = rng.normal(size=3)
    matrix = pt.transform_from(
        pr.matrix_from_axis_angle(np.r_[axis / np.linalg.norm(axis), angle]),
        rng.normal(size=3) * 1e3,
    )
    dq = DualQuaternion.from_matrix(matrix)
    np.testing.assert_allclose(dq.as_matrix(), matrix, atol=1e-12 * 1e3)
    np.testing.assert_allclose(np.linalg.norm(dq.rotation), 1.0, atol=1e-15)


def test_from_matrix_rejects_non_rigid_naming_the_index():
    good = np.tile(np.eye(4), (2, 3, 1, 1))
    reflected = good.copy()
    reflected[1, 2, 0, 0] = -1.0
    with pytest.raises(InputError, match=r"index \(1, 2\).*reflection"):
        DualQuaternion.from_matrix(reflected)
    sheared = good.copy()
    sheared[0, 1, 0, 1] = 0.1
    with pytest.raises(InputError, match=r"index \(0, 1\).*not orthonormal"):
        DualQuaternion.from_matrix(sheared)
    projective = good.copy()
    projective[1, 0, 3, 0] = 1.0
    with pytest.raises(InputError, match=r"index \(1, 0\).*last row"):
        DualQuaternion.from_matrix(projective)
    with pytest.raises(InputError, match=r"shape \(\.\.\., 4, 4\), got \(3, 4\)"):
        DualQuaternion.from_matrix(np.eye(4)[:3])
    nan = good.copy()
    nan[0, 2, 1, 3] = np.nan
    with pytest.raises(InputError, match=r"finite.*index \(0, 2\)"):
        DualQuaternion.from_matrix(nan)


def test_from_translation_and_translation(rng):
    t = rng.normal(size=(4, 3)) * 1e3
    dq = DualQuaternion.from_translation(t)
    np.testing.assert_allclose(dq.translation, t, rtol=0, atol=1e-12 * 1e3)
    np.testing.assert_allclose(dq.rotation, np.tile([1.0, 0, 0, 0], (4, 1)))
    expected = [pt.dual_quaternion_from_pq(np.r_[ti, 1, 0, 0, 0]) for ti in t]
    np.testing.assert_allclose(np.asarray(dq), expected, atol=1e-12)
    with pytest.raises(InputError, match=r"translations with shape \(\.\.\., 3\)"):
        DualQuaternion.from_translation([1.0, 2.0])


def test_from_quaternion_normalises_and_matches_pytransform3d(rng):
    q = rng.normal(size=(6, 4))
    t = rng.normal(size=(6, 3))
    dq = DualQuaternion.from_quaternion(q * 3.0, translation=t)
    for i in range(6):
        reference = pt.dual_quaternion_from_pq(np.r_[t[i], q[i] / np.linalg.norm(q[i])])
        assert (
            min(
                np.abs(np.asarray(dq[i]) - reference).max(),
                np.abs(np.asarray(dq[i]) + reference).max(),
            )
            < 1e-14
        )
    assert (dq.rotation[:, 0] >= 0).all()
    q[4] = 0.0
    with pytest.raises(InputError, match="zero quaternion at index 4"):
        DualQuaternion.from_quaternion(q)


def test_from_axis_angle_matches_pytransform3d_and_degrees(rng):
    axes = rng.normal(size=(5, 3))
    angles = rng.uniform(-4, 4, size=5)
    dq = DualQuaternion.from_axis_angle(axes, angles, translation=[1.0, 2.0, 3.0])
    for i in range(5):
        a = np.r_[axes[i] / np.linalg.norm(axes[i]), angles[i]]
        np.testing.assert_allclose(
            dq[i].as_rotation_matrix(), pr.matrix_from_axis_angle(a), atol=1e-14
        )
    np.testing.assert_allclose(dq.translation, np.tile([1.0, 2.0, 3.0], (5, 1)), atol=1e-14)
    in_degrees = DualQuaternion.from_axis_angle(axes, np.rad2deg(angles), degrees=True)
    np.testing.assert_allclose(in_degrees.as_rotation_matrix(), dq.as_rotation_matrix(), atol=1e-14)
    axes[3] = 0.0
    with pytest.raises(InputError, match="zero vector at index 3"):
        DualQuaternion.from_axis_angle(axes, angles)


SEQUENCES = ["xyz", "XYZ", "zyx", "ZYX", "zxz", "ZXZ", "yx", "XY", "z", "Y"]


@pytest.mark.parametrize("seq", SEQUENCES)
def test_from_euler_matches_scipy(rng, seq):
    angles = rng.uniform(-np.pi, np.pi, size=(7, len(seq)))
    dq = DualQuaternion.from_euler(seq, angles)
    expected = Rotation.from_euler(seq, angles).as_matrix()
    np.testing.assert_allclose(dq.as_rotation_matrix(), expected, atol=1e-14)
    in_degrees = DualQuaternion.from_euler(seq, np.rad2deg(angles), degrees=True)
    np.testing.assert_allclose(in_degrees.as_rotation_matrix(), expected, atol=1e-14)
    np.testing.assert_allclose(dq.translation, 0.0, atol=1e-15)


def test_from_euler_single_axis_takes_plain_angles():
    dq = DualQuaternion.from_euler("z", 0.5)
    assert dq.shape == ()
    np.testing.assert_allclose(
        dq.as_rotation_matrix(), Rotation.from_euler("z", 0.5).as_matrix(), atol=1e-15
    )
    angles = np.array([0.1, -0.7, 2.0])
    for form in (angles, angles[:, None]):
        batch = DualQuaternion.from_euler("Y", form)
        assert batch.shape == (3,)
        np.testing.assert_allclose(
            batch.as_rotation_matrix(),
            Rotation.from_euler("Y", angles[:, None]).as_matrix(),
            atol=1e-15,
        )


def test_docstring_examples():
    import doctest

    import dqcad.algebra

    result = doctest.testmod(dqcad.algebra)
    assert result.attempted > 0 and result.failed == 0


@pytest.mark.parametrize("seq", ["xYz", "xyzx", "", "abc", 3])
def test_from_euler_rejects_bad_sequences(seq):
    with pytest.raises(InputError, match="Euler sequence"):
        DualQuaternion.from_euler(seq, [0.1, 0.2, 0.3])


def test_from_euler_rejects_wrong_angle_count():
    with pytest.raises(InputError, match=r"Euler angles for 'xyz' with shape \(\.\.\., 3\)"):
        DualQuaternion.from_euler("xyz", [0.1, 0.2])
    with pytest.raises(InputError, match=r"Euler angles for 'xyz' with shape \(\.\.\., 3\)"):
        DualQuaternion.from_euler("xyz", 0.5)


def test_scipy_round_trip(rng):
    rotation = Rotation.random(6, random_state=1)
    t = rng.normal(size=(6, 3))
    dq = DualQuaternion.from_scipy(rotation, t)
    np.testing.assert_allclose(dq.as_rotation_matrix(), rotation.as_matrix(), atol=1e-14)
    back, t_back = dq.as_scipy()
    np.testing.assert_allclose(back.as_matrix(), rotation.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(t_back, t, atol=1e-14)
    single, t_single = DualQuaternion.from_scipy(rotation[2], t[2]).as_scipy()
    np.testing.assert_allclose(single.as_matrix(), rotation[2].as_matrix(), atol=1e-14)
    np.testing.assert_allclose(t_single, t[2], atol=1e-14)


# ---- algebra ----------------------------------------------------------------------------------


def test_product_matches_pytransform3d_and_matrix_order(rng, oracle):
    a = oracle.random_frames(rng, 20)
    b = oracle.random_frames(rng, 20)
    product = DualQuaternion(a) * DualQuaternion(b)
    expected = [pt.concatenate_dual_quaternions(a[i], b[i]) for i in range(20)]
    np.testing.assert_allclose(np.asarray(product), expected, atol=1e-13)
    # Like matrices: a * b applies b first.
    np.testing.assert_allclose(
        product.as_matrix(), oracle.matrices(a) @ oracle.matrices(b), atol=1e-12 * 10
    )


def test_product_broadcasts_and_refuses_other_types(rng, oracle):
    a = DualQuaternion(oracle.random_frames(rng, (4, 1)))
    b = DualQuaternion(oracle.random_frames(rng, 3))
    assert (a * b).shape == (4, 3)
    np.testing.assert_allclose(
        (a * b)[2, 1].as_matrix(), a[2, 0].as_matrix() @ b[1].as_matrix(), atol=1e-12
    )
    with pytest.raises(TypeError):
        a * 2.0
    with pytest.raises(TypeError):
        a * np.asarray(b)
    with pytest.raises(TypeError):
        np.asarray(b) * a
    with pytest.raises(TypeError):
        2.0 * a


def test_inverse_matches_pytransform3d_also_for_non_unit(rng, oracle):
    frames = oracle.random_frames(rng, 10, scale=1e3)
    dq = DualQuaternion(frames)
    expected = np.array([pt.invert_transform(m) for m in oracle.matrices(frames)])
    np.testing.assert_allclose(dq.inv().as_matrix(), expected, atol=1e-12 * 1e3)
    scaled = DualQuaternion(frames * 2.5)
    np.testing.assert_allclose(scaled.inv().as_matrix(), expected, atol=1e-12 * 1e3)
    identity = np.asarray((scaled * scaled.inv()).normalized())
    assert oracle.same_transform(identity, np.tile(np.eye(8)[0], (10, 1))) < 1e-12


def test_the_three_conjugates_are_named_apart(rng, oracle):
    frame = oracle.random_frames(rng)
    dq = DualQuaternion(frame)
    np.testing.assert_allclose(np.asarray(dq.quaternion_conjugate()), pt.dq_q_conj(frame))
    np.testing.assert_allclose(np.asarray(dq.combined_conjugate()), pt.dq_conj(frame))
    w, x, y, z, dw, dx, dy, dz = frame
    np.testing.assert_array_equal(np.asarray(dq.dual_conjugate()), [w, x, y, z, -dw, -dx, -dy, -dz])
    np.testing.assert_array_equal(
        np.asarray(dq.combined_conjugate()), [w, -x, -y, -z, -dw, dx, dy, dz]
    )
    # For a unit value the quaternion conjugate is the inverse.
    np.testing.assert_allclose(
        np.asarray(dq.quaternion_conjugate()), np.asarray(dq.inv()), atol=1e-15
    )


def test_point_sandwich_with_combined_conjugate_is_rotation_plus_translation(rng, oracle):
    frames = DualQuaternion(oracle.random_frames(rng, 8, scale=50))
    points = rng.normal(size=(8, 3)) * 20
    matrix = frames.as_matrix()
    expected = np.einsum("kij,kj->ki", matrix[:, :3, :3], points) + matrix[:, :3, 3]
    as_dq = DualQuaternion(np.concatenate((np.tile([1.0, 0, 0, 0, 0], (8, 1)), points), axis=1))
    sandwich = np.asarray(frames * as_dq * frames.combined_conjugate())
    np.testing.assert_allclose(sandwich[:, 5:], expected, atol=1e-12 * 100)
    np.testing.assert_allclose(frames.transform_points(points), expected, atol=1e-12 * 100)
    for i in range(8):
        np.testing.assert_allclose(
            pt.dq_prod_vector(np.asarray(frames[i]), points[i]), expected[i], atol=1e-12 * 100
        )
    # The paper's zeta p zeta^-1 loses the translation: only R v remains.
    wrong = np.asarray(frames * as_dq * frames.inv())
    np.testing.assert_allclose(wrong[:, 5:], frames.transform_vectors(points), atol=1e-12 * 100)


def test_transform_points_and_vectors_broadcast(rng, oracle):
    frames = DualQuaternion(oracle.random_frames(rng, 4))
    points = rng.normal(size=(6, 1, 3))
    moved = frames.transform_points(points)
    assert moved.shape == (6, 4, 3)
    matrix = frames.as_matrix()
    np.testing.assert_allclose(
        moved[5, 2], matrix[2, :3, :3] @ points[5, 0] + matrix[2, :3, 3], atol=1e-12 * 10
    )
    directions = frames.transform_vectors(points)
    np.testing.assert_allclose(directions[5, 2], matrix[2, :3, :3] @ points[5, 0], atol=1e-13)
    with pytest.raises(InputError, match=r"points with shape \(\.\.\., 3\), got \(4,\)"):
        frames.transform_points(np.ones(4))
    with pytest.raises(InputError, match="finite vectors"):
        frames.transform_vectors([np.nan, 0, 0])


def test_rotation_matrices_are_proper_orthogonal_even_for_raw_values(rng, oracle):
    raw = DualQuaternion(
        oracle.random_frames(rng, 50) * rng.uniform(0.2, 3.0, size=(50, 1))
        + rng.normal(size=(50, 8)) * 0.3
    )
    r = raw.as_matrix()[:, :3, :3]
    np.testing.assert_allclose(
        np.einsum("kji,kjl->kil", r, r), np.tile(np.eye(3), (50, 1, 1)), atol=1e-14
    )
    np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=1e-14)


def test_normalized_keeps_translation_and_makes_unit(rng, oracle):
    frames = oracle.random_frames(rng, 10, scale=100)
    t = oracle.matrices(frames)[:, :3, 3]
    # An orthogonality defect and a scale error, as a LERP blend or drift would leave.
    raw = frames * 1.7
    raw[:, 4:] += 0.01 * raw[:, :4]
    unit = DualQuaternion(raw).normalized()
    size, dot = unit.norm_defects()
    assert size.max() < 1e-15 and dot.max() < 1e-12
    np.testing.assert_allclose(unit.translation, t, atol=1e-12 * 100)
    np.testing.assert_allclose(DualQuaternion(raw).translation, t, atol=1e-12 * 100)
    np.testing.assert_allclose(np.asarray(unit), oracle.normalize(raw), atol=1e-14)


def test_rotation_is_unit_with_non_negative_w(rng, oracle):
    frames = oracle.random_frames(rng, 30)
    r = DualQuaternion(-frames * 2.0).rotation
    np.testing.assert_allclose(np.linalg.norm(r, axis=-1), 1.0, atol=1e-15)
    assert (r[:, 0] >= 0).all()
    np.testing.assert_allclose(np.abs(r), np.abs(frames[:, :4]), atol=1e-15)


def test_allclose_is_sign_insensitive(rng, oracle):
    frames = DualQuaternion(oracle.random_frames(rng, 5))
    assert frames.allclose(DualQuaternion(-np.asarray(frames)))
    assert not frames.allclose(frames * DualQuaternion.from_translation([0.0, 0.0, 1e-3]))


# ---- screws, powers, log and exp ---------------------------------------------------------------


def test_log_is_pytransform3d_exponential_coordinates(rng, oracle):
    frames = oracle.random_frames(rng, 30, scale=100)
    matrices = oracle.matrices(frames)
    expected = np.array([pt.exponential_coordinates_from_transform(m) for m in matrices])
    np.testing.assert_allclose(DualQuaternion(frames).log(), expected, atol=1e-12 * 100)
    np.testing.assert_allclose(DualQuaternion(-frames).log(), expected, atol=1e-12 * 100)
    back = DualQuaternion.exp(expected).as_matrix()
    np.testing.assert_allclose(back, matrices, atol=1e-12 * 100)
    with pytest.raises(InputError, match=r"twists.*shape \(\.\.\., 6\)"):
        DualQuaternion.exp(np.ones(5))


@pytest.mark.parametrize("angle", EDGE_ANGLES[:-1])
def test_log_and_exp_at_edge_angles(rng, angle):
    point = rng.normal(size=3) * 1e3
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    matrix = screw_matrix(point, direction, angle, 250.0)
    twist = DualQuaternion.from_matrix(matrix).log()
    # The twist of a screw: omega = angle u, v = -omega x point + displacement u.
    expected = np.r_[angle * direction, -np.cross(angle * direction, point) + 250.0 * direction]
    np.testing.assert_allclose(twist, expected, atol=1e-12 * 1e3)
    np.testing.assert_allclose(DualQuaternion.exp(twist).as_matrix(), matrix, atol=1e-12 * 1e3)


def test_log_of_pure_translation_and_identity():
    t = np.array([3e2, -4e2, 5.0])
    np.testing.assert_allclose(
        DualQuaternion.from_translation(t).log(), np.r_[0, 0, 0, t], atol=1e-12
    )
    np.testing.assert_array_equal(DualQuaternion.identity().log(), np.zeros(6))


@pytest.mark.parametrize("angle", EDGE_ANGLES[:-1])
def test_pow_matches_screw_motion(rng, angle):
    point = rng.normal(size=3) * 1e3
    direction = rng.normal(size=3)
    dq = DualQuaternion.from_matrix(screw_matrix(point, direction, angle, -40.0))
    s = np.array([0.0, 0.3, 1.0, 2.0, -0.5])
    powers = dq.pow(s)
    assert powers.shape == (5,)
    for k, sk in enumerate(s):
        np.testing.assert_allclose(
            powers[k].as_matrix(),
            screw_matrix(point, direction, sk * angle, sk * -40.0),
            atol=1e-12 * 1e3,
        )
    np.testing.assert_allclose((dq**2).as_matrix(), (dq * dq).as_matrix(), atol=1e-12 * 1e3)


def test_pow_matches_pytransform3d(rng, oracle):
    frames = oracle.random_frames(rng, 15)
    s = rng.uniform(-1, 2, size=15)
    ours = DualQuaternion(frames).pow(s)
    expected = [pt.dual_quaternion_power(frames[i], s[i]) for i in range(15)]
    assert oracle.same_transform(ours, expected) < 1e-12 * 10


def test_pow_at_exactly_180_degrees_is_one_of_the_two_screws():
    dq = DualQuaternion.from_axis_angle([0.0, 0.0, 1.0], np.pi, translation=[2.0, 0.0, 6.0])
    half = dq.pow(0.5).as_matrix()
    # Either way round the z axis through (1, 0, 0), a quarter turn with half the lift.
    candidates = [screw_matrix([1.0, 0, 0], [0, 0, 1.0], sign * np.pi / 2, 3.0) for sign in (1, -1)]
    assert min(np.abs(half - c).max() for c in candidates) < 1e-12


def test_screw_parameters_match_pytransform3d(rng, oracle):
    frames = oracle.random_frames(rng, 20, scale=100)
    direction, moment, angle, displacement = DualQuaternion(frames).as_screw()
    for i in range(20):
        q, s_axis, pitch, theta = pt.screw_parameters_from_dual_quaternion(frames[i])
        np.testing.assert_allclose(direction[i], s_axis, atol=1e-12)
        np.testing.assert_allclose(moment[i], np.cross(q, s_axis), atol=1e-12 * 100)
        np.testing.assert_allclose(angle[i], theta, atol=1e-13)
        np.testing.assert_allclose(displacement[i], pitch * theta, atol=1e-12 * 100)
        reference = pt.dual_quaternion_from_screw_parameters(q, s_axis, pitch, theta)
        ours = DualQuaternion.from_screw(s_axis, np.cross(q, s_axis), theta, pitch * theta)
        assert oracle.same_transform(ours, reference) < 1e-12 * 100
    back = DualQuaternion.from_screw(direction, moment, angle, displacement)
    assert oracle.same_transform(back, frames) < 1e-12 * 100


def test_from_screw_semantics():
    # A quarter turn about the vertical line through (1, 0, 0), lifting by 2.
    line_point = np.array([1.0, 0.0, 0.0])
    direction = np.array([0.0, 0.0, 1.0])
    dq = DualQuaternion.from_screw(direction * 5.0, np.cross(line_point, direction), np.pi / 2, 2.0)
    np.testing.assert_allclose(
        dq.as_matrix(), screw_matrix(line_point, direction, np.pi / 2, 2.0), atol=1e-15
    )
    # Points on the axis only slide along it.
    np.testing.assert_allclose(dq.transform_points([1.0, 0.0, 7.0]), [1.0, 0.0, 9.0], atol=1e-15)
    with pytest.raises(InputError, match="non-zero screw direction, got a zero vector at index 1"):
        DualQuaternion.from_screw([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]], [0.0, 0.0, 0.0], 1.0, 0.0)


def test_as_screw_of_pure_translation_and_identity():
    direction, moment, angle, displacement = DualQuaternion.from_translation(
        [0, 3.0, 4.0]
    ).as_screw()
    np.testing.assert_allclose(direction, [0.0, 0.6, 0.8])
    np.testing.assert_allclose(moment, 0.0)
    assert angle == 0.0
    np.testing.assert_allclose(displacement, 5.0)
    direction, moment, angle, displacement = DualQuaternion.identity().as_screw()
    np.testing.assert_allclose(np.linalg.norm(direction), 1.0)
    assert angle == 0.0 and displacement == 0.0


@pytest.mark.parametrize("angle", EDGE_ANGLES[1:])
def test_as_screw_edge_angles_recover_axis(rng, angle):
    point = rng.normal(size=3) * 1e3
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    matrix = screw_matrix(point, direction, angle, 12.0)
    d, m, a, s = DualQuaternion.from_matrix(matrix).as_screw()
    if np.dot(d, direction) < 0:  # exactly 180 degrees: either sense of the axis is shortest
        d, m, s = -d, -m, -s
    np.testing.assert_allclose(d, direction, atol=1e-9)
    np.testing.assert_allclose(a, angle, atol=1e-14)
    np.testing.assert_allclose(s, 12.0, atol=1e-9 * 1e3)
    if angle > 1e-6:
        np.testing.assert_allclose(m, np.cross(point, direction), atol=1e-9 * 1e3)


# ---- property tests ---------------------------------------------------------------------------

finite = st.floats(-1e3, 1e3, allow_nan=False)
unit_interval = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    axis=st.tuples(unit_interval, unit_interval, unit_interval).filter(
        lambda a: np.linalg.norm(a) > 1e-3
    ),
    angle=st.floats(-np.pi, np.pi, allow_nan=False),
    t=st.tuples(finite, finite, finite),
    s=st.floats(-2.0, 2.0, allow_nan=False),
)
def test_property_matrix_round_trip_and_pow_additivity(axis, angle, t, s):
    matrix = pt.transform_from(
        pr.matrix_from_axis_angle(np.r_[np.asarray(axis) / np.linalg.norm(axis), angle]), t
    )
    dq = DualQuaternion.from_matrix(matrix)
    scale = max(1.0, float(np.abs(t).max()))
    np.testing.assert_allclose(dq.as_matrix(), matrix, atol=1e-12 * scale)
    np.testing.assert_allclose(DualQuaternion.exp(dq.log()).as_matrix(), matrix, atol=1e-11 * scale)
    # Powers of one screw commute and add; valid away from the 180-degree ambiguity.
    if abs(angle) < np.pi - 1e-3:
        np.testing.assert_allclose(
            (dq.pow(s) * dq.pow(1 - s)).as_matrix(), matrix, atol=1e-11 * scale
        )


@settings(max_examples=60, deadline=None)
@given(
    q1=st.tuples(*[unit_interval] * 4).filter(lambda q: np.linalg.norm(q) > 1e-2),
    q2=st.tuples(*[unit_interval] * 4).filter(lambda q: np.linalg.norm(q) > 1e-2),
    t1=st.tuples(finite, finite, finite),
    t2=st.tuples(finite, finite, finite),
)
def test_property_product_and_inverse_match_matrices(q1, q2, t1, t2):
    a = DualQuaternion.from_quaternion(q1, t1)
    b = DualQuaternion.from_quaternion(q2, t2)
    ma = pt.transform_from_pq(np.r_[t1, np.asarray(q1) / np.linalg.norm(q1)])
    mb = pt.transform_from_pq(np.r_[t2, np.asarray(q2) / np.linalg.norm(q2)])
    scale = max(1.0, float(np.abs(np.r_[t1, t2]).max()))
    np.testing.assert_allclose((a * b).as_matrix(), ma @ mb, atol=1e-12 * scale)
    np.testing.assert_allclose(a.inv().as_matrix(), pt.invert_transform(ma), atol=1e-12 * scale)


@pytest.mark.parametrize(
    "call, match",
    [
        (
            lambda: DualQuaternion.from_translation([[0, 0, 0], [0, np.nan, 0]]),
            r"finite translations.*index 1",
        ),
        (
            lambda: DualQuaternion.from_quaternion([1, 0, 0, 0], [np.inf, 0, 0]),
            "finite translations",
        ),
        (
            lambda: DualQuaternion.from_quaternion([[1, 0, 0, 0], [1, np.nan, 0, 0]]),
            r"finite quaternions.*index 1",
        ),
        (
            lambda: DualQuaternion.from_axis_angle([0, 0, 1], [0.1, np.nan]),
            r"finite rotation angles.*index 1",
        ),
        (lambda: DualQuaternion.from_axis_angle([0, np.nan, 1], 0.1), "finite rotation axes"),
        (lambda: DualQuaternion.from_axis_angle([0, 1], 0.1), r"rotation axes with shape"),
        (
            lambda: DualQuaternion.from_euler("xy", [[0.1, 0.2], [np.nan, 0.0]]),
            r"finite Euler angles.*index 1",
        ),
        (
            lambda: DualQuaternion.from_screw([0, 0, 1], [0, 0, 0], np.nan, 0.0),
            "finite screw angles",
        ),
        (
            lambda: DualQuaternion.from_screw([0, 0, 1], [0, 0, np.inf], 1.0, 0.0),
            "finite screw moments",
        ),
        (
            lambda: DualQuaternion.from_screw([0, 0, 1], [0, 0, 0], 1.0, [0.0, np.nan]),
            r"finite screw displacements.*index 1",
        ),
        (lambda: DualQuaternion.identity(2).pow([0.5, np.nan]), r"finite exponents.*index 1"),
        (lambda: DualQuaternion.identity().pow("half"), "exponents"),
    ],
)
def test_constructors_and_operations_reject_non_finite_input(call, match):
    with pytest.raises(InputError, match=match):
        call()


def test_empty_batches_are_valid():
    empty = DualQuaternion(np.zeros((0, 8)))
    assert empty.shape == (0,) and len(empty) == 0 and list(empty) == []
    assert DualQuaternion.identity(0).as_matrix().shape == (0, 4, 4)
    assert DualQuaternion.from_translation(np.zeros((0, 3))).shape == (0,)
    assert DualQuaternion.from_matrix(np.zeros((0, 4, 4))).shape == (0,)
    assert DualQuaternion.identity().transform_points(np.zeros((0, 3))).shape == (0, 3)
    assert DualQuaternion.identity().pow(np.zeros(0)).shape == (0,)
    assert (empty * DualQuaternion.identity()).shape == (0,)
