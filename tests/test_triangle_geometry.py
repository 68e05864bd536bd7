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
