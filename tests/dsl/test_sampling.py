"""Adaptive sampling: density follows turning and bending; tolerances hold against dense checks."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import dqcad
from dqcad import InputError
from dqcad.dsl import sampling


def tight_turn():
    """Half a turn on a 5 mm radius (two frames, ScLERP): a semicircle with the frame turning."""
    return dqcad.FrameCurve([dqcad.frame(), dqcad.frame((10, 0, 0), rotate=(0, 0, 180))])


def gentle():
    return dqcad.FrameCurve([dqcad.frame(), dqcad.frame((100, 0, 0), rotate=(0, 0, 2))])


def spline():
    fs = [
        dqcad.frame((0, 0, 0)),
        dqcad.frame((20, 0, 10), rotate=(0, 30, 0)),
        dqcad.frame((40, 20, 0), rotate=(0, 60, 45)),
        dqcad.frame((60, 0, 0), rotate=(0, 90, 90)),
    ]
    return dqcad.FrameCurve(fs)


def check_tolerance(curve, s, helpers, extent=0.0, chordal=None, angular=None, scale=None):
    """Dense verification: chord error of probe points and frame turn between samples."""
    tol = dqcad.get_tolerance()
    chordal = tol.chordal if chordal is None else chordal
    angular = tol.angular if angular is None else angular
    local = helpers.ring(extent, 48)
    end = 1.0 if curve.closed else s.t[-1]
    t_samples = np.append(s.t, 1.0) if curve.closed else s.t

    def points_at(t):
        m = curve.evaluate(t).as_matrix()
        sc = None if scale is None else np.abs(curve.attribute(scale, t))
        return helpers.world_points(m, local, sc)

    dense = np.linspace(0.0, end, 4001)
    err = helpers.dense_chord_error(t_samples, dense, points_at)
    mats = curve.evaluate(t_samples).as_matrix()
    turn = np.degrees(helpers.relative_angles(mats)).max()
    assert err <= chordal, (err, chordal)
    assert turn <= angular * (1 + 1e-9), (turn, angular)
    return err


def test_straight_translation_gets_few_samples(helpers):
    c = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 100))])
    s = c.sample()
    assert len(s.t) == 2
    s = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 50)), dqcad.frame((0, 0, 100))]).sample(
        extent=20
    )
    assert len(s.t) <= 3
    np.testing.assert_allclose(s.positions[[0, -1]], [[0, 0, 0], [0, 0, 100]], atol=1e-12)


def test_tight_turns_get_many_more_samples(helpers):
    n_tight = len(tight_turn().sample().t)
    n_gentle = len(gentle().sample().t)
    assert n_tight > 3 * n_gentle
    # Half a turn at 5 degrees per step needs at least 36 intervals.
    assert n_tight >= 37
    check_tolerance(tight_turn(), tight_turn().sample(), helpers)
    check_tolerance(gentle(), gentle().sample(), helpers)


@pytest.mark.parametrize("chordal", [0.1, 0.01, 0.002])
def test_chordal_tolerance_met_against_dense_evaluation(chordal, helpers):
    c = spline()
    s = c.sample(tolerance=dqcad.Tolerance(chordal=chordal, angular=90.0))
    check_tolerance(c, s, helpers, chordal=chordal, angular=90.0)


def test_smaller_tolerance_means_more_samples():
    c = spline()
    counts = [
        len(c.sample(tolerance=dqcad.Tolerance(chordal=x, angular=90)).t)
        for x in (0.1, 0.01, 0.001)
    ]
    assert counts[0] < counts[1] < counts[2]
    with dqcad.tolerance(chordal=0.5, angular=30):
        loose = len(c.sample().t)
    assert loose < len(c.sample().t)


def test_angular_tolerance_bounds_frame_turn(helpers):
    # A pure twist: straight path, frame spinning 180 degrees about its own Z axis.
    c = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 50), rotate=(0, 0, 180))])
    for ang in (10.0, 2.0):
        s = c.sample(tolerance=dqcad.Tolerance(chordal=1.0, angular=ang))
        turn = np.degrees(helpers.relative_angles(s.matrices))
        assert turn.max() <= ang * (1 + 1e-9)
        assert len(s.t) >= 180 / ang + 1


def test_extent_adds_samples_where_the_section_swings(helpers):
    # The twist above moves the origin straight but a section point 10 mm out on a helix.
    c = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 50), rotate=(0, 0, 180))])
    tol = dqcad.Tolerance(chordal=0.01, angular=90.0)
    bare = c.sample(tolerance=tol)
    wide = c.sample(tolerance=tol, extent=10.0)
    assert len(wide.t) > len(bare.t)
    check_tolerance(c, wide, helpers, extent=10.0, chordal=0.01, angular=90.0)


def test_scale_attribute_is_part_of_the_chordal_check(helpers):
    # Straight path, section scale bulging 1 -> 4 -> 1: the cone surface bends, not the path.
    fs = [dqcad.frame(), dqcad.frame((0, 0, 50)), dqcad.frame((0, 0, 100))]
    c = dqcad.FrameCurve(fs, attributes={"scale": [1.0, 4.0, 1.0]})
    s = c.sample(extent=5.0)
    assert len(s.t) > 10
    check_tolerance(c, s, helpers, extent=5.0, scale="scale")


def test_closed_curve_sampling_meets_tolerance(helpers):
    angles = np.radians(np.arange(0, 360, 60))
    fs = [
        dqcad.frame(
            (20 * math.cos(a), 20 * math.sin(a), 3 * math.sin(2 * a)),
            rotate=(90, 0, math.degrees(a) + 90),
        )
        for a in angles
    ]
    c = dqcad.FrameCurve(fs, kind="bspline", closed=True)
    s = c.sample(extent=2.0)
    assert s.t[0] == 0.0 and s.t[-1] < 1.0
    check_tolerance(c, s, helpers, extent=2.0)


@pytest.mark.parametrize("method", ["sclerp", "dlb", "lerp"])
def test_sampling_is_deterministic_and_consistent(method):
    c = dqcad.FrameCurve(spline().control, method=method)
    a, b = c.sample(extent=3.0), c.sample(extent=3.0)
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_array_equal(a.matrices, b.matrices)
    assert np.all(np.diff(a.t) > 0) and a.t[0] == 0.0 and a.t[-1] == 1.0
    # Matrices are the frames', and rigid.
    np.testing.assert_allclose(a.matrices, a.frames.as_matrix())
    r = a.matrices[:, :3, :3]
    np.testing.assert_allclose(
        np.einsum("kji,kjl->kil", r, r), np.broadcast_to(np.eye(3), r.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(r), 1.0)
    assert a.linear.shape == a.angular.shape == (len(a.t), 3)
    assert len(a) == len(a.t)
    lin, ang = c.velocity(a.t)
    np.testing.assert_allclose(a.linear, lin)
    np.testing.assert_allclose(a.angular, ang)


def test_uniform_samples():
    c = spline()
    s = c.sample(samples=7)
    np.testing.assert_allclose(s.t, np.linspace(0, 1, 7))
    assert s.frames.allclose(c.evaluate(s.t))
    assert not s.closed


def test_sample_passes_cap_warns_instead_of_looping_forever(monkeypatch):
    monkeypatch.setattr(sampling, "MAX_PASSES", 2)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        tight_turn().sample(tolerance=dqcad.Tolerance(chordal=1e-5, angular=0.1))
    assert any(issubclass(w.category, dqcad.SamplingWarning) for w in caught)


def test_adaptive_sampling_past_the_sample_budget_is_refused_with_its_estimate():
    free = tight_turn().sample(tolerance=dqcad.Tolerance(chordal=1e-5, angular=0.1))
    with (
        dqcad.limits(samples=len(free.t) // 4),
        pytest.raises(dqcad.InputError, match=r"adaptive sampling of the curve .*estimated"),
    ):
        tight_turn().sample(tolerance=dqcad.Tolerance(chordal=1e-5, angular=0.1))
    # Under a budget that fits, the same samples come out.
    with dqcad.limits(samples=2 * len(free.t)):
        again = tight_turn().sample(tolerance=dqcad.Tolerance(chordal=1e-5, angular=0.1))
    np.testing.assert_array_equal(again.t, free.t)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"samples": 1}, "samples >= 2"),
        ({"samples": 0}, "samples >= 2"),
        ({"samples": 2.5}, "integer samples"),
        ({"samples": True}, "integer samples"),
        ({"extent": -1.0}, "extent"),
        ({"extent": float("nan")}, "extent"),
        ({"extent": "wide"}, "extent"),
        ({"tolerance": 0.0}, "tolerance"),
        ({"tolerance": -0.1}, "tolerance"),
    ],
)
def test_sample_errors(kwargs, match):
    with pytest.raises(InputError, match=match):
        spline().sample(**kwargs)


def test_closed_uniform_needs_three_samples():
    fs = [dqcad.frame((10 * math.cos(a), 10 * math.sin(a), 0)) for a in np.radians([0, 120, 240])]
    c = dqcad.FrameCurve(fs, kind="bspline", degree=2, closed=True)
    with pytest.raises(InputError, match="samples >= 3"):
        c.sample(samples=2)


@pytest.mark.filterwarnings("ignore::dqcad.curves.SignWarning")
@pytest.mark.parametrize("seed", range(8))
def test_random_curves_meet_the_tolerance(seed, helpers):
    rng = np.random.default_rng(1000 + seed)
    n = int(rng.integers(3, 7))
    fs = [dqcad.frame(rng.normal(size=3) * 20, rotate=rng.uniform(-120, 120, 3)) for _ in range(n)]
    kind = ["bezier", "bspline"][seed % 2]
    method = ["sclerp", "dlb", "lerp"][seed % 3]
    c = dqcad.FrameCurve(fs, method=method, kind=kind, closed=kind == "bspline" and seed % 4 == 1)
    tol = dqcad.Tolerance(chordal=[0.1, 0.02, 0.005][seed % 3], angular=[5.0, 20.0][seed % 2])
    extent = [0.0, 2.0, 10.0][seed % 3]
    with dqcad.tolerance(tol.chordal, tol.angular):
        check_tolerance(c, c.sample(tolerance=tol, extent=extent), helpers, extent=extent)


def test_a_closed_curve_keeps_at_least_three_samples():
    c = dqcad.FrameCurve([dqcad.frame()] * 4, kind="bspline", closed=True)
    s = c.sample()
    np.testing.assert_allclose(s.t, [0, 1 / 3, 2 / 3])
    assert s.closed and s.matrices.shape == (3, 4, 4)
