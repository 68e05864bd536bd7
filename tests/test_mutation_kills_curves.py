"""Tests for mutants of ``dqcad.curves`` that survived the widened mutation run (docs/testing.md).

Each pins a documented result against a closed form (knot vectors, Bernstein and B-spline
bases from ``math.comb`` and scipy) or names the one message expected.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.interpolate import BSpline

import dqcad
from dqcad.curves import (
    DOMAIN_SLACK,
    SignWarning,
    bspline_knots,
    check_breaks,
    check_parameters,
    warn_if_wide,
)
from dqcad.errors import InputError


def translations(points) -> np.ndarray:
    """Frames without rotation at ``points`` (..., 3) as (..., 8) arrays."""
    points = np.asarray(points, dtype=float)
    flat = [np.asarray(dqcad.translate(*p)) for p in points.reshape(-1, 3)]
    return np.array(flat).reshape(*points.shape[:-1], 8)


def origins(dq) -> np.ndarray:
    return np.asarray(dq.as_matrix())[..., :3, 3]


# ---- knot vectors ----------------------------------------------------------------------------


@pytest.mark.parametrize(("n", "p"), [(4, 1), (5, 2), (7, 3)])
def test_default_knots_are_the_clamped_and_the_periodic_uniform_vectors(n, p):
    clamped = [0.0] * (p + 1) + [i / (n - p) for i in range(1, n - p)] + [1.0] * (p + 1)
    got = bspline_knots(n, p)
    assert got.dtype == np.float64 and got.shape == (n + p + 1,)
    np.testing.assert_allclose(got, clamped, rtol=0, atol=1e-15)
    # one period of n equal spans, extended by p spans on each side
    periodic = [(i - p) / n for i in range(n + 2 * p + 1)]
    got = bspline_knots(n, p, closed=True)
    assert got.shape == (n + 2 * p + 1,)
    np.testing.assert_allclose(got, periodic, rtol=0, atol=1e-15)


def test_closed_breakpoints_extend_by_the_period():
    # breakpoints of one period that do not start at 0: the period is 1.5, not 1.9
    k = [0.2, 0.5, 0.9, 1.4, 1.7]
    got = bspline_knots(4, 2, knots=k, closed=True)
    np.testing.assert_allclose(got, [0.9 - 1.5, 1.4 - 1.5, *k, 0.5 + 1.5, 0.9 + 1.5], atol=1e-15)


def test_knot_errors_name_the_two_offending_values():
    with pytest.raises(InputError) as e:
        bspline_knots(4, 1, knots=[0.0, 0.3, 0.3, 0.8, 1.0], closed=True)
    assert str(e.value) == "expected strictly increasing breakpoints, got 0.3 then 0.3"
    with pytest.raises(InputError) as e:
        bspline_knots(4, 1, knots=[0.0, 0.0, 0.6, 0.4, 1.0, 1.0])
    assert str(e.value) == "expected non-decreasing knots, got 0.6 then 0.4 at index 2"
    with pytest.raises(InputError) as e:
        bspline_knots(4, 1, knots=[0.0, 0.5, 0.8, 1.0], closed=True)
    assert str(e.value) == (
        "expected 5 breakpoints for a closed B-spline of 4 control frames, got 4"
    )


# ---- parameters, degrees ---------------------------------------------------------------------


def test_parameters_within_the_slack_are_clipped_onto_the_domain():
    t, scalar = check_parameters(
        [-DOMAIN_SLACK, -1e-13, 0.5, 1.0 + 1e-13, 1.0 + DOMAIN_SLACK], False
    )
    assert not scalar
    assert t.tolist() == [0.0, 0.0, 0.5, 1.0, 1.0]
    t, scalar = check_parameters(0.25, False)
    assert scalar and t.tolist() == [0.25]
    t, _ = check_parameters([-0.25, 1.25, 2.0], True)
    assert t.tolist() == [0.75, 0.25, 0.0]


def test_degree_errors_say_what_to_do():
    control = translations([[x, 0, 0] for x in range(3)])
    with pytest.raises(InputError) as e:
        dqcad.bspline_curve(control, 0.5, degree=3, closed=True)
    assert str(e.value) == (
        "expected degree <= 2 for 3 control frames on a closed curve, got 3; "
        "add frames or lower the degree"
    )
    with pytest.raises(InputError) as e:
        dqcad.bspline_curve(control, 0.5, degree=3)
    assert str(e.value) == (
        "expected degree <= 2 for 3 control frames, got 3; add frames or lower the degree"
    )


def test_a_scalar_parameter_gives_a_single_frame():
    control = translations([[x, x * x, 0] for x in range(5)])
    for curve in (
        dqcad.bspline_curve(control, 0.5, degree=2),
        dqcad.bspline_curve(control, 0.5, degree=2, closed=True),
        dqcad.bezier_curve(control, 0.5),
    ):
        assert curve.shape == ()


# ---- LERP sign alignment of nets: a frame and its negation are the same pose -----------------


def bernstein(n: int, t: float) -> np.ndarray:
    return np.array([math.comb(n - 1, i) * t**i * (1 - t) ** (n - 1 - i) for i in range(n)])


@pytest.mark.parametrize("flipped", [(0, 1), (1, 0), (2, 2), (0, 0)])
def test_lerp_nets_with_a_negated_frame_blend_the_translations(flipped):
    # Frames without rotation: LERP blends their translations with the basis weights, whatever
    # the sign of each frame's quaternion (q and -q are the same pose).
    pts = np.array(
        [[[3.0 * i, 2.0 * j, (i - 1) * (j - 1) + i * j * j] for j in range(3)] for i in range(3)]
    )
    net = translations(pts)
    net[flipped] *= -1.0
    u, v = [0.0, 0.3, 0.8], [0.1, 0.5, 1.0]
    want = np.einsum(
        "ai,bj,ijx->abx", [bernstein(3, x) for x in u], [bernstein(3, y) for y in v], pts
    )
    got = origins(dqcad.bezier_surface(net, u, v, method="lerp"))
    np.testing.assert_allclose(got, want, atol=1e-12)
    # a clamped B-spline of degree 2 on 3 frames is the same Bézier
    got = origins(dqcad.bspline_surface(net, u, v, degree=2, method="lerp"))
    np.testing.assert_allclose(got, want, atol=1e-12)


def test_a_closed_lerp_curve_with_negated_frames_is_the_periodic_b_spline():
    # a periodic uniform quadratic B-spline of five points, against scipy's basis
    pts = np.array([[10, 0, 0], [3, 9, 1], [-8, 6, 2], [-8, -6, 3], [3, -9, 4]], dtype=float)
    control = translations(pts)
    control[[1, 4]] *= -1.0
    p, n = 2, len(pts)
    knots = (np.arange(n + 2 * p + 1) - p) / n
    ext = np.concatenate((pts, pts[:p]))
    t = np.linspace(0, 1, 11)
    want = BSpline(knots, ext, p)(t)
    got = origins(dqcad.bspline_curve(control, t, degree=p, closed=True, method="lerp"))
    np.testing.assert_allclose(got, want, atol=1e-12)


# ---- the 180-degree warning ------------------------------------------------------------------


def turned(degrees_z: float, z: float = 0.0) -> np.ndarray:
    return np.asarray(dqcad.rotate_z(degrees_z) * dqcad.translate(0, 0, z))


def test_the_warning_compares_rotations_only():
    # 10 degrees apart, far along their common axis: the dual parts' scalar components have
    # opposite signs and a large product, but the rotations are close: no warning
    control = np.array([turned(-5.0, 100.0), turned(5.0, 100.0), turned(0.0, 50.0)])
    with warnings.catch_warnings():
        warnings.simplefilter("error", SignWarning)
        dqcad.bezier_curve(control, [0.5], method="lerp")


def test_frames_exactly_half_a_turn_apart_do_not_warn():
    # 180 degrees is not more than 180: the real parts' dot is cos(90 degrees), 6e-17 >= 0
    control = np.array([turned(0.0), turned(180.0)])
    with warnings.catch_warnings():
        warnings.simplefilter("error", SignWarning)
        dqcad.bezier_curve(control, [0.5], method="lerp")


def test_the_warning_names_the_frames_and_the_fixes():
    control = np.array([turned(0.0), turned(100.0), turned(200.0)])
    with pytest.warns(SignWarning) as record:
        dqcad.bezier_curve(control, [0.5], method="lerp")
    assert str(record[0].message) == (
        "the control frames span more than 180 degrees of rotation (frames 0 and 2); "
        "LERP through them is ill-defined, use method='sclerp' or 'dlb' or add frames"
    )


def test_a_b_spline_warns_only_for_frames_inside_one_span():
    # 100 degrees per frame: every pair two apart is 200 degrees apart; a degree-1 window holds
    # neighbours only (no warning), a degree-2 window holds frames i and i + 2
    control = np.array([turned(100.0 * i) for i in range(6)])
    with warnings.catch_warnings():
        warnings.simplefilter("error", SignWarning)
        dqcad.bspline_curve(control, [0.5], degree=1, method="lerp")
    # 60 degrees per frame but frames 3 and 5 200 degrees apart: only the window 3..5 is wide
    angles = [0.0, 60.0, 120.0, 180.0, 240.0, 380.0]
    control = np.array([turned(a) for a in angles])
    with pytest.warns(SignWarning) as record:
        dqcad.bspline_curve(control, [0.5], degree=2, method="lerp")
    assert "(frames 3 and 5)" in str(record[0].message)
    assert str(record[0].message).startswith("the control frames span more than 180 degrees")


def test_warn_if_wide_windows_without_a_shape_name_the_frames_of_the_net():
    # a 4 x 3 net: frame (2, 1) turned 200 degrees from (3, 2), inside a 2 x 2 window; the other
    # frames all turn alike
    net = np.array([[turned(0.0) for _ in range(3)] for _ in range(4)])
    net[3, 2] = turned(200.0)
    with pytest.warns(SignWarning) as record:
        warn_if_wide(net, "control net", window=(2, 2))
    assert "(frames (2, 1) and (3, 2))" in str(
        record[0].message
    ) or "(frames (3, 2) and (2, 1))" in str(record[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SignWarning)
        net[3, 2] = turned(170.0)
        warn_if_wide(net, "control net", window=(2, 2))


# ---- break parameters ------------------------------------------------------------------------


def test_break_parameters_outside_the_domain_are_named():
    with pytest.raises(InputError) as e:
        check_breaks([0.5, 1.25], closed=False)
    assert str(e.value) == "expected break parameters in [0, 1], got 1.25 at index 1"
    with pytest.raises(InputError) as e:
        check_breaks([[0.5]], closed=False)
    assert str(e.value) == "expected break parameters as a 1-D array, got shape (1, 1)"
    assert check_breaks([1.0, 0.5, 0.0, 0.5], closed=True).tolist() == [0.0, 0.5]
    assert check_breaks([1.0, 0.5, 0.0, 0.5], closed=False).tolist() == [0.5]
    # within the slack of the domain: accepted, and the open ends dropped
    assert check_breaks([1.0 + DOMAIN_SLACK, -DOMAIN_SLACK, 0.25], closed=False).tolist() == [0.25]


# ---- the finite-difference step shrinks to the smallest gap between breaks -------------------


def ring(t):
    """A frame turning once about Z at radius 10 per unit t: periodic, smooth everywhere."""
    t = np.asarray(t, dtype=float)
    turn = dqcad.DualQuaternion.from_axis_angle([0.0, 0.0, 1.0], 2 * np.pi * t)
    return turn * dqcad.DualQuaternion.from_translation([10.0, 0.0, 0.0])


@pytest.mark.parametrize(
    ("closed", "breaks"), [(True, [0.02, 0.98]), (False, [0.5, 0.52]), (True, [0.3, 0.31])]
)
def test_the_step_shrinks_to_an_eighth_of_the_smallest_gap(closed, breaks):
    # the largest step (0.25) is cut to gap / 8 (0.0025 to 0.00125 here): the central and
    # one-sided 4th-order errors, ~h^4 |c^(5)| / 30 with |c^(5)| = 10 (2 pi)^5, stay below 1e-4;
    # a step of 0.25 (or the 0.96 gap / 8 = 0.12, the closed gap not counting the wrap) is off
    # by more than 0.1
    t = np.array([0.0, 0.1, 0.25, 0.51, 0.7, 0.99]) if closed else np.array([0.1, 0.51, 0.7])
    linear, angular = dqcad.curve_velocity(ring, t, closed=closed, step=0.25, breaks=breaks)
    w = 2 * np.pi
    want = np.stack([-10 * w * np.sin(w * t), 10 * w * np.cos(w * t), 0 * t], axis=1)
    np.testing.assert_allclose(linear, want, rtol=0, atol=1e-4)
    np.testing.assert_allclose(angular, np.broadcast_to([0, 0, w], (len(t), 3)), atol=1e-5)


def test_the_ends_of_a_bernstein_blend_are_its_end_frames_without_warnings():
    # t = 0 and 1 take log(0): the rows are set to the end weights, silently
    control = translations([[x, x * x, 1.0] for x in range(6)])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ends = origins(dqcad.bezier_curve(control, [0.0, 1.0], method="lerp"))
        weights = dqcad.curves.bernstein_weights(6, np.array([0.0, 1.0]))
    np.testing.assert_array_equal(ends, [[0.0, 0.0, 1.0], [5.0, 25.0, 1.0]])
    np.testing.assert_array_equal(weights, [[1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 1]])
