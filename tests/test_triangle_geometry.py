"""triangle_geometry: volume, area, smallest triangle and normals in blocks, judged by trimesh."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from dqcad import measures
from dqcad.measures import triangle_geometry


@pytest.mark.parametrize("block", [7, 1000, measures.GEOMETRY_BLOCK])
def test_blocks_of_any_size_give_trimeshs_volume_area_and_normals(monkeypatch, block):
    monkeypatch.setattr(measures, "GEOMETRY_BLOCK", block)
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=7.0)  # 20,480 triangles
    assert len(sphere.faces) > measures.GEOMETRY_BLOCK or block < measures.GEOMETRY_BLOCK
    volume, area, smallest, unit = triangle_geometry(sphere.vertices, sphere.faces, True)
    assert volume == pytest.approx(sphere.volume, rel=1e-12)
    assert area == pytest.approx(sphere.area, rel=1e-12)
    assert smallest == pytest.approx(2.0 * sphere.area_faces.min(), rel=1e-9)
    np.testing.assert_allclose(unit.T, sphere.face_normals, atol=1e-12)


def test_an_inside_out_mesh_has_negative_volume_and_a_flat_triangle_zero_area():
    box = trimesh.creation.box((2.0, 3.0, 4.0))
    volume, area, _, _ = triangle_geometry(box.vertices, box.faces[:, ::-1])
    assert volume == pytest.approx(-24.0) and area == pytest.approx(52.0)
    flat = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    _, area, smallest, unit = triangle_geometry(flat, np.array([[0, 1, 2]]), True)
    assert area == 0.0 and smallest == 0.0 and (unit == 0.0).all()
    assert triangle_geometry(flat, np.zeros((0, 3), np.int64))[:3] == (0.0, 0.0, np.inf)


def _brute_force_edge_defects(faces):
    """The edge counts by a dictionary of directed edges (independent of the sort)."""
    directed = {}
    for tri in faces.tolist():
        for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            directed[(a, b)] = directed.get((a, b), 0) + 1
    undirected = {}
    for (a, b), count in directed.items():
        undirected.setdefault((min(a, b), max(a, b)), []).append(count)
    counts = {key: sum(c) for key, c in undirected.items()}
    forward = {key: directed.get(key, 0) for key in undirected}
    return {
        "boundary_edges": sum(c == 1 for c in counts.values()),
        "non_manifold_edges": sum(c > 2 for c in counts.values()),
        "misoriented_edges": sum(c == 2 and forward[k] != 1 for k, c in counts.items()),
        "degenerate_triangles": sum(len(set(t)) < 3 for t in faces.tolist()),
    }


@pytest.mark.parametrize("spread", [1, 2**20])
def test_edge_defects_with_32_and_64_bit_keys_match_a_count_by_dictionary(spread):
    """Nearby vertex numbers take 32-bit edge keys, far-apart ones 64-bit: both count alike."""
    rng = np.random.default_rng(spread)
    sphere = np.asarray(trimesh.creation.icosphere(subdivisions=2).faces) * spread
    n = int(sphere.max()) + 1
    assert measures._edge_keys(sphere, n).dtype == (np.uint32 if spread == 1 else np.int64)
    cases = [sphere, sphere[1:], sphere[:, ::-1], np.concatenate([sphere, sphere[:2]])]
    cases += [rng.integers(0, 30, size=(40, 3)) * spread for _ in range(20)]
    for faces in cases:
        assert measures.edge_defects(faces, n) == _brute_force_edge_defects(faces)
