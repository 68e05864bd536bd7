"""The mesh kernel (``dqcad.kernels.mesh``, ``mesh_nodes``) on inputs whose answer is known.

Written for the survivors of the seeded sample of the mesh kernel (docs/testing.md): meshes
written out by hand with a known volume or a known defect, and vases whose net runs the other
way round (their floors' volumes are closed forms).
"""

from __future__ import annotations

import numpy as np
import pytest

import dqcad
from dqcad.errors import GeometryError, InputError
from dqcad.kernels.mesh import solid_of
from tests.bodies.test_sweep_twist import loop_frames
from tests.test_mutation_kills_mesh import CUBE_FACES, tube_frames

UNIT = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=float)


def cubes(*placed, inverted=()):
    """Cubes ``(corner, edge)``; those numbered in ``inverted`` wound inward."""
    vertices, faces = [], []
    for index, (corner, edge) in enumerate(placed):
        vertices.append(UNIT * edge + np.asarray(corner, float))
        f = CUBE_FACES + 8 * index
        faces.append(f[:, ::-1] if index in inverted else f)
    return np.concatenate(vertices), np.concatenate(faces)


def test_a_mesh_with_a_free_inside_out_shell_is_refused():
    # A 2 mm cube and, beside it, a unit cube wound inward: manifold3d takes both shells and
    # subtracts the second's volume (7 mm^3); no solid has that boundary.
    v, f = cubes(((0, 0, 0), 2.0), ((3, 0, 0), 1.0), inverted=(1,))
    with pytest.raises(GeometryError) as e:
        dqcad.Body.from_mesh(v, f)
    assert str(e.value) == (
        "expected a mesh whose closed shells neither cross nor nest inside out for "
        "Body.from_mesh, got 1 overlapping or wrongly nested shell(s) (a cavity must lie inside "
        "a solid and be wound the other way); wind every separate shell outward, or pass each "
        "solid as its own mesh and join them with +"
    )
    # the same unit cube inside the big one is a cavity: 8 - 1
    v, f = cubes(((0, 0, 0), 2.0), ((0.5, 0.5, 0.5), 1.0), inverted=(1,))
    assert dqcad.Body.from_mesh(v, f).volume == pytest.approx(7.0, rel=1e-12)
    # two outward cubes apart are one body of two solids
    v, f = cubes(((0, 0, 0), 2.0), ((3, 0, 0), 1.0))
    assert dqcad.Body.from_mesh(v, f).volume == pytest.approx(9.0, rel=1e-12)
    # crossing cubes are refused the same way
    v, f = cubes(((0, 0, 0), 2.0), ((1, 1, 1), 2.0))
    with pytest.raises(GeometryError, match="got 1 overlapping or wrongly nested shell"):
        dqcad.Body.from_mesh(v, f)


def test_a_mesh_of_volume_exactly_zero_is_refused_as_empty():
    # A unit cube and its inward copy 2 mm along -x: manifold3d sums their volumes to exactly
    # 0.0 (checked here, so the case stays the one meant); zero is not a positive volume.
    import manifold3d

    v, f = cubes(((0, 0, 0), 1.0), ((-2, 0, 0), 1.0), inverted=(1,))
    raw = manifold3d.Manifold(
        manifold3d.Mesh64(vert_properties=v.copy(), tri_verts=f.astype(np.uint32))
    )
    assert raw.status() == manifold3d.Error.NoError and raw.volume() == 0.0
    with pytest.raises(GeometryError) as e:
        dqcad.Body.from_mesh(v, f)
    assert str(e.value) == (
        "expected a solid with positive volume for Body.from_mesh, got an empty or inside-out "
        "mesh (volume 0 mm^3)"
    )


def test_solid_of_names_what_it_got_instead_of_a_body():
    with pytest.raises(InputError) as e:
        solid_of("box")
    assert str(e.value) == "expected a dqcad Body node, got str"


def _tube(radius, height, kv, reverse_columns, reverse_rows):
    """(3, kv, 4, 4) frames on a cylinder, Z outward, in the order asked for."""
    m = tube_frames(radius, height, kv=kv)
    if reverse_columns:
        m = m[:, ::-1]
    if reverse_rows:
        m = m[::-1]
    return np.ascontiguousarray(m)


