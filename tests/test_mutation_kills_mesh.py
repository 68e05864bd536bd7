"""The mesh predicate ``dqcad.measures`` on hand-built meshes whose every measure is known.

Written for the mutation run of ``measures.py`` (docs/testing.md): boxes of 8 vertices and 12
triangles, written out here, judged against their closed-form volume, area and bounds and
against edge counts worked out by hand.
"""

from __future__ import annotations

import numpy as np
import pytest

from dqcad.errors import GeometryError
from dqcad.measures import check_exportable, edge_defects, measure_mesh, weld_float32

#: Outward (counter-clockwise seen from outside) triangles of the unit cube's corners
#: ``(i, j, k) -> 4 i + 2 j + k``.
CUBE_FACES = np.array(
    [
        [0, 1, 3], [0, 3, 2],  # x = 0
        [4, 6, 7], [4, 7, 5],  # x = 1
        [0, 4, 5], [0, 5, 1],  # y = 0
        [2, 3, 7], [2, 7, 6],  # y = 1
        [0, 2, 6], [0, 6, 4],  # z = 0
        [1, 5, 7], [1, 7, 3],  # z = 1
    ]
)  # fmt: skip


def cuboid(size=(4.0, 3.0, 2.0), corner=(1.0, -2.0, 5.0)):
    unit = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=float)
    return unit * size + corner, CUBE_FACES.copy()


def joined(*meshes):
    vertices, faces, offset = [], [], 0
    for v, f in meshes:
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    return np.concatenate(vertices), np.concatenate(faces)


def test_a_cuboid_measures_its_closed_forms():
    v, f = cuboid()
    m = measure_mesh(v, f)
    assert m == {
        "triangles": 12,
        "vertices": 8,
        "nonfinite_vertices": 0,
        "volume": pytest.approx(24.0, rel=1e-15),
        "area": pytest.approx(2 * (12 + 8 + 6), rel=1e-15),
        "bounding_box": {"min": [1.0, -2.0, 5.0], "max": [5.0, 1.0, 7.0]},
        "boundary_edges": 0,
        "non_manifold_edges": 0,
        "misoriented_edges": 0,
        "degenerate_triangles": 0,
        "shells": 1,
        "watertight": True,
        "consistent_winding": True,
        "overlapping_shells": 0,
        "valid": True,
    }


def test_unused_vertices_do_not_count_in_the_bounds():
    v, f = cuboid()
    far = np.concatenate([v, [[1e6, np.nan, -1e6]]])
    m = measure_mesh(far, f)
    assert m["bounding_box"] == {"min": [1.0, -2.0, 5.0], "max": [5.0, 1.0, 7.0]}
    assert m["nonfinite_vertices"] == 0 and m["shells"] == 1 and m["valid"]


def test_an_open_cuboid_has_three_boundary_edges():
    v, f = cuboid()
    m = measure_mesh(v, f[1:])
    assert (m["boundary_edges"], m["non_manifold_edges"], m["misoriented_edges"]) == (3, 0, 0)
    assert not m["watertight"] and not m["consistent_winding"] and not m["valid"]


def test_one_flipped_triangle_misorients_its_three_edges():
    v, f = cuboid()
    f[4] = f[4][::-1]
    m = measure_mesh(v, f)
    assert m["watertight"] and m["misoriented_edges"] == 3 and not m["valid"]


def test_three_triangles_on_one_edge_are_non_manifold():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, -1, 0]], dtype=float)
    counts = edge_defects(np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]]), len(v))
    assert counts == {
        "boundary_edges": 6,
        "non_manifold_edges": 1,
        "misoriented_edges": 0,
        "degenerate_triangles": 0,
    }
    assert edge_defects(np.array([[0, 0, 1], [2, 3, 3], [4, 1, 4]]), 5)["degenerate_triangles"] == 3


def test_inside_out_and_degenerate_meshes_are_refused_with_their_reason():
    v, f = cuboid()
    m = measure_mesh(v, f[:, ::-1])
    assert m["volume"] == pytest.approx(-24.0) and m["consistent_winding"] and not m["valid"]
    with pytest.raises(GeometryError) as e:
        check_exportable(v, f[:, ::-1], False, "x.obj")
    assert str(e.value) == (
        "cannot write x.obj: the mesh is not a valid closed solid (volume -24 mm^3 (inside out "
        "or empty)); as written, 'dqcad info' would reject it"
    )
    with pytest.raises(GeometryError) as e:
        check_exportable(v, f[1:], True, "x.stl")
    assert "(3 open (boundary) edges)" in str(e.value)
    nan = v.copy()
    nan[7] = np.nan
    m = measure_mesh(nan, f)
    assert m["nonfinite_vertices"] == 1 and not m["valid"]
    with pytest.raises(GeometryError) as e:
        check_exportable(nan, f, False, "x.obj")
    assert "1 vertices with NaN or infinite coordinates" in str(e.value)
    empty = measure_mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=int))
    assert empty == {
        "triangles": 0, "vertices": 0, "volume": 0.0, "area": 0.0, "bounding_box": None,
        "boundary_edges": 0, "non_manifold_edges": 0, "misoriented_edges": 0,
        "degenerate_triangles": 0, "shells": 0, "watertight": False, "consistent_winding": False,
        "nonfinite_vertices": 0, "overlapping_shells": 0, "valid": False,
    }  # fmt: skip


