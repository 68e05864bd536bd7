"""The mesh kernel: evaluates a Body tree into a checked manifold3d Manifold.

One handler per node type in the :func:`mesh_handler` registry; results are kept with each
node through :meth:`Body.cached <dqcad.bodies.tree.Body.cached>`. manifold3d is imported by
the functions that call it: a body closed by construction (:func:`closed_triangles`) written to
a mesh file never loads it. The handlers of the mirror, scale and polyhedron nodes
(:mod:`dqcad.kernels.mesh_transforms`) load on the first node no loaded handler takes.
"""

from __future__ import annotations

import functools
import sys
from typing import TYPE_CHECKING, Any

import numpy as np

import dqcad.bodies.nodes as n
from dqcad.errors import GeometryError, InputError, KernelError
from dqcad.kernels.mesh_nodes import swept_mesh, thickened_meshes, triangulate
from dqcad.measures import edge_defects, signed_volume, surface_area, triangle_geometry

if TYPE_CHECKING:
    import manifold3d

__all__ = [
    "check_manifold",
    "check_status",
    "closed_triangles",
    "direct_handler",
    "known_edge_defects",
    "manifold_from_triangles",
    "measures_of",
    "mesh_handler",
    "shared_triangles",
    "solid_of",
    "solid_of_unchecked",
    "triangles_of",
    "triangulate",
]


