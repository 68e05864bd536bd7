"""CSG, moved copies, patterns and interop leaves against closed forms."""

from __future__ import annotations

import math

import manifold3d
import numpy as np
import pytest

import dqcad
from dqcad.bodies.nodes import Difference, Intersection, MeshLeaf, Moved, ShapeLeaf, Union
from dqcad.errors import GeometryError, InputError


def T(x, y, z):
    return dqcad.DualQuaternion.from_translation((x, y, z))


def test_box_minus_cylinder(valid_solid, ngon_area):
    r = 3.0
    hole = dqcad.cylinder(r, 20, center=True).moved(T(5, 5, 0))
    body = dqcad.box(10) - hole
    valid_solid(body)
    assert isinstance(body, Difference)
    assert body.volume == pytest.approx(1000 - ngon_area(hole.child.segments, r) * 10, rel=1e-9)
    assert abs(body.volume - (1000 - math.pi * r * r * 10)) <= 2 * math.pi * r * 0.02 * 10


def test_union_and_intersection_of_overlapping_boxes(valid_solid):
    a = dqcad.box(2)
    b = dqcad.box(2).moved(T(1, 1, 1))
    u = a + b
    i = a & b
    valid_solid(u)
    valid_solid(i)
    assert u.volume == pytest.approx(8 + 8 - 1, rel=1e-12)
    assert i.volume == pytest.approx(1, rel=1e-12)
    assert isinstance(u, Union) and isinstance(i, Intersection)
    # n-ary nodes stay flat
    assert len((a + b + a.moved(T(5, 0, 0))).children) == 3
    assert sum([a, b]).volume == pytest.approx(u.volume)


def test_empty_results_raise():
    a = dqcad.box(1)
    far = dqcad.box(1).moved(T(10, 0, 0))
    with pytest.raises(GeometryError, match="empty"):
        _ = (a & far).volume
    with pytest.raises(GeometryError, match="positive volume"):
        (a - dqcad.box(3, center=True)).mesh()


@pytest.mark.parametrize("other", [1, "box", None, np.eye(4)])
def test_operators_refuse_non_bodies(other):
    a = dqcad.box(1)
    for op in ("__add__", "__sub__", "__and__"):
        with pytest.raises(InputError, match="Body on both sides"):
            getattr(a, op)(other)


def test_moved_by_frames_and_matrices(valid_solid):
    b = dqcad.box((1, 2, 3))
    moved = b.moved(dqcad.DualQuaternion.from_axis_angle((0, 0, 1), 90, degrees=True)).moved(
        T(10, 0, 0)
    )
    valid_solid(moved)
    assert isinstance(moved, Moved) and moved.child is b  # composed, not nested
    lo, hi = moved.bounding_box
    np.testing.assert_allclose(lo, (8, 0, 0), atol=1e-9)
    np.testing.assert_allclose(hi, (10, 1, 3), atol=1e-9)
    m = np.eye(4)
    m[:3, 3] = (0, 0, 5)
    lo, _ = b.moved(m).bounding_box
    np.testing.assert_allclose(lo, (0, 0, 5), atol=1e-12)
    assert b.moved(np.asarray(T(1, 0, 0))).bounding_box[0][0] == pytest.approx(1)
    assert moved.volume == pytest.approx(6.0, rel=1e-12)


@pytest.mark.parametrize(
    "frame",
    [np.diag([2.0, 1, 1, 1]), np.eye(3), np.full((4, 4), np.nan), "x", np.zeros(8)],
)
def test_moved_rejects_bad_frames(frame):
    with pytest.raises(InputError, match="expected"):
        dqcad.box(1).moved(frame)


def test_pattern_count_and_volume(valid_solid):
    cube = dqcad.box(1, center=True)
    positions = np.array([[3.0 * i, 0, 0] for i in range(5)])
    frames = dqcad.DualQuaternion.from_translation(positions)
    row = dqcad.pattern(cube, frames)
    valid_solid(row)
    assert len(row.children) == 5
    assert row.volume == pytest.approx(5.0, rel=1e-12)
    assert row.bounding_box[1][0] == pytest.approx(12.5)
    matrices = frames.as_matrix()
    assert dqcad.pattern(cube, matrices).volume == pytest.approx(5.0, rel=1e-12)
    single = dqcad.pattern(cube, matrices[0])
    assert single.volume == pytest.approx(1.0)


def test_pattern_bad_input():
    with pytest.raises(InputError, match="Body"):
        dqcad.pattern("cube", np.eye(4)[None])
    with pytest.raises(InputError, match="frames"):
        dqcad.pattern(dqcad.box(1), np.zeros((0, 4, 4)))
    with pytest.raises(InputError, match="rigid"):
        dqcad.pattern(dqcad.box(1), np.tile(np.diag([1.0, 3, 1, 1]), (2, 1, 1)))


