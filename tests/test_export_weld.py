"""Mesh writers store the mesh a reader sees: welded, collapsed slivers dropped, pinches removed.

Judged by re-reading the files with trimesh and admesh, independent of dqcad's own predicate.
"""

import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
import trimesh

import dqcad
from dqcad.errors import GeometryError
from dqcad.measures import judge_stored


def _hooked_plate():
    # The reviewer's part: a plate, a swept hook standing on it, a countersunk hole whose rim
    # passes under the hook. manifold3d's Boolean leaves two vertices at one position there.
    plate = dqcad.extrude(dqcad.rect(20, 50, radius=3), 4)
    path = dqcad.FrameCurve(
        [
            dqcad.frame((0, 0, 4)),
            dqcad.frame((0, 0, 25)),
            dqcad.frame((0, 15, 40), rotate=(-90, 0, 0)),
            dqcad.frame((0, 30, 25), rotate=(-180, 0, 0)),
        ],
        kind="bspline",
        degree=2,
    )
    hook = dqcad.sweep(dqcad.circle(2.5), path, align="tangent")
    hole = dqcad.hole(4, 4, countersink=8).translated(0, -18, 4)
    return plate + hook.translated(0, -15, 0) - hole


def test_a_part_whose_surface_touches_itself_in_a_point_writes_every_mesh_format(tmp_path):
    body = _hooked_plate()
    vertices, faces = body.triangles()
    rows = np.unique(vertices, axis=0)
    assert len(rows) < len(vertices)  # the pinch is there: two vertices at one position
    for suffix in (".stl", ".obj", ".glb", ".3mf"):
        path = tmp_path / f"hook{suffix}"
        body.export(path)
        if suffix == ".3mf":
            continue  # trimesh's 3MF reader needs networkx; dqcad info judges it below
        mesh = trimesh.load(path, force="mesh")
        assert mesh.is_watertight and mesh.is_volume, suffix
        scale = 1e9 if suffix == ".glb" else 1.0  # glTF stores metres
        assert mesh.volume * scale == pytest.approx(body.volume, rel=1e-5)
    info = subprocess.run(
        [sys.executable, "-m", "dqcad", "info", str(tmp_path / "hook.3mf")],
        capture_output=True,
        text=True,
    )
    assert info.returncode == 0 and "NOT" not in info.stdout, info.stdout + info.stderr
    admesh = shutil.which("admesh")
    assert admesh, "admesh is an outside judge installed on this machine"
    out = subprocess.run([admesh, str(tmp_path / "hook.stl")], capture_output=True, text=True)
    for label in ("Total disconnected facets", "Degenerate facets", "Edges fixed", "Backwards"):
        assert re.search(label + r"[^:]*:\s+0\b", out.stdout), (label, out.stdout)
    assert re.search(r"Number of parts\s*:\s+1\b", out.stdout), out.stdout


def _cube_with_a_split_edge():
    # A cube whose edge (0, 1) carries a second vertex at the position of vertex 0: valid by
    # index, but a reader welds the two and two triangles collapse to slivers of no area.
    mesh = trimesh.creation.box((10, 10, 10))
    v, f = mesh.vertices.copy(), mesh.faces.copy()
    a, b = f[0][0], f[0][1]
    m = len(v)
    v = np.vstack([v, v[a]])
    out = []
    for tri in f.tolist():
        edges = [(tri[i], tri[(i + 1) % 3]) for i in range(3)]
        for i, (p, q) in enumerate(edges):
            if {p, q} == {a, b}:
                c = tri[(i + 2) % 3]
                out += [[p, m, c], [m, q, c]]
                break
        else:
            out.append(tri)
    return v, np.array(out)


@pytest.mark.parametrize("float32", [True, False])
def test_triangles_welding_collapses_are_dropped_from_the_stored_mesh(float32):
    v, f = _cube_with_a_split_edge()
    assert len(f) == 14
    m, _, (stored, stored_faces) = judge_stored(v, f, float32, "x.stl")
    assert m["valid"] and m["triangles"] == 12 and len(stored) == 8
    assert m["volume"] == pytest.approx(1000.0)
    assert trimesh.Trimesh(stored, stored_faces).is_volume


def test_a_genuinely_non_manifold_part_is_still_refused(tmp_path):
    body = dqcad.box(10) + dqcad.box(10).moved(dqcad.translate(10, 10, 0))
    with pytest.raises(GeometryError, match="non-manifold edges"):
        body.export(tmp_path / "touch.stl")
    assert list(tmp_path.iterdir()) == []
