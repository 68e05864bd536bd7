"""Sweeps, lofts and thickened nets are written straight from their tessellation.

The files are judged by trimesh (independent of dqcad and manifold3d), and a property test
compares the direct route with the manifold3d route over random sweeps.
"""

from __future__ import annotations

import sys

import manifold3d
import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

import dqcad
from dqcad.errors import KernelError
from dqcad.kernels import mesh as mesh_kernel
from dqcad.measures import edge_defects


def bent_sweep(angle=40.0, frames=48, profile=None):
    control = [
        dqcad.frame((0, 0, 0)),
        dqcad.frame((0, 10, 30), rotate=(-20, 0, 0)),
        dqcad.frame((30, 10, 50), rotate=(-angle, 30, 30)),
    ]
    curve = dqcad.FrameCurve(control, method="sclerp")
    return dqcad.sweep(profile or dqcad.circle(3), curve, samples=frames)


def wavy_net(closed_u=False):
    u = np.linspace(0, 2 * np.pi, 12, endpoint=not closed_u)
    grid = [
        [dqcad.frame((12 * np.cos(a), 12 * np.sin(a), 8.0 * j), rotate=(0, 0, 0)) for j in range(5)]
        for a in u
    ]
    return dqcad.FrameNet(grid, kind="bspline", closed=(closed_u, False))


def bodies():
    sweep = bent_sweep()
    loft = dqcad.loft(
        [dqcad.rect(8, 6), dqcad.rect(6, 4, radius=1), dqcad.rect(8, 6)],
        [dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, 10)), dqcad.frame((2, 0, 20))],
    )
    thick = dqcad.thicken(wavy_net(), 1.0)
    tube = dqcad.thicken(wavy_net(closed_u=True), 1.2)
    moved = sweep.moved(dqcad.frame((5, -3, 2), rotate=(10, 20, 30)))
    return {"sweep": sweep, "loft": loft, "thicken": thick, "tube": tube, "moved": moved}


@pytest.mark.parametrize("suffix", [".stl", ".3mf", ".obj", ".glb"])
@pytest.mark.parametrize("name", ["sweep", "loft", "thicken", "tube", "moved"])
def test_direct_files_are_closed_oriented_solids(tmp_path, name, suffix):
    body = bodies()[name]
    path = tmp_path / f"{name}{suffix}"
    body.export(path)
    assert ("mesh", "manifold") not in body.__dict__.get("_kernel_results", {})
    if suffix == ".3mf":
        from tests.test_export import load_3mf

        loaded, _ = load_3mf(path)
    else:
        loaded = trimesh.load(path, force="mesh", process=True)
    assert loaded.is_watertight
    assert loaded.is_winding_consistent
    assert loaded.volume > 0
    if suffix != ".glb":  # glTF is metres and Y up (its node matrix converts)
        assert loaded.volume == pytest.approx(body.volume, rel=1e-5)


def test_a_direct_stl_loads_no_heavy_module(tmp_path):
    import subprocess

    script = (
        "import sys, dqcad\n"
        "c = dqcad.FrameCurve([dqcad.frame((0,0,0)), dqcad.frame((0,5,20), rotate=(-30,0,0))])\n"
        "b = dqcad.sweep(dqcad.circle(2), c, samples=16)\n"
        f"b.export({str(tmp_path / 'a.stl')!r})\n"
        "print(b.volume, b.area, b.triangle_count)\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in "
        "('build123d', 'OCP', 'scipy', 'trimesh', 'matplotlib')))\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "[]"


def test_a_boolean_goes_through_manifold3d():
    body = bent_sweep() - dqcad.box((4, 4, 4), center=True)
    vertices, faces = body.triangles()
    assert ("mesh", "manifold") in body.__dict__["_kernel_results"]
    assert trimesh.Trimesh(vertices, faces).is_watertight


def test_edge_defects_counts_each_kind():
    box = trimesh.creation.box()
    faces = np.asarray(box.faces)
    assert set(edge_defects(faces, 8).values()) == {0}
    opened = edge_defects(faces[1:], 8)
    assert opened["boundary_edges"] == 3
    flipped = faces.copy()
    flipped[0] = flipped[0, ::-1]
    assert edge_defects(flipped, 8)["misoriented_edges"] == 3
    doubled = edge_defects(np.concatenate([faces, faces[:1, ::-1]]), 8)
    assert doubled["non_manifold_edges"] == 3
    assert edge_defects(np.array([[0, 0, 1], [1, 0, 0]]), 2)["degenerate_triangles"] == 2


def test_a_broken_tessellation_is_a_kernel_error(monkeypatch):
    body = bent_sweep()
    original = mesh_kernel.swept_mesh

    def broken(node):
        v, f = original(node)
        return v, f[1:]

    monkeypatch.setattr(mesh_kernel, "swept_mesh", broken)
    with pytest.raises(KernelError, match="3 boundary edges"):
        body.triangles()


def manifold_route(body):
    """The same triangles through manifold3d's half-edge rebuild."""
    vertices, faces = mesh_kernel.closed_triangles(body)
    solid = manifold3d.Manifold(
        manifold3d.Mesh64(
            vert_properties=np.array(vertices, dtype=np.float64),
            tri_verts=np.array(faces, dtype=np.uint32),
        )
    )
    assert solid.status() == manifold3d.Error.NoError
    return solid


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    angle=st.floats(0.0, 80.0),
    frames=st.integers(3, 60),
    radius=st.floats(0.5, 6.0),
    sides=st.integers(3, 24),
    turn=st.floats(-180.0, 180.0),
)
def test_direct_route_matches_the_manifold3d_route(angle, frames, radius, sides, turn):
    body = bent_sweep(angle, frames, dqcad.regular_polygon(sides, radius).rotated(turn))
    body = body.moved(dqcad.frame((1, 2, 3), rotate=(turn, 0, angle)))
    solid = manifold_route(body)
    vertices, faces = body.triangles()
    # Same vertices and triangles (manifold3d keeps an indexed closed mesh as it is).
    assert solid.num_vert() == len(vertices)
    assert solid.num_tri() == len(faces) == body.triangle_count
    assert body.volume == pytest.approx(solid.volume(), rel=1e-9)
    assert body.area == pytest.approx(solid.surface_area(), rel=1e-9)
    lo, hi = body.bounding_box
    box = np.asarray(solid.bounding_box())
    np.testing.assert_allclose(np.concatenate([lo, hi]), box, atol=1e-9)
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(body.volume, rel=1e-9)
