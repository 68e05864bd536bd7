"""The immutable Body tree: primitives, CSG nodes, moved copies, patterns and interop leaves."""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Hashable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

import numpy as np

from dqcad.algebra import RIGID_FIX, DualQuaternion, rigid_defect
from dqcad.dsl.framecurve import FrameBlend, FrameCurve
from dqcad.dsl.frames import frames as stack_frames
from dqcad.dsl.frames import points_hint
from dqcad.errors import DqcadError, InputError
from dqcad.tolerances import Tolerance, as_tolerance, check_positive, check_segments

from ._seam import kernel

__all__ = [
    "Body",
    "Boolean",
    "Box",
    "Cylinder",
    "Difference",
    "Intersection",
    "MeshLeaf",
    "Moved",
    "ShapeLeaf",
    "Sphere",
    "Union",
    "box",
    "NodeFrames",
    "check_rigid_matrices",
    "circle_segments",
    "frame_matrices",
    "frozen_array",
    "is_frame_curve",
    "matrix_of_frame",
    "read_only",
    "cylinder",
    "pattern",
    "sphere",
]


T = TypeVar("T")


def frozen_array(value: Any, dtype: Any = np.float64) -> np.ndarray:
    """Return a read-only copy of ``value`` as an array of ``dtype`` (node fields are frozen).

    Parameters
    ----------
    value : array_like
    dtype : numpy dtype

    Returns
    -------
    ndarray
        A copy with ``flags.writeable`` False.
    """
    a = np.array(value, dtype=dtype)
    a.flags.writeable = False
    return a


def read_only(value: Any) -> Any:
    """A read-only view of an array (its base, maybe the caller's, stays writable); else value.

    Parameters
    ----------
    value : object

    Returns
    -------
    object
        A read-only view when ``value`` is an ndarray, else ``value`` itself.
    """
    if not isinstance(value, np.ndarray):
        return value
    view = value.view()
    view.flags.writeable = False
    return view


def check_rigid_matrices(matrices: Any, name: str) -> np.ndarray:
    """Return ``matrices`` as a float64 ``(..., 4, 4)`` array of rigid motions or raise.

    A rigid motion has a rotation block with ``R^T R = I`` and ``det R = +1`` (within 1e-6)
    and the last row ``(0, 0, 0, 1)``.

    Parameters
    ----------
    matrices : array_like, shape (..., 4, 4)
    name : str
        What the matrices are, for the message.

    Returns
    -------
    ndarray, shape (..., 4, 4)

    Raises
    ------
    InputError
        Another shape, NaN/inf, or a non-rigid matrix (the message names the first index, says
        whether it scales, shears, reflects or projects, and points at ``Body.scaled`` and
        ``Body.mirrored``).
    """
    try:
        m = np.asarray(matrices, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"expected (..., 4, 4) matrices for {name}, got {matrices!r}") from None
    if m.ndim < 2 or m.shape[-2:] != (4, 4):
        raise InputError(f"expected (..., 4, 4) matrices for {name}, got shape {m.shape}")
    flat = m.reshape(-1, 4, 4)
    bad = ~np.isfinite(flat).all(axis=(1, 2))
    if bad.any():
        raise InputError(f"expected finite matrices for {name}, got NaN/inf at index {_at(bad)}")
    defect = rigid_defect(flat)
    if defect is not None:
        index, why = defect
        raise InputError(
            f"expected rigid motions (orthonormal rotation with det +1, last row 0 0 0 1) for "
            f"{name}, got a non-rigid matrix at index {index}: {why}; {RIGID_FIX}"
        )
    return m