def test_pattern_takes_a_list_of_frames(valid_solid):
    # The README's idiom: a list of dqcad.frame(...) (a list mixing in a (4, 4) matrix too).
    cube = dqcad.box(1, center=True)
    frames = [dqcad.frame((3.0 * i, 0, 0)) for i in range(4)]
    row = dqcad.pattern(cube, frames + [np.array(dqcad.frame((12, 0, 0)).as_matrix())])
    valid_solid(row)
    assert row.volume == pytest.approx(5.0, rel=1e-12)
    assert row.bounding_box[1][0] == pytest.approx(12.5)
    with pytest.raises(InputError, match="pattern frame 1"):
        dqcad.pattern(cube, [dqcad.frame((0, 0, 0)), "up"])
    with pytest.raises(InputError, match="frames"):
        dqcad.pattern(cube, [])


def test_pattern_count_without_a_curve_is_an_error():
    # count= with one frame must not silently give one copy (it is not a repeat count).
    with pytest.raises(InputError, match="count= applies to patterns along a FrameCurve"):
        dqcad.pattern(dqcad.box(1), dqcad.rotate_z(30), count=12)


def test_from_mesh_and_from_manifold(valid_solid):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    tet = dqcad.Body.from_mesh(v, f)
    assert isinstance(tet, MeshLeaf)
    valid_solid(tet)
    assert tet.volume == pytest.approx(1 / 6, rel=1e-12)
    ball = dqcad.Body.from_manifold(manifold3d.Manifold.sphere(2.0, 32))
    valid_solid(ball)
    valid_solid(ball - tet)
    assert (ball - tet).volume == pytest.approx(ball.volume - 1 / 6, rel=1e-9)


def test_from_mesh_rejects_bad_meshes():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    with pytest.raises(GeometryError, match="2-manifold"):
        dqcad.Body.from_mesh(np.vstack([v, [[5, 5, 5]]]), np.vstack([f[:3], [[1, 2, 4]]]))
    inside_out = (
        r"positive volume for Body.from_mesh, got an empty or inside-out mesh \(volume -0.16666"
    )
    with pytest.raises(GeometryError, match=inside_out):
        dqcad.Body.from_mesh(v, f[:, ::-1])
    with pytest.raises(InputError, match="indices"):
        dqcad.Body.from_mesh(v, f + 10)
    with pytest.raises(InputError, match="finite"):
        dqcad.Body.from_mesh(np.where(v == 1, np.nan, v), f)
    with pytest.raises(InputError, match="vertices"):
        dqcad.Body.from_mesh(v[:, :2], f)
    with pytest.raises(InputError, match="faces"):
        dqcad.Body.from_mesh(v, f.astype(float))
    with pytest.raises(InputError, match="Manifold"):
        dqcad.Body.from_manifold(v)
    with pytest.raises(InputError, match="shape"):
        dqcad.Body.from_build123d(None)


def test_mesh_is_cached_and_triangles_are_copies():
    b = dqcad.box(1) + dqcad.sphere(0.7)
    assert b.mesh() is b.mesh()
    v1, f1 = b.triangles()
    v1[:] = 0
    v2, _ = b.triangles()
    assert np.abs(v2).max() > 0
    info = b.info()
    assert info["type"] == "Union" and info["triangles"] == b.triangle_count
    assert info["volume"] == pytest.approx(b.volume)


def test_pattern_rejects_non_numeric_frames():
    with pytest.raises(InputError, match="matrices"):
        dqcad.pattern(dqcad.box(1), "abc")


def test_build123d_shape_enters_the_mesh_tree(valid_solid):
    import build123d

    leaf = dqcad.Body.from_build123d(build123d.Box(4, 2, 3))
    assert isinstance(leaf, ShapeLeaf)
    valid_solid(leaf)
    assert leaf.volume == pytest.approx(24.0, rel=1e-9)
    holed = leaf - dqcad.box(1, center=True)
    valid_solid(holed)
    assert holed.volume == pytest.approx(23.0, rel=1e-9)


def test_from_mesh_welds_a_triangle_soup(valid_solid, tmp_path):
    # An STL stores every corner again: read one back with numpy alone and rebuild the body.
    cube = dqcad.box(3)
    out = tmp_path / "cube.stl"
    cube.export(out)
    record = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])
    data = np.frombuffer(out.read_bytes()[84:], dtype=record)
    soup_v = data["vertices"].reshape(-1, 3).astype(float)
    soup_f = np.arange(len(soup_v)).reshape(-1, 3)
    welded = dqcad.Body.from_mesh(soup_v, soup_f)
    valid_solid(welded)
    assert welded.volume == pytest.approx(27.0, rel=1e-6)
