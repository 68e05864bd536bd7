"""Shared checks for body tests: every produced solid is judged by trimesh, independently."""

from __future__ import annotations

import manifold3d
import numpy as np
import pytest
import trimesh


def assert_valid_solid(body, min_volume: float = 0.0) -> trimesh.Trimesh:
    """Check manifold status, watertightness, winding, positive volume; return the trimesh."""
    m = body.mesh()
    assert m.status() == manifold3d.Error.NoError
    vertices, faces = body.triangles()
    assert vertices.dtype == np.float64 and faces.dtype == np.int64
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    assert mesh.is_watertight
    assert mesh.is_winding_consistent
    assert mesh.is_volume
    assert mesh.volume > min_volume
    assert mesh.volume == pytest.approx(body.volume, rel=1e-9)
    assert mesh.area == pytest.approx(body.area, rel=1e-9)
    return mesh


@pytest.fixture
def valid_solid():
    return assert_valid_solid


def polygon_area(n: int, r: float) -> float:
    """Area of the regular n-gon inscribed in a circle of radius r."""
    return 0.5 * n * r * r * np.sin(2.0 * np.pi / n)


@pytest.fixture
def ngon_area():
    return polygon_area
