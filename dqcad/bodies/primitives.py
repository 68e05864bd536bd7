"""The primitive solids (box, cylinder, sphere) and patterns of placed copies."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.algebra import DualQuaternion
from dqcad.bodies.fields import (
    check_rigid_matrices,
    circle_segments,
    is_frame_curve,
    matrix_of_frame,
)
from dqcad.bodies.tree import Body, Union, _set
from dqcad.errors import InputError
from dqcad.tolerances import (
    Tolerance,
    as_tolerance,
    check_length,
    check_segments,
)

__all__ = ["Box", "Cylinder", "Sphere", "box", "cylinder", "pattern", "sphere"]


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
        _set(self, "r", check_length(self.r, "cylinder radius r"))
        _set(self, "h", check_length(self.h, "cylinder height h"))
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
        _set(self, "r", check_length(self.r, "sphere radius r"))
        _set(self, "segments", _segments(self.segments, "sphere segments", 4))

    def _sampling_info(self) -> dict[str, Any]:
        return {"segments": self.segments}


def _segments(segments: Any, where: str, minimum: int) -> int:
    if segments is None:
        raise InputError(f"expected an integer for {where}, got None")
    return int(check_segments(segments, where, minimum))  # type: ignore[arg-type]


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
    return tuple(check_length(x, f"box size {'xyz'[i]}") for i, x in enumerate(a.tolist()))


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
    r = check_length(r, "cylinder radius r")
    h = check_length(h, "cylinder height h")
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
    r = check_length(r, "sphere radius r")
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
