"""What the viewer computes of a Body: fold margin and twist rate against closed forms."""

from __future__ import annotations

import base64
import math

import numpy as np
import pytest

import dqcad
from dqcad.viewer.scene import (
    combined_mesh,
    fold_margin,
    net_twist_rate,
    offset_fold_margin,
    scene_data,
    section_twist_rate,
    shading_mesh,
    write_glb,
)


def _values(field: dict) -> np.ndarray:
    return np.frombuffer(base64.b64decode(field["values"]), dtype="<f4")


def ring_frames(radius: float, count: int) -> np.ndarray:
    """Frames around a circle of ``radius`` in XY: Z along the tangent, X pointing outwards."""
    theta = np.linspace(0.0, 2 * np.pi, count, endpoint=False)
    m = np.zeros((count, 4, 4))
    c, s = np.cos(theta), np.sin(theta)
    m[:, :3, 0] = np.stack([c, s, 0 * c], axis=1)  # x: outwards
    m[:, :3, 2] = np.stack([-s, c, 0 * c], axis=1)  # z: the tangent
    m[:, :3, 1] = np.cross(m[:, :3, 2], m[:, :3, 0])
    m[:, :3, 3] = radius * m[:, :3, 0]
    m[:, 3, 3] = 1.0
    return m


def test_fold_margin_of_a_torus_is_the_distance_to_the_bend_axis():
    # a circle of radius r swept around a circle of radius R: the section would fold where it
    # reaches the axis, so a point at local x (outwards) has the margin R + x; the least is R - r
    R, r = 30.0, 8.0
    frames = dqcad.DualQuaternion.from_matrix(ring_frames(R, 180))
    body = dqcad.sweep(dqcad.circle(r, segments=48), frames, closed=True)
    grid = body.grid
    margins = fold_margin(list(grid.loops), grid.matrices, True)
    local_x = grid.local[0][..., 0]
    assert margins[0] == pytest.approx(R + local_x, rel=2e-3)
    assert margins[0].min() == pytest.approx(R - r, rel=2e-3)


def test_fold_margin_is_infinite_on_a_straight_path_and_negative_when_folded():
    m = np.repeat(np.eye(4)[None], 5, axis=0)
    m[:, 2, 3] = np.arange(5.0)
    ring = np.stack([m[:, :3, 3] + [x, y, 0] for x, y in [(1, 0), (0, 1), (-1, 0)]], axis=1)
    assert np.isinf(fold_margin([ring], m, False)[0]).all()
    # a bend of radius 5 mm about the Y axis with a section reaching 8 mm inwards has folded
    bend = ring_frames(5.0, 90)[:10]
    points = np.stack([bend[:, :3, 3] + x * bend[:, :3, 0] for x in (-8.0, 0.0, 3.0)], axis=1)
    margin = fold_margin([points], bend, False)[0]
    assert margin[:, 0] == pytest.approx(-3.0, rel=1e-2)
    assert margin[:, 2] == pytest.approx(8.0, rel=1e-2)


def test_twist_rate_of_a_uniformly_twisted_bar():
    # twisted_handle's closed form: 180 degrees over 90 mm is 2 deg/mm everywhere
    z = np.linspace(0.0, 90.0, 4)
    roll = np.linspace(0.0, 180.0, 4)
    path = dqcad.FrameCurve(
        [dqcad.frame((0, 0, zi), rotate=(0, 0, ri)) for zi, ri in zip(z, roll, strict=True)]
    )
    body = dqcad.sweep(dqcad.rect(20, 8), path)
    assert section_twist_rate(body.grid.matrices, False) == pytest.approx(2.0, rel=1e-6)
    vertices, faces = combined_mesh({"bar": body})
    scene = scene_data({"bar": body}, vertices, faces)
    twist = _values(scene["fields"]["twist"])
    assert np.isfinite(twist).all() and twist == pytest.approx(2.0, rel=1e-5)
    # the t-scrubber's rate comes from the curve's velocity: the same closed form
    (curve,) = scene["curves"]
    assert _values({"values": curve["twist"]}) == pytest.approx(2.0, rel=1e-4)
    positions = _values({"values": curve["matrices"]}).reshape(-1, 16)[:, 12:15]
    assert positions[:, 2] == pytest.approx(np.linspace(0, 90, len(positions)), abs=1e-3)
    # a left-handed twist is negative
    flipped = dqcad.FrameCurve(
        [dqcad.frame((0, 0, zi), rotate=(0, 0, -ri)) for zi, ri in zip(z, roll, strict=True)]
    )
    bar = dqcad.sweep(dqcad.rect(20, 8), flipped)
    assert section_twist_rate(bar.grid.matrices, False) == pytest.approx(-2.0, rel=1e-6)


