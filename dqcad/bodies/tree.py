"""The immutable Body tree: primitives, CSG nodes, moved copies, patterns and interop leaves."""

from __future__ import annotations

import importlib
import math
import os
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.errors import InputError
from dqcad.tolerances import Tolerance, resolve

__all__ = [
    "Body",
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
    "circle_segments",
    "cylinder",
    "pattern",
    "sphere",
]


def _mesh_kernel() -> Any:
    return importlib.import_module("dqcad.kernels.mesh")


def _brep_kernel() -> Any:
    return importlib.import_module("dqcad.kernels.brep")


def check_finite_positive(value: Any, name: str) -> float:
    """Return ``value`` as a float or raise :class:`InputError` naming ``name``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"expected a positive number for {name}, got {value!r}") from None
    if not math.isfinite(number) or number <= 0.0:
        raise InputError(f"expected a positive finite number for {name}, got {value!r}")
    return number


def tolerance_of(tolerance: Any) -> Tolerance:
    """The tolerance in force with an override: None, a chordal float (mm) or a Tolerance."""
    if isinstance(tolerance, Tolerance):
        return tolerance
    return resolve(tolerance)


def check_rigid_matrices(matrices: Any, name: str) -> np.ndarray:
    """Return ``matrices`` as a float64 ``(..., 4, 4)`` array of rigid motions or raise.

    A rigid motion has a rotation block with ``R^T R = I`` and ``det R = +1`` (within 1e-6) and
    the last row ``(0, 0, 0, 1)``.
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
    rot = flat[:, :3, :3]
    defect = np.abs(np.einsum("kji,kjl->kil", rot, rot) - np.eye(3)).max(axis=(1, 2))
    bottom = np.abs(flat[:, 3, :] - (0.0, 0.0, 0.0, 1.0)).max(axis=1)
    bad = (defect > 1e-6) | (bottom > 1e-12) | (np.linalg.det(rot) <= 0.0)
    if bad.any():
        raise InputError(
            f"expected rigid motions (orthonormal rotation with det +1, last row 0 0 0 1) for "
            f"{name}, got a non-rigid matrix at index {_at(bad)}; put scaling in the profile "
            f"or the sweep's scale= instead"
        )
    return m


