"""FrameCurve.through and FrameCurve.fit: curves through / near given poses."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import dqcad
import dqcad.dsl.interpolate as interpolate


def _poses(n=7):
    s = np.linspace(0.0, 1.0, n)
    return [
        dqcad.frame((40 * a, 20 * np.sin(3 * a), 10 * a * a), rotate=(50 * a, -30 * a, 90 * a * a))
        for a in s
    ]


def _assert_through(curve, poses, atol):
    """Positions and rotation matrices at pose_params against the poses, via pytransform3d."""
    from pytransform3d.trajectories import transforms_from_dual_quaternions

    got = transforms_from_dual_quaternions(np.asarray(curve.evaluate(curve.pose_params)))
    want = transforms_from_dual_quaternions(np.asarray(dqcad.frames(poses)))
    np.testing.assert_allclose(got[:, :3, 3], want[:, :3, 3], atol=atol)
    np.testing.assert_allclose(got[:, :3, :3], want[:, :3, :3], atol=atol)


@pytest.mark.parametrize("kind", ["bspline", "bezier"])
def test_lerp_curve_passes_through_every_pose(kind):
    poses = _poses()
    curve = dqcad.FrameCurve.through(poses, kind=kind)
    assert isinstance(curve, dqcad.FrameCurve)
    _assert_through(curve, poses, 1e-9)
    assert curve.fit_error.position < 1e-9 and curve.fit_error.iterations == 0
    # chord-length parameters by default
    p = np.asarray(dqcad.frames(poses).translation)
    chord = np.r_[0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
    np.testing.assert_allclose(curve.pose_params, chord / chord[-1], atol=1e-15)


def test_lerp_through_accepts_flipped_signs_and_given_params():
    poses = np.array(dqcad.frames(_poses(5)))
    poses[2] *= -1.0  # the same pose
    params = [0.0, 0.2, 0.5, 0.7, 1.0]
    curve = dqcad.FrameCurve.through(poses, params=params)
    np.testing.assert_array_equal(curve.pose_params, params)
    _assert_through(curve, dqcad.frames(poses), 1e-9)


def test_closed_curve_through_poses_on_a_ring():
    ring = [
        dqcad.rotate_z(40 * i) * dqcad.frame((30, 0, 5 * np.sin(i)), rotate=(-90, 0, 0))
        for i in range(9)
    ]
    curve = dqcad.FrameCurve.through(ring, closed=True)
    assert curve.closed
    _assert_through(curve, ring, 1e-9)
    body = dqcad.sweep(dqcad.circle(2), curve)
    assert body.volume == pytest.approx(np.pi * 4 * 2 * np.pi * 30, rel=0.03)


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_sclerp_and_dlb_iterate_to_the_poses(method):
    poses = _poses()
    curve = dqcad.FrameCurve.through(poses, method=method)
    assert curve.method == method
    _assert_through(curve, poses, 1e-9)
    assert curve.fit_error.iterations > 0


def test_a_bezier_sclerp_curve_says_how_close_it_got():
    poses = _poses()
    with pytest.warns(dqcad.InterpolationWarning, match="reached"):
        curve = dqcad.FrameCurve.through(poses, kind="bezier", method="sclerp")
    err = curve.fit_error
    assert 0 < err.position < 0.1
    got = np.asarray(curve.evaluate(curve.pose_params).translation)
    want = np.asarray(dqcad.frames(poses).translation)
    assert np.linalg.norm(got - want, axis=1).max() == pytest.approx(err.position, rel=1e-9)


def test_through_makes_a_grip_reach_its_height():
    """The issue's case: a curve of rotated frames misses its control points; this one does not."""
    poses = [
        dqcad.frame((0, 0, 0), rotate=(0, 0, 0)),
        dqcad.frame((20, 0, 35), rotate=(0, 40, 0)),
        dqcad.frame((60, 0, 40), rotate=(0, 90, 0)),
    ]
    body = dqcad.sweep(dqcad.circle(4), dqcad.FrameCurve.through(poses))
    v, _ = body.triangles()
    end = v[np.abs(v[:, 0] - 60.0) < 1e-6]  # the end cap lies in the plane x = 60
    assert len(end) > 12
    np.testing.assert_allclose(end.mean(axis=0), [60, 0, 40], atol=0.05)
    np.testing.assert_allclose(np.linalg.norm(end - [60, 0, 40], axis=1), 4.0, atol=0.01)


def test_fit_is_least_squares_with_fairness():
    rng = np.random.default_rng(3)
    s = np.linspace(0, 1, 40)
    exact = [dqcad.frame((40 * a, 10 * np.sin(3 * a), 0), rotate=(0, 0, 30 * a)) for a in s]
    noisy = [dqcad.translate(*rng.normal(scale=0.2, size=3)) * f for f in exact]
    loose = dqcad.FrameCurve.fit(noisy, n_control=10, fairness=0.0)
    fair = dqcad.FrameCurve.fit(noisy, n_control=10, fairness=10.0)
    # Residuals of a least-squares fit: the fair one trades closeness for smoothness.
    assert 0.1 < loose.fit_error.position < 1.0
    assert fair.fit_error.position >= loose.fit_error.position

    def roughness(c):
        p = np.asarray(c.control.normalized().translation)
        return np.linalg.norm(np.diff(p, 2, axis=0), axis=1).sum()

    assert roughness(fair) < roughness(loose)
    # with as many controls as poses and no fairness the fit interpolates
    full = dqcad.FrameCurve.fit(exact[:8], n_control=8, fairness=0.0)
    _assert_through(full, exact[:8], 1e-8)
    sc = dqcad.FrameCurve.fit(noisy, n_control=10, method="sclerp")
    assert sc.fit_error.position < 1.0


@pytest.mark.parametrize(
    ("call", "kind", "match"),
    [
        (lambda: dqcad.FrameCurve.through([dqcad.frame()]), dqcad.InputError, "at least 2"),
        (
            lambda: dqcad.FrameCurve.through([dqcad.frame(), dqcad.frame()]),
            dqcad.GeometryError,
            "coincide",
        ),
        (
            lambda: dqcad.FrameCurve.through(_poses(3), params=[0, 0.7, 0.5]),
            dqcad.InputError,
            "increasing",
        ),
        (lambda: dqcad.FrameCurve.through(_poses(3), params=[0, 0.5]), dqcad.InputError, "one per"),
        (lambda: dqcad.FrameCurve.through(_poses(3), kind="nurbs"), dqcad.InputError, "kind"),
        (lambda: dqcad.FrameCurve.through(_poses(3), method="slerp"), dqcad.InputError, "method"),
        (lambda: dqcad.FrameCurve.fit(_poses(5), n_control=9), dqcad.InputError, "n_control"),
        (
            lambda: dqcad.FrameCurve.fit(_poses(5), n_control=4, fairness=-1),
            dqcad.InputError,
            "fairness",
        ),
    ],
)
def test_bad_input_is_refused(call, kind, match):
    with pytest.raises(kind, match=match):
        call()


def test_doctests():
    assert doctest.testmod(interpolate).failed == 0
