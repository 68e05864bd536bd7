"""Property tests (Hypothesis): profile areas and offsets in closed form, random control frames."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dqcad

sizes = st.floats(0.5, 200.0)


@st.composite
def star_polygons(draw):
    """Simple polygons: vertices at increasing angles with random radii (star-shaped)."""
    n = draw(st.integers(3, 40))
    gaps = np.array(draw(st.lists(st.floats(0.2, 1.0), min_size=n, max_size=n)))
    angles = np.cumsum(gaps) / gaps.sum() * 2 * math.pi
    radii = np.array(draw(st.lists(st.floats(1.0, 50.0), min_size=n, max_size=n)))
    pts = np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=1)
    if draw(st.booleans()):
        pts = pts[::-1]
    return pts


def shoelace(p):
    return 0.5 * float(
        np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(np.roll(p[:, 0], -1), p[:, 1])
    )


@settings(max_examples=40, deadline=None, derandomize=True)
@given(star_polygons())
def test_polygon_area_orientation_and_points(pts):
    p = dqcad.polygon(pts)
    assert p.area == pytest.approx(abs(shoelace(pts)), rel=1e-12)
    assert p.outer.is_counterclockwise
    (out,) = p.polygons()
    assert shoelace(out) > 0
    # The same vertex set, nothing added or dropped.
    assert sorted(map(tuple, np.round(out, 9))) == sorted(map(tuple, np.round(pts, 9)))


@settings(max_examples=40, deadline=None, derandomize=True)
@given(sizes, sizes, st.floats(0.0, 1.0), st.floats(-0.45, 1.0))
def test_rounded_rect_offset_closed_form(w, h, radius_fraction, d_fraction):
    r = radius_fraction * 0.5 * min(w, h)
    d = d_fraction * min(w, h)
    grown = dqcad.rect(w, h, radius=r).offset(d)
    r2 = max(r + d, 0.0)
    expected = (w + 2 * d) * (h + 2 * d) - (4 - math.pi) * r2 * r2
    assert grown.area == pytest.approx(expected, rel=1e-9)
    lo, hi = grown.bounds
    np.testing.assert_allclose(hi - lo, [w + 2 * d, h + 2 * d], rtol=1e-12)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(sizes, st.floats(0.05, 0.95), st.floats(-0.9, 2.0))
def test_annulus_offset_closed_form(r_outer, inner_fraction, d_fraction):
    ri = inner_fraction * r_outer
    d = d_fraction * ri
    if r_outer + d <= ri - d + 1e-9 * r_outer:
        with pytest.raises(dqcad.GeometryError, match="consumes"):
            dqcad.annulus(r_outer, ri).offset(d)
        return
    a = dqcad.annulus(r_outer, ri).offset(d)
    hole = max(ri - d, 0.0)
    assert a.area == pytest.approx(math.pi * ((r_outer + d) ** 2 - hole**2), rel=1e-12)
    assert len(a.loops) == (2 if hole > 0 else 1)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.integers(2, 6), st.sampled_from(["sclerp", "dlb"]), st.integers(0, 2**31))
def test_random_curves_interpolate_ends_and_sample_monotonically(n, method, seed):
    rng = np.random.default_rng(seed)
    fs = [
        dqcad.frame(rng.normal(size=3) * 20, rotate=rng.uniform(-80, 80, size=3)) for _ in range(n)
    ]
    c = dqcad.FrameCurve(fs, method=method)
    assert c.evaluate(0.0).allclose(fs[0], atol=1e-9)
    assert c.evaluate(1.0).allclose(fs[-1], atol=1e-9)
    s = c.sample(tolerance=dqcad.Tolerance(chordal=0.1, angular=10.0))
    assert s.t[0] == 0.0 and s.t[-1] == 1.0 and np.all(np.diff(s.t) > 0)
    np.testing.assert_allclose(s.positions[0], fs[0].translation, atol=1e-9)
    np.testing.assert_allclose(s.positions[-1], fs[-1].translation, atol=1e-9)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
        lambda v: np.linalg.norm(v) > 1e-3
    ),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
        lambda v: np.linalg.norm(v) > 1e-3
    ),
)
def test_look_at_is_rigid_and_points_z_along_direction(direction, up):
    d, u = np.array(direction), np.array(up)
    cos = abs(d @ u) / (np.linalg.norm(d) * np.linalg.norm(u))
    if cos > 1 - 1e-9:
        with pytest.raises(dqcad.InputError):
            dqcad.look_at((0, 0, 0), d, u)
        return
    r = dqcad.look_at((0, 0, 0), d, u).as_rotation_matrix()
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-9)
    assert np.linalg.det(r) == pytest.approx(1.0)
    np.testing.assert_allclose(r[:, 2], d / np.linalg.norm(d), atol=1e-9)
    assert r[:, 1] @ u > -1e-12