def test_shells_apart_nested_as_a_cavity_crossing_and_wrongly_nested():
    outer = cuboid((10.0, 10.0, 10.0), (0.0, 0.0, 0.0))
    apart = cuboid((2.0, 2.0, 2.0), (20.0, 0.0, 0.0))
    inner_v, inner_f = cuboid((2.0, 2.0, 2.0), (4.0, 4.0, 4.0))
    crossing = cuboid((4.0, 4.0, 4.0), (8.0, 8.0, 8.0))
    m = measure_mesh(*joined(outer, apart))
    assert (m["shells"], m["overlapping_shells"], m["valid"]) == (2, 0, True)
    assert m["volume"] == pytest.approx(1008.0)
    cavity = measure_mesh(*joined(outer, (inner_v, inner_f[:, ::-1])))
    assert (cavity["shells"], cavity["overlapping_shells"], cavity["valid"]) == (2, 0, True)
    assert cavity["volume"] == pytest.approx(992.0)
    both_out = measure_mesh(*joined(outer, (inner_v, inner_f)))
    assert (both_out["overlapping_shells"], both_out["valid"]) == (1, False)
    crossed = measure_mesh(*joined(outer, crossing))
    assert (crossed["overlapping_shells"], crossed["valid"]) == (1, False)
    with pytest.raises(GeometryError) as e:
        check_exportable(*joined(outer, crossing), False, "x.obj")
    assert "(1 overlapping or wrongly nested shells)" in str(e.value)


def test_float32_welding_merges_what_readers_merge():
    points = np.array([[0.0, -0.0, 1.0], [0.0, 0.0, 1.0], [1.0 + 1e-9, 0, 0], [1.0, 0, 0]])
    vertices, faces = weld_float32(points[[0, 1, 2, 3, 0, 2]])
    assert vertices.dtype == np.float64 and faces.dtype == np.int64
    assert vertices.tolist() == [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]
    assert faces.tolist() == [[0, 0, 1], [1, 0, 1]]


def test_a_part_far_from_the_origin_is_refused_with_the_reach_and_the_fix():
    v, f = cuboid((1e-3, 1e-3, 1e-3), (2e5, 0.0, 0.0))
    with pytest.raises(GeometryError) as e:
        check_exportable(v, f, True, "far.stl")
    assert str(e.value).startswith(
        "cannot write far.stl: coordinates reach 200000 mm from the origin, where float32 (the "
        "format's precision) resolves only 0.0156 mm, so 4 of 8 vertices would merge and the "
        "stored mesh is not a closed solid ("
    )
    assert str(e.value).endswith(
        "move the part nearer the origin (body.moved(dqcad.translate(-x, -y, -z))) or write STEP"
    )
    # the same part as text (no float32) is fine, and so is a thin one at the origin in float64
    assert check_exportable(v, f, False, "far.obj")["valid"]
    # a sliver 1e-8 thick 4 mm from the middle of the part: merged wherever the part sits
    thin = joined(cuboid((10.0, 10.0, 10.0), (0.0, 0.0, 0.0)), cuboid((1e-8, 1, 1), (9, 20, 0)))
    with pytest.raises(GeometryError) as e:
        check_exportable(*thin, True, "thin.stl")
    assert str(e.value).startswith(
        "cannot write thin.stl: the part has features thinner than float32 (the format's "
        "precision) resolves, so 4 of 16 vertices would merge, wherever the part sits, and the "
        "stored mesh is not a closed solid ("
    )


def test_each_defect_is_named_in_the_refusal():
    # two cuboids sharing one edge: that edge carries four triangles
    a = cuboid((1.0, 1.0, 1.0), (0.0, 0.0, 0.0))
    b = cuboid((1.0, 1.0, 1.0), (1.0, 1.0, 0.0))
    v, f = joined(a, b)
    welded, index = np.unique(v, axis=0, return_inverse=True)
    m = measure_mesh(welded, index.reshape(-1)[f])
    assert (m["non_manifold_edges"], m["boundary_edges"], m["shells"]) == (1, 0, 1)
    with pytest.raises(GeometryError) as e:
        check_exportable(*joined(a, b), False, "x.obj")
    assert "(1 non-manifold edges (shared by more than two triangles))" in str(e.value)
    v, f = cuboid()
    f[0] = [0, 0, 3]
    with pytest.raises(GeometryError) as e:
        check_exportable(v, f, False, "x.obj")
    assert "1 degenerate triangles" in str(e.value)
    f = cuboid()[1]
    f[4] = f[4][::-1]
    with pytest.raises(GeometryError) as e:
        check_exportable(v, f, False, "x.obj")
    assert "(3 edges with inconsistent winding)" in str(e.value)
    with pytest.raises(GeometryError) as e:
        check_exportable(v, np.zeros((0, 3), dtype=int), False, "x.obj")
    assert "(no triangles)" in str(e.value)


