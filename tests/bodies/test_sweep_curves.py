"""Sweeps along FrameCurves: adaptive sampling, closed curves, attributes, tangent alignment."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad.errors import InputError

DQ = dqcad.DualQuaternion
TOL = dqcad.get_tolerance().chordal


def helix_curve(radius, degrees, rise):
    theta = math.radians(degrees)
    tangent = np.array([0.0, radius * theta, rise])
    tangent /= np.linalg.norm(tangent)
    m = np.eye(4)
    m[:3, 0] = (1, 0, 0)
    m[:3, 1] = np.cross(tangent, (1, 0, 0))
    m[:3, 2] = tangent
    m[:3, 3] = (radius, 0, 0)
    a = DQ.from_matrix(m)
    return dqcad.FrameCurve([a, dqcad.screw(degrees, rise) * a]), math.hypot(radius * theta, rise)


def test_two_frame_helix_has_area_times_length(valid_solid):
    r = 1.0
    curve, length = helix_curve(10.0, 150.0, 9.0)
    body = dqcad.sweep(dqcad.circle(r), curve)
    valid_solid(body)
    exact = math.pi * r * r * length
    # Profile chords lose <= perimeter * tol per unit length; path chords shorten it slightly.
    assert 0 < exact - body.volume <= (2 * math.pi * r * TOL + 2 * math.pi * r * TOL) * length
    assert body.samples_used >= 3
    fixed = dqcad.sweep(dqcad.circle(r), curve, samples=50)
    assert fixed.samples_used == 50
    assert fixed.volume == pytest.approx(body.volume, rel=1e-3)


def test_finer_tolerance_means_more_frames():
    curve, _ = helix_curve(10.0, 150.0, 9.0)
    coarse = dqcad.sweep(dqcad.circle(1.0), curve, tolerance=0.2)
    fine = dqcad.sweep(dqcad.circle(1.0), curve, tolerance=0.0005)
    assert fine.samples_used > coarse.samples_used
    assert fine.segments_used[0] > coarse.segments_used[0]


def ring_curve(radius=10.0, n=8, twist=0.0):
    ctrl = [
        dqcad.rotate_z(360 * i / n)
        * dqcad.translate(radius, 0, 0)
        * dqcad.rotate_x(-90)
        * dqcad.rotate_z(twist * i)
        for i in range(n)
    ]
    return dqcad.FrameCurve(ctrl, kind="bspline", closed=True)


def test_closed_curve_joins_without_seam(valid_solid):
    body = dqcad.sweep(dqcad.circle(1.5), ring_curve())
    mesh = valid_solid(body)
    assert body.section_grid().closed_path
    assert mesh.euler_number == 0
    assert len(mesh.faces) == 2 * body.samples_used * body.segments_used[0]  # no caps
    with pytest.raises(InputError, match="closed=False"):
        dqcad.sweep(dqcad.circle(1.5), ring_curve(), closed=False)


def test_twisted_closed_band_is_a_valid_solid(valid_solid):
    # 8 * 45 degrees of roll: the rectangle comes back onto itself after a full turn.
    band = dqcad.sweep(dqcad.rect(3, 1), ring_curve(twist=45.0))
    valid_solid(band)


def test_scale_attribute_tapers(valid_solid):
    curve = dqcad.FrameCurve(
        [dqcad.translate(0, 0, 0), dqcad.translate(0, 0, 10)], attributes={"scale": [1.0, 0.5]}
    )
    square = [[-1, -1], [1, -1], [1, 1], [-1, 1]]
    body = dqcad.sweep(square, curve)
    valid_solid(body)
    assert body.volume == pytest.approx(4 * 10 * (1 + 0.5 + 0.25) / 3, rel=1e-9)


def test_callable_scale_is_sampled_along_a_straight_curve(valid_solid):
    # A straight curve needs two frames; a bulging scale needs more: V = A L int s(t)^2 dt.
    curve = dqcad.FrameCurve([dqcad.translate(0, 0, 0), dqcad.translate(0, 0, 10)])
    square = [[-1, -1], [1, -1], [1, 1], [-1, 1]]
    body = dqcad.sweep(square, curve, scale=lambda t: 1.0 + 0.5 * np.sin(np.pi * t))
    valid_solid(body)
    exact = 4 * 10 * (1 + 2 / np.pi + 0.125)
    assert body.volume == pytest.approx(exact, rel=1e-2)
    assert body.info()["samples"] > 2


def test_callable_scale_on_two_samples_is_per_frame_not_per_axis():
    # Two samples and a (2,) answer: from a callable it is one factor per frame (a frustum).
    curve = dqcad.FrameCurve([dqcad.translate(0, 0, 0), dqcad.translate(0, 0, 10)])
    square = [[-1, -1], [1, -1], [1, 1], [-1, 1]]
    body = dqcad.sweep(square, curve, scale=lambda t: 1.0 - 0.5 * t)
    assert body.info()["samples"] == 2
    assert body.volume == pytest.approx(4 * 10 * (1 + 0.5 + 0.25) / 3, rel=1e-9)


def test_scale_x_attribute_is_sampled_along_a_straight_curve(valid_solid):
    # scale_x bulges 1 -> 2 -> 1 (a quadratic Bezier blend, 1 + 2 t (1 - t)); y stays 1.
    curve = dqcad.FrameCurve(
        [dqcad.translate(0, 0, 0), dqcad.translate(0, 0, 5), dqcad.translate(0, 0, 10)],
        attributes={"scale_x": [1.0, 2.0, 1.0]},
    )
    square = [[-1, -1], [1, -1], [1, 1], [-1, 1]]
    body = dqcad.sweep(square, curve)
    valid_solid(body)
    assert body.volume == pytest.approx(4 * 10 * (1 + 1 / 3), rel=1e-2)


def test_varying_scale_samples_for_the_scaled_reach():
    # A section scaled 10 times reaches 10 times as far: the curve is sampled as for the big one.
    curve = dqcad.FrameCurve(
        [
            dqcad.frame((0, 0, 0)),
            dqcad.frame((0, 10, 40), rotate=(-30, 0, 0)),
            dqcad.frame((0, 40, 60), rotate=(-80, 0, 0)),
        ]
    )
    big = dqcad.sweep(dqcad.rect(20, 10), curve).info()["samples"]
    fn = dqcad.sweep(dqcad.rect(2, 1), curve, scale=lambda t: 10 + 0 * t).info()["samples"]
    tens = {"scale_x": [10.0] * 3, "scale_y": [10.0] * 3}
    attr = dqcad.FrameCurve(curve.control, attributes=tens)
    assert fn == big
    assert dqcad.sweep(dqcad.rect(2, 1), attr).info()["samples"] == big


def test_tangent_alignment_along_a_curve(valid_solid):
    # Identity frames along a planar Bezier: only align="tangent" makes a sweep of them.
    curve = dqcad.FrameCurve(
        [dqcad.translate(0, 0, 0), dqcad.translate(10, 10, 0), dqcad.translate(20, 0, 0)]
    )
    body = dqcad.sweep(dqcad.circle(0.5), curve, align="tangent")
    valid_solid(body)
    g = body.section_grid()
    lin, _ = curve.velocity(g.t)
    tangent = lin / np.linalg.norm(lin, axis=1, keepdims=True)
    np.testing.assert_allclose(g.matrices[:, :3, 2], tangent, atol=1e-9)
    # V = A * integral |c'| dt: the arc length of the parabola, by dense quadrature.
    t = np.linspace(0, 1, 20001)
    speed = np.linalg.norm(curve.velocity(t)[0], axis=1)
    length = float(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t)))
    n = body.segments_used[0]
    area = 0.5 * n * 0.25 * math.sin(2 * math.pi / n)
    # Within what the chordal tolerance implies (surface area * tolerance) ...
    assert abs(body.volume - area * length) <= 2 * math.pi * 0.5 * length * TOL
    # ... and converging onto the closed form as the frames get denser.
    dense_body = dqcad.sweep(dqcad.circle(0.5), curve, align="tangent", samples=1000)
    assert dense_body.volume == pytest.approx(area * length, rel=2e-4)


def test_pattern_along_a_curve():
    curve, _ = helix_curve(10.0, 150.0, 9.0)
    ball = dqcad.sphere(0.5)
    row = dqcad.pattern(ball, curve, count=6)
    assert len(row.children) == 6
    assert row.volume == pytest.approx(6 * ball.volume, rel=1e-9)
    loop = dqcad.pattern(ball, ring_curve(), count=4)
    assert loop.volume == pytest.approx(4 * ball.volume, rel=1e-9)
    with pytest.raises(InputError, match="count="):
        dqcad.pattern(ball, curve)
    with pytest.raises(InputError, match="count >= 1"):
        dqcad.pattern(ball, curve, count=0)
