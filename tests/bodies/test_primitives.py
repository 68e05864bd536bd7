"""Primitives: closed-form volumes, tolerance-driven segments, validity, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad.errors import InputError


def test_box_volume_bounds_and_center(valid_solid):
    b = dqcad.box((2, 3, 4))
    valid_solid(b)
    assert b.volume == pytest.approx(24.0, rel=1e-12)
    assert b.area == pytest.approx(2 * (6 + 8 + 12), rel=1e-12)
    lo, hi = b.bounding_box
    np.testing.assert_allclose(lo, 0.0, atol=1e-12)
    np.testing.assert_allclose(hi, (2, 3, 4), atol=1e-12)
    lo, hi = dqcad.box(2, center=True).bounding_box
    np.testing.assert_allclose(lo, -1.0, atol=1e-12)
    np.testing.assert_allclose(hi, 1.0, atol=1e-12)
    assert b.triangle_count == 12


def test_cylinder_volume_matches_polygon_and_circle(valid_solid, ngon_area):
    r, h = 5.0, 7.0
    c = dqcad.cylinder(r, h)
    valid_solid(c)
    n = c.segments
    assert c.volume == pytest.approx(ngon_area(n, r) * h, rel=1e-9)
    # The chordal tolerance bounds the area lost by the chords: perimeter * sagitta.
    tol = dqcad.get_tolerance().chordal
    assert 0 < math.pi * r * r * h - c.volume <= 2 * math.pi * r * tol * h
    lo, hi = dqcad.cylinder(r, h, center=True).bounding_box
    assert lo[2] == pytest.approx(-h / 2) and hi[2] == pytest.approx(h / 2)


def test_cylinder_segments_follow_tolerance():
    coarse = dqcad.cylinder(50, 1, tolerance=0.5)
    fine = dqcad.cylinder(50, 1, tolerance=0.005)
    assert fine.segments > coarse.segments
    for c, tol in ((coarse, 0.5), (fine, 0.005)):
        sagitta = 50 * (1 - math.cos(math.pi / c.segments))
        assert sagitta <= tol * (1 + 1e-9)
    with dqcad.tolerance(chordal=0.5):
        assert dqcad.cylinder(50, 1).segments == coarse.segments
    assert dqcad.cylinder(50, 1, segments=6).segments == 6
    assert dqcad.cylinder(50, 1, segments=6).info()["segments"] == 6


def test_sphere_volume_within_tolerance(valid_solid):
    r = 4.0
    s = dqcad.sphere(r)
    valid_solid(s)
    exact = 4 / 3 * math.pi * r**3
    tol = dqcad.get_tolerance().chordal
    # Inscribed facets lose at most area * chordal error.
    assert 0 < exact - s.volume <= 4 * math.pi * r * r * tol * 1.5
    assert s.segments % 4 == 0


@pytest.mark.parametrize(
    "call",
    [
        lambda: dqcad.box(-1),
        lambda: dqcad.box((1, 0, 1)),
        lambda: dqcad.box((1, 2)),
        lambda: dqcad.box((1, float("nan"), 1)),
        lambda: dqcad.box("abc"),
        lambda: dqcad.cylinder(0, 1),
        lambda: dqcad.cylinder(1, -2),
        lambda: dqcad.cylinder(float("inf"), 1),
        lambda: dqcad.cylinder(1, 1, segments=2),
        lambda: dqcad.cylinder(1, 1, segments=True),
        lambda: dqcad.cylinder(1, 1, segments=4.5),
        lambda: dqcad.cylinder(1, 1, tolerance=-1),
        lambda: dqcad.sphere(float("nan")),
        lambda: dqcad.sphere(1, segments=3),
        lambda: dqcad.sphere(None),
    ],
)
def test_primitive_bad_input(call):
    with pytest.raises(InputError, match="expected"):
        call()