def test_thicken_without_a_thickness_says_where_one_comes_from():
    import dqcad
    from dqcad.errors import InputError

    net = dqcad.FrameNet(
        [
            [dqcad.translate(0, 0, 0), dqcad.translate(0, 10, 0)],
            [dqcad.translate(20, 0, 0), dqcad.translate(20, 10, 0)],
        ]
    )
    with pytest.raises(InputError) as e:
        dqcad.thicken(net, None)
    assert str(e.value) == (
        "expected a thickness in mm, or a FrameNet with a 'thickness' attribute, got "
        "thickness=None and no such attribute"
    )
    # the plate itself: 20 x 10 x 2, exact (a flat bilinear net)
    assert dqcad.thicken(net, 2.0).volume == pytest.approx(400.0, rel=1e-12)


def tube_frames(radius=10.0, height=12.0, ku=3, kv=48, at=(0.0, 0.0, 0.0)):
    """(ku, kv, 4, 4) frames on a cylinder about the vertical through ``at``, Z outward."""
    phi = np.linspace(0, 2 * np.pi, kv, endpoint=False)
    c, s = np.cos(phi), np.sin(phi)
    m = np.zeros((ku, kv, 4, 4))
    m[..., :3, 0] = np.stack([-s, c, 0 * c], axis=-1)
    m[..., :3, 1] = (0.0, 0.0, 1.0)
    m[..., :3, 2] = np.stack([c, s, 0 * c], axis=-1)
    m[..., 0, 3] = radius * c + at[0]
    m[..., 1, 3] = radius * s + at[1]
    m[..., 2, 3] = np.linspace(0, height, ku)[:, None] + at[2]
    m[..., 3, 3] = 1.0
    return m


@pytest.mark.parametrize("at", [(0.0, 0.0, 0.0), (-100.0, 0.0, 0.0), (0.0, 40.0, -60.0)])
def test_a_vase_floor_closes_the_bottom_wherever_the_vase_stands(at):
    # the n-gon wall (r +- t/2) times h plus the floor, the inner n-gon times t, as at the
    # origin: the floor's side is found from the rows above it, not from the coordinates
    import dqcad

    r, h, t, kv = 10.0, 12.0, 1.0, 48

    def ngon(radius):
        return 0.5 * kv * radius * radius * np.sin(2 * np.pi / kv)

    vase = dqcad.thicken(tube_frames(r, h, kv=kv, at=at), t, closed=(False, True), bottom=True)
    want = (ngon(r + t / 2) - ngon(r - t / 2)) * h + ngon(r - t / 2) * t
    assert vase.volume == pytest.approx(want, rel=1e-9)
    lo, hi = vase.bounding_box
    assert lo[2] == pytest.approx(at[2], abs=1e-9) and hi[2] == pytest.approx(at[2] + h, abs=1e-9)


def test_thicken_samples_a_curved_net_to_the_tolerance_it_is_given():
    # a quarter cylinder of radius 20 as a ScLERP net: coarser tolerance, fewer triangles
    import dqcad

    rows = [
        [
            dqcad.rotate_z(30.0 * j) * dqcad.translate(20, 0, z) * dqcad.rotate_y(90)
            for j in range(4)
        ]
        for z in (0.0, 10.0)
    ]
    net = dqcad.FrameNet(rows, kind="bspline", degree=(1, 3))
    counts = [
        dqcad.thicken(net, 1.0, tolerance=tol).triangle_count for tol in (0.05, 0.005, 0.0005)
    ]
    assert counts[0] < counts[1] < counts[2]


def test_a_failed_manifold_status_names_where_it_came_from():
    import manifold3d

    from dqcad.errors import KernelError
    from dqcad.kernels.mesh import check_manifold

    v, f = cuboid()
    broken = manifold3d.Manifold(
        manifold3d.Mesh(
            vert_properties=np.ascontiguousarray(v, dtype=np.float32),
            tri_verts=np.ascontiguousarray(f[1:], dtype=np.uint32),  # open: not a manifold
        )
    )
    with pytest.raises(KernelError) as e:
        check_manifold(broken, "my_part.py")
    assert str(e.value) == f"manifold3d failed in my_part.py: status {broken.status().name}"
    assert broken.status().name == "NotManifold"
