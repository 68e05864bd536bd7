"""Adaptive sampling is near-minimal: counts against closed-form minima, measured deviation."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad


def circle_minimum(eps: float, radius: float) -> float:
    """Segments a full circle of ``radius`` needs for the chordal error ``eps``."""
    return math.pi / math.acos(1.0 - eps / radius)


def torus(ring: float, tube: float) -> dqcad.Body:
    control = [
        dqcad.rotate_z(a) * dqcad.frame((ring, 0, 0), rotate=(-90, 0, 0))
        for a in np.arange(0, 360, 45)
    ]
    return dqcad.sweep(dqcad.circle(tube), dqcad.FrameCurve(control, kind="bspline", closed=True))


def helix(radius: float, rise_per_turn: float, turns: int, tube: float) -> dqcad.Body:
    # Co-axial screw frames blend into an exact screw motion: the path is a helix.
    control = [
        dqcad.frame((0, 0, rise_per_turn * a / 360.0), rotate=(0, 0, a))
        * dqcad.frame((radius, 0, 0), rotate=(-90, 0, 0))
        for a in np.linspace(0.0, 360.0 * turns, 8 * turns + 1)
    ]
    return dqcad.sweep(dqcad.circle(tube), dqcad.FrameCurve(control, kind="bspline"))


@pytest.mark.parametrize("eps", [0.02, 0.005])
def test_torus_counts_are_within_1_3_of_the_minimum(eps):
    ring, tube = 20.0, 3.0
    with dqcad.tolerance(chordal=eps, angular=90.0):  # the chordal tolerance governs
        body = torus(ring, tube)
    k, n = body.grid.loops[0].shape[:2]
    assert circle_minimum(eps, ring + tube) <= k <= 1.3 * circle_minimum(eps, ring + tube)
    assert circle_minimum(eps, tube) <= n <= 1.3 * circle_minimum(eps, tube)


def test_helix_path_count_is_within_1_3_of_the_minimum():
    radius, rise, turns, tube, eps = 10.0, 8.0, 3, 2.0, 0.02
    with dqcad.tolerance(chordal=eps, angular=90.0):
        body = helix(radius, rise, turns, tube)
    k = body.grid.loops[0].shape[0]
    # The outermost line of the tube is a helix of radius a; its radius of curvature rho.
    a, c = radius + tube, rise / (2 * math.pi)
    rho = (a * a + c * c) / a
    turn = 2 * math.pi * turns * math.hypot(a, c) / rho  # total turn of its tangent
    minimum = turn / (2 * math.acos(1 - eps / rho))
    assert minimum <= k - 1 <= 1.3 * minimum


def test_at_the_default_angular_tolerance_the_minimum_meeting_both():
    ring, tube = 20.0, 3.0
    body = torus(ring, tube)
    tol = dqcad.get_tolerance()
    k, n = body.grid.loops[0].shape[:2]
    by_angle = 360.0 / tol.angular
    path = max(circle_minimum(tol.chordal, ring + tube), by_angle)
    assert path <= k <= 1.3 * path
    assert n == math.ceil(max(circle_minimum(tol.chordal, tube), by_angle))


def test_vases_meet_the_tolerance_with_far_fewer_triangles():
    from scripts.measure_deviation import cases, measured_deviation

    tol = dqcad.get_tolerance()
    counts = {}
    for name, (body, net) in cases().items():
        assert measured_deviation(body, net) <= tol.chordal
        counts[name] = body.triangle_count
    # Before near-minimal sampling: 134,204 and 280,896 triangles at the defaults.
    assert counts["gallery vase"] < 134_204 / 3
    assert counts["twisted hexagonal vase (14x24 net)"] < 280_896 / 3
