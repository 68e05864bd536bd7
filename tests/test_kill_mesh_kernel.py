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

#: Outward triangles of the unit cube's corners ``(i, j, k) -> 4 i + 2 j + k``.
CUBE_FACES = np.array(
    [
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
        [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
    ]
)  # fmt: skip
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
    phi = np.linspace(0, 2 * np.pi, kv, endpoint=False)
    c, s = np.cos(phi), np.sin(phi)
    m = np.zeros((3, kv, 4, 4))
    m[..., :3, 0] = np.stack([-s, c, 0 * c], axis=-1)
    m[..., :3, 1] = (0.0, 0.0, 1.0)
    m[..., :3, 2] = np.stack([c, s, 0 * c], axis=-1)
    m[..., 0, 3] = radius * c
    m[..., 1, 3] = radius * s
    m[..., 2, 3] = np.linspace(0, height, 3)[:, None]
    m[..., 3, 3] = 1.0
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
