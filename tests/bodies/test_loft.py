"""Lofts: matched sections by construction, closed forms, validity and errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad.errors import GeometryError, InputError

DQ = dqcad.DualQuaternion
TOL = dqcad.get_tolerance().chordal


def stack(*z):
    return DQ.from_translation([[0.0, 0.0, zi] for zi in z])


def test_square_frustum_is_exact(valid_solid):
    body = dqcad.loft([dqcad.rect(4, 4), dqcad.rect(2, 2)], stack(0, 5))
    valid_solid(body)
    a1, a2, h = 16.0, 4.0, 5.0
    assert body.volume == pytest.approx(h / 3 * (a1 + a2 + math.sqrt(a1 * a2)), rel=1e-12)
    assert body.segments_used == (4,)


def test_square_to_circle_is_resampled_from_the_x_ray(valid_solid):
    body = dqcad.loft([dqcad.rect(8, 8), dqcad.circle(3)], stack(0, 10))
    valid_solid(body)
    g = body.section_grid()
    # Both sections start on the +X ray from their centroid: no twist between them.
    np.testing.assert_allclose(g.local[0][0, 0], (4.0, 0.0), atol=1e-12)
    np.testing.assert_allclose(g.local[0][1, 0], (3.0, 0.0), atol=1e-12)
    # Every corner of the square is kept exactly (no chamfers from resampling).
    square = g.local[0][0]
    for corner in ((4, 4), (-4, 4), (-4, -4), (4, -4)):
        assert np.min(np.linalg.norm(square - corner, axis=1)) < 1e-12
    # The loft lies between the two prisms.
    assert math.pi * 9 * 10 * (1 - 2 * TOL / 3) < body.volume < 64 * 10


def test_raw_polygons_and_holes(valid_solid):
    sq = np.array([[-2, -2], [2, -2], [2, 2], [-2, 2]], float)
    big = dqcad.loft([[sq, sq / 2], [sq * 1.5, sq / 2]], stack(0, 3))
    valid_solid(big)
    # Outer: frustum of squares 16 -> 36; hole: prism of 4.
    expected = 3 / 3 * (16 + 36 + math.sqrt(16 * 36)) - 4 * 3
    assert big.volume == pytest.approx(expected, rel=1e-12)


def test_loft_along_a_bezier_curve_blends_with_its_weights(valid_solid):
    curve = dqcad.FrameCurve(
        [dqcad.translate(0, 0, 0), dqcad.translate(0, 0, 5), dqcad.translate(0, 0, 10)]
    )
    body = dqcad.loft([dqcad.rect(4, 4), dqcad.rect(2, 2), dqcad.rect(4, 4)], curve)
    valid_solid(body)
    # Half width w(t) = 2 (1-t)^2 + 2 t (1-t) + 2 t^2, z = 10 t: V = 40 * int w^2 = 112.
    assert body.samples_used > 2
    perimeter = 16.0
    assert abs(body.volume - 112.0) <= perimeter * TOL * 10


@pytest.mark.parametrize(
    ("profiles", "frames", "error", "match"),
    [
        ([dqcad.rect(2, 2)], stack(0), GeometryError, "at least 2 profiles"),
        ([dqcad.rect(2, 2)] * 3, stack(0, 1), InputError, "one profile per frame"),
        ([dqcad.rect(2, 2), dqcad.annulus(2, 1)], stack(0, 1), GeometryError, "number of loops"),
        ("ab", stack(0, 1), InputError, "sequence of profiles"),
        ([dqcad.rect(2, 2), [[0, 0], [1, 1]]], stack(0, 1), GeometryError, "3 points"),
        ([dqcad.rect(2, 2)] * 2, stack(0, 0), GeometryError, "coincident"),
    ],
)
def test_bad_lofts(profiles, frames, error, match):
    with pytest.raises(error, match=match):
        dqcad.loft(profiles, frames)


def test_loft_profile_count_must_match_control_frames():
    curve = dqcad.FrameCurve([dqcad.translate(0, 0, 0), dqcad.translate(0, 0, 5)])
    with pytest.raises(InputError, match="control frame"):
        dqcad.loft([dqcad.rect(2, 2)] * 3, curve)


def test_closed_loft_around_a_ring(valid_solid):
    k = 12
    phi = np.linspace(0, 2 * np.pi, k, endpoint=False)
    m = np.zeros((k, 4, 4))
    m[:, 3, 3] = 1.0
    m[:, :3, 0] = np.column_stack([np.cos(phi), np.sin(phi), 0 * phi])
    m[:, :3, 1] = (0.0, 0.0, -1.0)
    m[:, :3, 2] = np.column_stack([-np.sin(phi), np.cos(phi), 0 * phi])
    m[:, :3, 3] = 20 * m[:, :3, 0]
    sizes = 2.0 + np.sin(phi) ** 2
    body = dqcad.loft([dqcad.rect(s, s) for s in sizes], m, closed=True)
    mesh = valid_solid(body)
    assert mesh.euler_number == 0 and body.section_grid().closed_path