def check_status(manifold: manifold3d.Manifold, where: str) -> manifold3d.Manifold:
    """Return ``manifold`` after checking its status; raise :class:`KernelError` otherwise.

    manifold3d reports failures as an empty result with a status, so every call is followed by
    this check.

    Parameters
    ----------
    manifold : manifold3d.Manifold
    where : str
        What made it, for the message.

    Returns
    -------
    manifold3d.Manifold
        ``manifold`` itself.

    Raises
    ------
    KernelError
        Naming ``where`` and manifold3d's status.
    """
    import manifold3d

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
    import manifold3d

    # manifold3d takes writable C arrays only: read-only node arrays are copied.
    mesh = manifold3d.Mesh64(
        vert_properties=np.require(vertices, np.float64, ("C", "W")),
        tri_verts=np.require(faces, np.uint32, ("C", "W")),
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


def triangles_of(manifold: manifold3d.Manifold) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(vertices (n, 3) float64, faces (m, 3) int64)`` of a Manifold.

    Parameters
    ----------
    manifold : manifold3d.Manifold

    Returns
    -------
    vertices : ndarray, shape (n, 3), float64
    faces : ndarray, shape (m, 3), int64
    """
    mesh = manifold.to_mesh64()
    vertices = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
    faces = np.asarray(mesh.tri_verts, dtype=np.int64)
    return np.ascontiguousarray(vertices), faces


def check_manifold(manifold: Any, where: str) -> manifold3d.Manifold:
    """Return ``manifold`` if it is a manifold3d ``Manifold`` with a clean status, or raise.

    Raises
    ------
    InputError
        For anything that is not a ``manifold3d.Manifold``.
    KernelError
        For a Manifold whose status reports a failure.
    """
    import manifold3d

    if not isinstance(manifold, manifold3d.Manifold):
        raise InputError(
            f"expected a manifold3d.Manifold for {where}, got {type(manifold).__name__}"
        )
    return check_status(manifold, where)


# -- the registry: one handler per node type ----------------------------------------------------
@functools.singledispatch
def mesh_handler(node: Any) -> manifold3d.Manifold:
    """Evaluate one node into a Manifold (status unchecked); dispatched on the node's type.

    A node type registers its handler with ``@mesh_handler.register(NodeType)``; the handler
    gets the node and returns a ``manifold3d.Manifold``, evaluating children through
    :func:`solid_of_unchecked` (which caches).  Lookup follows the MRO, so a subclass uses its
    base's handler unless it registers its own.

    Parameters
    ----------
    node : Body

    Returns
    -------
    manifold3d.Manifold

    Raises
    ------
    InputError
        For an object whose type has no handler.
    """
    if isinstance(node, n.Body) and _load_more_handlers():
        return mesh_handler(node)
    raise InputError(f"expected a dqcad Body node, got {type(node).__name__}")


def _load_more_handlers() -> bool:
    """Register the mirror, scale and polyhedron handlers; False when they already are.

    Their node types live in modules (:mod:`dqcad.bodies.transforms`,
    :mod:`dqcad.bodies.solids`) that a sweep written to STL never imports, so their handlers
    load on the first node that no loaded handler takes.
    """
    if "dqcad.kernels.mesh_transforms" in sys.modules:
        return False
    import dqcad.kernels.mesh_transforms  # noqa: F401  (registers its handlers)

    return True


def _affine(matrix: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(matrix[:3, :4], dtype=np.float64)


@mesh_handler.register(n.Box)
def _box(node: n.Box) -> manifold3d.Manifold:
    import manifold3d

    return manifold3d.Manifold.cube(node.size, node.center)


@mesh_handler.register(n.Cylinder)
def _cylinder(node: n.Cylinder) -> manifold3d.Manifold:
    import manifold3d

    return manifold3d.Manifold.cylinder(node.h, node.r, node.r, node.segments, node.center)


@mesh_handler.register(n.Sphere)
def _sphere(node: n.Sphere) -> manifold3d.Manifold:
    import manifold3d

    return manifold3d.Manifold.sphere(node.r, node.segments)


_OPERATIONS = {n.Union: "Add", n.Difference: "Subtract", n.Intersection: "Intersect"}


@mesh_handler.register(n.Union)
@mesh_handler.register(n.Difference)
@mesh_handler.register(n.Intersection)
def _boolean(node: n.Union | n.Difference | n.Intersection) -> manifold3d.Manifold:
    import manifold3d

    parts = [solid_of_unchecked(child) for child in node.children]
    kind = next(op for cls, op in _OPERATIONS.items() if isinstance(node, cls))  # subclasses too
    return manifold3d.Manifold.batch_boolean(parts, getattr(manifold3d.OpType, kind))


@mesh_handler.register(n.Moved)
def _moved(node: n.Moved) -> manifold3d.Manifold:
    return solid_of_unchecked(node.child).transform(_affine(node.matrix))


@mesh_handler.register(n.MeshLeaf)
def _mesh_leaf(node: n.MeshLeaf) -> manifold3d.Manifold:
    if node.manifold is not None:
        return node.manifold
    return manifold_from_triangles(node.vertices, node.faces, "Body.from_mesh", user_input=True)


@mesh_handler.register(n.ShapeLeaf)
def _shape_leaf(node: n.ShapeLeaf) -> manifold3d.Manifold:
    # The B-rep kernel (build123d/OCP) is loaded only when a B-rep leaf is met.
    from dqcad.kernels import brep

    vertices, faces = brep.mesh_of_shape(node.shape, node.tolerance)
    return manifold_from_triangles(
        np.asarray(vertices), np.asarray(faces), "the tessellated build123d shape"
    )


@mesh_handler.register(n.Sweep)
@mesh_handler.register(n.Loft)
def _swept(node: n.Sweep | n.Loft) -> manifold3d.Manifold:
    # The triangles already built and checked, when the node has them; they share every
    # vertex (an indexed mesh), so manifold3d needs no merge of its own.
    vertices, faces = closed_triangles(node) or swept_mesh(node)
    return manifold_from_triangles(vertices, faces, f"the {type(node).__name__} mesh")


@mesh_handler.register(n.Thicken)
def _thickened(node: n.Thicken) -> manifold3d.Manifold:
    # A vase is the union of closed meshes: wall + bottom plate.
    where = f"the {type(node).__name__} mesh"
    solids = [manifold_from_triangles(v, f, where) for v, f in thickened_meshes(node)]
    if len(solids) == 1:
        return solids[0]
    import manifold3d

    return manifold3d.Manifold.batch_boolean(solids, manifold3d.OpType.Add)


def solid_of_unchecked(body: n.Body) -> manifold3d.Manifold:
    """Return the cached Manifold of ``body`` (status checked; may be empty, e.g. a - a).

    Parameters
    ----------
    body : Body

    Returns
    -------
    manifold3d.Manifold

    Raises
    ------
    KernelError
        When manifold3d reports a failure for the node.
    """

    def evaluate() -> manifold3d.Manifold:
        return check_status(mesh_handler(body), f"the {type(body).__name__} node")

    return body.cached(("mesh", "manifold"), evaluate)


def shared_triangles(body: n.Body) -> tuple[np.ndarray, np.ndarray]:
    """Return the body's mesh as read-only ``(vertices (n, 3), faces (m, 3))``, cached.

    A body whose mesh is closed by construction (see :func:`direct_handler`) is not rebuilt by
    manifold3d: its triangles are checked with :func:`dqcad.measures.edge_defects` and a
    positive signed volume and returned as built. Any other body goes through its Manifold.

    Parameters
    ----------
    body : Body

    Returns
    -------
    vertices : ndarray, shape (n, 3), float64, read-only
    faces : ndarray, shape (m, 3), int64, read-only

    Raises
    ------
    KernelError
        A manifold3d failure, or a mesh built by construction that is not a closed oriented
        2-manifold (see :func:`closed_triangles`).
    GeometryError
        An empty solid, or one of no positive volume.
    """
    direct = closed_triangles(body)
    if direct is not None:
        return direct

    def compute() -> tuple[np.ndarray, np.ndarray]:
        vertices, faces = triangles_of(solid_of(body))
        vertices.flags.writeable = False
        faces.flags.writeable = False
        return vertices, faces

    return body.cached(("mesh", "triangles"), compute)


def solid_of(body: Any) -> manifold3d.Manifold:
    """Return the cached Manifold of ``body``; raise :class:`GeometryError` if it is empty.

    Raises
    ------
    GeometryError
        When the result has no volume (for example ``a - b`` with ``b`` containing ``a``, or the
        intersection of disjoint bodies): dqcad never hands out an empty solid.
    """
    if not isinstance(body, n.Body):
        raise InputError(f"expected a dqcad Body node, got {type(body).__name__}")
    result = solid_of_unchecked(body)
    if result.is_empty() or result.volume() <= 0.0:
        raise GeometryError(
            f"expected a solid with positive volume, got an empty result from the "
            f"{type(body).__name__} node (check that the operands overlap as intended)"
        )
    return result


# -- meshes closed by construction: written without a manifold3d rebuild -------------------------
@functools.singledispatch
def direct_handler(node: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """The triangles of a node whose mesh is closed by construction, or None; by node type.

    A sweep, a loft and a thickened net without a bottom plate build one closed, outward-wound
    triangle mesh from their section grids (their geometry is checked by the nodes' fold and
    overlap checks), and so does such a node moved; these meshes are written and measured
    without manifold3d. Every other node returns None and is evaluated through its Manifold.

    Parameters
    ----------
    node : Body

    Returns
    -------
    (vertices (n, 3) float64, faces (m, 3) int64) or None
    """
    return None


@direct_handler.register(n.Sweep)
@direct_handler.register(n.Loft)
def _direct_swept(node: n.Sweep | n.Loft) -> tuple[np.ndarray, np.ndarray]:
    return swept_mesh(node)


@direct_handler.register(n.Thicken)
def _direct_thickened(node: n.Thicken) -> tuple[np.ndarray, np.ndarray] | None:
    parts = thickened_meshes(node)
    return parts[0] if len(parts) == 1 else None  # a vase's plate needs a union


@direct_handler.register(n.Moved)
def _direct_moved(node: n.Moved) -> tuple[np.ndarray, np.ndarray] | None:
    inner = closed_triangles(node.child)
    if inner is None:
        return None
    vertices, faces = inner
    matrix = node.matrix
    moved = vertices @ matrix[:3, :3].T + matrix[:3, 3]
    if np.linalg.det(matrix[:3, :3]) < 0.0:
        faces = faces[:, ::-1]
    return moved, np.ascontiguousarray(faces)


def closed_triangles(body: n.Body) -> tuple[np.ndarray, np.ndarray] | None:
    """Checked, read-only triangles of a body that is closed by construction, or None (cached).

    Raises
    ------
    KernelError
        When the triangles built are not a closed, consistently oriented 2-manifold (a bug in
        the tessellation, never the user's input).
    GeometryError
        When they enclose no positive volume.
    """

    def compute() -> tuple[np.ndarray, np.ndarray] | None:
        built = direct_handler(body)
        if built is None:
            return None
        vertices = np.ascontiguousarray(built[0], dtype=np.float64)
        faces = np.ascontiguousarray(built[1], dtype=np.int64)
        where = f"the {type(body).__name__} mesh"
        defects = {k: v for k, v in edge_defects(faces, len(vertices)).items() if v}
        if defects or not np.isfinite(vertices).all():
            found = ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in defects.items())
            raise KernelError(
                f"expected a closed, consistently oriented 2-manifold for {where}, got "
                f"{found or 'non-finite vertices'}"
            )
        volume, _, smallest, _ = triangle_geometry(vertices, faces)
        extent = float((vertices.max(axis=0) - vertices.min(axis=0)).max())
        if smallest <= 1e-14 * extent**2:
            # Collapsed triangles (profile points on a revolve's axis): manifold3d removes them
            # and repairs the topology, so such a mesh takes the Manifold route.
            return None
        if not volume > 0.0:
            raise GeometryError(
                f"expected a solid with positive volume for {where}, got an empty or "
                f"inside-out mesh (volume {volume:.6g} mm^3)"
            )
        vertices.flags.writeable = False
        faces.flags.writeable = False
        return vertices, faces

    return body.cached(("mesh", "closed"), compute)


def known_edge_defects(body: n.Body, faces: np.ndarray) -> dict[str, int] | None:
    """The edge counts of ``faces`` when they are the body's checked direct mesh, else None.

    :func:`closed_triangles` runs :func:`dqcad.measures.edge_defects` on the mesh it returns
    and refuses any defect, so for those very ``faces`` every count is zero; a writer judging
    them (:func:`dqcad.measures.check_exportable`) need not count again.

    Parameters
    ----------
    body : Body
    faces : ndarray, shape (m, 3), int
        The faces about to be judged.

    Returns
    -------
    dict or None
        ``edge_defects``' counts (all zero), or None when ``faces`` is not that mesh.
    """
    direct = closed_triangles(body)
    if direct is None or direct[1] is not faces:
        return None
    return {"boundary_edges": 0, "non_manifold_edges": 0, "misoriented_edges": 0,
            "degenerate_triangles": 0}  # fmt: skip


def measures_of(body: n.Body) -> dict[str, Any]:
    """``volume`` (mm^3), ``area`` (mm^2), ``bounds`` ((6,) min then max, mm), ``triangles``.

    From the triangles in numpy for a body closed by construction, else from its Manifold.

    Parameters
    ----------
    body : Body

    Returns
    -------
    dict
        ``volume``, ``area``, ``bounds`` and ``triangles``, computed once per body.
    """

    def compute() -> dict[str, Any]:
        direct = closed_triangles(body)
        if direct is None:
            solid = solid_of(body)
            return {
                "volume": float(solid.volume()),
                "area": float(solid.surface_area()),
                "bounds": np.asarray(solid.bounding_box(), dtype=np.float64),
                "triangles": int(solid.num_tri()),
            }
        vertices, faces = direct
        return {
            "volume": signed_volume(vertices, faces),
            "area": surface_area(vertices, faces),
            "bounds": np.concatenate([vertices.min(axis=0), vertices.max(axis=0)]),
            "triangles": len(faces),
        }

    return body.cached(("mesh", "measures"), compute)
