"""Adaptive sampling is near-minimal: counts against closed-form minima, measured deviation."""

from __future__ import annotations

import math

import pytest

import dqcad
from scripts.bench_sampling import circle_minimum, helix, helix_minimum, torus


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
    minimum = helix_minimum(eps, radius, rise, turns, tube)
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
    from scripts.bench_sampling import cases, measured_deviation

    tol = dqcad.get_tolerance()
    counts = {}
    for name, (body, net) in cases().items():
        assert measured_deviation(body, net) <= tol.chordal
        counts[name] = body.triangle_count
    # Before near-minimal sampling: 134,204 and 280,896 triangles at the defaults.
    assert counts["gallery vase"] < 134_204 / 3
    assert counts["twisted hexagonal vase (14x24 net)"] < 280_896 / 3
