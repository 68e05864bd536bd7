"""Twisted straight edges stay within the tolerance, and closed sweeps join Möbius-like seams."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

import dqcad
from dqcad.errors import GeometryError

W, H, CORNER = 22.0, 9.0, 3.0
LENGTH = 90.0
CHORDAL = dqcad.tolerances.CHORDAL_TOLERANCE


def handle_path(twist: float = 180.0, frames: int = 4) -> dqcad.FrameCurve:
    """Frames up the z axis turning uniformly about it (the brief's twisted handle)."""
    return dqcad.FrameCurve(
        [
            dqcad.frame(
                (0.0, 0.0, LENGTH * i / (frames - 1)), rotate=(0.0, 0.0, twist * i / (frames - 1))
            )
            for i in range(frames)
        ]
    )


def rounded_rect_area(w: float, h: float, r: float) -> float:
    return w * h - (4.0 - math.pi) * r * r


def point_triangle_distance(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Distances from points ``p`` (m, 3) to triangles ``tri`` (m, t, 3, 3), shape (m, t)."""
    a, b, c = tri[..., 0, :], tri[..., 1, :], tri[..., 2, :]
    q = p[:, None, :]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    height = np.einsum("mti,mti->mt", q - a, n)
    foot = q - height[..., None] * n
    inside = np.ones(height.shape, dtype=bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("mti,mti->mt", np.cross(v - u, foot - u), n) >= 0.0
    edge = np.full(height.shape, np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        d = v - u
        s = np.clip(np.einsum("mti,mti->mt", q - u, d) / np.einsum("mti,mti->mt", d, d), 0, 1)
        edge = np.minimum(edge, np.linalg.norm(q - (u + s[..., None] * d), axis=-1))
    return np.where(inside, np.abs(height), edge)


def distance_to_mesh(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest of the 64 triangles whose centres are nearest."""
    tri = vertices[faces]
    _, near = cKDTree(tri.mean(axis=1)).query(points, k=min(64, len(tri)))
    return point_triangle_distance(points, tri[near]).min(axis=1)


def flat_side_deviation(body: dqcad.Body, curve: dqcad.FrameCurve) -> float:
    """Largest distance from the mesh to exact points of the profile's two long flat sides,
    taken half-way between the sweep's sections, where a split quad strays most."""
    t = body.grid.t
    mid = 0.5 * (t[1:] + t[:-1])
    frames = np.asarray(curve.evaluate(mid).as_matrix())
    s = np.linspace(0.02, 0.98, 25)
    x = -W / 2 + CORNER + s * (W - 2 * CORNER)
    local = np.concatenate(
        [np.column_stack([x, np.full_like(x, y), np.zeros_like(x)]) for y in (-H / 2, H / 2)]
    )
    points = np.einsum("kij,nj->kni", frames[:, :3, :3], local) + frames[:, None, :3, 3]
    vertices, faces = body.triangles()
    return float(distance_to_mesh(points.reshape(-1, 3), vertices, faces).max())


# -- the twisted handle ------------------------------------------------------------------------


def test_twisted_rect_handle_has_area_times_length_volume(valid_solid):
    body = dqcad.sweep(dqcad.rect(W, H, radius=CORNER), handle_path())
    valid_solid(body)
    # a twist moves the section within its plane: the volume is area x length (Cavalieri)
    assert body.volume == pytest.approx(rounded_rect_area(W, H, CORNER) * LENGTH, rel=0.003)


def test_twisted_flat_sides_meet_the_chordal_tolerance():
    curve = handle_path()
    body = dqcad.sweep(dqcad.rect(W, H, radius=CORNER), curve)
    assert flat_side_deviation(body, curve) <= CHORDAL


def test_a_finer_tolerance_cuts_the_flat_sides_finer():
    curve = handle_path()
    coarse = dqcad.sweep(dqcad.rect(W, H, radius=CORNER), curve, tolerance=0.1)
    fine = dqcad.sweep(dqcad.rect(W, H, radius=CORNER), curve, tolerance=0.01)
    assert flat_side_deviation(coarse, curve) <= 0.1
    assert flat_side_deviation(fine, curve) <= 0.01
    assert fine.segments_used[0] > coarse.segments_used[0]


def test_raw_polygons_and_the_opposite_twist_are_cut_too(valid_solid):
    square = np.array([[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]])
    for twist in (90.0, -90.0):
        curve = handle_path(twist)
        body = dqcad.sweep(square, curve)
        valid_solid(body)
        assert body.segments_used[0] > 4
        assert body.volume == pytest.approx(400.0 * LENGTH, rel=0.003)


def test_cuts_are_the_same_in_every_section_and_keep_the_bookkeeping():
    profile = dqcad.rect(W, H, radius=CORNER)
    body = dqcad.sweep(profile, handle_path())
    g = body.grid
    index, parameter = g.edge_index[0], g.edge_parameter[0]
    edges = profile.loops[0].edges
    # every edge's points are consecutive, start at parameter 0 and rise within [0, 1)
    starts = np.flatnonzero(np.r_[True, index[1:] != index[:-1]])
    np.testing.assert_array_equal(index[starts], np.arange(len(edges)))
    assert (parameter[starts] == 0.0).all()
    assert ((parameter >= 0.0) & (parameter < 1.0)).all()
    for e in range(len(edges)):
        assert (np.diff(parameter[index == e]) > 0).all()
    # each point is the exact profile point of its edge and parameter, in every section
    exact = np.array(
        [edges[i].evaluate(np.array([s]))[0] for i, s in zip(index, parameter, strict=True)]
    )
    np.testing.assert_allclose(g.local[0], np.broadcast_to(exact, g.local[0].shape), atol=1e-12)
    # the long straight sides were cut, the rounded corners kept as discretised
    lines = [e for e, edge in enumerate(edges) if edge.kind == "line"]
    assert all(np.count_nonzero(index == e) > 1 for e in lines)
    plain = profile.polygons(body.tolerance)
    for e, edge in enumerate(edges):
        if edge.kind != "line":
            assert np.count_nonzero(index == e) == np.count_nonzero(plain.edge_index[0] == e)


def test_denser_samples_keep_the_same_cuts():
    # the B-rep kernel checks its fit against a sweep resampled with about twice the samples
    curve = handle_path()
    body = dqcad.sweep(dqcad.rect(W, H, radius=CORNER), curve)
    dense = dqcad.sweep(dqcad.rect(W, H, radius=CORNER), curve, samples=2 * body.samples_used - 1)
    assert dense.segments_used == body.segments_used


@pytest.mark.parametrize(
    "path",
    [
        dqcad.FrameCurve([dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, 40))]),
        dqcad.FrameCurve(
            [
                dqcad.rotate_z(30 * i) * dqcad.frame((30, 0, 0), rotate=(-90, 0, 0))
                for i in range(12)
            ],
            kind="bspline",
            closed=True,
        ),
        dqcad.FrameCurve([dqcad.frame((0, 0, 0)), dqcad.frame((20, 0, 20), rotate=(0, 90, 0))]),
    ],
    ids=["straight", "ring", "bend"],
)
def test_untwisted_sweeps_keep_one_segment_per_line_edge(path, valid_solid):
    body = dqcad.sweep(dqcad.rect(8.0, 4.0), path)
    valid_solid(body)
    assert body.segments_used == (4,)