def test_a_rotation_minimising_frame_has_no_twist():
    m = ring_frames(40.0, 120)  # turning about the ring's axis only: no turn about Z
    assert section_twist_rate(m, True) == pytest.approx(0.0, abs=1e-9)


def test_fields_follow_placement_and_leave_other_solids_grey():
    frames = dqcad.DualQuaternion.from_matrix(ring_frames(30.0, 120))
    torus = dqcad.sweep(dqcad.circle(5.0, segments=32), frames, closed=True)
    moved = torus.moved(dqcad.frame((100, 0, 0), rotate=(30, 0, 0)))
    block = dqcad.box((10, 10, 10)).moved(dqcad.frame((200, 0, 0)))
    body = moved + block
    vertices, faces = combined_mesh({"b": body})
    scene = scene_data({"b": body}, vertices, faces)
    fold = _values(scene["fields"]["fold"])
    on_torus = vertices[:, 0] < 150
    assert np.isfinite(fold[on_torus]).all() and np.isnan(fold[~on_torus]).all()
    # the margin is rigid-motion invariant: least 30 - 5 mm, on the inside of the ring
    assert scene["fields"]["fold"]["min"] == pytest.approx(25.0, rel=2e-3)
    lo, hi = scene["fields"]["fold"]["range"]
    assert lo == 0 and hi >= 5.0
    (frame_set,) = scene["frameSets"]
    assert frame_set["sampleCount"] == len(torus.grid.matrices)


def test_frames_and_glb_of_a_net():
    net = dqcad.FrameNet(
        [[dqcad.frame((i * 10.0, j * 10.0, 0.0)) for j in range(4)] for i in range(3)],
        kind="bspline",
    )
    body = dqcad.thicken(net, 1.0)
    vertices, faces = combined_mesh({"sheet": body})
    scene = scene_data({"sheet": body}, vertices, faces)
    (frame_set,) = scene["frameSets"]
    assert frame_set["controlCount"] == 12 and frame_set["shape"] == [3, 4]
    control = _values({"values": frame_set["control"]}).reshape(-1, 4, 4)
    assert control[5, 3, :3] == pytest.approx([10.0, 10.0, 0.0])  # column-major: origin last
    assert math.isfinite(scene["bounds"][1][0])


def test_shading_mesh_keeps_edges_sharp_and_surfaces_smooth():
    import io

    import trimesh

    cube = dqcad.box((10, 10, 10))
    vertices, faces = cube.triangles()
    positions, normals, shaded, source = shading_mesh(vertices, faces)
    assert np.allclose(positions[shaded], vertices[faces])  # the same triangles
    assert np.allclose(positions, vertices[source])
    # every cube corner is sharp: each normal is one of the six face normals
    assert np.allclose(np.abs(normals).max(axis=1), 1.0)
    # a finely tessellated cylinder: its side is smooth (normals radial at every vertex, not
    # one per facet) and its caps flat, split along the rims
    tube = dqcad.cylinder(5.0, 10.0, segments=64)
    v, f = tube.triangles()
    p, nrm, shaded_tube, src = shading_mesh(v, f)
    assert np.allclose(p[shaded_tube], v[f])
    side = np.abs(nrm[:, 2]) < 0.5
    radial = p[side][:, :2] / np.linalg.norm(p[side][:, :2], axis=1, keepdims=True)
    cos = np.einsum("ki,ki->k", nrm[side][:, :2], radial) / np.linalg.norm(nrm[side][:, :2], axis=1)
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 2.0
    assert np.allclose(np.abs(nrm[~side][:, 2]), 1.0)
    assert len(p) == len(v) + 128  # each rim vertex once for the side, once for its cap
    # the GLB re-reads with trimesh as the same solid (the node scales mm to m)
    mesh = trimesh.load(io.BytesIO(write_glb(p, shaded_tube, nrm)), file_type="glb", force="mesh")
    assert mesh.volume * 1e9 == pytest.approx(tube.volume, rel=1e-6)


def twisted_plate(rate: float, ku: int = 21, kv: int = 6) -> np.ndarray:
    """A 40 x 10 mm plate net in XY whose frames turn about their Z by ``rate`` deg per mm of x."""
    m = np.zeros((ku, kv, 4, 4))
    for i, x in enumerate(np.linspace(0.0, 40.0, ku)):
        a = math.radians(rate * x)
        for j, y in enumerate(np.linspace(0.0, 10.0, kv)):
            m[i, j] = np.eye(4)
            m[i, j, :2, :2] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]
            m[i, j, :3, 3] = (x, y, 0.0)
    return m


