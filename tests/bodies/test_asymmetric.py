"""Per-axis scales on non-square sections: a swapped x/y or a world-axis scale cannot hide here.

Every case uses a section whose width and height differ and a scale whose factors differ, so
applying ``sx`` to y (or scaling in world axes instead of the frame's) changes the answer.
"""

from __future__ import annotations

import numpy as np
import pytest

import dqcad

L = 6.0


def straight(length: float, k: int = 2, turn_z: float = 0.0) -> np.ndarray:
    """k frames up the world Z axis, each turned ``turn_z`` degrees about Z."""
    c, s = np.cos(np.radians(turn_z)), np.sin(np.radians(turn_z))
    m = np.tile(np.eye(4), (k, 1, 1))
    m[:, :2, :2] = [[c, -s], [s, c]]
    m[:, 2, 3] = np.linspace(0.0, length, k)
    return m


def extents(body) -> np.ndarray:
    lo, hi = body.bounding_box
    return np.asarray(hi) - np.asarray(lo)


def test_a_4_by_2_rectangle_at_scale_2_1_is_8_by_2(valid_solid):
    body = dqcad.sweep(dqcad.rect(4, 2), straight(L), scale=(2, 1))
    valid_solid(body)
    # The mesh is the exact prism (straight edges, two sections): exact to rounding.
    np.testing.assert_allclose(extents(body), [8.0, 2.0, L], atol=1e-9)
    assert body.volume == pytest.approx(8.0 * 2.0 * L, rel=1e-12)
    local = body.section_grid().local[0]
    np.testing.assert_allclose(np.ptp(local[..., 0], axis=1), 8.0, atol=1e-12)
    np.testing.assert_allclose(np.ptp(local[..., 1], axis=1), 2.0, atol=1e-12)


def test_the_other_axis_scales_the_other_side():
    body = dqcad.sweep(dqcad.rect(4, 2), straight(L), scale=(1, 3))
    np.testing.assert_allclose(extents(body), [4.0, 6.0, L], atol=1e-9)


def test_per_frame_per_axis_scale_is_x_then_y():
    # (k, 2): each row is (sx, sy) of one frame. A frustum-like taper with different axes:
    # x goes 4*1 -> 4*2, y goes 2*1 -> 2*0.5; a ruled solid between two rectangles
    # a0 x b0 and a1 x b1 has volume L/6 (2 a0 b0 + a0 b1 + a1 b0 + 2 a1 b1) (prismatoid).
    body = dqcad.sweep(dqcad.rect(4, 2), straight(L), scale=[[1.0, 1.0], [2.0, 0.5]])
    grid = body.section_grid()
    np.testing.assert_allclose(np.ptp(grid.local[0][-1, :, 0]), 8.0, atol=1e-12)
    np.testing.assert_allclose(np.ptp(grid.local[0][-1, :, 1]), 1.0, atol=1e-12)
    a0, b0, a1, b1 = 4.0, 2.0, 8.0, 1.0
    prismatoid = L / 6 * (2 * a0 * b0 + a0 * b1 + a1 * b0 + 2 * a1 * b1)
    assert body.volume == pytest.approx(prismatoid, rel=1e-12)


def test_scale_is_applied_in_the_frame_not_the_world():
    # Frames turned 90 degrees about Z: the section's X lies along world Y, so the 8 mm side
    # (x scaled by 2) must lie along world Y.
    body = dqcad.sweep(dqcad.rect(4, 2), straight(L, turn_z=90.0), scale=(2, 1))
    np.testing.assert_allclose(extents(body), [2.0, 8.0, L], atol=1e-9)


def test_callable_per_axis_scale_answers_x_then_y():
    curve = dqcad.FrameCurve([dqcad.translate(0, 0, 0), dqcad.translate(0, 0, L)])
    body = dqcad.sweep(
        dqcad.rect(4, 2), curve, scale=lambda t: np.column_stack([2 + 0 * t, 1 + 0 * t])
    )
    np.testing.assert_allclose(extents(body), [8.0, 2.0, L], atol=1e-9)


@pytest.mark.parametrize(
    ("attributes", "expected"),
    [
        ({"scale_x": [2.0, 2.0]}, [8.0, 2.0]),
        ({"scale_y": [3.0, 3.0]}, [4.0, 6.0]),
        ({"scale_x": [2.0, 2.0], "scale_y": [0.5, 0.5]}, [8.0, 1.0]),
    ],
)
def test_scale_x_and_scale_y_attributes_scale_their_own_axis(attributes, expected):
    curve = dqcad.FrameCurve(
        [dqcad.translate(0, 0, 0), dqcad.translate(0, 0, L)], attributes=attributes
    )
    body = dqcad.sweep(dqcad.rect(4, 2), curve)
    np.testing.assert_allclose(extents(body), [*expected, L], atol=1e-9)


def test_an_ellipse_swept_at_an_anisotropic_scale_is_the_scaled_ellipse():
    # ellipse(3, 1) scaled (1, 2) is the ellipse with semi-axes 3 and 2: its polygon's
    # vertices lie on x^2/9 + y^2/4 = 1 (the sampled points are on the curve).
    body = dqcad.sweep(dqcad.ellipse(3, 1), straight(L), scale=(1, 2))
    local = body.section_grid().local[0][0]
    np.testing.assert_allclose((local[:, 0] / 3) ** 2 + (local[:, 1] / 2) ** 2, 1.0, atol=1e-9)
    np.testing.assert_allclose(extents(body)[:2], [6.0, 4.0], atol=1e-6)


def test_brep_of_an_anisotropic_sweep_has_the_scaled_box():
    # The B-rep kernel places the sections itself (B-spline faces through the sampled frames):
    # read back through OCP, independent of the mesh.
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    body = dqcad.sweep(dqcad.rect(4, 2), straight(L), scale=(2, 1))
    shape = body.to_build123d().wrapped
    box = Bnd_Box()
    box.SetGap(0.0)
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    lo, hi = box.CornerMin(), box.CornerMax()
    np.testing.assert_allclose(
        [hi.X() - lo.X(), hi.Y() - lo.Y(), hi.Z() - lo.Z()], [8.0, 2.0, L], atol=1e-6
    )