def test_a_straight_box_like_sweep_stays_small():
    ends = np.stack([np.eye(4), np.eye(4)])
    ends[1, 2, 3] = 30.0
    body = dqcad.sweep(dqcad.rect(8.0, 4.0), ends)
    assert body.triangle_count == 12
    assert body.volume == pytest.approx(8.0 * 4.0 * 30.0, rel=1e-12)


def test_a_tapered_straight_sweep_is_not_cut(valid_solid):
    body = dqcad.sweep(dqcad.rect(8.0, 4.0), handle_path(0.0), scale=lambda t: 1.0 - 0.5 * t)
    valid_solid(body)
    assert body.segments_used == (4,)


def test_twisted_rect_loft_is_cut_too(valid_solid):
    curve = handle_path()
    body = dqcad.loft([dqcad.rect(W, H)] * 4, curve)
    valid_solid(body)
    assert body.segments_used[0] > 4
    assert body.volume == pytest.approx(W * H * LENGTH, rel=0.003)
    dense = dqcad.loft([dqcad.rect(W, H)] * 4, curve, samples=2 * body.samples_used - 1)
    assert dense.segments_used == body.segments_used


def test_twisted_handle_step_is_a_valid_solid_of_the_same_volume(tmp_path):
    build123d = pytest.importorskip("build123d")
    body = dqcad.sweep(dqcad.rect(W, H, radius=CORNER), handle_path())
    path = tmp_path / "handle.step"
    body.export(path)
    solid = build123d.import_step(str(path))
    assert solid.is_valid
    assert len(solid.faces()) == 10  # one face per profile edge, two caps: cuts add none
    assert solid.volume == pytest.approx(rounded_rect_area(W, H, CORNER) * LENGTH, rel=0.003)


# -- Möbius-like seams -------------------------------------------------------------------------

R = 30.0


def loop_frames(turn: float, count: int = 160) -> np.ndarray:
    """(count + 1, 4, 4) frames round a circle of radius R, rolling ``turn`` degrees about
    their own Z: the last is the first turned by ``turn``."""
    out = []
    for s in np.arange(count + 1) / count:
        a, roll = 2 * math.pi * s, math.radians(turn) * s
        outward = np.array([math.cos(a), math.sin(a), 0.0])
        along = np.array([-math.sin(a), math.cos(a), 0.0])
        down = np.array([0.0, 0.0, -1.0])  # outward x down = along: right-handed
        x = math.cos(roll) * outward + math.sin(roll) * down
        y = -math.sin(roll) * outward + math.cos(roll) * down
        m = np.eye(4)
        m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, along, R * outward
        out.append(m)
    return np.array(out)


def judged(body: dqcad.Body) -> trimesh.Trimesh:
    vertices, faces = body.triangles()
    return trimesh.Trimesh(vertices, faces, process=True)


