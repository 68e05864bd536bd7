"""Profiles: closed-form areas, bounds and extents, orientation, discretisation, offsets, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad import GeometryError, InputError
from dqcad.dsl.edges import MIN_SEGMENTS_PER_TURN, ArcEdge, LineEdge, Loop

L_SHAPE = [(0, 0), (10, 0), (10, 2), (2, 2), (2, 10), (0, 10)]


# ---- circles and ellipses --------------------------------------------------------------------


@pytest.mark.parametrize("r", [0.1, 1.0, 7.5, 250.0])
def test_circle_closed_forms_and_discretisation(r, helpers):
    c = dqcad.circle(r)
    assert c.area == pytest.approx(math.pi * r * r, rel=1e-14)
    lo, hi = c.bounds
    np.testing.assert_allclose(lo, [-r, -r], rtol=1e-14)
    np.testing.assert_allclose(hi, [r, r], rtol=1e-14)
    assert c.extent == pytest.approx(r, rel=1e-14)
    (edge,) = c.outer.edges
    assert edge.kind == "smooth" and edge.closed and edge.radius == pytest.approx(r)
    tol = dqcad.get_tolerance()
    (pts,) = c.polygons()
    n = len(pts)
    np.testing.assert_allclose(np.linalg.norm(pts, axis=1), r, rtol=1e-13)
    assert n >= MIN_SEGMENTS_PER_TURN
    assert r * (1 - math.cos(math.pi / n)) <= tol.chordal * (1 + 1e-9)
    assert 360.0 / n <= tol.angular * (1 + 1e-9)
    assert helpers.shoelace(pts) > 0
    np.testing.assert_array_equal(pts[0], [r, 0.0])


def test_small_circles_stay_round_even_with_loose_tolerances():
    (pts,) = dqcad.circle(0.05).polygons(dqcad.Tolerance(chordal=1.0, angular=90.0))
    assert len(pts) >= MIN_SEGMENTS_PER_TURN


def test_circle_segments_like_openscad_fn():
    (pts,) = dqcad.circle(3, segments=6).polygons()
    assert len(pts) == 6
    angles = np.degrees(np.arctan2(pts[:, 1], pts[:, 0])) % 360
    np.testing.assert_allclose(np.sort(angles), np.arange(0, 360, 60), atol=1e-12)
    assert dqcad.circle(3, segments=6).area == pytest.approx(9 * math.pi)  # the edge stays exact
    assert len(dqcad.circle(3).polygons(segments=10)[0]) == 10


def test_tighter_tolerance_gives_more_segments():
    c = dqcad.circle(20)
    counts = [len(c.polygons(t)[0]) for t in (0.1, 0.01, 0.001)]
    assert counts[0] < counts[1] < counts[2]
    with dqcad.tolerance(chordal=0.001):
        assert len(c.polygons()[0]) == counts[2]


def test_ellipse_closed_forms_and_chordal_error(helpers):
    e = dqcad.ellipse(10, 2)
    assert e.area == pytest.approx(20 * math.pi, rel=1e-14)
    lo, hi = e.bounds
    np.testing.assert_allclose(np.r_[lo, hi], [-10, -2, 10, 2], atol=1e-12)
    assert e.extent == pytest.approx(10, rel=1e-6)
    (edge,) = e.outer.edges
    assert edge.kind == "smooth" and edge.radius is None
    for tol in (0.05, 0.005):
        (pts,) = e.polygons(tol)
        a = np.linspace(0, 2 * np.pi, 20001)
        exact = np.stack([10 * np.cos(a), 2 * np.sin(a)], axis=1)
        assert helpers.distance_to_polygon(exact, pts).max() <= tol * 1.02
        assert np.allclose((pts[:, 0] / 10) ** 2 + (pts[:, 1] / 2) ** 2, 1.0)


# ---- rectangles, polygons, annuli ------------------------------------------------------------


def test_rect_edges_corners_and_area(helpers):
    r = dqcad.rect(10, 6)
    assert [e.kind for e in r.outer.edges] == ["line"] * 4
    assert r.area == pytest.approx(60.0)
    (pts,) = r.polygons()
    assert len(pts) == 4
    corners = {(5, -3), (5, 3), (-5, 3), (-5, -3)}
    assert {tuple(p) for p in pts.tolist()} == corners
    assert helpers.shoelace(pts) == pytest.approx(60.0)
    assert r.extent == pytest.approx(math.hypot(5, 3))


def test_rounded_rect_closed_forms(helpers):
    w, h, rad = 10.0, 6.0, 2.0
    r = dqcad.rect(w, h, radius=rad)
    kinds = [e.kind for e in r.outer.edges]
    assert kinds.count("line") == 4 and kinds.count("arc") == 4
    assert r.area == pytest.approx(w * h - (4 - math.pi) * rad**2, rel=1e-14)
    assert r.extent == pytest.approx(math.hypot(w / 2 - rad, h / 2 - rad) + rad, rel=1e-12)
    lo, hi = r.bounds
    np.testing.assert_allclose(np.r_[lo, hi], [-5, -3, 5, 3], atol=1e-12)
    polys = r.polygons(0.001)
    (pts,) = polys
    assert helpers.shoelace(pts) == pytest.approx(r.area, rel=1e-3)
    # Every edge start is a polygon point, exactly.
    starts = np.array([e.start for e in r.outer.edges])
    for s in starts:
        assert np.min(np.linalg.norm(pts - s, axis=1)) == 0.0
    # edge_index / edge_parameter reproduce the points through Edge.evaluate.
    idx, par = polys.edge_index[0], polys.edge_parameter[0]
    again = np.array([r.outer.edges[i].evaluate(s) for i, s in zip(idx, par, strict=True)])
    np.testing.assert_allclose(again, pts, atol=1e-12)
    assert np.all(np.diff(idx) >= 0) and np.all((par >= 0) & (par < 1))


def test_stadium_drops_zero_length_sides():
    s = dqcad.rect(10, 4, radius=2)
    kinds = [e.kind for e in s.outer.edges]
    assert kinds.count("line") == 2 and kinds.count("arc") == 4
    assert s.area == pytest.approx(6 * 4 + math.pi * 4, rel=1e-14)
    disc = dqcad.rect(4, 4, radius=2)
    assert disc.area == pytest.approx(4 * math.pi, rel=1e-14)


@pytest.mark.parametrize("n", [3, 5, 6, 12])
def test_regular_polygon(n):
    p = dqcad.regular_polygon(n, 4.0)
    assert p.area == pytest.approx(0.5 * n * 16 * math.sin(2 * math.pi / n), rel=1e-13)
    (pts,) = p.polygons()
    assert len(pts) == n
    np.testing.assert_allclose(np.linalg.norm(pts, axis=1), 4.0)
    np.testing.assert_allclose(pts[0], [4.0, 0.0])


def test_polygon_orientation_is_normalised(helpers):
    ccw = dqcad.polygon(L_SHAPE)
    cw = dqcad.polygon(L_SHAPE[::-1])
    for p in (ccw, cw):
        assert p.area == pytest.approx(36.0)
        assert p.outer.is_counterclockwise
        assert helpers.shoelace(p.polygons()[0]) == pytest.approx(36.0)
    # A repeated closing point and repeated consecutive points are dropped.
    again = dqcad.polygon([*L_SHAPE, L_SHAPE[0]])
    assert len(again.outer.edges) == 6
    dup = dqcad.polygon([L_SHAPE[0], *L_SHAPE])
    assert len(dup.outer.edges) == 6


def test_annulus_and_holes_are_clockwise(helpers):
    a = dqcad.annulus(5, 3)
    assert a.area == pytest.approx(math.pi * (25 - 9), rel=1e-14)
    assert len(a.loops) == 2
    assert a.loops[0].is_counterclockwise and not a.loops[1].is_counterclockwise
    outer, hole = a.polygons()
    assert helpers.shoelace(outer) > 0 > helpers.shoelace(hole)
    assert a.extent == pytest.approx(5.0)


def test_general_profile_with_holes_of_either_orientation(helpers):
    square_hole = [(1, 1), (1, 3), (3, 3), (3, 1)]  # clockwise already
    tri_hole = [(-3, -3), (-1, -3), (-2, -1)]  # counter-clockwise: reversed on input
    p = dqcad.Profile(
        dqcad.rect(10, 10), holes=[square_hole, tri_hole, dqcad.circle(1).translated(2, -2.5)]
    )
    assert len(p.holes) == 3
    assert all(not h.is_counterclockwise for h in p.holes)
    assert p.area == pytest.approx(100 - 4 - 2 - math.pi, rel=1e-13)
    polys = p.polygons()
    assert [helpers.shoelace(q) > 0 for q in polys] == [True, False, False, False]


def test_edges_evaluate_and_derivative():
    arc = ArcEdge.circular((1.0, 2.0), 3.0, 0.0, math.pi / 2)
    np.testing.assert_allclose(arc.evaluate(0.0), [4.0, 2.0], atol=1e-15)
    np.testing.assert_allclose(arc.evaluate(1.0), [1.0, 5.0], atol=1e-15)
    np.testing.assert_allclose(arc.evaluate([0.5]), [[1 + 3 / math.sqrt(2), 2 + 3 / math.sqrt(2)]])
    s, h = 0.3, 1e-6
    fd = (arc.evaluate(s + h) - arc.evaluate(s - h)) / (2 * h)
    np.testing.assert_allclose(arc.derivative(s), fd, rtol=1e-8)
    assert arc.kind == "arc" and arc.length == pytest.approx(1.5 * math.pi)
    line = LineEdge((0, 0), (3, 4))
    assert line.kind == "line" and line.length == 5.0
    np.testing.assert_allclose(line.evaluate([0.0, 0.5, 1.0]), [[0, 0], [1.5, 2], [3, 4]])
    # A mirrored arc traces the same points.
    mirrored = ArcEdge((0, 0), ((1, 0), (0, -1)), 0.0, math.pi / 2)
    np.testing.assert_allclose(mirrored.evaluate(1.0), [0.0, -1.0], atol=1e-15)
    assert mirrored.sweep < 0


# ---- transforms ------------------------------------------------------------------------------


def test_scaled_translated_rotated():
    c = dqcad.circle(2).scaled((3, 1))
    assert c.area == pytest.approx(math.pi * 6 * 2)
    assert c.outer.edges[0].kind == "smooth"
    r = dqcad.rect(10, 4, radius=1)
    m = r.scaled(-2)  # a point reflection keeps the orientation
    assert m.area == pytest.approx(4 * r.area) and m.outer.is_counterclockwise
    f = dqcad.polygon(L_SHAPE).scaled((-1, 1))  # a mirror reverses: re-oriented
    assert f.area == pytest.approx(36.0) and f.outer.is_counterclockwise
    lo, hi = dqcad.rect(10, 4).rotated(90).bounds
    np.testing.assert_allclose(np.r_[lo, hi], [-2, -5, 2, 5], atol=1e-12)
    t = dqcad.circle(1).translated(3, 4)
    assert t.extent == pytest.approx(6.0)
    a = dqcad.annulus(4, 2).scaled(0.5)
    assert a.area == pytest.approx(math.pi * (4 - 1))
    assert not a.loops[1].is_counterclockwise


# ---- offsets ---------------------------------------------------------------------------------


def test_offset_circles_and_annulus_exactly():
    assert dqcad.circle(5).offset(2).area == pytest.approx(49 * math.pi, rel=1e-14)
    assert dqcad.circle(5).offset(-2).area == pytest.approx(9 * math.pi, rel=1e-14)
    a = dqcad.annulus(5, 3)
    assert a.offset(1).area == pytest.approx(math.pi * (36 - 4), rel=1e-14)
    shrunk = a.offset(-0.5)
    assert shrunk.area == pytest.approx(math.pi * (4.5**2 - 3.5**2), rel=1e-14)
    closed_hole = a.offset(3)  # the hole closes up and disappears
    assert len(closed_hole.loops) == 1
    assert closed_hole.area == pytest.approx(64 * math.pi, rel=1e-14)


def test_offset_rectangles_exactly():
    w, h = 10.0, 6.0
    grown = dqcad.rect(w, h).offset(1)
    assert grown.area == pytest.approx(w * h + 2 * (w + h) + math.pi, rel=1e-13)
    assert {e.kind for e in grown.outer.edges} == {"line", "arc"}
    assert dqcad.rect(w, h).offset(1, join="miter").area == pytest.approx(12 * 8)
    assert dqcad.rect(w, h).offset(-1).area == pytest.approx(8 * 4)
    rr = dqcad.rect(w, h, radius=2)
    assert rr.offset(1).area == pytest.approx(dqcad.rect(12, 8, radius=3).area, rel=1e-13)
    assert rr.offset(-1).area == pytest.approx(dqcad.rect(8, 4, radius=1).area, rel=1e-13)
    assert rr.offset(-2.5).area == pytest.approx(5 * 1, rel=1e-13)  # corners turn sharp


def test_offset_polygon_exact_steiner_formula():
    # L shape: area 36, perimeter 40, five convex right angles and one reflex one.
    p = dqcad.polygon(L_SHAPE)
    d = 0.5
    assert p.offset(d).area == pytest.approx(36 + 40 * d + 5 * math.pi / 4 * d * d - d * d)
    assert p.offset(-d).area == pytest.approx(36 - 40 * d + 5 * d * d - math.pi / 4 * d * d)


def test_offset_fallback_merges_prongs(helpers):
    # A U whose prongs are 1 mm apart: growing by 1 mm fills the gap (no longer edge by edge).
    u = dqcad.polygon([(0, 0), (3, 0), (3, 5), (2, 5), (2, 1), (1, 1), (1, 5), (0, 5)])
    d = 1.0
    grown = u.offset(d, tolerance=0.01)
    assert len(grown.loops) == 1
    (orig,) = u.polygons()
    (out,) = grown.polygons()
    # Every vertex of the result lies at distance d from the original boundary...
    np.testing.assert_allclose(helpers.distance_to_polygon(out, orig), d, atol=0.02)
    # ...and the result covers the original with the gap filled: its area exceeds the
    # bounding-rectangle offset of the prongs alone.
    assert grown.area > (3 + 2) * (5 + 2) - 1.0


def test_offset_drops_an_edge_that_vanishes_and_stays_exact():
    # A 10 x 6 rectangle with one corner cut by 0.3 mm: shrunk by more than
    # 0.3 / (2 - sqrt 2) the cut's offset turns round; its neighbours meet at the plain corner.
    cut = dqcad.polygon([(-5, -3), (5, -3), (5, 2.7), (4.7, 3), (-5, 3)])
    shrunk = cut.offset(-1.0)
    (loop,) = shrunk.loops
    assert len(loop.edges) == 4 and all(isinstance(e, LineEdge) for e in loop.edges)
    assert shrunk.area == pytest.approx(8.0 * 4.0, rel=1e-12)
    # below the event the cut is still there, shorter
    assert len(cut.offset(-0.4).loops[0].edges) == 5


def test_offset_of_the_cable_clip_section_keeps_its_lines_and_arcs():
    # a ring open at the top on a tab: the short edge where the opening meets the inner circle
    # vanishes at an inset of 1/7 mm; past it the round join meets the circle directly
    from dqcad.dsl.profile_offset import _offset_polygonal
    from dqcad.tolerances import as_tolerance

    r = 6.0
    ring = (
        dqcad.circle(r) - dqcad.circle(4) - dqcad.rect(6, r).transformed([[1, 0], [0, 1]], (0, r))
    )
    plate = dqcad.rect(r + 12, 2).transformed([[1, 0], [0, 1]], ((r + 12) / 2, -r + 1))
    clip = ring + plate
    for d in (0.1, 0.5):
        exact = clip.offset(-d)
        edges = [e for lp in exact.loops for e in lp.edges]
        assert all(
            isinstance(e, LineEdge) or (isinstance(e, ArcEdge) and e.is_circular) for e in edges
        )
        fine = _offset_polygonal(clip, -d, "round", as_tolerance(1e-4))
        assert exact.area == pytest.approx(fine.area, rel=2e-5)
    assert len(clip.offset(-0.1).loops[0].edges) == len(clip.offset(-0.5).loops[0].edges) + 2


def test_offset_errors_when_region_vanishes_or_splits():
    with pytest.raises(GeometryError, match="consumes"):
        dqcad.circle(5).offset(-5)
    with pytest.raises(GeometryError, match="consumes"):
        dqcad.polygon(L_SHAPE).offset(-1.5)
    dumbbell = dqcad.polygon(
        [
            (0, 0),
            (4, 0),
            (4, 1.5),
            (6, 1.5),
            (6, 0),
            (10, 0),
            (10, 4),
            (6, 4),
            (6, 2.5),
            (4, 2.5),
            (4, 4),
            (0, 4),
        ]
    )
    with pytest.raises(GeometryError, match="separate pieces"):
        dqcad.polygon(dumbbell.polygons()[0]).offset(-0.75)
    with pytest.raises(InputError):
        dqcad.circle(1).offset(float("nan"))
    with pytest.raises(InputError, match="join"):
        dqcad.circle(1).offset(1, join="bevel")
    same = dqcad.circle(1).offset(0)  # a zero offset is the profile itself
    assert same.area == pytest.approx(dqcad.circle(1).area, rel=1e-12)
    assert same.area == pytest.approx(np.pi, rel=1e-12)


# ---- errors ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("make", "error", "match"),
    [
        (lambda: dqcad.polygon([(0, 0), (1, 0)]), GeometryError, "at least 3"),
        (lambda: dqcad.polygon([(0, 0), (1, 1), (2, 2)]), GeometryError, "zero area"),
        (
            lambda: dqcad.polygon([(0, 0), (1, 1), (1, 0), (0, 1)]),
            GeometryError,
            "intersects itself",
        ),
        (lambda: dqcad.polygon([(0, 0), (1, float("nan")), (1, 0)]), InputError, "finite"),
        (lambda: dqcad.polygon([(0, 0, 0), (1, 0, 0), (0, 1, 0)]), InputError, "shape"),
        (lambda: dqcad.polygon("abc"), InputError, "polygon points"),
        (
            lambda: dqcad.Profile(dqcad.circle(1), holes=[dqcad.circle(2)]),
            GeometryError,
            "intersect|outside",
        ),
        (
            lambda: dqcad.Profile(dqcad.circle(5), holes=[dqcad.circle(1).translated(7, 0)]),
            GeometryError,
            "outside",
        ),
        (
            lambda: dqcad.Profile(dqcad.circle(5), holes=[dqcad.circle(1).translated(4.5, 0)]),
            GeometryError,
            "intersect",
        ),
        (
            lambda: dqcad.Profile(dqcad.circle(5), holes=[dqcad.circle(2), dqcad.circle(1)]),
            GeometryError,
            "inside hole",
        ),
        (
            lambda: dqcad.Profile(dqcad.circle(5), holes=[dqcad.annulus(2, 1)]),
            InputError,
            "without holes",
        ),
        (lambda: dqcad.rect(4, 2, radius=1.5), GeometryError, "too large"),
        (lambda: dqcad.rect(4, 2, radius=-1), InputError, "radius"),
        (lambda: dqcad.rect(-4, 2), InputError, "width"),
        (lambda: dqcad.rect(4, float("nan")), InputError, "height"),
        (lambda: dqcad.circle(0), InputError, "radius"),
        (lambda: dqcad.circle(float("inf")), InputError, "radius"),
        (lambda: dqcad.circle("big"), InputError, "radius"),
        (lambda: dqcad.circle(1, segments=2), InputError, "segments"),
        (lambda: dqcad.circle(1, segments=4.5), InputError, "segments"),
        (lambda: dqcad.ellipse(1, -2), InputError, "semi-axis b"),
        (lambda: dqcad.annulus(2, 3), GeometryError, "r_inner < r_outer"),
        (lambda: dqcad.annulus(2, 0), InputError, "r_inner"),
        (lambda: dqcad.regular_polygon(2, 1), InputError, "n >= 3"),
        (lambda: dqcad.regular_polygon(4.0, 1), InputError, "n >= 3"),
        (lambda: dqcad.regular_polygon(5, float("nan")), InputError, "radius"),
        (lambda: dqcad.circle(1).scaled(0), InputError, "non-zero"),
        (lambda: dqcad.circle(1).scaled((1, 2, 3)), InputError, "scale"),
        (lambda: dqcad.circle(1).rotated(float("nan")), InputError, "angle"),
        (lambda: dqcad.circle(1).transformed([[1, 1], [1, 1]]), InputError, "invertible"),
        (lambda: dqcad.circle(1).polygons(segments=1), InputError, "segments"),
        (lambda: dqcad.circle(1).polygons(tolerance=-1), InputError, "tolerance"),
        (
            lambda: Loop((LineEdge((0, 0), (1, 0)), LineEdge((1, 1), (0, 0)))),
            GeometryError,
            "not closed",
        ),
        (lambda: Loop(()), InputError, "at least one edge"),
        (lambda: LineEdge((0, 0), (1, float("nan"))), InputError, "finite"),
        (lambda: ArcEdge((0, 0), ((1, 0), (0, 1)), 0.0, 0.0), InputError, "sweep"),
        (lambda: ArcEdge((0, 0), ((1, 0), (2, 0)), 0.0, 1.0), GeometryError, "degenerate"),
        (lambda: LineEdge((0, 0), (1, 0)).evaluate(1.5), InputError, r"\[0, 1\]"),
    ],
)
def test_errors(make, error, match):
    with pytest.raises(error, match=match):
        make()


def test_profiles_are_immutable():
    c = dqcad.circle(1)
    with pytest.raises(AttributeError):
        c.loops = ()
    with pytest.raises(AttributeError):
        c.outer.edges[0].sweep = 1.0
    assert isinstance(dqcad.circle(1), dqcad.Profile)
    assert "Profile" in repr(dqcad.rect(1, 2))


def test_offset_with_a_polygon_hole_is_exact():
    p = dqcad.Profile(dqcad.circle(10), holes=[dqcad.rect(4, 4)])
    grown = p.offset(0.5)
    # The circle grows to 10.5; the square hole shrinks to 3 x 3 with sharp corners.
    assert grown.area == pytest.approx(math.pi * 10.5**2 - 9.0, rel=1e-13)
    assert not grown.loops[1].is_counterclockwise
    shrunk = p.offset(-0.5)
    hole_area = 25 - (4 - math.pi) * 0.25  # 5 x 5 with corners rounded by 0.5
    assert shrunk.area == pytest.approx(math.pi * 9.5**2 - hole_area, rel=1e-13)


def test_offset_of_an_ellipse_is_a_polygon_at_the_right_distance(helpers):
    e = dqcad.ellipse(10, 3)
    grown = e.offset(1.0, tolerance=0.005)
    assert all(edge.kind == "line" for edge in grown.outer.edges)
    a = np.linspace(0, 2 * np.pi, 4000, endpoint=False)
    exact = np.stack([10 * np.cos(a), 3 * np.sin(a)], axis=1)
    (out,) = grown.polygons()
    np.testing.assert_allclose(helpers.distance_to_polygon(out, exact), 1.0, atol=0.01)
    # Steiner: the area of an offset convex region is A + P d + pi d^2.
    perimeter = e.outer.length
    assert grown.area == pytest.approx(30 * math.pi + perimeter + math.pi, rel=2e-3)


def test_polygon_corner_radius_closed_forms():
    sq = dqcad.polygon([(0, 0), (10, 0), (10, 10), (0, 10)], radius=2)
    assert sq.area == pytest.approx(100 - (4 - math.pi) * 4, rel=1e-14)
    assert [e.kind for e in sq.outer.edges].count("arc") == 4
    # A clockwise triangle, rounded: area A - r^2 sum(tan(phi/2) - phi/2) over exterior angles.
    tri = dqcad.polygon([(5, 5 * math.sqrt(3)), (10, 0), (0, 0)], radius=1.0)
    phi = 2 * math.pi / 3
    assert tri.area == pytest.approx(
        25 * math.sqrt(3) - 3 * (math.tan(phi / 2) - phi / 2), rel=1e-13
    )
    assert tri.outer.is_counterclockwise
    # Per-corner radii: five convex corners of 0.5 and the reflex one of 1 on the L shape.
    L = dqcad.polygon(L_SHAPE, radius=[0.5, 0.5, 0.5, 1.0, 0.5, 0.5])
    assert L.area == pytest.approx(36 - 5 * (1 - math.pi / 4) * 0.25 + (1 - math.pi / 4), rel=1e-13)
    # Collinear points need no fillet; the edges stay tangent-continuous.
    flat = dqcad.polygon([(0, 0), (5, 0), (10, 0), (10, 10), (0, 10)], radius=1)
    assert [e.kind for e in flat.outer.edges].count("arc") == 4
    for a, b in zip(L.outer.edges, L.outer.edges[1:] + L.outer.edges[:1], strict=True):
        ta, tb = a.derivative(1.0), b.derivative(0.0)
        assert abs(ta[0] * tb[1] - ta[1] * tb[0]) <= 1e-9 * np.linalg.norm(ta) * np.linalg.norm(tb)


def test_rounded_polygon_offsets_exactly_and_fillets_collapse_to_corners():
    sq = dqcad.polygon([(0, 0), (10, 0), (10, 10), (0, 10)], radius=2)
    assert sq.offset(1).area == pytest.approx(144 - (4 - math.pi) * 9, rel=1e-13)
    assert sq.offset(-3).area == pytest.approx(16, rel=1e-13)  # the fillets vanish
    assert all(e.kind == "line" for e in sq.offset(-3).outer.edges)


@pytest.mark.parametrize(
    ("radius", "error", "match"),
    [
        (6.0, GeometryError, "do not fit"),
        (-1.0, InputError, "radii >= 0"),
        (float("nan"), InputError, "radii >= 0"),
        ([1, 2], InputError, "one per point"),
        ("round", InputError, "corner radius"),
    ],
)
def test_polygon_radius_errors(radius, error, match):
    with pytest.raises(error, match=match):
        dqcad.polygon([(0, 0), (10, 0), (10, 10), (0, 10)], radius=radius)


def test_self_intersection_names_the_crossing_point():
    # The bow tie's edges cross at its centre; a vertex touching an edge is reported there.
    with pytest.raises(GeometryError, match=r"intersects itself at \(0\.5, 0\.5\)"):
        dqcad.polygon([(0, 0), (1, 1), (1, 0), (0, 1)])
    with pytest.raises(GeometryError, match=r"intersects itself at \(3, 0\)"):
        dqcad.polygon([(0, 0), (4, 0), (4, 2), (3, 0), (2, 2)])