def _at(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


FRAMES_EXPECTED = "frames (DualQuaternions, 8 numbers or (4, 4) matrices each)"


def is_frame_curve(value: Any) -> bool:
    """True for a :class:`~dqcad.FrameCurve` (a path that samples itself).

    Parameters
    ----------
    value : object

    Returns
    -------
    bool
    """
    return isinstance(value, FrameCurve)


def frame_matrices(value: Any, where: str, expected: str = FRAMES_EXPECTED) -> np.ndarray:
    """Return frames as ``(..., 4, 4)`` float64 matrices: the one frame coercion of bodies.

    Parameters
    ----------
    value : DualQuaternion, array_like (..., 8) or (..., 4, 4), or a list
        A DualQuaternion of any batch shape; dual-quaternion numbers; homogeneous matrices;
        a list of single frames (mixing those kinds, as FrameCurve takes) or a list of rows
        of them (a frame grid).
    where : str
        What the frames are for, for error messages.
    expected : str
        What was expected, for error messages.

    Returns
    -------
    ndarray of float64, shape (..., 4, 4)
        Not checked to be rigid (see :func:`check_rigid_matrices`).

    Raises
    ------
    InputError
        For anything else; list entries are named by their index.
    """
    if isinstance(value, DualQuaternion):
        return np.asarray(value.as_matrix(), dtype=np.float64)
    try:
        a = np.asarray(value, dtype=np.float64) if value is not None else np.zeros(0)
    except (TypeError, ValueError):
        if not isinstance(value, list | tuple) or not value:
            raise InputError(f"expected {expected} for {where}, got {value!r}") from None
        if all(isinstance(item, list | tuple) for item in value):
            return _rows_of_frames(value, where, expected)
        # Messages name the control frame at fault.
        return np.asarray(stack_frames(value).as_matrix(), dtype=np.float64)
    if a.shape[-1:] == (8,):
        return np.asarray(DualQuaternion(a).as_matrix(), dtype=np.float64)
    if a.ndim >= 2 and a.shape[-2:] == (4, 4):
        return a
    raise InputError(f"expected {expected} for {where}, got shape {a.shape}{points_hint(a.shape)}")


def _rows_of_frames(rows: list | tuple, where: str, expected: str) -> np.ndarray:
    out = []
    for i, row in enumerate(rows):
        try:
            out.append(frame_matrices(row, where, expected))
        except DqcadError as exc:
            raise type(exc)(f"row {i} of {where}: {exc}") from None
    shapes = [m.shape for m in out]
    if len(set(shapes)) != 1:
        lengths = [len(m) for m in out]
        raise InputError(f"expected rows of equal length in {where}, got lengths {lengths}")
    return np.stack(out)


def matrix_of_frame(frame: Any, name: str = "frame") -> np.ndarray:
    """Return one rigid frame (a DualQuaternion, a (4, 4) matrix or an (8,) array) as (4, 4).

    Parameters
    ----------
    frame : DualQuaternion, array_like (4, 4) or array_like (8,)
    name : str
        What the frame is, for the message.

    Returns
    -------
    ndarray, shape (4, 4)

    Raises
    ------
    InputError
        A batch of frames, or a frame that is not rigid.
    """
    one = "one frame (a DualQuaternion, a (4, 4) matrix or 8 numbers)"
    m = frame_matrices(frame, name, one)
    if m.shape != (4, 4):
        raise InputError(f"expected {one} for {name}, got shape {m.shape}")
    return check_rigid_matrices(m, name)


def circle_segments(radius: float, tol: Tolerance) -> int:
    """Segments for a circle of ``radius`` so sagitta <= chordal and turn <= angular tolerance.

    The sagitta of one chord is ``r (1 - cos(pi / n))``; the chordal tolerance bounds it, the
    angular tolerance bounds ``360 / n``; at least 8 segments.

    Parameters
    ----------
    radius : float, mm
    tol : Tolerance

    Returns
    -------
    int

    Examples
    --------
    >>> import dqcad
    >>> from dqcad.bodies.tree import circle_segments
    >>> circle_segments(5.0, dqcad.Tolerance(chordal=0.02, angular=5.0))
    72
    """
    from dqcad.limits import check_limit

    chordal = min(tol.chordal, radius)
    cosine = 1.0 - chordal / radius
    by_chord = math.pi / math.acos(cosine) if cosine < 1.0 else math.inf
    by_angle = 360.0 / tol.angular
    check_limit(
        "segments",
        by_chord,
        f"a circle of radius {radius:g} mm at chordal tolerance {tol.chordal:g} mm",
        "give segments= or a coarser tolerance (dqcad.tolerance(chordal=...))",
    )
    return max(8, math.ceil(by_chord - 1e-9), math.ceil(by_angle - 1e-9))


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


def control_matrices(frames: Any) -> tuple[np.ndarray, tuple[int, ...] | None]:
    """Control frames of a FrameCurve, FrameNet or frame batch as ``(n, 4, 4)`` and net shape.

    A batch of DualQuaternions, ``(k, 8)`` numbers or ``(k, 4, 4)`` matrices (or a ``(ku, kv)``
    grid of them) is its own control; anything else gives no frames.

    Parameters
    ----------
    frames : FrameCurve, FrameNet, frame batch or anything

    Returns
    -------
    control : ndarray, shape (n, 4, 4)
        Empty ``(0, 4, 4)`` when there are none.
    shape : tuple of int or None
        ``(ku, kv)`` for a net or grid, else None.
    """
    if isinstance(frames, FrameBlend):  # a FrameCurve or FrameNet
        frames = frames.control
    try:
        m = frame_matrices(frames, "the control frames")
    except DqcadError:
        return np.zeros((0, 4, 4)), None
    shape = tuple(m.shape[:-2]) if m.ndim == 4 else None
    return m.reshape(-1, 4, 4), shape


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
            gives manifold3d's status).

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
            For an empty Manifold.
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


@dataclass(frozen=True, eq=False)
class Box(Body):
    """An axis-aligned box of ``size`` (3,) mm; corner at the origin unless ``center``.

    Parameters
    ----------
    size : (float, float, float) or float, mm
        Positive edge lengths along x, y, z (one number for a cube).
    center : bool
        Centre the box on the origin.

    Raises
    ------
    InputError
        A size of another shape, or edges that are not positive finite numbers.
    """

    size: tuple[float, float, float]
    center: bool = False

    def __post_init__(self) -> None:
        _set(self, "size", _size3(self.size))
        _set(self, "center", bool(self.center))


@dataclass(frozen=True, eq=False)
class Cylinder(Body):
    """A cylinder along Z of radius ``r`` and height ``h`` with ``segments`` around.

    Parameters
    ----------
    r, h : float, mm
        Positive radius and height.
    center : bool
        Centre the cylinder on the origin (else it stands on z = 0).
    segments : int >= 3
        Sides of the polygon around.

    Raises
    ------
    InputError
        Non-positive sizes or too few segments.
    """

    r: float
    h: float
    center: bool = False
    segments: int = 32

    def __post_init__(self) -> None:
        _set(self, "r", check_positive(self.r, "cylinder radius r"))
        _set(self, "h", check_positive(self.h, "cylinder height h"))
        _set(self, "center", bool(self.center))
        _set(self, "segments", _segments(self.segments, "cylinder segments", 3))

    def _sampling_info(self) -> dict[str, Any]:
        return {"segments": self.segments}


@dataclass(frozen=True, eq=False)
class Sphere(Body):
    """A sphere of radius ``r`` about the origin, ``segments`` around a great circle.

    Parameters
    ----------
    r : float, mm
        Positive radius.
    segments : int >= 4
        Segments around a great circle.

    Raises
    ------
    InputError
        A non-positive radius or too few segments.
    """

    r: float
    segments: int = 32

    def __post_init__(self) -> None:
        _set(self, "r", check_positive(self.r, "sphere radius r"))
        _set(self, "segments", _segments(self.segments, "sphere segments", 4))

    def _sampling_info(self) -> dict[str, Any]:
        return {"segments": self.segments}


def _segments(segments: Any, where: str, minimum: int) -> int:
    if segments is None:
        raise InputError(f"expected an integer for {where}, got None")
    return int(check_segments(segments, where, minimum))  # type: ignore[arg-type]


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


def _size3(size: Any) -> tuple[float, float, float]:
    try:
        a = np.asarray(size, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"expected a size (x, y, z) or one number for box, got {size!r}") from None
    if a.ndim == 0:
        a = np.repeat(a, 3)
    if a.shape != (3,):
        raise InputError(f"expected a size (x, y, z) or one number for box, got shape {a.shape}")
    if not np.isfinite(a).all() or (a <= 0).any():
        raise InputError(f"expected three positive finite sizes for box, got {a.tolist()}")
    return (float(a[0]), float(a[1]), float(a[2]))


def box(size: Any, center: bool = False) -> Box:
    """An axis-aligned box.

    Parameters
    ----------
    size : float or (3,) array_like
        Edge lengths in mm (one number makes a cube).
    center : bool
        Center the box on the origin instead of putting its minimum corner there.

    Examples
    --------
    >>> import dqcad
    >>> cube = dqcad.box(10)
    >>> cube.volume, cube.bounding_box[1].tolist()
    (1000.0, [10.0, 10.0, 10.0])
    >>> dqcad.box((4, 2, 1), center=True).bounding_box[0].tolist()
    [-2.0, -1.0, -0.5]
    """
    return Box(_size3(size), bool(center))


def cylinder(
    r: float,
    h: float,
    center: bool = False,
    segments: int | None = None,
    tolerance: float | Tolerance | None = None,
) -> Cylinder:
    """A cylinder along +Z (from z = 0, or centered on the origin).

    Parameters
    ----------
    r, h : float
        Radius and height in mm.
    center : bool
        Center the cylinder on the origin.
    segments : int, optional
        Number of sides; by default the chordal and angular tolerance decide.
    tolerance : float, optional
        Chordal tolerance override in mm.

    Examples
    --------
    >>> import dqcad
    >>> rod = dqcad.cylinder(5, 20, segments=64)
    >>> float(rod.bounding_box[0][2]), float(rod.bounding_box[1][2])
    (0.0, 20.0)
    """
    r = check_positive(r, "cylinder radius r")
    h = check_positive(h, "cylinder height h")
    n = check_segments(segments, "cylinder")
    if n is None:
        n = circle_segments(r, as_tolerance(tolerance))
    return Cylinder(r, h, bool(center), n)


def sphere(
    r: float, segments: int | None = None, tolerance: float | Tolerance | None = None
) -> Sphere:
    """A sphere of radius ``r`` mm centered on the origin.

    Parameters
    ----------
    r : float, mm
        Positive radius.
    segments : int >= 4, optional
        Segments around a great circle, rounded up to a multiple of 4; from the tolerance when
        not given.
    tolerance : float (chordal, mm) or Tolerance, optional
        The tolerance that chooses ``segments``; the one in force by default.

    Returns
    -------
    Sphere

    Raises
    ------
    InputError
        A non-positive radius, too few segments or a bad tolerance.

    Examples
    --------
    >>> import dqcad
    >>> ball = dqcad.sphere(10, segments=64)
    >>> abs(ball.volume - 4 / 3 * 3.141592653589793 * 1000) < 0.01 * 4189
    True
    """
    r = check_positive(r, "sphere radius r")
    n = check_segments(segments, "sphere", minimum=4)
    if n is None:
        n = circle_segments(r, as_tolerance(tolerance))
    from dqcad.limits import check_limit

    n = 4 * math.ceil(n / 4)
    check_limit("triangles", n * n, f"sphere(r={r:g}) with {n} segments", "give fewer segments")
    return Sphere(r, n)


def pattern(body: Body, frames: Any, count: int | None = None) -> Body:
    """Place copies of ``body`` at ``frames`` and return their union.

    Parameters
    ----------
    body : Body
        The body to copy; it is placed as if its origin frame were each frame.
    frames : DualQuaternion (k,), (k, 4, 4) array_like, list of frames or FrameCurve
        Where to put the copies (a list may mix DualQuaternions and (4, 4) matrices). A
        FrameCurve needs ``count``: the copies are spread evenly in its parameter (a closed
        curve does not repeat its first frame).
    count : int, optional
        Number of copies along a FrameCurve (an error with any other ``frames``).

    Examples
    --------
    >>> import dqcad
    >>> row = dqcad.pattern(dqcad.box(2), [dqcad.frame((5 * i, 0, 0)) for i in range(3)])
    >>> row.volume
    24.0
    """
    if not isinstance(body, Body):
        raise InputError(f"expected a Body to pattern, got {type(body).__name__}")
    if is_frame_curve(frames):
        if count is None or isinstance(count, bool) or not isinstance(count, int | np.integer):
            raise InputError(f"expected an integer count= to pattern along a curve, got {count!r}")
        if count < 1:
            raise InputError(f"expected count >= 1 to pattern along a curve, got {count}")
        from dqcad.limits import check_limit

        check_limit("count", int(count), f"pattern(count={count})", "place fewer copies")
        closed = bool(frames.closed)
        t = np.linspace(0.0, 1.0, int(count), endpoint=not closed)
        matrices = np.asarray(frames.evaluate(t).as_matrix(), dtype=np.float64)
    elif count is not None:
        raise InputError(
            f"count= applies to patterns along a FrameCurve, got count={count!r} with "
            f"{type(frames).__name__} frames; give one frame per copy instead"
        )
    elif isinstance(frames, DualQuaternion):
        matrices = np.asarray(frames.as_matrix(), dtype=np.float64)
    elif isinstance(frames, list | tuple) and len(frames) > 0:
        # A list like FrameCurve takes: DualQuaternions, (4, 4) matrices or 8 numbers each.
        matrices = np.stack(
            [matrix_of_frame(f, f"pattern frame {i}") for i, f in enumerate(frames)]
        )
    else:
        matrices = frames
    matrices = check_rigid_matrices(matrices, "pattern frames")
    from dqcad.limits import check_limit

    check_limit("count", len(matrices), f"pattern of {len(matrices)} frames", "use fewer frames")
    if matrices.ndim == 2:
        matrices = matrices[None]
    if matrices.ndim != 3 or len(matrices) == 0:
        raise InputError(f"expected (k >= 1, 4, 4) frames for pattern, got {matrices.shape}")
    copies = tuple(body.moved(m) for m in matrices)
    return copies[0] if len(copies) == 1 else Union(copies)
