"""Thickened nets against closed forms and whole messages: survivors of ``thicken.py``'s sample.

Written for docs/testing.md's third mutation run: a tube whose last column repeats its first
within the join tolerance, a FrameNet carrying its thickness, every refusal's wording (the
grid named, the side, the direction), and a node re-made with a writable array.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dqcad
from dqcad.errors import GeometryError, InputError
from tests.test_mutation_kills_mesh import tube_frames


def tube(radius=10.0, height=12.0):
    """(3, 48, 4, 4) frames on a cylinder about Z, Z outward (the mesh kill tests' tube)."""
    return tube_frames(radius, height)


def ngon(radius, n=48):
    return 0.5 * n * radius * radius * np.sin(2 * np.pi / n)


def test_a_last_column_within_the_join_tolerance_of_the_first_closes_the_tube():
    # The tube given open with its first column repeated 1e-9 mm off (the tolerance is 1e-9 of
    # the net's reach, here 12 mm): the ends are joined, the same closed tube, the 48-gon wall.
    frames = tube()
    repeated = np.concatenate([frames, frames[:, :1]], axis=1)
    repeated[:, -1, :3, 3] += 1e-9
    body = dqcad.thicken(repeated, 1.0)
    assert body.grid.closed == (False, True)
    assert body.volume == pytest.approx((ngon(10.5) - ngon(9.5)) * 12.0, rel=1e-12)


def test_a_frame_net_carries_its_own_thickness():
    rows = [
        [dqcad.translate(0, 0, 0), dqcad.translate(0, 10, 0)],
        [dqcad.translate(20, 0, 0), dqcad.translate(20, 10, 0)],
    ]
    net = dqcad.FrameNet(rows, attributes={"thickness": [[2.0, 2.0], [2.0, 2.0]]})
    assert dqcad.thicken(net, None).volume == pytest.approx(20 * 10 * 2, rel=1e-12)


def test_refusals_name_the_grid_the_side_and_the_direction():
    bad = tube()
    bad[1, 3, :3, :3] *= 1.01
    with pytest.raises(InputError) as e:
        dqcad.thicken(bad, 1.0, closed=(False, True))
    assert str(e.value).startswith(
        "expected rigid motions (orthonormal rotation with det +1, last row 0 0 0 1) for the "
        "thickened frame grid, got a non-rigid matrix at index 51: it scales"
    )
    with pytest.raises(GeometryError) as e:
        dqcad.thicken(tube(radius=5.0), 12.0, closed=(False, True), side="in")
    assert "the thickness 12 mm (side='in') exceeds the surface's local radius" in str(e.value)
    with pytest.raises(GeometryError) as e:
        dqcad.thicken(tube()[:, :1], 1.0)
    assert str(e.value) == "expected at least 2 samples in v to thicken a net, got 1"


def test_a_node_remade_with_a_writable_array_keeps_a_read_only_copy():
    frames = tube()
    body = dqcad.thicken(frames, 1.0, closed=(False, True))
    again = dataclasses.replace(body, net=frames.copy())
    assert not again.net.flags.writeable and np.array_equal(again.net, frames)


@pytest.mark.parametrize("at", [(0.0, 0.0, 0.0), (1000.0, -500.0, 200.0)])
def test_folds_are_found_wherever_the_net_stands(at):
    # A tube of radius 5 cannot be thickened 12 mm inward (the inner sheet passes the axis),
    # 1 mm inward it can: the same at the origin and a kilometre away.
    frames = tube(radius=5.0)
    frames[..., :3, 3] += at
    with pytest.raises(GeometryError, match="folds over itself"):
        dqcad.thicken(frames, 12.0, closed=(False, True), side="in")
    body = dqcad.thicken(frames, 1.0, closed=(False, True), side="in")
    assert body.volume == pytest.approx((ngon(5.0) - ngon(4.0)) * 12.0, rel=1e-9)


def test_a_frame_nets_thickness_attribute_is_sampled_like_a_given_thickness():
    # The sampler is handed the thickness to place the offset sheets within the tolerance: an
    # attribute of 4 mm and a thickness of 4 mm give the same samples, so the same solid.
    rows = [
        [dqcad.rotate_z(30.0 * j) * dqcad.translate(20, 0, z) * dqcad.rotate_y(90)
         for j in range(4)]
        for z in (0.0, 10.0)
    ]  # fmt: skip
    plain = dqcad.FrameNet(rows, kind="bspline", degree=(1, 3))
    carried = dqcad.FrameNet(
        rows, kind="bspline", degree=(1, 3), attributes={"thickness": np.full((2, 4), 4.0)}
    )
    given, own = dqcad.thicken(plain, 4.0), dqcad.thicken(carried, None)
    assert own.triangle_count == given.triangle_count
    assert own.volume == pytest.approx(given.volume, rel=1e-12)


def test_the_bottom_rim_in_plane_coordinates_is_about_its_centre():
    # The mid-wall rim of a tube of radius 10 standing at (30, -20, 5): plane coordinates
    # about the rim's centre, so every point is 10 mm from the plane origin.
    frames = tube()
    frames[..., :3, 3] += (30.0, -20.0, 5.0)
    rim = dqcad.thicken(frames, 1.0, closed=(False, True), bottom=True).grid.bottom_rim()
    flat = rim.flat()
    assert np.allclose(rim.centre, (30.0, -20.0, 5.0), atol=1e-9)
    assert np.abs(np.linalg.norm(flat, axis=1) - 10.0).max() < 1e-9
    assert np.abs(flat.mean(axis=0)).max() < 1e-9
