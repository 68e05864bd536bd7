"""The mesh kernel: status checks, mesh validation, triangulation, caching, empty results."""

from __future__ import annotations

import manifold3d
import numpy as np
import pytest
import trimesh

import dqcad
from dqcad.errors import GeometryError, KernelError
from dqcad.kernels import mesh as kernel

TET_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
TET_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def test_manifold_from_triangles_accepts_a_closed_mesh():
    m = kernel.manifold_from_triangles(TET_V, TET_F, "a tetrahedron")
    assert m.status() == manifold3d.Error.NoError
    assert m.volume() == pytest.approx(1 / 6, rel=1e-12)
    v, f = kernel.triangles_of(m)
    t = trimesh.Trimesh(v, f, process=False)
    assert t.is_watertight and t.is_winding_consistent and t.volume > 0


def test_open_mesh_is_rejected_with_the_culprit_named():
    with pytest.raises(KernelError, match="the sweep mesh.*NotManifold"):
        kernel.manifold_from_triangles(TET_V, TET_F[:3], "the sweep mesh")
    with pytest.raises(GeometryError, match="user mesh"):
        kernel.manifold_from_triangles(TET_V, TET_F[:3], "user mesh", user_input=True)


def test_inside_out_mesh_is_rejected():
    inside_out = "positive volume for an inverted tetrahedron, got an empty or inside-out mesh"
    with pytest.raises(GeometryError, match=inside_out):
        kernel.manifold_from_triangles(TET_V, TET_F[:, ::-1], "an inverted tetrahedron")


def test_check_status_raises_on_a_failed_manifold():
    bad = manifold3d.Manifold(
        manifold3d.Mesh(
            vert_properties=np.array(TET_V * np.nan, dtype=np.float32),
            tri_verts=np.array(TET_F, dtype=np.uint32),
        )
    )
    with pytest.raises(KernelError, match="in the test"):
        kernel.check_status(bad, "the test")


def test_triangulate_with_a_hole():
    outer = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)
    hole = np.array([[1, 1], [1, 3], [3, 3], [3, 1]], float)  # clockwise
    tri = kernel.triangulate([outer, hole])
    pts = np.vstack([outer, hole])
    a = pts[tri]
    u, w = a[:, 1] - a[:, 0], a[:, 2] - a[:, 0]
    area = 0.5 * (u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    assert (area > 0).all()
    assert area.sum() == pytest.approx(16 - 4)
    with pytest.raises(GeometryError, match="positive area"):
        kernel.triangulate([])


def test_solid_of_caches_per_node_and_refuses_empty_results():
    a = dqcad.box(2)
    assert kernel.solid_of(a) is kernel.solid_of(a)
    empty = a - dqcad.box(3, center=True).moved(dqcad.DualQuaternion.from_translation((1, 1, 1)))
    assert kernel.solid_of_unchecked(empty).is_empty()
    with pytest.raises(GeometryError, match="Difference"):
        kernel.solid_of(empty)
    # An empty part inside a larger tree is fine: the tree's result is not empty.
    assert kernel.solid_of(empty + a).volume() == pytest.approx(8.0)


def test_unknown_node_is_refused():
    class Stranger(dqcad.Body):
        pass

    with pytest.raises(dqcad.InputError, match="Body node"):
        Stranger().mesh()