def _at(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


def matrix_of_frame(frame: Any, name: str = "frame") -> np.ndarray:
    """Return one rigid frame (a DualQuaternion, a (4, 4) matrix or an (8,) array) as (4, 4)."""
    if hasattr(frame, "as_matrix"):
        m = np.asarray(frame.as_matrix(), dtype=np.float64)
    else:
        try:
            a = np.asarray(frame, dtype=np.float64) if frame is not None else np.zeros(0)
        except (TypeError, ValueError):
            raise InputError(
                f"expected one frame (a DualQuaternion, a (4, 4) matrix or 8 numbers) for "
                f"{name}, got {frame!r}"
            ) from None
        if a.shape == (8,):
            from dqcad.algebra import DualQuaternion

            m = DualQuaternion(a).as_matrix()
        else:
            m = a
    if m.shape != (4, 4):
        raise InputError(
            f"expected one frame (a DualQuaternion, a (4, 4) matrix or 8 numbers) for {name}, "
            f"got shape {m.shape}"
        )
    return check_rigid_matrices(m, name)


def circle_segments(radius: float, tol: Tolerance) -> int:
    """Segments for a circle of ``radius`` so sagitta <= chordal and turn <= angular tolerance.

    The sagitta of one chord is ``r (1 - cos(pi / n))``; the chordal tolerance bounds it, the
    angular tolerance bounds ``360 / n``; at least 8 segments.
    """
    chordal = min(tol.chordal, radius)
    by_chord = math.pi / math.acos(1.0 - chordal / radius)
    by_angle = 360.0 / tol.angular
    return max(8, math.ceil(by_chord - 1e-9), math.ceil(by_angle - 1e-9))


@dataclass(frozen=True, eq=False)
class Body:
    """An immutable solid described as a tree; kernels evaluate it lazily and cache the result.

    Combine bodies with ``a + b`` (union), ``a - b`` (difference) and ``a & b`` (intersection);
    place them with :meth:`moved`. Equality is identity: two separately built bodies are
    different descriptions even when they describe the same solid.
    """

    def _kernel_cache(self) -> dict[str, Any]:
        # A frozen dataclass forbids attribute assignment, not its own __dict__; the cache is
        # invisible to fields(), repr and equality.
        return self.__dict__.setdefault("_cache", {})

    # -- kernel results -----------------------------------------------------------------------
    def mesh(self) -> Any:
        """Return the manifold3d ``Manifold`` of this body (built once, cached)."""
        return _mesh_kernel().solid_of(self)

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(vertices (n, 3) float64, faces (m, 3) int64)``, faces wound outward."""
        vertices, faces = self._cached_triangles()
        return vertices.copy(), faces.copy()

    def _cached_triangles(self) -> tuple[np.ndarray, np.ndarray]:
        # Shared, read-only arrays for writers inside dqcad; users get copies.
        cache = self._kernel_cache()
        if "triangles" not in cache:
            vertices, faces = _mesh_kernel().triangles_of(self.mesh())
            vertices.flags.writeable = False
            faces.flags.writeable = False
            cache["triangles"] = (vertices, faces)
        return cache["triangles"]

    @property
    def volume(self) -> float:
        """Enclosed volume in mm^3 of the triangle mesh."""
        return float(self.mesh().volume())

    @property
    def area(self) -> float:
        """Surface area in mm^2 of the triangle mesh."""
        return float(self.mesh().surface_area())

    @property
    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds ``(min (3,), max (3,))`` in mm."""
        box = np.asarray(self.mesh().bounding_box(), dtype=np.float64)
        return box[:3].copy(), box[3:].copy()

    @property
    def triangle_count(self) -> int:
        """Number of triangles of the mesh."""
        return int(self.mesh().num_tri())

    def info(self) -> dict[str, Any]:
        """Return a JSON-friendly summary: node type, sampling counts, triangles, volume."""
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

    def _sampling_info(self) -> dict[str, Any]:
        return {}

    # -- output and interop --------------------------------------------------------------------
    def _repr_html_(self) -> str:
        """The body in a notebook cell: the dqcad viewer, self-contained (see dqcad.viewer)."""
        return importlib.import_module("dqcad.viewer").body_html(self)

    def export(self, path: str | os.PathLike[str], **options: Any) -> None:
        """Write this body to ``path``; the suffix picks the format (see :func:`dqcad.export`)."""
        importlib.import_module("dqcad.export").export(self, path, **options)

    def to_build123d(self, tolerance: float | None = None) -> Any:
        """Return this body as a build123d shape (needs ``pip install dqcad[step]``)."""
        return _brep_kernel().to_build123d(self, tolerance)

    def to_cadquery(self, tolerance: float | None = None) -> Any:
        """Return this body as a CadQuery Workplane (needs ``pip install dqcad[cadquery]``)."""
        return _brep_kernel().to_cadquery(self, tolerance)

    @staticmethod
    def from_cadquery(workplane: Any, tolerance: float | None = None) -> ShapeLeaf:
        """Wrap a CadQuery Workplane or Shape as a leaf (through its OCP shape)."""
        return _brep_kernel().from_cadquery(workplane, tolerance)

    @staticmethod
    def from_build123d(shape: Any, tolerance: float | None = None) -> ShapeLeaf:
        """Wrap a build123d (or OCP) shape as a leaf; its mesh is the shape's tessellation."""
        if shape is None:
            raise InputError("expected a build123d shape for Body.from_build123d, got None")
        return ShapeLeaf(shape, tolerance_of(tolerance))

    @staticmethod
    def from_mesh(vertices: Any, faces: Any) -> MeshLeaf:
        """Wrap a closed triangle mesh (``(n, 3)`` vertices, ``(m, 3)`` faces) as a mesh-only leaf.

        The mesh is checked to be a closed oriented 2-manifold with positive volume when it is
        first evaluated; mesh-only leaves cannot be written as STEP.
        """
        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces)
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
        leaf = MeshLeaf(v.copy(), f.astype(np.int64), None)
        leaf.mesh()
        return leaf

    @staticmethod
    def from_manifold(manifold: Any) -> MeshLeaf:
        """Wrap a manifold3d ``Manifold`` as a mesh-only leaf (checked, non-empty)."""
        kernel = _mesh_kernel()
        if type(manifold).__name__ != "Manifold":
            raise InputError(
                f"expected a manifold3d.Manifold for Body.from_manifold, got "
                f"{type(manifold).__name__}"
            )
        kernel.check_status(manifold, "Body.from_manifold")
        leaf = MeshLeaf(None, None, manifold)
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
        """Return this body placed by ``frame`` (a DualQuaternion or a (4, 4) rigid matrix)."""
        matrix = matrix_of_frame(frame, "Body.moved")
        if isinstance(self, Moved):
            return Moved(self.child, matrix @ self.matrix)
        return Moved(self, matrix)


def _flatten(kind: type, items: Iterable[Body]) -> tuple[Body, ...]:
    out: list[Body] = []
    for item in items:
        if type(item) is kind:
            out.extend(item.children)  # type: ignore[attr-defined]
        else:
            out.append(item)
    return tuple(out)


@dataclass(frozen=True, eq=False)
class Box(Body):
    """An axis-aligned box of ``size`` (3,) mm; corner at the origin unless ``center``."""

    size: tuple[float, float, float]
    center: bool = False


