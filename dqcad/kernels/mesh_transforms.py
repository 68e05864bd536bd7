"""Mesh handlers for the mirror and scale nodes (registered when dqcad.kernels.mesh loads)."""

from __future__ import annotations

import manifold3d

from dqcad.bodies.transforms import Mirrored, Scaled
from dqcad.kernels.mesh import mesh_handler, solid_of_unchecked


@mesh_handler.register(Mirrored)
def _mirrored(node: Mirrored) -> manifold3d.Manifold:
    # Manifold.mirror reflects and re-winds, so the triangles stay outward.
    return solid_of_unchecked(node.child).mirror(tuple(float(x) for x in node.normal))


@mesh_handler.register(Scaled)
def _scaled(node: Scaled) -> manifold3d.Manifold:
    return solid_of_unchecked(node.child).scale(tuple(float(x) for x in node.factors))
