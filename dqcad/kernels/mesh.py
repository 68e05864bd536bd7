"""The mesh kernel: evaluates a Body tree into a checked manifold3d Manifold."""

from __future__ import annotations

import importlib
from typing import Any

import manifold3d
import numpy as np

import dqcad.bodies as b
from dqcad.errors import GeometryError, InputError, KernelError

__all__ = [
    "check_status",
    "manifold_from_triangles",
    "solid_of",
    "triangles_of",
    "triangulate",
]


def check_status(manifold: manifold3d.Manifold, where: str) -> manifold3d.Manifold:
    """Return ``manifold`` after checking its status; raise :class:`KernelError` otherwise.

    manifold3d reports failures as an empty result with a status, so every call is followed by
    this check.
    """
    status = manifold.status()
    if status != manifold3d.Error.NoError:
        raise KernelError(f"manifold3d failed in {where}: status {status.name}")
    return manifold


def manifold_from_triangles(
    vertices: np.ndarray, faces: np.ndarray, where: str, user_input: bool = False
) -> manifold3d.Manifold:
    """Build a Manifold from an indexed triangle mesh and check that it is a valid solid.

    Parameters
    ----------
    vertices : (n, 3) float array
        Vertex positions in mm.
    faces : (m, 3) int array
        Counter-clockwise (seen from outside) vertex indices of each triangle.
    where : str
        What the mesh is, for error messages.
    user_input : bool
        When True, coincident vertices along open edges are merged first (triangle soups, as
        read from STL), and a mesh that is still not a closed oriented 2-manifold raises
        :class:`GeometryError` (the input is at fault) instead of :class:`KernelError` (a bug in
        our own tessellation).
    """
    mesh = manifold3d.Mesh64(
        vert_properties=np.ascontiguousarray(vertices, dtype=np.float64),
        tri_verts=np.ascontiguousarray(faces, dtype=np.uint32),
    )
    if user_input:
        # Meshes read from files are often triangle soups (STL repeats every corner); merge
        # coincident vertices along open edges so such a mesh can still be a solid.
        mesh.merge()
    result = manifold3d.Manifold(mesh)
    status = result.status()
    if status != manifold3d.Error.NoError:
        message = (
            f"expected a closed, consistently oriented 2-manifold triangle mesh for {where}, "
            f"got one manifold3d rejects with status {status.name}"
        )
        raise (GeometryError if user_input else KernelError)(message)
    if result.is_empty() or result.volume() <= 0.0:
        raise GeometryError(
            f"expected a solid with positive volume for {where}, got an empty or inside-out "
            f"mesh (volume {result.volume():.6g} mm^3)"
        )
    return result


def triangulate(polygons: list[np.ndarray]) -> np.ndarray:
    """Triangulate planar loops (outer CCW, holes CW) into (m, 3) indices of the stacked points."""
    loops = [np.ascontiguousarray(p, dtype=np.float64) for p in polygons]
    triangles = np.asarray(manifold3d.triangulate(loops), dtype=np.int64).reshape(-1, 3)
    if len(triangles) == 0:
        raise GeometryError("expected a profile with positive area, got one with no triangles")
    return triangles


def triangles_of(manifold: manifold3d.Manifold) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(vertices (n, 3) float64, faces (m, 3) int64)`` of a Manifold."""
    mesh = manifold.to_mesh64()
    vertices = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
    faces = np.asarray(mesh.tri_verts, dtype=np.int64)
    return np.ascontiguousarray(vertices), faces


def _affine(matrix: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(matrix[:3, :4], dtype=np.float64)


def _evaluate(body: Any) -> manifold3d.Manifold:
    name = type(body).__name__
    if isinstance(body, b.Box):
        size = tuple(float(s) for s in body.size)
        result = manifold3d.Manifold.cube(size, bool(body.center))
    elif isinstance(body, b.Cylinder):
        result = manifold3d.Manifold.cylinder(
            float(body.h), float(body.r), float(body.r), int(body.segments), bool(body.center)
        )
    elif isinstance(body, b.Sphere):
        result = manifold3d.Manifold.sphere(float(body.r), int(body.segments))
    elif isinstance(body, b.Union | b.Difference | b.Intersection):
        parts = [solid_of_unchecked(child) for child in body.children]
        op = {
            b.Union: manifold3d.OpType.Add,
            b.Difference: manifold3d.OpType.Subtract,
            b.Intersection: manifold3d.OpType.Intersect,
        }[type(body)]
        result = manifold3d.Manifold.batch_boolean(parts, op)
    elif isinstance(body, b.Moved):
        result = solid_of_unchecked(body.child).transform(_affine(body.matrix))
    elif isinstance(body, b.MeshLeaf):
        if body.manifold is not None:
            result = body.manifold
        else:
            result = manifold_from_triangles(
                body.vertices, body.faces, "Body.from_mesh", user_input=True
            )
    elif hasattr(body, "tessellate"):
        parts = body.tessellate()
        # A node may describe itself as a union of closed meshes (a vase: wall + bottom plate).
        parts = parts if isinstance(parts, list) else [parts]
        solids = [manifold_from_triangles(v, f, f"the {name} mesh") for v, f in parts]
        if len(solids) == 1:
            return solids[0]
        result = manifold3d.Manifold.batch_boolean(solids, manifold3d.OpType.Add)
    elif isinstance(body, b.ShapeLeaf):
        # The B-rep kernel (build123d/OCP) is loaded only when a B-rep leaf is met.
        brep = importlib.import_module("dqcad.kernels.brep")
        vertices, faces = brep.mesh_of_shape(body.shape, body.tolerance)
        return manifold_from_triangles(
            np.asarray(vertices), np.asarray(faces), "the tessellated build123d shape"
        )
    else:
        raise InputError(f"expected a dqcad Body node, got {type(body).__name__}")
    return check_status(result, f"the {name} node")


def solid_of_unchecked(body: Any) -> manifold3d.Manifold:
    """Return the cached Manifold of ``body`` (status checked; may be empty, e.g. a - a)."""
    cache = body._kernel_cache()
    if "manifold" not in cache:
        cache["manifold"] = _evaluate(body)
    return cache["manifold"]


def solid_of(body: Any) -> manifold3d.Manifold:
    """Return the cached Manifold of ``body``; raise :class:`GeometryError` if it is empty.

    Raises
    ------
    GeometryError
        When the result has no volume (for example ``a - b`` with ``b`` containing ``a``, or the
        intersection of disjoint bodies): dqcad never hands out an empty solid.
    """
    result = solid_of_unchecked(body)
    if result.is_empty() or result.volume() <= 0.0:
        raise GeometryError(
            f"expected a solid with positive volume, got an empty result from the "
            f"{type(body).__name__} node (check that the operands overlap as intended)"
        )
    return result