@pytest.mark.parametrize("reverse_columns", [False, True])
@pytest.mark.parametrize("reverse_rows", [False, True])
def test_a_vase_floor_is_the_same_whichever_way_its_net_runs(reverse_columns, reverse_rows):
    # The wall, the n-gon annulus (r +- t/2) times h, plus the floor, the inner n-gon times t;
    # the floor closes the net's first row, at z = 0 or (rows reversed) at z = h, inside.
    r, h, t, kv = 10.0, 12.0, 1.0, 48

    def ngon(radius):
        return 0.5 * kv * radius * radius * np.sin(2 * np.pi / kv)

    frames = _tube(r, h, kv, reverse_columns, reverse_rows)
    vase = dqcad.thicken(frames, t, closed=(False, True), bottom=True)
    want = (ngon(r + t / 2) - ngon(r - t / 2)) * h + ngon(r - t / 2) * t
    assert vase.volume == pytest.approx(want, rel=1e-9)
    # the floor sits at the first row, inside the wall: a probe box there is inside the vase
    z = h - t / 2 if reverse_rows else t / 2
    probe = dqcad.box((1.0, 1.0, 0.5), center=True).moved(dqcad.translate(0, 0, z))
    assert (vase & probe).volume == pytest.approx(0.5, rel=1e-9)


def _manifold(vertices, faces):
    import manifold3d

    mesh = manifold3d.Mesh64(vert_properties=vertices.copy(), tri_verts=faces.astype(np.uint32))
    return manifold3d.Manifold(mesh)


def test_an_inside_out_manifold_is_refused():
    # manifold3d builds an inward unit cube with a clean status and volume -1
    inward = _manifold(*cubes(((0, 0, 0), 1.0), inverted=(0,)))
    assert inward.status() == inward.status().NoError and inward.volume() == pytest.approx(-1.0)
    with pytest.raises(GeometryError, match="^expected a solid with positive volume"):
        dqcad.Body.from_manifold(inward)


def test_a_manifold_with_a_free_inward_shell_is_refused():
    # a 2 mm cube beside an inward unit cube: manifold3d's volume is 8 - 1
    free = _manifold(*cubes(((0, 0, 0), 2.0), ((3, 0, 0), 1.0), inverted=(1,)))
    assert free.volume() == pytest.approx(7.0)
    with pytest.raises(GeometryError) as e:
        dqcad.Body.from_manifold(free)
    assert str(e.value).startswith(
        "expected a mesh whose closed shells neither cross nor nest inside out for "
        "Body.from_manifold, got 1 overlapping or wrongly nested shell(s)"
    )


def test_a_sweep_whose_frames_face_backwards_is_a_closed_outward_box():
    # Frames turned half a turn about X: their Z points down the path (orientation -1). The
    # 4 x 2 section at y in [0, 2] lands at y in [-2, 0]; the box is 4 x 2 x 10.
    from dqcad.kernels.mesh import closed_triangles
    from dqcad.measures import measure_mesh

    path = dqcad.FrameCurve(
        [dqcad.translate(0, 0, z) * dqcad.rotate_x(180) for z in (0.0, 10.0)], method="lerp"
    )
    body = dqcad.sweep(dqcad.polygon([(0, 0), (4, 0), (4, 2), (0, 2)]), path)
    assert body.grid.orientation == -1
    m = measure_mesh(*closed_triangles(body))
    assert m["valid"] and (m["boundary_edges"], m["misoriented_edges"]) == (0, 0)
    assert m["volume"] == pytest.approx(80.0, rel=1e-12)
    assert m["area"] == pytest.approx(2 * 8 + 10 * 12, rel=1e-12)
    assert np.allclose(m["bounding_box"]["min"], [0, -2, 0], atol=1e-12)
    assert np.allclose(m["bounding_box"]["max"], [4, 0, 10], atol=1e-12)


