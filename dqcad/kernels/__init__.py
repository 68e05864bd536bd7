"""Geometry kernels: mesh (manifold3d) and brep (build123d/OCP), imported only when needed."""

__all__: list[str] = []
