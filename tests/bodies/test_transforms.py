"""Body.mirrored, scaled, translated and rotated in both kernels."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from tests.bodies.test_solids import valid_step, valid_stl


def _part():
    # an asymmetric part: a cone on a box, off the origin
    return dqcad.box((10, 6, 4)).translated(3, 1, 0) + dqcad.cone(3, 1, 8).translated(8, 4, 4)


def test_mirror_image_keeps_volume_flips_bounds_and_stays_outward(tmp_path):
    part = _part()
    image = part.mirrored((1, 0, 0))
    assert image.volume == pytest.approx(part.volume, rel=1e-12)
    lo, hi = part.bounding_box
    mlo, mhi = image.bounding_box
    np.testing.assert_allclose([mlo[0], mhi[0]], [-hi[0], -lo[0]], atol=1e-9)
    np.testing.assert_allclose([mlo[1:], mhi[1:]], [lo[1:], hi[1:]], atol=1e-9)
    mesh = valid_stl(image, tmp_path / "m.stl")
    assert mesh.volume > 0  # outward: a positive signed volume
    assert valid_step(image, tmp_path / "m.step") == pytest.approx(part.volume, rel=2e-3)
    oblique = part.mirrored((1, 1, 0))
    v = oblique.triangles()[0]
    assert (v[:, 0] + v[:, 1]).max() <= 1e-9  # (1, 1, 0) side emptied: all of it is mirrored
    assert oblique.volume == pytest.approx(part.volume, rel=1e-12)


def test_scaled_uniform_and_per_axis(tmp_path):
    part = dqcad.cone(5, 2, 10, tolerance=0.002)
    v = math.pi * 10 / 3 * (25 + 10 + 4)
    assert part.scaled(2).volume == pytest.approx(8 * part.volume, rel=1e-12)
    stretched = part.scaled((1, 2, 3))
    assert stretched.volume == pytest.approx(6 * part.volume, rel=1e-12)
    lo, hi = stretched.bounding_box
    assert hi[2] == pytest.approx(30) and hi[1] == pytest.approx(10, abs=1e-9)
    valid_stl(stretched, tmp_path / "s.stl")
    assert valid_step(part.scaled(2), tmp_path / "u.step") == pytest.approx(8 * v, rel=2e-3)
    assert valid_step(stretched, tmp_path / "s.step") == pytest.approx(6 * v, rel=2e-3)


def test_translated_and_rotated_are_moved_frames():
    part = dqcad.box((10, 2, 2))
    lo, hi = part.translated(1, 2, 3).bounding_box
    np.testing.assert_allclose(lo, [1, 2, 3])
    lo, hi = part.rotated(0, 0, 90).bounding_box
    np.testing.assert_allclose([lo, hi], [[-2, 0, 0], [0, 10, 2]], atol=1e-9)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda b: b.mirrored((0, 0, 0)), "non-zero"),
        (lambda b: b.mirrored("x"), "three numbers|3D vector"),
        (lambda b: b.scaled(0), "positive"),
        (lambda b: b.scaled((1, -1, 1)), "mirrored"),
        (lambda b: b.scaled((1, 2)), "3D vector"),
    ],
)
def test_bad_transforms_are_refused(call, match):
    with pytest.raises(dqcad.InputError, match=match):
        call(dqcad.box((1, 1, 1)))