@dataclass(frozen=True, eq=False)
class Cylinder(Body):
    """A cylinder along Z of radius ``r`` and height ``h`` with ``segments`` around."""

    r: float
    h: float
    center: bool = False
    segments: int = 32

    def _sampling_info(self) -> dict[str, Any]:
        return {"segments": self.segments}


@dataclass(frozen=True, eq=False)
class Sphere(Body):
    """A sphere of radius ``r`` about the origin, ``segments`` around a great circle."""

    r: float
    segments: int = 32

    def _sampling_info(self) -> dict[str, Any]:
        return {"segments": self.segments}


@dataclass(frozen=True, eq=False)
class Union(Body):
    """The union of ``children``."""

    children: tuple[Body, ...]


@dataclass(frozen=True, eq=False)
class Difference(Body):
    """``children[0]`` minus every later child."""

    children: tuple[Body, ...]


@dataclass(frozen=True, eq=False)
class Intersection(Body):
    """The intersection of ``children``."""

    children: tuple[Body, ...]


@dataclass(frozen=True, eq=False)
class Moved(Body):
    """``child`` placed by the rigid (4, 4) ``matrix``."""

    child: Body
    matrix: np.ndarray


@dataclass(frozen=True, eq=False)
class MeshLeaf(Body):
    """A mesh-only leaf: triangles ``vertices (n, 3)``/``faces (m, 3)`` or a ready ``manifold``."""

    vertices: np.ndarray | None
    faces: np.ndarray | None
    manifold: Any = None


@dataclass(frozen=True, eq=False)
class ShapeLeaf(Body):
    """A build123d/OCP shape; the mesh kernel tessellates it with ``tolerance``."""

    shape: Any
    tolerance: Tolerance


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
    """
    return Box(_size3(size), bool(center))


def _segments_override(segments: Any, name: str, minimum: int = 3) -> int | None:
    if segments is None:
        return None
    if isinstance(segments, bool) or not isinstance(segments, int | np.integer):
        raise InputError(f"expected an integer segments= for {name}, got {segments!r}")
    if segments < minimum:
        raise InputError(f"expected segments >= {minimum} for {name}, got {segments}")
    return int(segments)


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
    """
    r = check_finite_positive(r, "cylinder radius r")
    h = check_finite_positive(h, "cylinder height h")
    n = _segments_override(segments, "cylinder")
    if n is None:
        n = circle_segments(r, tolerance_of(tolerance))
    return Cylinder(r, h, bool(center), n)


def sphere(
    r: float, segments: int | None = None, tolerance: float | Tolerance | None = None
) -> Sphere:
    """A sphere of radius ``r`` mm centered on the origin.

    ``segments`` (rounded up to a multiple of 4 by manifold3d) defaults from the tolerance.
    """
    r = check_finite_positive(r, "sphere radius r")
    n = _segments_override(segments, "sphere", minimum=4)
    if n is None:
        n = circle_segments(r, tolerance_of(tolerance))
    return Sphere(r, 4 * math.ceil(n / 4))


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
    """
    if not isinstance(body, Body):
        raise InputError(f"expected a Body to pattern, got {type(body).__name__}")
    if hasattr(frames, "evaluate") and hasattr(frames, "sample"):
        if count is None or isinstance(count, bool) or not isinstance(count, int | np.integer):
            raise InputError(f"expected an integer count= to pattern along a curve, got {count!r}")
        if count < 1:
            raise InputError(f"expected count >= 1 to pattern along a curve, got {count}")
        closed = bool(getattr(frames, "closed", False))
        t = np.linspace(0.0, 1.0, int(count), endpoint=not closed)
        matrices = np.asarray(frames.evaluate(t).as_matrix(), dtype=np.float64)
    elif count is not None:
        raise InputError(
            f"count= applies to patterns along a FrameCurve, got count={count!r} with "
            f"{type(frames).__name__} frames; give one frame per copy instead"
        )
    elif hasattr(frames, "as_matrix"):
        matrices = np.asarray(frames.as_matrix(), dtype=np.float64)
    elif isinstance(frames, list | tuple) and len(frames) > 0:
        # A list like FrameCurve takes: DualQuaternions, (4, 4) matrices or 8 numbers each.
        matrices = np.stack(
            [matrix_of_frame(f, f"pattern frame {i}") for i, f in enumerate(frames)]
        )
    else:
        matrices = frames
    matrices = check_rigid_matrices(matrices, "pattern frames")
    if matrices.ndim == 2:
        matrices = matrices[None]
    if matrices.ndim != 3 or len(matrices) == 0:
        raise InputError(f"expected (k >= 1, 4, 4) frames for pattern, got {matrices.shape}")
    copies = tuple(body.moved(m) for m in matrices)
    return copies[0] if len(copies) == 1 else Union(copies)