def check_band(body: dqcad.Body, area: float, span: float) -> trimesh.Trimesh:
    """A closed band: manifold, watertight torus, volume area x 2 pi R, no seam jump."""
    mesh = judged(body)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume
    assert body.mesh().genus() == 1 and mesh.euler_number == 0
    assert len(mesh.split(only_watertight=False)) == 1
    # a mesh within the chordal tolerance of the exact band has a volume within area x tol
    assert abs(body.volume - area * 2 * math.pi * R) <= mesh.area * CHORDAL
    assert body.volume == pytest.approx(area * 2 * math.pi * R, rel=0.003)
    # a seam joined with the wrong shift would run triangles across the section
    edges = np.linalg.norm(
        mesh.vertices[mesh.edges[:, 0]] - mesh.vertices[mesh.edges[:, 1]], axis=1
    )
    assert edges.max() < 0.75 * span
    return mesh


@pytest.mark.parametrize("closed", [True, None])
def test_half_twisted_rect_band_joins_its_seam(closed):
    w, h = 10.0, 2.0
    body = dqcad.sweep(dqcad.rect(w, h), loop_frames(180.0), closed=closed)
    assert body.grid.closed_path
    assert math.degrees(body.grid.seam_turn) == pytest.approx(180.0)
    assert body.info()["seam_turn"] == pytest.approx(180.0)
    check_band(body, w * h, math.hypot(w, h))


def test_three_half_twists_and_a_triangle_third_twist_join_too():
    w, h = 10.0, 2.0
    check_band(
        dqcad.sweep(dqcad.rect(w, h), loop_frames(540.0, 240), closed=True),
        w * h,
        math.hypot(w, h),
    )
    triangle = dqcad.regular_polygon(3, 5.0)
    body = dqcad.sweep(triangle, loop_frames(120.0), closed=True)
    assert math.degrees(body.grid.seam_turn) == pytest.approx(120.0)
    check_band(body, triangle.area, 5.0 * math.sqrt(3.0))


def test_holes_that_trade_places_at_the_seam():
    outer = [[-6.0, -2.0], [6.0, -2.0], [6.0, 2.0], [-6.0, 2.0]]
    holes = [
        [[x - 1.0, -1.0], [x - 1.0, 1.0], [x + 1.0, 1.0], [x + 1.0, -1.0]] for x in (-3.0, 3.0)
    ]
    body = dqcad.sweep([outer, *holes], loop_frames(180.0), closed=True)
    mesh = judged(body)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume
    # the two holes become one tunnel running twice round the loop: two boundary surfaces
    # (the band's outside and that tunnel), not three
    assert len(mesh.split(only_watertight=False)) == 2
    assert body.volume == pytest.approx((48.0 - 8.0) * 2 * math.pi * R, rel=0.003)
    assert abs(body.volume - 40.0 * 2 * math.pi * R) <= mesh.area * CHORDAL


def test_a_turn_that_does_not_map_the_section_is_refused_with_the_angles_needed():
    with pytest.raises(GeometryError, match=r"turned 90 degrees.*0, 180 degrees"):
        dqcad.sweep(dqcad.rect(10.0, 2.0), loop_frames(90.0), closed=True)
    with pytest.raises(GeometryError, match=r"turned 180 degrees.*0, 120, 240 degrees"):
        dqcad.sweep(dqcad.regular_polygon(3, 5.0), loop_frames(180.0), closed=True)


def test_an_open_curve_ending_on_its_start_turned_is_closed_with_the_seam():
    # an open FrameCurve whose end frame is its start frame turned half a turn
    control = loop_frames(180.0, 16)
    curve = dqcad.FrameCurve(dqcad.DualQuaternion.from_matrix(control), kind="bspline")
    body = dqcad.sweep(dqcad.rect(10.0, 2.0), curve, closed=True)
    assert body.grid.seam is not None
    mesh = judged(body)
    assert mesh.is_watertight and mesh.is_winding_consistent and body.mesh().genus() == 1


def test_a_mobius_band_has_a_step_and_an_stl(tmp_path):
    pytest.importorskip("build123d")
    from dqcad.kernels import brep_occ

    body = dqcad.sweep(dqcad.rect(10.0, 2.0), loop_frames(180.0, 48), closed=True)
    path = tmp_path / "band.step"
    body.export(path)
    shape = brep_occ.read_step_file(path)
    assert len(brep_occ.subshapes(shape, "solid")) == 1
    # The section turns about its own centre, which stays on the circle of radius R, so by
    # Pappus the band holds area * 2 pi R. The B-rep runs smoothly through the 48 frames on
    # that circle: it may stray by the B-rep tolerance over the band's surface. The mesh joins
    # the frames by straight chords, so it is a little smaller (a 48-gon's perimeter and the
    # twisted ruling between frames).
    exact = 10.0 * 2.0 * 2.0 * math.pi * R
    slack = body.area * dqcad.get_brep_tolerance()
    assert brep_occ.volume_of(shape) == pytest.approx(exact, abs=slack)
    assert 0.99 * exact < body.volume < exact
    stl = tmp_path / "band.stl"
    body.export(stl)
    assert trimesh.load(stl, force="mesh").is_watertight
