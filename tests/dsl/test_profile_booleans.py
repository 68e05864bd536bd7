"""Profile Booleans through CrossSection, exact edges kept, and the one loop validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad.dsl.edges import ArcEdge

TOL = 1e-3


def _moved(p, dx, dy=0.0):
    return p.transformed(np.eye(2), (dx, dy))


def _perimeter(*profiles):
    return sum(lp.length for p in profiles for lp in p.loops)


def _raster_area(square, a, b, h=0.01):
    """Area of the 20 x 20 square (centred) inside the ellipse x^2/a^2 + y^2/b^2 <= 1, on a grid."""
    x, y = np.meshgrid(np.arange(-10, 10, h) + h / 2, np.arange(-10, 10, h) + h / 2)
    return float(np.count_nonzero((x / a) ** 2 + (y / b) ** 2 <= 1)) * h * h


def test_difference_with_an_untouched_circle_is_exact():
    sq, c = dqcad.rect(20, 20), dqcad.circle(6)
    r = sq - c
    assert r.area == pytest.approx(400 - 36 * math.pi, rel=1e-12)
    assert len(r.holes) == 1 and r.holes[0].edges[0] == c.outer.edges[0].reversed()
    assert [e.kind for e in r.outer.edges] == ["line"] * 4


def test_lens_of_two_circles_matches_the_closed_form():
    r, d = 10.0, 10.0
    a, b = dqcad.circle(r), _moved(dqcad.circle(r), d)
    lens = a & b
    exact = 2 * r * r * math.acos(d / (2 * r)) - 0.5 * d * math.sqrt(4 * r * r - d * d)
    # crossings of lines and circles are exact: the lens is arcs only, to rounding
    assert lens.area == pytest.approx(exact, rel=1e-12)
    arcs = [e for e in lens.outer.edges if isinstance(e, ArcEdge)]
    assert len(arcs) == len(lens.outer.edges)
    assert all(e.radius == pytest.approx(r, rel=1e-12) for e in arcs)
    assert sum(abs(e.sweep) for e in arcs) == pytest.approx(2 * (2 * math.pi / 3), rel=1e-12)
    union = a + b
    assert union.area == pytest.approx(2 * math.pi * r * r - exact, rel=1e-12)


def test_square_with_a_half_disc_on_one_side():
    sq = dqcad.rect(20, 20)
    u = sq + _moved(dqcad.circle(6), 10)
    assert u.area == pytest.approx(400 + 18 * math.pi, rel=1e-12)
    d = sq - _moved(dqcad.circle(6), 10)
    assert d.area == pytest.approx(400 - 18 * math.pi, rel=1e-12)
    # a circle cutting the corners: four segments beyond x, y = +-10 removed
    c = sq & dqcad.circle(12)
    segment = 144 * math.acos(10 / 12) - 10 * math.sqrt(144 - 100)
    assert c.area == pytest.approx(144 * math.pi - 4 * segment, rel=1e-12)
    # an ellipse's crossings stay polygonal (within the tolerance)
    e = sq & dqcad.ellipse(14, 8)
    assert e.area == pytest.approx(_raster_area(sq, 14, 8), rel=2e-3)


def test_booleans_of_profiles_with_holes():
    ring = dqcad.annulus(10, 6)
    half = ring & _moved(dqcad.rect(40, 40), 20)
    assert half.area == pytest.approx(0.5 * math.pi * (100 - 36), rel=1e-12)
    washer = dqcad.circle(10) - dqcad.circle(3) - _moved(dqcad.circle(1), 6)
    assert washer.area == pytest.approx(math.pi * (100 - 9 - 1), rel=1e-12)
    assert len(washer.holes) == 2
    body = dqcad.sweep(washer, [dqcad.frame(), dqcad.frame((0, 0, 5))])
    assert body.volume == pytest.approx(5 * washer.area, rel=2e-3)


def test_a_polygon_operand_and_bad_operands():
    tri = dqcad.rect(10, 10) - [[-6, -6], [0, -6], [-6, 0]]
    assert tri.area == pytest.approx(100 - 8, rel=1e-12)  # the corner x + y < -6 is cut off
    with pytest.raises(dqcad.InputError, match="both sides"):
        dqcad.rect(10, 10) + "circle"
    with pytest.raises(dqcad.GeometryError, match="separate regions"):
        dqcad.circle(1) + _moved(dqcad.circle(1), 5)
    with pytest.raises(dqcad.GeometryError, match="empty"):
        dqcad.circle(1) - dqcad.circle(2)
    with pytest.raises(dqcad.GeometryError, match="separate regions"):
        dqcad.rect(20, 4) - dqcad.rect(2, 10)


def test_offsets_round_and_miter_against_closed_forms():
    sq = dqcad.rect(10, 10)
    d = 2.0
    assert sq.offset(d).area == pytest.approx((10 + 2 * d) ** 2 - (4 - math.pi) * d * d, rel=1e-12)
    assert sq.offset(d, join="miter").area == pytest.approx((10 + 2 * d) ** 2, rel=1e-12)
    assert sq.offset(-d).area == pytest.approx((10 - 2 * d) ** 2, rel=1e-12)


BAD_LOOPS = [
    ([[0, 0], [10, 0], [10, 10], [0, 10]], [[5, 2], [15, 2], [15, 8], [5, 8]], "intersect"),
    ([[0, 0], [10, 0], [10, 10], [0, 10]], [[20, 2], [25, 2], [25, 8]], "outside"),
    ([[0, 0], [10, 0], [0, 10], [10, 10]], None, "intersects itself"),
]


@pytest.mark.parametrize(("outer", "hole", "match"), BAD_LOOPS)
def test_every_path_into_a_profile_validates_the_loops(outer, hole, match):
    loops = [np.array(outer, float)] + ([] if hole is None else [np.array(hole, float)])
    path = [dqcad.frame(), dqcad.frame((0, 0, 10))]
    with pytest.raises(dqcad.GeometryError, match=match):
        dqcad.Profile(loops[0], loops[1:])
    with pytest.raises(dqcad.GeometryError, match=match):
        dqcad.sweep(loops if hole is not None else loops[0], path)
    with pytest.raises(dqcad.GeometryError, match=match):
        dqcad.loft([loops, loops] if hole is not None else [loops[0], loops[0]], path)


def test_overlapping_and_nested_holes_are_refused_for_raw_loops():
    outer = np.array([[0, 0], [30, 0], [30, 30], [0, 30]], float)
    a = np.array([[5, 5], [15, 5], [15, 15], [5, 15]], float)
    b = a + 5
    inner = np.array([[7, 7], [9, 7], [9, 9]], float)
    path = [dqcad.frame(), dqcad.frame((0, 0, 10))]
    with pytest.raises(dqcad.GeometryError, match="hole 0 and the hole 1"):
        dqcad.sweep([outer, a, b], path)
    with pytest.raises(dqcad.GeometryError, match="inside hole"):
        dqcad.sweep([outer, a, inner], path)
    # clockwise outer and counter-clockwise hole are reoriented, not refused
    body = dqcad.sweep([outer[::-1], a], path)
    assert body.volume == pytest.approx(10 * (900 - 100), rel=1e-9)


def test_inset_of_a_half_disc_crosses_arc_and_line_exactly():
    # the half disc's corners join its arc and its diameter: shrunk by d the arc (radius R - d)
    # meets the moved diameter (y = d) where the offset edges cross, still one arc and a line
    big, d = 5.0, 0.5
    half = dqcad.circle(big) & dqcad.rect(2 * big, big).transformed([[1, 0], [0, 1]], (0, big / 2))
    inset = half.offset(-d)
    kinds = sorted(type(e).__name__ for e in inset.outer.edges)
    assert kinds == ["ArcEdge", "LineEdge"]
    r = big - d
    expected = r * r * math.acos(d / r) - d * math.sqrt(r * r - d * d)
    assert inset.area == pytest.approx(expected, rel=1e-12)
