"""The immutable Body tree: the Body protocol, CSG nodes, moved copies and interop leaves.

The primitives (:func:`box`, :func:`cylinder`, :func:`sphere`) and :func:`pattern` live in
:mod:`dqcad.bodies.primitives`; the field coercions re-exported here in
:mod:`dqcad.bodies.fields`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Hashable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

import numpy as np

from dqcad.bodies.fields import (  # noqa: F401  (re-exported: they were defined here)
    check_rigid_matrices,
    circle_segments,
    control_matrices,
    frame_matrices,
    frozen_array,
    is_frame_curve,
    matrix_of_frame,
    read_only,
)
from dqcad.errors import InputError
from dqcad.tolerances import Tolerance, as_tolerance

from ._seam import kernel

__all__ = [
    "Body",
    "Boolean",
    "Difference",
    "Intersection",
    "MeshLeaf",
    "Moved",
    "ShapeLeaf",
    "Union",
    "NodeFrames",
]


T = TypeVar("T")


@dataclass(frozen=True)
class NodeFrames:
    """The frames a node is built from, for drawing (``dqcad render --frames``).

    Attributes
    ----------
    control : (n, 4, 4) float
        Control frames (of a FrameCurve or FrameNet, or a loft's given frames); may be empty.
    samples : (k, 4, 4) or (ku, kv, 4, 4) float
        The sampled frames the mesh was built on; may be empty.
    closed : bool or (bool, bool)
        Whether the sampled path (or net, per direction) wraps.
    shape : tuple of int or None
        ``(nu, nv)`` when ``control`` is a flattened net, else None.
    """

    control: np.ndarray
    samples: np.ndarray
    closed: bool | tuple[bool, bool]
    shape: tuple[int, ...] | None = None


@dataclass(frozen=True, eq=False)
class Body:
    """An immutable solid described as a tree; kernels evaluate it lazily and cache the result.

    Combine bodies with ``a + b`` (union), ``a - b`` (difference) and ``a & b`` (intersection);
    place them with :meth:`moved`. Equality is identity: two separately built bodies are
    different descriptions even when they describe the same solid.

    Every node class checks and freezes its fields at construction (arrays are read-only
    copies) and offers the node protocol: :attr:`children`, :meth:`walk`, :meth:`placements`,
    :meth:`cached` and :meth:`node_frames`. Build bodies with the factories
    (:func:`dqcad.box`, :func:`dqcad.sweep`, ...); ``Body`` itself has no fields.

    Attributes
    ----------
    children : tuple of Body
        The nodes this node is built from (leaves have none; ``Moved`` has its one child).

    Examples
    --------
    >>> import dqcad
    >>> plate = dqcad.box((20, 20, 2)) - dqcad.cylinder(3, 10).moved(dqcad.frame((10, 10, -1)))
    >>> [type(node).__name__ for node in plate.walk()]
    ['Difference', 'Box', 'Moved', 'Cylinder']
    """

    #: The nodes this node is built from (leaves have none; ``Moved`` has its one child).
    children: ClassVar[tuple[Body, ...]] = ()

    # -- the node protocol ---------------------------------------------------------------------
    def walk(self) -> Iterator[Body]:
        """Yield this node and every node below it, depth first, children in order.

        Yields
        ------
        Body
        """
        for node, _ in self.placements():
            yield node

    def placements(self) -> Iterator[tuple[Body, np.ndarray]]:
        """Yield ``(node, placement (4, 4))`` for this node and every node below it.

        The placement composes the matrices of the ``Moved`` nodes above a node (the identity at
        the root); the order is that of :meth:`walk`.

        Yields
        ------
        node : Body
        placement : ndarray, shape (4, 4)
            Where the node's own coordinates sit in the root's.
        """
        stack: list[tuple[Body, np.ndarray]] = [(self, np.eye(4))]
        while stack:
            node, placement = stack.pop()
            yield node, placement
            inner = placement @ node.matrix if isinstance(node, Moved) else placement
            stack.extend((child, inner) for child in reversed(node.children))

    def cached(self, key: Hashable, compute: Callable[[], T]) -> T:
        """Return the kernel result stored under ``key``, computing and storing it once.

        Kernels keep what they evaluate with the node through this method (for example
        ``("manifold",)`` or ``("brep", chordal)``); the store is invisible to the node's fields,
        repr and equality, and the node's description never changes, so results stay valid.

        Parameters
        ----------
        key : hashable
            Which result (kernels prefix their own name).
        compute : callable () -> object
            Called once, when ``key`` is not stored yet.
        """
        # A frozen dataclass forbids attribute assignment, not its own __dict__.
        store = self.__dict__.setdefault("_kernel_results", {})
        if key not in store:
            store[key] = compute()
        return store[key]

    def node_frames(self) -> NodeFrames | None:
        """The frames this node (not its children) is built from, or None (primitives, CSG).

        Returns
        -------
        NodeFrames or None
            Control and sampled frames of a sweep, loft or thickened net, for drawing.
        """
        return None

    def _sampling_info(self) -> dict[str, Any]:
        return {}

    # -- kernel results -----------------------------------------------------------------------
    def mesh(self) -> Any:
        """Return the manifold3d ``Manifold`` of this body (built once, cached).

        Returns
        -------
        manifold3d.Manifold

        Raises
        ------
        KernelError
            When manifold3d reports a failure.
        GeometryError
            When the result is empty (e.g. a difference that removes everything).
        """
        return kernel("mesh").solid_of(self)

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the body's triangle mesh, faces wound outward.

        Returns
        -------
        vertices : ndarray, shape (n, 3), float64, mm
        faces : ndarray, shape (m, 3), int64
            Indices into ``vertices``, counter-clockwise seen from outside (copies: yours to
            change).

        Raises
        ------
        KernelError, GeometryError
            As :meth:`mesh`.
        """
        vertices, faces = self._cached_triangles()
        return vertices.copy(), faces.copy()

    def _cached_triangles(self) -> tuple[np.ndarray, np.ndarray]:
        # Shared, read-only arrays for writers inside dqcad; users get copies.
        return kernel("mesh").shared_triangles(self)

    @property
    def volume(self) -> float:
        """Enclosed volume in mm^3 of the triangle mesh."""
        return float(kernel("mesh").measures_of(self)["volume"])

    @property
    def area(self) -> float:
        """Surface area in mm^2 of the triangle mesh."""
        return float(kernel("mesh").measures_of(self)["area"])

    @property
    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds ``(min (3,), max (3,))`` in mm."""
        box = kernel("mesh").measures_of(self)["bounds"]
        return box[:3].copy(), box[3:].copy()

    @property
    def triangle_count(self) -> int:
        """Number of triangles of the mesh."""
        return int(kernel("mesh").measures_of(self)["triangles"])

    def info(self) -> dict[str, Any]:
        """Return a JSON-friendly summary: node type, sampling counts, triangles, volume.

        Returns
        -------
        dict
            ``type`` (the node class), the node's sampling (``samples``, ``segments``,
            ``chordal_tolerance``, ... for sweep-like nodes; ``segments`` for cylinders and
            spheres), ``triangles``, ``volume`` (mm^3), ``area`` (mm^2) and ``bounding_box``
            (``[min, max]`` lists, mm).

        Examples
        --------
        >>> import dqcad
        >>> info = dqcad.box(10).info()
        >>> info["type"], info["volume"], info["triangles"]
        ('Box', 1000.0, 12)
        """
        lo, hi = self.bounding_box
        summary: dict[str, Any] = {"type": type(self).__name__}
        summary.update(self._sampling_info())
        summary.update(
            triangles=self.triangle_count,
            volume=self.volume,
            area=self.area,
            bounding_box=[lo.tolist(), hi.tolist()],
        )
        return summary

    # -- output and interop --------------------------------------------------------------------
    def _repr_html_(self) -> str:
        """The body in a notebook cell: the dqcad viewer, self-contained (see dqcad.viewer)."""
        return kernel("viewer").body_html(self)

    def export(self, path: str | os.PathLike[str], **options: Any) -> None:
        """Write this body to ``path``; the suffix picks the format (see :func:`dqcad.export`).

        Parameters
        ----------
        path : str or os.PathLike
            ``.stl``, ``.3mf``, ``.obj``, ``.glb`` (mesh) or ``.step``, ``.stp``, ``.brep`` (B-rep).
        **options
            Passed to :func:`dqcad.export` (``tolerance``, ``format``).

        Raises
        ------
        ExportError
            Unknown suffix, missing directory or a failed write (no partial file is left).
        MissingDependencyError
            STEP/BREP without the ``step`` extra.
        KernelError
            When a kernel cannot build the body (e.g. a Möbius seam as STEP).
        """
        kernel("export").export(self, path, **options)

    def to_build123d(self, tolerance: float | None = None) -> Any:
        """Return this body as a build123d shape (needs ``pip install dqcad[step]``).

        Parameters
        ----------
        tolerance : float, mm, optional
            Chordal tolerance of the fitted B-spline faces; the tolerance in force by default.

        Returns
        -------
        build123d.Shape
            A closed solid.

        Raises
        ------
        MissingDependencyError
            Without build123d.
        KernelError
            When the body has no B-rep (a mesh-only leaf, a Möbius seam) or OCP fails.
        """
        return kernel("brep").to_build123d(self, tolerance)

    def to_cadquery(self, tolerance: float | None = None) -> Any:
        """Return this body as a CadQuery Workplane (needs ``pip install dqcad[cadquery]``).

        Parameters
        ----------
        tolerance : float, mm, optional
            Chordal tolerance of the fitted B-spline faces.

        Returns
        -------
        cadquery.Workplane

        Raises
        ------
        MissingDependencyError
            Without CadQuery.
        KernelError
            As :meth:`to_build123d`.
        """
        return kernel("brep").to_cadquery(self, tolerance)

    @staticmethod
    def from_cadquery(workplane: Any, tolerance: float | None = None) -> ShapeLeaf:
        """Wrap a CadQuery Workplane or Shape as a leaf (through its OCP shape).

        Parameters
        ----------
        workplane : cadquery.Workplane or cadquery.Shape
        tolerance : float, mm, optional
            Chordal tolerance of the leaf's tessellation for the mesh formats.

        Returns
        -------
        ShapeLeaf

        Raises
        ------
        MissingDependencyError
            Without CadQuery.
        InputError
            For an object that is not a CadQuery shape.
        """
        return kernel("brep").from_cadquery(workplane, tolerance)

    @staticmethod
    def from_build123d(shape: Any, tolerance: float | None = None) -> ShapeLeaf:
        """Wrap a build123d (or OCP) shape as a leaf; its mesh is the shape's tessellation.

        Parameters
        ----------
        shape : build123d.Shape or OCP TopoDS_Shape
            A closed solid (or a compound of them).
        tolerance : float, mm, optional
            Chordal tolerance of the tessellation; the tolerance in force by default.

        Returns
        -------
        ShapeLeaf

        Raises
        ------
        InputError
            For None or an object that is not a shape.
        GeometryError
            For a shape without a closed solid (a bare Face, a wire).
        """
        if shape is None:
            raise InputError("expected a build123d shape for Body.from_build123d, got None")
        return kernel("brep").from_build123d(shape, tolerance)

    @staticmethod
    def from_mesh(vertices: Any, faces: Any) -> MeshLeaf:
        """Wrap a closed triangle mesh (``(n, 3)`` vertices, ``(m, 3)`` faces) as a mesh-only leaf.

        The mesh is checked to be a closed oriented 2-manifold with positive volume here;
        mesh-only leaves cannot be written as STEP.

        Parameters
        ----------
        vertices : array_like, shape (n, 3), mm
            At least 4 finite points.
        faces : array_like, shape (m, 3), int
            At least 4 triangles, indices into ``vertices``, counter-clockwise seen from outside.

        Returns
        -------
        MeshLeaf

        Raises
        ------
        InputError
            Arrays of the wrong shape or type, non-finite vertices, indices out of range.
        GeometryError
            When the triangles do not close into a consistently oriented solid (the message
            gives manifold3d's status), or when closed shells cross or one is wound inside out
            outside any other.

        Examples
        --------
        >>> import dqcad
        >>> v = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
        >>> f = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
        >>> round(dqcad.Body.from_mesh(v, f).volume, 12)
        0.166666666667
        """
        leaf = MeshLeaf(vertices, faces, None)
        leaf.mesh()
        return leaf

    @staticmethod
    def from_manifold(manifold: Any) -> MeshLeaf:
        """Wrap a manifold3d ``Manifold`` as a mesh-only leaf (checked, non-empty).

        Parameters
        ----------
        manifold : manifold3d.Manifold

        Returns
        -------
        MeshLeaf

        Raises
        ------
        InputError
            For an object that is not a Manifold.
        KernelError
            For a Manifold whose status reports a failure.
        GeometryError
            For an empty Manifold, one of no positive volume, or one whose closed shells cross
            or have one wound inside out outside any other.
        """
        leaf = MeshLeaf(None, None, kernel("mesh").check_manifold(manifold, "Body.from_manifold"))
        leaf.mesh()
        return leaf

    # -- operators -----------------------------------------------------------------------------
    def _other(self, other: Any, op: str) -> Body:
        if not isinstance(other, Body):
            raise InputError(
                f"expected a dqcad Body on both sides of '{op}', got {type(other).__name__}"
            )
        return other

    def __add__(self, other: Any) -> Body:
        other = self._other(other, "+")
        return Union(_flatten(Union, (self, other)))

    def __sub__(self, other: Any) -> Body:
        other = self._other(other, "-")
        if isinstance(self, Difference):
            return Difference((*self.children, other))
        return Difference((self, other))

    def __and__(self, other: Any) -> Body:
        other = self._other(other, "&")
        return Intersection(_flatten(Intersection, (self, other)))

    def __radd__(self, other: Any) -> Body:
        # sum(bodies) starts from 0; accept that one case so sum() works.
        if isinstance(other, int) and other == 0:
            return self
        return self._other(other, "+") + self

    def moved(self, frame: Any) -> Body:
        """Return this body placed by ``frame`` (a DualQuaternion or a (4, 4) rigid matrix).

        The body is placed as if its origin frame were ``frame``; moving a moved body composes
        the two placements into one node.

        Parameters
        ----------
        frame : DualQuaternion, shape (), or array_like, shape (4, 4)
            A rigid transform (lengths in mm).

        Returns
        -------
        Moved

        Raises
        ------
        InputError
            A batch of frames, or a matrix that is not rigid.

        Examples
        --------
        >>> import dqcad
        >>> lo, hi = dqcad.box(10).moved(dqcad.frame((5, 0, 0))).bounding_box
        >>> lo.tolist(), hi.tolist()
        ([5.0, 0.0, 0.0], [15.0, 10.0, 10.0])
        """
        matrix = matrix_of_frame(frame, "Body.moved")
        if isinstance(self, Moved):
            return Moved(self.child, matrix @ self.matrix)
        return Moved(self, matrix)

    def translated(self, x: Any = 0.0, y: float = 0.0, z: float = 0.0) -> Body:
        """This body moved by ``(x, y, z)`` mm (or one (3,) vector as ``x``).

        Parameters
        ----------
        x : float or array_like, shape (3,), mm
        y, z : float, mm

        Returns
        -------
        Body

        Raises
        ------
        InputError
            Non-finite values, or a vector ``x`` together with ``y``/``z``.

        Examples
        --------
        >>> import dqcad
        >>> dqcad.box(2).translated(10, 0, 0).bounding_box[0].tolist()
        [10.0, 0.0, 0.0]
        """
        from dqcad.dsl.frames import translate

        return self.moved(translate(x, y, z))

    def rotated(self, rx: float = 0.0, ry: float = 0.0, rz: float = 0.0) -> Body:
        """This body turned about the origin by ``rx, ry, rz`` degrees.

        The angles are about the fixed X, then Y, then Z axes (extrinsic ``"xyz"``, as
        :func:`dqcad.frame`'s ``rotate``).

        Parameters
        ----------
        rx, ry, rz : float, degrees

        Returns
        -------
        Body

        Raises
        ------
        InputError
            Non-finite angles.
        """
        from dqcad.dsl.frames import frame

        return self.moved(frame(rotate=(rx, ry, rz)))

    def mirrored(self, normal: Any) -> Body:
        """This body reflected in the plane through the origin with ``normal`` (3,).

        The result is kept outward-facing in both kernels: ``body.mirrored((1, 0, 0))`` maps x
        to -x.

        Parameters
        ----------
        normal : array_like, shape (3,)
            Normal of the mirror plane, any non-zero length.

        Returns
        -------
        Body

        Raises
        ------
        InputError
            A zero or non-finite normal.

        Examples
        --------
        >>> import dqcad
        >>> dqcad.box(2).mirrored((1, 0, 0)).bounding_box[0].tolist()
        [-2.0, 0.0, 0.0]
        """
        from dqcad.bodies.transforms import Mirrored

        return Mirrored(self, normal)

    def scaled(self, s: Any) -> Body:
        """This body scaled about the origin by ``s`` (one factor) or ``(sx, sy, sz)``, all > 0.

        Exact in B-rep: ``gp_Trsf`` when uniform, ``gp_GTrsf`` otherwise.

        Parameters
        ----------
        s : float or array_like, shape (3,)
            Positive factors.

        Returns
        -------
        Body

        Raises
        ------
        InputError
            A factor that is not a positive finite number, or another shape.

        Examples
        --------
        >>> import dqcad
        >>> dqcad.box(1).scaled((2, 3, 4)).volume
        24.0
        """
        from dqcad.bodies.transforms import Scaled, scale_factors

        return Scaled(self, scale_factors(s))


def _flatten(kind: type, items: Iterable[Body]) -> tuple[Body, ...]:
    out: list[Body] = []
    for item in items:
        if type(item) is kind:
            out.extend(item.children)
        else:
            out.append(item)
    return tuple(out)


def _set(node: Body, name: str, value: Any) -> None:
    """Store a checked value on a frozen node (only from the node's own ``__post_init__``)."""
    object.__setattr__(node, name, value)


def _children(node: Body, children: Any) -> tuple[Body, ...]:
    name = type(node).__name__
    if isinstance(children, Body) or not isinstance(children, tuple | list):
        raise InputError(
            f"expected a tuple of Body children for {name}, got {type(children).__name__}"
        )
    for index, child in enumerate(children):
        if not isinstance(child, Body):
            raise InputError(
                f"expected a Body as child {index} of {name}, got {type(child).__name__}"
            )
    if not children:
        raise InputError(f"expected at least one child for {name}, got none")
    return tuple(children)


@dataclass(frozen=True, eq=False)
class Boolean(Body):
    """A Boolean combination of ``children`` (at least one Body); see its three subclasses.

    Parameters
    ----------
    children : tuple of Body
        The operands, at least one.

    Raises
    ------
    InputError
        No children, or a child that is not a Body.
    """

    children: tuple[Body, ...]

    def __post_init__(self) -> None:
        _set(self, "children", _children(self, self.children))


@dataclass(frozen=True, eq=False)
class Union(Boolean):
    """The union of ``children``."""


@dataclass(frozen=True, eq=False)
class Difference(Boolean):
    """``children[0]`` minus every later child."""


@dataclass(frozen=True, eq=False)
class Intersection(Boolean):
    """The intersection of ``children``."""


@dataclass(frozen=True, eq=False)
class Moved(Body):
    """``child`` placed by the rigid (4, 4) ``matrix`` (stored as a read-only copy).

    Parameters
    ----------
    child : Body
    matrix : array_like, shape (4, 4)
        A rigid homogeneous transform (lengths in mm).

    Raises
    ------
    InputError
        A child that is not a Body, or a matrix that is not one rigid (4, 4) transform.
    """

    child: Body
    matrix: np.ndarray

    def __post_init__(self) -> None:
        if not isinstance(self.child, Body):
            raise InputError(f"expected a Body as the child of Moved, got {type(self.child)}")
        matrix = check_rigid_matrices(self.matrix, "Moved matrix")
        if matrix.shape != (4, 4):
            raise InputError(f"expected one (4, 4) matrix for Moved, got shape {matrix.shape}")
        _set(self, "matrix", frozen_array(matrix))

    @property
    def children(self) -> tuple[Body, ...]:  # type: ignore[override]
        """``(child,)``."""
        return (self.child,)


@dataclass(frozen=True, eq=False)
class MeshLeaf(Body):
    """A mesh-only leaf: triangles ``vertices (n, 3)``/``faces (m, 3)`` or a ready ``manifold``.

    The arrays are checked (shape, finite, indices in range) and stored as read-only copies;
    whether they close into a solid is the mesh kernel's check, on first evaluation. Made by
    :meth:`Body.from_mesh` and :meth:`Body.from_manifold`.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), mm, or None
    faces : array_like, shape (m, 3), int, or None
    manifold : manifold3d.Manifold, optional
        Instead of the triangles.

    Raises
    ------
    InputError
        Both forms, or malformed triangles.
    """

    vertices: np.ndarray | None
    faces: np.ndarray | None
    manifold: Any = None

    def __post_init__(self) -> None:
        if self.manifold is not None:
            if self.vertices is not None or self.faces is not None:
                raise InputError("expected either triangles or a manifold for MeshLeaf, got both")
            return
        v = np.asarray(self.vertices, dtype=np.float64)
        f = np.asarray(self.faces)
        if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4:
            raise InputError(f"expected (n >= 4, 3) vertices for Body.from_mesh, got {v.shape}")
        if not np.isfinite(v).all():
            raise InputError("expected finite vertices for Body.from_mesh, got NaN/inf")
        if f.ndim != 2 or f.shape[1] != 3 or len(f) < 4 or not np.issubdtype(f.dtype, np.integer):
            raise InputError(
                f"expected (m >= 4, 3) integer faces for Body.from_mesh, got {f.shape} {f.dtype}"
            )
        if f.min() < 0 or f.max() >= len(v):
            raise InputError(
                f"expected face indices in [0, {len(v) - 1}] for Body.from_mesh, "
                f"got [{f.min()}, {f.max()}]"
            )
        _set(self, "vertices", frozen_array(v))
        _set(self, "faces", frozen_array(f, np.int64))


@dataclass(frozen=True, eq=False)
class ShapeLeaf(Body):
    """A build123d/OCP shape; the mesh kernel tessellates it with ``tolerance``.

    Made by :meth:`Body.from_build123d` and :meth:`Body.from_cadquery`.

    Parameters
    ----------
    shape : build123d.Shape or OCP TopoDS_Shape
    tolerance : Tolerance
        Tessellation tolerance for the mesh formats.

    Raises
    ------
    InputError
        A missing shape or a bad tolerance.
    """

    shape: Any
    tolerance: Tolerance

    def __post_init__(self) -> None:
        if self.shape is None:
            raise InputError("expected a build123d shape for ShapeLeaf, got None")
        _set(self, "tolerance", as_tolerance(self.tolerance, "ShapeLeaf tolerance"))
