"""The fast paths of the mesh measures agree with their plain definitions.

``weld_float32`` groups rows by a hash (verified row by row) instead of ``np.unique`` of the
rows; ``check_exportable`` judges a mesh whose float32 rounding merges nothing without rebuilding
it; the shell count comes from hooking and pointer jumping. Each is compared here with the
straightforward computation (``np.unique``, a Python union-find, trimesh's shell split).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

import dqcad
from dqcad import measures
from dqcad.errors import GeometryError


def union_find_shells(faces: np.ndarray, n: int) -> int:
    parent = list(range(n))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b, c in faces.tolist():
        for u, v in ((a, b), (b, c)):
            ru, rv = root(u), root(v)
            if ru != rv:
                parent[max(ru, rv)] = min(ru, rv)
    return len({root(int(i)) for i in np.unique(faces)})


def scattered_boxes(seed: int, count: int) -> tuple[np.ndarray, np.ndarray]:
    """``count`` unit-ish boxes at random places, vertices shuffled (so not ring-ordered)."""
    rng = np.random.default_rng(seed)
    vertices, faces = [], []
    for _ in range(count):
        box = trimesh.creation.box(extents=rng.uniform(0.5, 2.0, 3))
        box.apply_translation(rng.uniform(-20, 20, 3))
        faces.append(box.faces + sum(len(v) for v in vertices))
        vertices.append(box.vertices)
    v, f = np.concatenate(vertices), np.concatenate(faces)
    order = rng.permutation(len(v))
    rank = np.empty_like(order)
    rank[order] = np.arange(len(v))
    return v[order], rank[f]


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 6))
def test_shell_count_matches_union_find_and_trimesh(seed, count):
    vertices, faces = scattered_boxes(seed, count)
    m = measures.measure_mesh(vertices, faces)
    assert m["shells"] == union_find_shells(faces, len(vertices))
    split = trimesh.Trimesh(vertices, faces, process=False).split(only_watertight=False)
    assert m["shells"] == len(split)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 400), st.integers(1, 40))
def test_weld_float32_matches_unique_rows(seed, rows, distinct):
    rng = np.random.default_rng(seed)
    pool = rng.normal(size=(distinct, 3)) * 10.0 ** rng.integers(-3, 4)
    pool[0] = [0.0, -0.0, 1.0]  # -0.0 welds with 0.0
    points = pool[rng.integers(0, distinct, 3 * rows)]
    vertices, faces = measures.weld_float32(points)
    rounded = points.astype(np.float32) + np.float32(0.0)
    expected = np.unique(rounded.view(np.dtype((np.void, 12))).ravel())
    assert len(vertices) == len(expected)
    assert np.array_equal(vertices[faces].reshape(-1, 3), rounded.astype(np.float64))
    assert len(np.unique(vertices, axis=0)) == len(vertices)


def test_weld_float32_survives_hash_collisions(monkeypatch):
    points = np.random.default_rng(1).normal(size=(30, 3))[np.arange(60) % 30]
    fast = measures.weld_float32(points)
    monkeypatch.setattr(measures, "_row_hash", lambda bits: np.zeros(len(bits), np.uint64))
    slow = measures.weld_float32(points)
    assert len(fast[0]) == len(slow[0]) == 30
    assert np.array_equal(fast[0][fast[1]], slow[0][slow[1]])


def test_check_exportable_fast_path_equals_welded_judgement(monkeypatch):
    control = [dqcad.frame((0, 0, 0)), dqcad.frame((0, 10, 30), rotate=(-20, 0, 0))]
    body = dqcad.sweep(dqcad.circle(3), dqcad.FrameCurve(control, method="sclerp"), samples=9)
    vertices, faces = body.triangles()
    fast = measures.check_exportable(vertices, faces, True, "x.stl")
    monkeypatch.setattr(measures, "_rows_distinct", lambda points: False)  # the welded route
    slow = measures.check_exportable(vertices, faces, True, "x.stl")
    assert fast == slow
    assert fast["vertices"] == len(np.unique(faces))


@pytest.mark.parametrize("float32", [True, False])
def test_check_exportable_still_refuses_merged_and_crossing_meshes(float32):
    a = trimesh.creation.box(extents=(2, 2, 2))
    b = trimesh.creation.box(extents=(2, 2, 2))
    b.apply_translation((1, 1, 1))
    both = trimesh.util.concatenate([a, b])
    with pytest.raises(GeometryError, match="overlapping"):
        measures.check_exportable(both.vertices, both.faces, float32, "x")
    tiny = a.vertices * 1e-9 + 1e6  # float32 merges the corners
    if float32:
        with pytest.raises(GeometryError, match="float32"):
            measures.check_exportable(tiny, a.faces, float32, "x.stl")


def test_check_exportable_fast_path_ignores_unused_vertices(monkeypatch):
    control = [dqcad.frame((0, 0, 0)), dqcad.frame((0, 10, 30), rotate=(-20, 0, 0))]
    body = dqcad.sweep(dqcad.circle(3), dqcad.FrameCurve(control, method="sclerp"), samples=9)
    vertices, faces = body.triangles()
    extra = np.concatenate([vertices, [[np.nan, 0.0, 0.0], vertices[0]]])  # unused rows
    fast = measures.check_exportable(extra, faces, True, "x.stl")
    monkeypatch.setattr(measures, "_rows_distinct", lambda points: False)
    slow = measures.check_exportable(extra, faces, True, "x.stl")
    assert fast == slow
    assert fast["vertices"] == len(vertices) and fast["nonfinite_vertices"] == 0


def test_stl_normals_from_the_judgement_are_the_stored_triangles_unit_normals(tmp_path):
    control = [dqcad.frame((0, 0, 0)), dqcad.frame((0, 10, 30), rotate=(-20, 0, 0))]
    body = dqcad.sweep(dqcad.circle(3), dqcad.FrameCurve(control, method="sclerp"), samples=40)
    path = dqcad.export(body, tmp_path / "tube.stl")
    record = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])
    data = np.frombuffer(path.read_bytes()[84:], dtype=record)
    tri = data["vertices"].astype(np.float64)
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    expected = cross / np.linalg.norm(cross, axis=1)[:, None]
    assert np.abs(data["normal"] - expected).max() < 1e-6
    vertices, faces = body.triangles()
    assert measures.judge_stored(vertices, faces, True, "x.stl")[1] is not None
    assert measures.judge_stored(vertices, faces, False, "x.obj")[1] is None
