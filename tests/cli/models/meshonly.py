"""A manifold3d solid returned as it is: dqcad wraps it as a mesh-only leaf (no B-rep)."""

import manifold3d


def build(height: float = 3.0):
    return manifold3d.Manifold.cube((1.0, 2.0, height))