def tube_net(radius: float, rows: int = 8, columns: int = 48) -> np.ndarray:
    """A cylinder net of ``radius`` about Z, 30 mm tall: Z outwards, X along the circle."""
    m = np.zeros((rows, columns, 4, 4))
    for i, z in enumerate(np.linspace(0.0, 30.0, rows)):
        for j in range(columns):
            theta = 2 * math.pi * j / columns
            out = np.array([math.cos(theta), math.sin(theta), 0.0])
            along = np.array([-math.sin(theta), math.cos(theta), 0.0])
            m[i, j] = np.eye(4)
            m[i, j, :3, 0], m[i, j, :3, 1], m[i, j, :3, 2] = along, np.cross(out, along), out
            m[i, j, :3, 3] = radius * out + [0.0, 0.0, z]
    return m


def test_twist_rate_of_a_net_with_a_constant_twist():
    # frames turning 1.5 deg per mm about their normal as x (u) grows: 1.5 deg/mm on every
    # vertex of both sheets and the rim, whatever the thickness
    body = dqcad.thicken(twisted_plate(1.5), 2.0, side="both")
    assert net_twist_rate(body.grid.matrices, body.grid.closed) == pytest.approx(1.5, abs=1e-9)
    vertices, faces = combined_mesh({"plate": body})
    fields = scene_data({"plate": body}, vertices, faces)["fields"]
    assert fields["twist"]["unit"] == "deg/mm"
    assert _values(fields["twist"]) == pytest.approx(1.5, rel=1e-6)
    assert fields["twist"]["range"] == pytest.approx([-1.5, 1.5])
    # a flat plate never folds: the fold margin is the top of its scale everywhere
    fold = fields["fold"]
    assert fold["min"] is None and (_values(fold) == pytest.approx(fold["range"][1]))


@pytest.mark.parametrize(("side", "inner_distance"), [("in", 3.0), ("both", 1.5), ("out", 0.0)])
def test_fold_margin_of_a_thickened_tube_is_its_radius_less_the_wall(side, inner_distance):
    # a tube's normals converge inwards at its axis, R away: the inner sheet, d inside the
    # surface, could move R - d further before it folds; the outer sheet never folds
    R, t = 20.0, 3.0
    body = dqcad.thicken(tube_net(R), t, side=side, closed=(False, True))
    grid = body.grid
    inner = offset_fold_margin(grid.points, grid.normals, grid.closed, inner_distance, False)
    outer = offset_fold_margin(grid.points, grid.normals, grid.closed, t - inner_distance, True)
    assert inner == pytest.approx(R - inner_distance, rel=1e-9)
    assert np.isinf(outer).all()
    vertices, faces = combined_mesh({"tube": body})
    fold = scene_data({"tube": body}, vertices, faces)["fields"]["fold"]
    values = _values(fold)
    radii = np.hypot(vertices[:, 0], vertices[:, 1])
    on_inner = np.isclose(radii, R - inner_distance)
    assert fold["unit"] == "mm" and fold["min"] == pytest.approx(R - inner_distance)
    assert values[on_inner] == pytest.approx(R - inner_distance, rel=1e-6)
    assert values[~on_inner] == pytest.approx(fold["range"][1])  # inf, shown at the scale's top


def test_fold_margin_of_a_sphere_net_and_of_a_folded_wall():
    # both principal radii of a sphere are R: a wall thickened inwards by t keeps R - t, and a
    # wall thicker than R has folded (negative margin) where the fold check refuses it
    R = 10.0
    u, v = np.meshgrid(np.linspace(0.3, 2.8, 40), np.linspace(0, 2 * np.pi, 64, endpoint=False),
                       indexing="ij")  # fmt: skip
    normals = np.stack([np.sin(u) * np.cos(v), np.sin(u) * np.sin(v), np.cos(u)], axis=-1)
    points = R * normals
    margin = offset_fold_margin(points, normals, (False, True), 4.0, False)
    assert margin[1:-1] == pytest.approx(R - 4.0, rel=5e-3)  # inside: central differences
    assert (offset_fold_margin(points, normals, (False, True), 12.0, False)[1:-1] < 0).all()
    assert np.isinf(offset_fold_margin(points, normals, (False, True), 4.0, True)).all()


def test_the_vase_has_both_colour_maps_and_a_grey_bottom():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "gallery" / "vase.py"
    spec = importlib.util.spec_from_file_location("vase_for_fields", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    body = module.build()
    vertices, faces = combined_mesh({"vase": body})
    fields = scene_data({"vase": body}, vertices, faces)["fields"]
    fold, twist = _values(fields["fold"]), _values(fields["twist"])
    walls = np.isfinite(fold)
    assert walls.mean() > 0.8  # both sheets of the wall; the bottom plate is grey (NaN)
    bottom = vertices[~walls][:, 2]
    assert bottom.max() < 3 * 1.6  # the grey vertices are the plate's, one wall thick at the foot
    assert (fold[walls] > 0).all() and fields["fold"]["min"] < 40.0  # the radius, less the wall
    # its frames turn about world Z, which lies in their planes: no twist about their normal
    assert np.abs(twist[np.isfinite(twist)]).max() < 1e-6
