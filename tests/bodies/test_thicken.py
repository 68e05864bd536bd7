"""Thickened nets: plates, tubes and vases against closed forms; folds and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad.errors import GeometryError, InputError


def ngon(n, r):
    return 0.5 * n * r * r * math.sin(2 * math.pi / n)


def plate_net(w=20.0, h=10.0):
    return dqcad.FrameNet(
        [
            [dqcad.translate(0, 0, 0), dqcad.translate(0, h, 0)],
            [dqcad.translate(w, 0, 0), dqcad.translate(w, h, 0)],
        ]
    )


def tube_grid(radius, height, ku=3, kv=48):
    """(ku, kv, 4, 4) frames on a cylinder, Z pointing outward (closed in v)."""
    phi = np.linspace(0, 2 * np.pi, kv, endpoint=False)
    z = np.linspace(0, height, ku)
    m = np.zeros((ku, kv, 4, 4))
    c, s = np.cos(phi), np.sin(phi)
    m[..., :3, 0] = np.stack([-s, c, 0 * c], axis=-1)
    m[..., :3, 1] = (0.0, 0.0, 1.0)
    m[..., :3, 2] = np.stack([c, s, 0 * c], axis=-1)
    m[..., 0, 3] = radius * c
    m[..., 1, 3] = radius * s
    m[..., 2, 3] = z[:, None]
    m[..., 3, 3] = 1.0
    return m


@pytest.mark.parametrize(("side", "zmin", "zmax"), [("both", -1, 1), ("out", 0, 2), ("in", -2, 0)])
def test_translation_only_net_is_an_exact_plate(side, zmin, zmax, valid_solid):
    body = dqcad.thicken(plate_net(), 2.0, side=side)
    valid_solid(body)
    assert body.volume == pytest.approx(20 * 10 * 2, rel=1e-12)
    lo, hi = body.bounding_box
    assert lo[2] == pytest.approx(zmin) and hi[2] == pytest.approx(zmax)


def test_plate_from_a_frame_grid_flips_with_the_frames(valid_solid):
    m = np.tile(np.eye(4), (2, 2, 1, 1))
    m[1, :, 0, 3] = 4.0
    m[:, 1, 1, 3] = 3.0
    down = m.copy()
    down[..., :3, :3] = np.diag([1.0, -1.0, -1.0])
    up_body = dqcad.thicken(m, 1.0, side="out")
    down_body = dqcad.thicken(down, 1.0, side="out")
    valid_solid(down_body)
    assert up_body.bounding_box[1][2] == pytest.approx(1.0)
    assert down_body.bounding_box[0][2] == pytest.approx(-1.0)


def test_tube_and_vase_volumes(valid_solid):
    r, h, t, kv = 10.0, 12.0, 1.0, 48
    grid = tube_grid(r, h, kv=kv)
    tube = dqcad.thicken(grid, t, closed=(False, True))
    mesh = valid_solid(tube)
    assert mesh.euler_number == 0  # an annulus swept up: a solid torus topologically
    wall = (ngon(kv, r + t / 2) - ngon(kv, r - t / 2)) * h
    assert tube.volume == pytest.approx(wall, rel=1e-9)
    vase = dqcad.thicken(grid, t, closed=(False, True), bottom=True)
    mesh = valid_solid(vase)
    assert mesh.euler_number == 2  # one closed cup
    assert vase.volume == pytest.approx(wall + ngon(kv, r - t / 2) * t, rel=1e-9)


def test_vase_from_a_frame_net(valid_solid):
    rows = []
    for z, r in [(0, 10), (10, 14), (20, 8), (30, 11)]:
        rows.append(
            [
                dqcad.rotate_z(45 * j) * dqcad.translate(r, 0, z) * dqcad.rotate_y(90)
                for j in range(8)
            ]
        )
    net = dqcad.FrameNet(rows, kind="bspline", closed=(False, True))
    tube = dqcad.thicken(net, 1.2)
    vase = dqcad.thicken(net, 1.2, bottom=True)
    valid_solid(tube)
    valid_solid(vase)
    # The bottom is the mid-wall rim's disc extruded inward by the thickness; where it lies
    # under the wall it overlaps the tube. So the added volume lies between the inner rim's
    # disc times t (all overlap) and the mid rim's disc times t (no overlap).
    grid = vase.section_grid()

    def disc(ring):
        x, y = ring[:, 0], ring[:, 1]
        return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))

    added = vase.volume - tube.volume
    assert disc(np.asarray(grid.inner)[0]) * 1.2 < added < disc(np.asarray(grid.points)[0]) * 1.2
    assert vase.info()["closed"] == [False, True]


def test_fold_names_the_parameter_range():
    with pytest.raises(GeometryError, match=r"folds over itself for u in \[.*\], v in \[") as e:
        dqcad.thicken(tube_grid(2.0, 5.0), 3.0, side="in", closed=(False, True))
    assert "smaller thickness" in str(e.value)
    dqcad.thicken(tube_grid(2.0, 5.0), 3.0, side="out", closed=(False, True)).mesh()


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"thickness": -1.0}, InputError, "positive finite thickness"),
        ({"thickness": 0.0}, InputError, "positive finite thickness"),
        ({"thickness": float("nan")}, InputError, "positive finite thickness"),
        ({"thickness": 1.0, "side": "up"}, InputError, "side="),
        ({"thickness": 1.0, "bottom": True}, InputError, "closed in exactly one"),
        ({"thickness": 1.0, "closed": True}, InputError, "closed= applies"),
    ],
)
def test_bad_thicken(kwargs, error, match):
    with pytest.raises(error, match=match):
        dqcad.thicken(plate_net(), **kwargs)


def test_bad_grids():
    with pytest.raises(InputError, match="grid"):
        dqcad.thicken(np.zeros((3, 4, 4)), 1.0)
    with pytest.raises(InputError, match="finite"):
        dqcad.thicken(np.full((2, 2, 4, 4), np.nan), 1.0)
    with pytest.raises(GeometryError, match="zero area"):
        dqcad.thicken(np.tile(np.eye(4), (2, 2, 1, 1)), 1.0)
    with pytest.raises(GeometryError, match="at least 2 samples"):
        dqcad.thicken(np.tile(np.eye(4), (1, 2, 1, 1)), 1.0)
    with pytest.raises(InputError, match="closed as"):
        dqcad.thicken(tube_grid(2, 2), 1.0, closed="yes")


def test_bowl_with_a_pole_row(valid_solid):
    # A hemisphere net whose first row collapses to the bottom pole: the normal there comes
    # from the frames, the degenerate cells collapse, the shell stays a valid solid.
    r, ku, kv = 10.0, 20, 48
    theta = np.linspace(0, np.pi / 2, ku)[:, None]
    phi = np.linspace(0, 2 * np.pi, kv, endpoint=False)[None, :]
    pos = np.stack(
        np.broadcast_arrays(
            r * np.sin(theta) * np.cos(phi), r * np.sin(theta) * np.sin(phi), -r * np.cos(theta)
        ),
        axis=-1,
    )
    z = -pos / r
    z[0] = (0.0, 0.0, 1.0)
    x = np.cross(z, (0.0, 1.0, 0.0))
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    m = np.zeros((ku, kv, 4, 4))
    m[..., :3, 0], m[..., :3, 1], m[..., :3, 2] = x, np.cross(z, x), z
    m[..., :3, 3] = pos
    m[..., 3, 3] = 1.0
    bowl = dqcad.thicken(m, 1.0, closed=(False, True))
    valid_solid(bowl)
    exact = 2 / 3 * np.pi * ((r + 0.5) ** 3 - (r - 0.5) ** 3)
    assert bowl.volume == pytest.approx(exact, rel=1e-2)
    assert bowl.volume < exact  # inscribed facets


def test_bad_net_types():
    with pytest.raises(InputError, match="FrameNet"):
        dqcad.thicken("net", 1.0)
    with pytest.raises(InputError, match="samples= applies"):
        dqcad.thicken(tube_grid(2, 2), 1.0, samples=5)


def test_thickness_attribute_varies_the_wall(valid_solid):
    # A flat 20 x 10 net whose thickness goes 1 -> 3 along u: a wedge of volume 20 * 10 * 2.
    net = dqcad.FrameNet(
        [
            [dqcad.translate(0, 0, 0), dqcad.translate(0, 10, 0)],
            [dqcad.translate(20, 0, 0), dqcad.translate(20, 10, 0)],
        ],
        attributes={"thickness": [[1.0, 1.0], [3.0, 3.0]]},
    )
    wedge = dqcad.thicken(net, None, side="out", samples=(5, 2))
    valid_solid(wedge)
    assert wedge.volume == pytest.approx(20 * 10 * 2.0, rel=1e-12)
    assert wedge.bounding_box[1][2] == pytest.approx(3.0)
    np.testing.assert_allclose(wedge.grid.thickness[:, 0], [1.0, 1.5, 2.0, 2.5, 3.0])
    assert wedge.varying and wedge.thickness == pytest.approx(1.0)
    with pytest.raises(InputError, match="'thickness' attribute"):
        dqcad.thicken(plate_net(), None)
    bad = dqcad.FrameNet(
        [
            [dqcad.translate(0, 0, 0), dqcad.translate(0, 10, 0)],
            [dqcad.translate(20, 0, 0), dqcad.translate(20, 10, 0)],
        ],
        attributes={"thickness": [[1.0, -1.0], [3.0, 3.0]]},
    )
    with pytest.raises(InputError, match="positive 'thickness' attribute"):
        dqcad.thicken(bad, None, samples=3)


def band_grid(centreline, height):
    """(k, 2, 4, 4) upright frames over a planar centreline (k, 2): a wall of ``height``."""
    k = len(centreline)
    m = np.tile(np.eye(4), (k, 2, 1, 1))
    m[..., 0, 3] = centreline[:, None, 0]
    m[..., 1, 3] = centreline[:, None, 1]
    m[:, 1, 2, 3] = height
    return m


def hairpin(tip_gap):
    """A half turn of radius 5 about the origin, then two legs converging to ``tip_gap``."""
    phi = np.linspace(np.pi / 2, 3 * np.pi / 2, 41)
    bend = 5.0 * np.column_stack([np.cos(phi), np.sin(phi)])
    x = np.linspace(0.0, 30.0, 31)[1:]
    y = 5.0 + (0.5 * tip_gap - 5.0) * x / 30.0
    lower = np.column_stack([x, -y])
    upper = np.column_stack([x, y])[::-1]
    return np.concatenate([upper, bend, lower])


def test_thick_hairpin_whose_legs_meet_is_caught(valid_solid):
    # Wall 2 mm: legs 4 mm apart at the tips leave a 2 mm gap; 1 mm apart, the walls overlap.
    line = hairpin(4.0)
    open_band = dqcad.thicken(band_grid(line, 10.0), 2.0)
    valid_solid(open_band)
    length = float(np.linalg.norm(np.diff(line, axis=0), axis=1).sum())
    assert open_band.volume == pytest.approx(2.0 * 10.0 * length, rel=1e-2)
    with pytest.raises(GeometryError, match="runs into itself") as e:
        dqcad.thicken(band_grid(hairpin(1.0), 10.0), 2.0)
    assert "thickened net (along u)" in str(e.value) and "u = " in str(e.value)


@pytest.mark.parametrize("turn, overlaps", [(340.0, False), (400.0, True)])
def test_wall_on_an_arc_of_more_than_a_turn_is_caught(turn, overlaps, valid_solid):
    # The wall of an arc past 360 degrees lies on its own start: no solid, two layers of one.
    phi = np.radians(np.linspace(0.0, turn, 81))
    grid = band_grid(10.0 * np.column_stack([np.cos(phi), np.sin(phi)]), 10.0)
    if overlaps:
        with pytest.raises(GeometryError, match="runs into itself"):
            dqcad.thicken(grid, 2.0)
        return
    body = dqcad.thicken(grid, 2.0)
    valid_solid(body)
    assert body.volume == pytest.approx(np.pi * (11**2 - 9**2) * 10 * turn / 360, rel=2e-3)


def test_wall_overlap_is_checked_across_v_too():
    # The same arc with u and v swapped: the overlap is found with v as the path.
    phi = np.radians(np.linspace(0.0, 400.0, 81))
    grid = band_grid(10.0 * np.column_stack([np.cos(phi), np.sin(phi)]), 10.0)
    with pytest.raises(GeometryError, match="along v"):
        dqcad.thicken(np.swapaxes(grid, 0, 1), 2.0)


def test_grid_as_rows_of_frames(valid_solid):
    # Rows of DualQuaternions (mixed with a (4, 4) matrix), as FrameNet takes them.
    rows = [
        [dqcad.translate(0, 0, 0), dqcad.translate(0, 10, 0)],
        [np.asarray(dqcad.translate(20, 0, 0).as_matrix()), dqcad.translate(20, 10, 0)],
    ]
    plate = dqcad.thicken(rows, 2.0)
    valid_solid(plate)
    assert plate.volume == pytest.approx(20 * 10 * 2, rel=1e-12)
    with pytest.raises(InputError, match="equal length"):
        dqcad.thicken([rows[0], rows[1][:1]], 2.0)
    with pytest.raises(InputError, match="row 1 of the thickened frame grid"):
        dqcad.thicken([rows[0], [rows[1][0], "up"]], 2.0)


def test_grid_whose_last_column_repeats_the_first_is_joined(valid_solid):
    # Two end walls on one another are no solid: like a sweep, the repeated row closes the net.
    tube = tube_grid(10.0, 10.0)
    repeated = np.concatenate([tube, tube[:, :1]], axis=1)
    joined = dqcad.thicken(repeated, 1.0)
    valid_solid(joined)
    assert joined.grid.closed == (False, True)
    assert joined.volume == pytest.approx(dqcad.thicken(tube, 1.0, closed=(False, True)).volume)
    assert dqcad.thicken(repeated, 1.0, bottom=True).volume > joined.volume
    with pytest.raises(GeometryError, match="runs into itself"):
        dqcad.thicken(repeated, 1.0, closed=False)


def test_frame_net_returning_onto_its_first_row_is_joined(valid_solid):
    # A degree-1 net of frames around the Z axis ending on its first column: a tube of radius 10
    # (ScLERP between frames turned about one axis stays on the circle).
    rows = [
        [dqcad.rotate_z(a) * dqcad.frame((10, 0, h), rotate=(0, 90, 0)) for a in range(0, 361, 45)]
        for h in (0, 10)
    ]
    body = dqcad.thicken(dqcad.FrameNet(rows, kind="bspline", degree=(1, 1)), 1.0)
    assert body.wraps == (False, True) and body.sampled is None  # decided from the net
    valid_solid(body)
    assert body.grid.closed == (False, True)
    assert body.volume == pytest.approx(np.pi * (10.5**2 - 9.5**2) * 10, rel=2e-3)


def test_an_adaptive_frame_net_is_sampled_when_first_asked_for():
    net = dqcad.FrameNet(tube_grid(10.0, 10.0), kind="bspline", closed=(False, True))
    body = dqcad.thicken(net, 1.0, tolerance=0.05)
    assert body.sampled is None and body.wraps == (False, True)
    grid = body.grid
    assert body.sampled is grid and body.grid is grid
    # The samples of the net's own adaptive scheme (for half the wall, as thicken asks).
    expected = net.sample(tolerance=0.05, extent=0.5)
    # The same samples: equal counts; the values agree to rounding, since one sampling may take
    # the compiled evaluation (loaded in the background) and the other numpy's (2e-14 apart).
    assert grid.u.shape == expected.u.shape and grid.v.shape == expected.v.shape
    np.testing.assert_allclose(grid.u, expected.u, rtol=0, atol=1e-12)
    np.testing.assert_allclose(grid.v, expected.v, rtol=0, atol=1e-12)
    # A fold of a lazily sampled net is found when the net is first evaluated.
    folded = dqcad.thicken(
        dqcad.FrameNet(tube_grid(2.0, 5.0), kind="bspline", closed=(False, True)), 3.0, side="in"
    )
    with pytest.raises(GeometryError, match=r"folds over itself for u in \["):
        folded.mesh()
    # What needs no samples is still checked when the node is made.
    with pytest.raises(InputError, match="closed in exactly one"):
        dqcad.thicken(dqcad.FrameNet(tube_grid(2.0, 5.0)[:, :4], kind="bspline"), 1.0, bottom=True)


def test_a_varying_floor_of_an_adaptive_net_is_the_mean_along_its_start():
    phi = np.linspace(0.0, 2.0 * np.pi, 48, endpoint=False)
    # Along u the wall goes 1 -> 3; around the start ring it is 1 + 0.5 cos: mean 1.
    ring = 1.0 + 0.5 * np.cos(phi)
    thickness = [ring, np.full(48, 2.0), np.full(48, 3.0)]
    net = dqcad.FrameNet(
        tube_grid(10.0, 10.0),
        kind="bspline",
        closed=(False, True),
        attributes={"thickness": thickness},
    )
    vase = dqcad.thicken(net, None, side="out", bottom=True)
    assert vase.varying and vase.sampled is None
    assert vase.thickness == pytest.approx(1.0, abs=1e-9)
    bad = dqcad.FrameNet(
        tube_grid(10.0, 10.0),
        kind="bspline",
        closed=(False, True),
        attributes={"thickness": [ring - 1.2, ring, ring]},
    )
    with pytest.raises(InputError, match="positive 'thickness' attribute"):
        dqcad.thicken(bad, None)
