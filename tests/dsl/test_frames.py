"""Frame constructors against scipy's Rotation and hand-made homogeneous matrices."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import dqcad
from dqcad import DualQuaternion, InputError


def homogeneous(rotation: np.ndarray, translation=(0.0, 0.0, 0.0)) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rotation
    m[:3, 3] = translation
    return m


def test_frame_euler_matches_scipy(rng):
    for _ in range(20):
        angles = rng.uniform(-180, 180, size=3)
        position = rng.normal(size=3) * 20
        f = dqcad.frame(position, rotate=angles)
        expected = homogeneous(
            Rotation.from_euler("xyz", angles, degrees=True).as_matrix(), position
        )
        np.testing.assert_allclose(f.as_matrix(), expected, atol=1e-12)


def test_frame_axis_angle_matches_scipy(rng):
    for _ in range(20):
        axis = rng.normal(size=3)
        angle = rng.uniform(-360, 360)
        f = dqcad.frame((1, 2, 3), axis=axis, angle=angle)
        rotvec = axis / np.linalg.norm(axis) * math.radians(angle)
        expected = homogeneous(Rotation.from_rotvec(rotvec).as_matrix(), (1, 2, 3))
        np.testing.assert_allclose(f.as_matrix(), expected, atol=1e-12)


def test_default_frame_is_identity_and_position_only_translates():
    np.testing.assert_allclose(dqcad.frame().as_matrix(), np.eye(4))
    np.testing.assert_allclose(
        dqcad.frame((4, 5, 6)).as_matrix(), homogeneous(np.eye(3), (4, 5, 6))
    )


def test_translate_and_axis_rotations_against_hand_matrices():
    np.testing.assert_allclose(
        dqcad.translate(1, 2, 3).as_matrix(), homogeneous(np.eye(3), (1, 2, 3))
    )
    np.testing.assert_allclose(
        dqcad.translate((1, 2, 3)).as_matrix(), homogeneous(np.eye(3), (1, 2, 3))
    )
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    np.testing.assert_allclose(dqcad.rotate_x(30).as_matrix(), homogeneous(rx), atol=1e-15)
    np.testing.assert_allclose(dqcad.rotate_y(30).as_matrix(), homogeneous(ry), atol=1e-15)
    np.testing.assert_allclose(dqcad.rotate_z(30).as_matrix(), homogeneous(rz), atol=1e-15)


def test_composition_with_star_is_matrix_product():
    a = dqcad.translate(10, 0, 0)
    b = dqcad.rotate_z(90)
    np.testing.assert_allclose((a * b).as_matrix(), a.as_matrix() @ b.as_matrix(), atol=1e-12)
    # Apply b first, then a: the point (1, 0, 0) turns to (0, 1, 0) and moves to (10, 1, 0).
    np.testing.assert_allclose((a * b).transform_points([1.0, 0, 0]), [10, 1, 0], atol=1e-12)


def test_rotate_about_a_line():
    f = dqcad.rotate_about((0, 0, 1), 90, point=(5, 0, 0))
    np.testing.assert_allclose(f.transform_points([5.0, 0, 7]), [5, 0, 7], atol=1e-12)
    np.testing.assert_allclose(f.transform_points([6.0, 0, 0]), [5, 1, 0], atol=1e-12)
    rz = Rotation.from_euler("z", 90, degrees=True).as_matrix()
    expected = (
        homogeneous(np.eye(3), (5, 0, 0)) @ homogeneous(rz) @ homogeneous(np.eye(3), (-5, 0, 0))
    )
    np.testing.assert_allclose(f.as_matrix(), expected, atol=1e-12)


def test_screw_moves_along_its_axis():
    f = dqcad.screw(360, 5.0)
    np.testing.assert_allclose(f.transform_points([1.0, 0, 0]), [1, 0, 5], atol=1e-12)
    half = dqcad.screw(180, 2.0, axis=(1, 0, 0), point=(0, 1, 0))
    np.testing.assert_allclose(half.transform_points([0.0, 2, 0]), [2, 0, 0], atol=1e-12)


@pytest.mark.parametrize(
    ("direction", "up"),
    [
        ((1, 0, 0), (0, 0, 1)),
        ((1, 2, 3), (0, 0, 1)),
        ((0, 0, 1), None),
        ((0, 0, -2), None),
        ((1, 1, 0), None),
        ((0, 1, 0), (1, 1, 1)),
    ],
)
def test_look_at_axes(direction, up):
    f = dqcad.look_at((1, 2, 3), direction, up)
    m = f.as_matrix()
    r = m[:3, :3]
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    d = np.asarray(direction, float)
    np.testing.assert_allclose(r[:, 2], d / np.linalg.norm(d), atol=1e-12)
    np.testing.assert_allclose(m[:3, 3], [1, 2, 3])
    up_v = (
        np.array([0.0, 0, 1])
        if up is None and abs(d[2]) < np.linalg.norm(d) * 0.999
        else (np.array([0.0, 1, 0]) if up is None else np.asarray(up, float))
    )
    # The Y axis lies in the plane of direction and up, on up's side.
    assert abs(np.dot(np.cross(d, up_v), r[:, 1])) < 1e-9
    assert np.dot(r[:, 1], up_v) > 0


def test_frames_stacks_every_input_form(rng):
    items = [dqcad.frame(rng.normal(size=3), rotate=rng.uniform(-90, 90, 3)) for _ in range(5)]
    batch = dqcad.frames(items)
    assert batch.shape == (5,)
    mats = np.stack([f.as_matrix() for f in items])
    np.testing.assert_allclose(batch.as_matrix(), mats, atol=1e-12)
    assert dqcad.frames(mats).allclose(batch)
    assert dqcad.frames(list(mats)).allclose(batch)
    assert dqcad.frames(np.asarray(batch)).allclose(batch)
    assert dqcad.frames(batch).allclose(batch)
    mixed = dqcad.frames([items[0], mats[1], np.asarray(items[2])])
    assert mixed.allclose(batch[:3])
    # Non-unit input is normalised.
    assert dqcad.frames([2.0 * np.asarray(items[0]), items[1]]).allclose(batch[:2])


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: dqcad.look_at((0, 0, 0), (0, 0, 0)), "non-zero look_at direction"),
        (lambda: dqcad.look_at((0, 0, 0), (0, 0, 1), up=(0, 0, 5)), "not parallel"),
        (lambda: dqcad.look_at((0, 0, 0), (1, 0, 0), up=(0, 0, 0)), "non-zero look_at up"),
        (lambda: dqcad.look_at((0, float("nan"), 0), (1, 0, 0)), "finite"),
        (lambda: dqcad.frame((0, 0, float("nan"))), "finite"),
        (lambda: dqcad.frame((0, 0)), "3D vector"),
        (lambda: dqcad.frame(rotate=(0, float("inf"), 0)), "finite"),
        (lambda: dqcad.frame(axis=(0, 0, 1), angle=float("nan")), "finite angle"),
        (lambda: dqcad.frame(axis=(0, 0, 0), angle=10), "non-zero rotation axis"),
        (lambda: dqcad.frame(rotate=(1, 2, 3), axis=(0, 0, 1), angle=5), "not both|got both"),
        (lambda: dqcad.frame(angle=30), "needs axis"),
        (lambda: dqcad.rotate_x("ninety"), "angle in degrees"),
        (lambda: dqcad.rotate_z(float("nan")), "finite"),
        (lambda: dqcad.translate(1, float("nan"), 0), "finite"),
        (lambda: dqcad.translate((1, 2, 3), 4), "both forms"),
        (lambda: dqcad.rotate_about((0, 0, 0), 10), "non-zero rotation axis"),
        (lambda: dqcad.screw(90, float("nan")), "finite"),
        (lambda: dqcad.frames([]), "empty"),
        (lambda: dqcad.frames(5), "sequence of frames"),
        (lambda: dqcad.frames([dqcad.frame(), np.zeros(8)]), "control frame 1"),
        (
            lambda: dqcad.frames([dqcad.frame(), [1, 0, 0, float("nan"), 0, 0, 0, 0]]),
            "control frame 1",
        ),
        (lambda: dqcad.frames([dqcad.frame(), np.ones(3)]), "control frame 1"),
        (
            lambda: dqcad.frames([dqcad.frame(), dqcad.frames([dqcad.frame()] * 2)]),
            "control frame 1",
        ),
        (lambda: dqcad.frames(np.zeros((3, 5))), "shape"),
        (lambda: dqcad.frames(np.tile(np.diag([1.0, 1, -1, 1]), (2, 1, 1))), "reflection"),
    ],
)
def test_errors(make, match):
    with pytest.raises(InputError, match=match):
        make()


def test_constructors_return_dual_quaternions():
    for f in (
        dqcad.frame(),
        dqcad.translate(1, 2, 3),
        dqcad.rotate_y(5),
        dqcad.look_at((0, 0, 0), (1, 0, 0)),
        dqcad.rotate_about((1, 0, 0), 3),
        dqcad.screw(10, 1),
    ):
        assert isinstance(f, DualQuaternion) and f.shape == ()


@pytest.mark.parametrize(
    "make",
    [
        lambda: dqcad.sweep(dqcad.circle(1), [(0, 0, 0), (0, 0, 10)]),
        lambda: dqcad.sweep(dqcad.circle(1), np.array([[0, 0, 0], [0, 0, 10.0]])),
        lambda: dqcad.FrameCurve([(0, 0, 0), (0, 0, 10)]),
        lambda: dqcad.FrameCurve([dqcad.frame(), (0, 0, 10)]),
        lambda: dqcad.FrameCurve(np.array([[0, 0, 0], [0, 0, 10.0]])),
    ],
)
def test_points_given_as_frames_get_told_how_to_make_frames(make):
    with pytest.raises(dqcad.InputError, match=r"look like points.*dqcad\.frames_along") as err:
        make()
    assert "(3,)" in str(err.value) or "(2, 3)" in str(err.value)


def test_a_wrong_frame_shape_that_is_not_points_gets_no_points_advice():
    with pytest.raises(dqcad.InputError) as err:
        dqcad.sweep(dqcad.circle(1), np.zeros((3, 5)))
    assert "points" not in str(err.value)
