"""Fixtures for the kernel tests: closed-form sweeps and independent checks of OCP solids."""

from __future__ import annotations

import types

import numpy as np
import pytest


def helix_frames(t: np.ndarray, radius: float, turn: float, rise: float) -> np.ndarray:
    """Closed-form frames (k, 4, 4) of a screw motion about world Z, written out by hand.

    Frame ``t`` is the start frame rotated by ``t * turn`` radians about Z and raised by
    ``t * rise``; the start frame sits at (radius, 0, 0) with its Z axis along the helix
    tangent, so a profile in its XY plane sweeps a helical tube of length
    ``sqrt((radius * turn)**2 + rise**2)``.
    """
    t = np.asarray(t, dtype=float)
    tangent = np.array([0.0, radius * turn, rise])
    z = tangent / np.linalg.norm(tangent)
    x = np.array([1.0, 0.0, 0.0])
    y = np.cross(z, x)
    start = np.eye(4)
    start[:3, 0], start[:3, 1], start[:3, 2], start[:3, 3] = x, y, z, (radius, 0.0, 0.0)
    c, s = np.cos(t * turn), np.sin(t * turn)
    screw = np.zeros((len(t), 4, 4))
    screw[:, 0, 0], screw[:, 0, 1], screw[:, 1, 0], screw[:, 1, 1] = c, -s, s, c
    screw[:, 2, 2] = screw[:, 3, 3] = 1.0
    screw[:, 2, 3] = t * rise
    return screw @ start


def distance_to_circle_sweep(points: np.ndarray, frames: np.ndarray, radius: float) -> np.ndarray:
    """Distance from points (p, 3) to the surface swept by a circle through dense frames.

    The nearest point of a swept circle lies in one section plane, so the distance is the
    smallest, over the (dense) frames, of the in-plane distance to that section's circle.
    """
    rotation = frames[:, :3, :3]
    origin = frames[:, :3, 3]
    local = np.einsum("kji,pkj->pki", rotation, points[:, None, :] - origin[None])
    rho = np.hypot(local[..., 0], local[..., 1])
    return np.sqrt(local[..., 2] ** 2 + (rho - radius) ** 2).min(axis=1)


def face_points(face, count: int, rng: np.random.Generator) -> np.ndarray:
    """Random points (count, 3) on a face, evaluated by OCCT on its own surface."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepTools import BRepTools

    surface = BRep_Tool.Surface_s(face)
    u0, u1, v0, v1 = BRepTools.UVBounds_s(face)
    out = np.empty((count, 3))
    parameters = zip(rng.uniform(u0, u1, count), rng.uniform(v0, v1, count), strict=True)
    for i, (u, v) in enumerate(parameters):
        p = surface.Value(float(u), float(v))
        out[i] = p.X(), p.Y(), p.Z()
    return out


def surface_kinds(shape) -> list[str]:
    """The OCCT surface type name of every face of a shape (e.g. 'GeomAbs_BSplineSurface')."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface

    from dqcad.kernels import brep_occ

    return sorted(
        BRepAdaptor_Surface(face).GetType().name for face in brep_occ.subshapes(shape, "face")
    )


def check_solid(shape, expect_faces: int | None = None) -> dict:
    """Independent validity checks of an OCP solid; returns what was measured.

    OCCT's BRepCheck_Analyzer, no free edges (ShapeAnalysis_FreeBounds), and trimesh judging
    the tessellation watertight and consistently wound with the same volume.
    """
    import trimesh
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.ShapeAnalysis import ShapeAnalysis_FreeBounds

    from dqcad.kernels import brep, brep_occ

    assert BRepCheck_Analyzer(shape).IsValid(), "BRepCheck_Analyzer rejects the solid"
    free = ShapeAnalysis_FreeBounds(shape)
    for wires in (free.GetClosedWires(), free.GetOpenWires()):
        assert wires.IsNull() or not brep_occ.subshapes(wires, "edge"), "free edges remain"
    faces = brep_occ.subshapes(shape, "face")
    if expect_faces is not None:
        assert len(faces) == expect_faces, f"expected {expect_faces} faces, got {len(faces)}"
    volume = brep_occ.volume_of(shape)
    assert volume > 0.0
    # A deflection of 1/300 of the size keeps the volume within 2 % and the mesh small.
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    bounds = Bnd_Box()
    BRepBndLib.Add_s(shape, bounds)
    diagonal = bounds.CornerMin().Distance(bounds.CornerMax())
    vertices, triangles = brep.mesh_of_shape(shape, max(0.005, diagonal / 300.0))
    mesh = trimesh.Trimesh(vertices, triangles, process=False)
    assert mesh.is_watertight, "the tessellation of the solid is not watertight"
    assert mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(volume, rel=2e-2)
    return {"volume": volume, "faces": len(faces)}


@pytest.fixture(scope="session")
def solid_checks() -> types.SimpleNamespace:
    """Helpers shared by the B-rep and CadQuery tests."""
    return types.SimpleNamespace(
        helix_frames=helix_frames,
        distance_to_circle_sweep=distance_to_circle_sweep,
        face_points=face_points,
        surface_kinds=surface_kinds,
        check_solid=check_solid,
    )