def test_a_net_closed_along_u_meshes_as_its_transpose_closed_along_v():
    # A sheared tube whose section is the limacon r = 10 - 7 cos(phi), concave about phi = 0
    # where the net closes: the cells are twisted, so the diagonal chosen in each (the
    # wrap-around cells included, whose parameter step ends at 1) changes the volume. Closing
    # the net along u instead of v, rows and columns swapped, must give the same solid.
    kv = 24
    rows = []
    for i, z in enumerate(np.linspace(0.0, 12.0, 4)):
        phi = np.linspace(0, 2 * np.pi, kv, endpoint=False) + 0.3 * i
        rad, drad = 10 - 7 * np.cos(phi), 7 * np.sin(phi)
        tangent = np.stack([drad * np.cos(phi) - rad * np.sin(phi),
                            drad * np.sin(phi) + rad * np.cos(phi)], axis=-1)  # fmt: skip
        tx, ty = (tangent / np.linalg.norm(tangent, axis=1, keepdims=True)).T
        m = np.zeros((kv, 4, 4))
        m[:, :3, 0] = np.stack([tx, ty, 0 * tx], axis=-1)
        m[:, :3, 1] = (0.0, 0.0, 1.0)
        m[:, :3, 2] = np.stack([ty, -tx, 0 * tx], axis=-1)  # outward
        m[:, :3, 3] = np.stack([rad * np.cos(phi), rad * np.sin(phi), np.full(kv, z)], axis=-1)
        m[:, 3, 3] = 1.0
        rows.append(m)
    frames = np.stack(rows)  # (4, kv, 4, 4): closed along v
    along_v = dqcad.thicken(frames, 1.0, closed=(False, True))
    along_u = dqcad.thicken(np.ascontiguousarray(frames.transpose(1, 0, 2, 3)), 1.0,
                            closed=(True, False))  # fmt: skip
    assert along_u.triangle_count == along_v.triangle_count
    assert along_u.volume == pytest.approx(along_v.volume, rel=1e-12)
    assert along_u.area == pytest.approx(along_v.area, rel=1e-12)


def test_a_twisted_closed_sweep_of_a_holed_section_joins_each_loop_at_its_seam():
    # A Moebius band of a 10 x 4 rectangle with a 6 x 2 hole: the last ring joins the first
    # turned half a turn, loop by loop. Without caps, the mesh's volume is the outer band's
    # minus the hole's (the same side triangles); by Pappus each band is a little less than
    # area * 2 pi R (chords of a 48-gon).
    from dqcad.kernels.mesh import closed_triangles
    from dqcad.measures import measure_mesh

    frames = loop_frames(180.0, 48)  # round a circle of radius R = 30
    holed = dqcad.sweep(dqcad.rect(10.0, 4.0) - dqcad.rect(6.0, 2.0), frames, closed=True)
    outer = dqcad.sweep(dqcad.rect(10.0, 4.0), frames, closed=True)
    hole = dqcad.sweep(dqcad.rect(6.0, 2.0), frames, closed=True)
    m = measure_mesh(*closed_triangles(holed))
    assert m["valid"] and (m["shells"], m["overlapping_shells"]) == (2, 0)  # the hole: a cavity
    assert m["volume"] == pytest.approx(outer.volume - hole.volume, rel=1e-12)
    exact = (40.0 - 12.0) * 2 * np.pi * 30.0
    assert 0.99 * exact < m["volume"] < exact


def test_a_mesh_built_by_construction_with_a_defect_is_refused_as_a_kernel_bug():
    # closed_triangles judges what a direct handler builds: a box node whose direct mesh has
    # one triangle flipped (three misoriented edges), or is wound inward throughout.
    import dataclasses

    from dqcad.errors import KernelError
    from dqcad.kernels.mesh import closed_triangles, direct_handler

    @dataclasses.dataclass(frozen=True, eq=False)
    class Misbuilt(dqcad.bodies.nodes.Box):
        flip: str = "one"

    @direct_handler.register(Misbuilt)
    def _misbuilt(node):
        v, f = cubes(((0, 0, 0), 2.0))
        f = f.copy()
        if node.flip == "one":
            f[0] = f[0][::-1]
        else:
            f = f[:, ::-1]
        return v, f

    with pytest.raises(KernelError) as e:
        closed_triangles(Misbuilt((2.0, 2.0, 2.0), flip="one"))
    assert str(e.value) == (
        "expected a closed, consistently oriented 2-manifold for the Misbuilt mesh, got "
        "3 misoriented edges"
    )
    with pytest.raises(GeometryError) as e:
        closed_triangles(Misbuilt((2.0, 2.0, 2.0), flip="all"))
    assert str(e.value) == (
        "expected a solid with positive volume for the Misbuilt mesh, got an empty or "
        "inside-out mesh (volume -8 mm^3)"
    )
