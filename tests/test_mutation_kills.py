"""Tests that kill mutants which survived the per-module mutation runs (docs/testing.md)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import dqcad
from dqcad.curves import SignWarning
from dqcad.errors import InputError

DQ = dqcad.DualQuaternion


def test_identity_of_every_batch_shape():
    one = np.array([1.0, 0, 0, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(np.asarray(DQ.identity()), one)
    np.testing.assert_array_equal(np.asarray(DQ.identity(3)), np.tile(one, (3, 1)))
    np.testing.assert_array_equal(np.asarray(DQ.identity((2, 3))), np.tile(one, (2, 3, 1)))
    with pytest.raises(InputError, match="batch shape of non-negative ints, got -1"):
        DQ.identity(-1)


def test_norm_defects_measure_both_unit_conditions():
    # 2 * identity: |q_r| = 2, q_r . q_d = 0. A dual part along the real part: q_r . q_d = 0.5.
    scaled = np.asarray(DQ.identity()) * 2.0
    along = np.array([1.0, 0, 0, 0, 0.5, 0, 0, 0])
    defects = DQ(np.stack([scaled, along])).norm_defects()
    np.testing.assert_allclose(defects[0], [1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(defects[1], [0.0, 0.5], atol=1e-15)


# ---- interpolation: messages name the argument and the shapes that arrived --------------------


def test_unknown_method_lists_every_choice():
    from dqcad.interpolation import check_method

    with pytest.raises(InputError) as e:
        check_method("slerp")
    assert str(e.value) == "expected method one of 'lerp', 'dlb', 'sclerp', got 'slerp'"


@pytest.mark.parametrize("interpolate", [dqcad.lerp, dqcad.dlb, dqcad.sclerp])
def test_interpolation_errors_name_the_argument_and_the_shapes(interpolate):
    a = DQ.identity(2)
    with pytest.raises(InputError) as e:
        interpolate(a, a, np.zeros(3))
    assert str(e.value) == (
        "expected a, b and t with broadcastable batch shapes, got (2,), (2,) and (3,)"
    )
    with pytest.raises(InputError) as e:
        interpolate(a, DQ.identity(3), 0.5)
    assert str(e.value).endswith("got (2,), (3,) and ()")
    with pytest.raises(InputError, match=r"^expected second dual quaternions \(b\) with shape"):
        interpolate(a, np.zeros((2, 7)), 0.5)
    with pytest.raises(InputError, match="^expected finite interpolation parameters t, got NaN"):
        interpolate(a, a, [np.nan, 0.0])


# ---- surfaces: closed directions and the LERP warning ------------------------------------------


def ring_net(rows: int, columns: int, turn: float = 60.0) -> np.ndarray:
    """Frames turned ``turn`` degrees per row about Z at radius 5, 10 mm apart per column."""
    return np.array(
        [
            [
                np.asarray(dqcad.rotate_z(turn * i) * dqcad.translate(5, 0, 10 * j))
                for j in range(columns)
            ]
            for i in range(rows)
        ]
    )


def positions(surface) -> np.ndarray:
    return np.asarray(surface.as_matrix())[..., :3, 3]


def test_a_net_closed_in_u_is_an_exact_tube():
    # Six frames a sixth of a turn apart: every blend of turns about Z is a turn about Z, so the
    # surface is the cylinder of radius 5, its angle linear in u (a uniform periodic B-spline
    # reproduces linear functions) and its height the clamped cubic of 0, 10, 20, 30 in v.
    net = ring_net(6, 4)
    s = dqcad.bspline_surface(net, np.linspace(0, 1, 13), [0.0, 0.5, 1.0], closed=(True, False))
    p = positions(s)
    np.testing.assert_allclose(np.linalg.norm(p[..., :2], axis=-1), 5.0, rtol=1e-12)
    steps = np.degrees(np.diff(np.unwrap(np.arctan2(p[:, 0, 1], p[:, 0, 0]))))
    np.testing.assert_allclose(steps, 30.0, atol=1e-9)
    np.testing.assert_allclose(p[:, :, 2], np.tile([0.0, 15.0, 30.0], (13, 1)), atol=1e-12)
    # Parameters wrap in a closed direction.
    wrapped = dqcad.bspline_surface(net, [0.25, 1.25], [0.5], closed=(True, False))
    assert wrapped[0].allclose(wrapped[1], atol=1e-12)
    # Closed in v instead: the transposed net gives the transposed surface.
    t = dqcad.bspline_surface(
        np.swapaxes(net, 0, 1), [0.0, 0.5, 1.0], np.linspace(0, 1, 13), closed=(False, True)
    )
    np.testing.assert_allclose(positions(t), np.swapaxes(p, 0, 1), atol=1e-12)
    wrapped_v = dqcad.bspline_surface(
        np.swapaxes(net, 0, 1), [0.5], [0.25, 1.25], closed=(False, True)
    )
    assert wrapped_v[0, 0].allclose(wrapped_v[0, 1], atol=1e-12)


def test_closed_degree_limits_name_the_direction():
    net = ring_net(3, 4)
    with pytest.raises(InputError, match="u degree <= 2 for 3 control frames on a closed curve"):
        dqcad.bspline_surface(net, [0.5], [0.5], closed=(True, False))
    with pytest.raises(InputError, match="v degree <= 2 for 3 control frames on a closed curve"):
        dqcad.bspline_surface(np.swapaxes(net, 0, 1), [0.5], [0.5], closed=(False, True))


def test_lerp_warns_for_a_window_of_degree_plus_one_frames_only():
    # Rows 70 degrees apart: 4 rows (a cubic's window) span 210 degrees, 3 rows only 140.
    net = ring_net(4, 4, turn=70.0)
    with pytest.warns(SignWarning, match=r"control net span .* \(frames \(0, 0\) and \(3, 0\)\)"):
        dqcad.bspline_surface(net, [0.5], [0.5], degree=(3, 1), method="lerp")
    with pytest.warns(SignWarning, match=r"frames \(2, 0\) and \(1, 0\)"):
        dqcad.bspline_surface(net, [0.5], [0.5], degree=(3, 1), closed=(True, False), method="lerp")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dqcad.bspline_surface(net, [0.5], [0.5], degree=(2, 3), method="lerp")
        dqcad.bspline_surface(net, [0.5], [0.5], method="sclerp")


def test_two_column_nets_evaluate_and_one_column_is_refused_by_count():
    net = ring_net(4, 2, turn=70.0)
    p = positions(dqcad.bezier_surface(net, [0.0, 1.0], [0.0, 1.0]))
    np.testing.assert_allclose(p[0, 1], [5.0, 0.0, 10.0], atol=1e-12)
    with pytest.raises(InputError) as e:
        dqcad.bspline_surface(net[:, :1], [0.5], [0.5])
    assert str(e.value) == "expected at least 2 columns in the control net, got 1"
    with pytest.raises(InputError) as e:
        dqcad.bspline_surface(net, [0.5], [0.5], knots=(None, None, None))
    assert str(e.value) == "expected knots as one value or a pair (u, v), got (None, None, None)"


def test_bezier_lerp_warns_about_its_whole_control_net():
    with pytest.warns(SignWarning, match=r"control net span .* \(frames 0 and 6\)") as record:
        dqcad.bezier_surface(ring_net(4, 2, turn=70.0), [0.5], [0.5], method="lerp")
    # the warning points at the caller, not into dqcad; under mutmut its trampoline adds a frame
    # between the two, so there only the second half can be checked
    assert not Path(record[0].filename).resolve().is_relative_to(Path(dqcad.__file__).parent)
    assert record[0].filename == __file__ or "MUTANT_UNDER_TEST" in os.environ


def test_broadcast_message_shows_whole_batch_shapes():
    with pytest.raises(InputError) as e:
        dqcad.sclerp(DQ.identity((2, 3)), DQ.identity(4), 0.5)
    assert str(e.value).endswith("got (2, 3), (4,) and ()")
    with pytest.raises(InputError) as e:
        dqcad.sclerp(DQ.identity(4), DQ.identity((2, 3)), 0.5)
    assert str(e.value).endswith("got (4,), (2, 3) and ()")


# ---- curves: break parameters and velocities against closed forms ------------------------------


def test_check_breaks_sorts_filters_and_names_the_bad_value():
    from dqcad.curves import check_breaks

    assert check_breaks(None, False).shape == (0,)
    np.testing.assert_array_equal(check_breaks([0.5, 0.0, 1.0, 0.25, 0.5], False), [0.25, 0.5])
    np.testing.assert_array_equal(check_breaks([0.5, 0.0, 1.0, 0.25], True), [0.0, 0.25, 0.5])
    np.testing.assert_array_equal(check_breaks([0.0, 1.0], False), [])
    for bad, message in [
        ([[0.5]], "expected break parameters as a 1-D array, got shape (1, 1)"),
        ([0.2, -0.1], "expected break parameters in [0, 1], got -0.1 at index 1"),
        ([0.2, 1.5, 2.0], "expected break parameters in [0, 1], got 1.5 at index 1"),
        ([-0.5, 0.2, 1.5], "expected break parameters in [0, 1], got -0.5 at index 0"),
    ]:
        with pytest.raises(InputError) as e:
            check_breaks(bad, False)
        assert str(e.value) == message
    with pytest.raises(InputError, match="^expected finite break parameters"):
        check_breaks([0.5, np.nan], False)


@pytest.mark.parametrize("breaks", [None, [0.5], [0.3, 0.6]])
def test_curve_velocity_of_a_screw_arc_is_the_closed_form(breaks):
    from dqcad.curves import curve_velocity

    # ScLERP from the origin to (10, 0, 0) turned 90 degrees about Z is the turn about the
    # axis through c = (5, 5, 0) (it maps 0 to (10, 0, 0)): angular velocity (0, 0, pi/2) and
    # linear velocity (pi/2) z x (p - c). 4th-order differences with h = 1e-4: ~1e-10 relative.
    curve = dqcad.FrameCurve(
        [dqcad.frame((0, 0, 0)), dqcad.frame((10, 0, 0), rotate=(0, 0, 90))], method="sclerp"
    )
    t = np.linspace(0.0, 1.0, 9)
    linear, angular = curve_velocity(curve.evaluate, t, breaks=breaks)
    theta = 0.5 * np.pi * t
    c = np.array([5.0, 5.0])
    rel = np.stack(
        [
            np.cos(theta) * -c[0] + np.sin(theta) * c[1],
            np.sin(theta) * -c[0] - np.cos(theta) * c[1],
        ],
        1,
    )
    expected = 0.5 * np.pi * np.column_stack([-rel[:, 1], rel[:, 0], 0 * t])
    np.testing.assert_allclose(linear, expected, atol=1e-8)
    np.testing.assert_allclose(angular, np.tile([0.0, 0.0, 0.5 * np.pi], (9, 1)), atol=1e-8)


# ---- algebra: the logarithm's small-angle series against the closed-form twist ----------------


@pytest.mark.parametrize("angle", [0.0, 1e-13, 1e-7, 5e-4, 9.9e-4, 1.1e-3, 0.3, 2.5])
def test_log_of_a_screw_is_its_twist_at_every_angle(angle):
    # A turn by `angle` about the axis along z through p = (3, -4, 0), sliding d = 2 along it:
    # twist omega = angle z, v = velocity of the origin = omega x (0 - p) + (d / 1) z, exactly
    # (exponential coordinates of a unit-time screw). The series branch (angles < 1e-3) must
    # agree with the closed form as well as the exact branch does.
    p = np.array([3.0, -4.0, 0.0])
    z = np.array([0.0, 0.0, 1.0])
    dq = DQ.from_screw(z, np.cross(p, z), angle, 2.0)
    twist = dq.log()
    np.testing.assert_allclose(twist[:3], angle * z, atol=1e-15)
    v = np.cross(angle * z, -p) + 2.0 * z
    np.testing.assert_allclose(twist[3:], v, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(np.asarray(DQ.exp(twist)), np.asarray(dq), atol=1e-14)
    # -q is the same motion: the same twist.
    np.testing.assert_allclose(DQ(-np.asarray(dq)).log(), twist, atol=1e-14)


def test_curve_velocity_of_a_closed_ring_wraps_around():
    from dqcad.curves import curve_velocity

    # Twelve frames a twelfth of a turn apart on a periodic B-spline: the circle of radius 10
    # at constant angular speed 2 pi (a uniform periodic B-spline reproduces the linear angle).
    ring = dqcad.FrameCurve(
        [dqcad.rotate_z(30 * i) * dqcad.translate(10, 0, 0) for i in range(12)],
        kind="bspline",
        closed=True,
    )
    t = np.array([0.0, 0.3, 0.99999, 1.0])  # at and just before the seam too
    for breaks in (None, [0.25, 0.5]):
        linear, angular = curve_velocity(ring.evaluate, t, closed=True, breaks=breaks)
        p = np.asarray(ring.evaluate(t).as_matrix())[:, :3, 3]
        expected = 2 * np.pi * np.column_stack([-p[:, 1], p[:, 0], 0 * t])
        np.testing.assert_allclose(linear, expected, atol=1e-7)
        np.testing.assert_allclose(angular, np.tile([0.0, 0.0, 2 * np.pi], (4, 1)), atol=1e-7)
