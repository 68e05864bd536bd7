"""Mesh handlers for the mirror, scale and polyhedron nodes (registered when the mesh kernel
loads)."""

from __future__ import annotations

import manifold3d

from dqcad.bodies.solids import Polyhedron
from dqcad.bodies.transforms import Mirrored, Scaled
from dqcad.kernels.mesh import manifold_from_triangles, mesh_handler, solid_of_unchecked


@mesh_handler.register(Mirrored)
def _mirrored(node: Mirrored) -> manifold3d.Manifold:
    # Manifold.mirror reflects and re-winds, so the triangles stay outward.
    return solid_of_unchecked(node.child).mirror(tuple(float(x) for x in node.normal))


@mesh_handler.register(Scaled)
def _scaled(node: Scaled) -> manifold3d.Manifold:
    return solid_of_unchecked(node.child).scale(tuple(float(x) for x in node.factors))


@mesh_handler.register(Polyhedron)
def _polyhedron(node: Polyhedron) -> manifold3d.Manifold:
    return manifold_from_triangles(node.vertices, node.triangles, "dqcad.polyhedron", True)
