"""Readable frame constructors in millimetres and degrees, all returning DualQuaternion."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from dqcad.algebra import DualQuaternion, as_dual_quaternion_array
from dqcad.errors import DqcadError, InputError

#: Direction and up vectors shorter than this (mm, or unitless) count as zero.
ZERO_LENGTH = 1e-12

#: ``look_at`` refuses an up vector within this angle (degrees) of the direction.
PARALLEL_ANGLE = 1e-6


def check_vector(value: Any, name: str) -> np.ndarray:
    """Return ``value`` as a finite (3,) float vector or raise :class:`InputError`.

    Parameters
    ----------
    value : array_like, shape (3,)
    name : str
        What the vector is, for the error message.

    Returns
    -------
    ndarray, shape (3,)

    Raises
    ------
    InputError
        For a non-numeric value, another shape, or NaN/inf components.
    """
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected a 3D vector (x, y, z) for {name}, got {value!r}") from None
    if v.shape != (3,):
        raise InputError(f"expected a 3D vector (x, y, z) for {name}, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise InputError(f"expected finite components for {name}, got {v.tolist()}")
    return v


def check_angle(value: Any, name: str) -> float:
    """Return ``value`` as a finite float (degrees) or raise :class:`InputError`.

    Parameters
    ----------
    value : float
    name : str
        What the angle is, for the error message.

    Returns
    -------
    float

    Raises
    ------
    InputError
        For a value that is not a finite number.
    """
    try:
        a = float(value)
    except (TypeError, ValueError):
        raise InputError(f"expected an angle in degrees for {name}, got {value!r}") from None
    if not math.isfinite(a):
        raise InputError(f"expected a finite angle in degrees for {name}, got {value!r}")
    return a


def _unit(v: np.ndarray, name: str) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if not n > ZERO_LENGTH:
        raise InputError(f"expected a non-zero {name}, got {v.tolist()}")
    return v / n


def frame(
    position: Any = (0.0, 0.0, 0.0),
    rotate: Any = None,
    axis: Any = None,
    angle: float = 0.0,
) -> DualQuaternion:
    """A frame at ``position`` (mm), rotated by Euler angles or about an axis (degrees).

    Parameters
    ----------
    position : (3,) mm
        Where the frame's origin goes.
    rotate : (rx, ry, rz) degrees, optional
        Rotations about the fixed X, then Y, then Z axes (extrinsic "xyz", like OpenSCAD's
        ``rotate([rx, ry, rz])``).
    axis : (3,), optional
        Rotate by ``angle`` degrees about this direction through the frame's origin (right-hand
        rule). Give ``rotate`` or ``axis``, not both.
    angle : float, degrees

    Returns
    -------
    DualQuaternion, shape ()
        The pose ``x -> R x + position``.

    Examples
    --------
    >>> import dqcad
    >>> f = dqcad.frame((10, 0, 0), rotate=(0, 0, 90))
    >>> f.transform_points([1.0, 0.0, 0.0]).round(12).tolist()
    [10.0, 1.0, 0.0]
    """
    p = check_vector(position, "frame position")
    if rotate is not None and axis is not None:
        raise InputError("expected either rotate=(rx, ry, rz) or axis= with angle=, got both")
    if rotate is not None:
        r = check_vector(rotate, "frame rotate (rx, ry, rz) in degrees")
        rot = DualQuaternion.from_euler("xyz", r, degrees=True)
    elif axis is not None:
        ax = _unit(check_vector(axis, "frame axis"), "rotation axis")
        rot = DualQuaternion.from_axis_angle(ax, check_angle(angle, "frame angle"), degrees=True)
    else:
        if check_angle(angle, "frame angle") != 0.0:
            raise InputError(f"angle={angle} needs axis= (the direction to rotate about)")
        rot = DualQuaternion.identity()
    return DualQuaternion.from_translation(p) * rot


def translate(x: Any = 0.0, y: float = 0.0, z: float = 0.0) -> DualQuaternion:
    """A pure translation by ``(x, y, z)`` mm; ``translate((x, y, z))`` also works.

    Parameters
    ----------
    x : float or array_like, shape (3,)
        The x offset in mm, or the whole vector ``(x, y, z)``.
    y, z : float
        The y and z offsets in mm (only with a number ``x``).

    Returns
    -------
    DualQuaternion, shape ()

    Raises
    ------
    InputError
        For non-finite values, or a vector ``x`` together with ``y``/``z``.

    Examples
    --------
    >>> import dqcad
    >>> dqcad.translate(1, 2, 3).transform_points([0, 0, 0]).tolist()
    [1.0, 2.0, 3.0]
    """
    if np.ndim(x) == 1:
        if y != 0.0 or z != 0.0:
            raise InputError("expected translate(x, y, z) or translate((x, y, z)), got both forms")
        return DualQuaternion.from_translation(check_vector(x, "translation"))
    return DualQuaternion.from_translation(check_vector((x, y, z), "translation (x, y, z)"))


def _rotation(axis: tuple[float, float, float], angle: Any, name: str) -> DualQuaternion:
    return DualQuaternion.from_axis_angle(axis, check_angle(angle, name), degrees=True)


def rotate_x(angle: float) -> DualQuaternion:
    """A rotation by ``angle`` degrees about the X axis through the origin (right-handed).

    Parameters
    ----------
    angle : float, degrees

    Returns
    -------
    DualQuaternion, shape ()

    Raises
    ------
    InputError
        For an angle that is not a finite number.

    Examples
    --------
    >>> import dqcad
    >>> dqcad.rotate_x(90).transform_points([0, 1, 0]).round(12).tolist()
    [0.0, 0.0, 1.0]
    """
    return _rotation((1.0, 0.0, 0.0), angle, "rotate_x angle")


def rotate_y(angle: float) -> DualQuaternion:
    """A rotation by ``angle`` degrees about the Y axis through the origin (right-handed).

    Parameters
    ----------
    angle : float, degrees

    Returns
    -------
    DualQuaternion, shape ()

    Raises
    ------
    InputError
        For an angle that is not a finite number.

    Examples
    --------
    >>> import dqcad
    >>> dqcad.rotate_y(90).transform_points([0, 0, 1]).round(12).tolist()
    [1.0, 0.0, 0.0]
    """
    return _rotation((0.0, 1.0, 0.0), angle, "rotate_y angle")


def rotate_z(angle: float) -> DualQuaternion:
    """A rotation by ``angle`` degrees about the Z axis through the origin (right-handed).

    Parameters
    ----------
    angle : float, degrees

    Returns
    -------
    DualQuaternion, shape ()

    Raises
    ------
    InputError
        For an angle that is not a finite number.

    Examples
    --------
    >>> import dqcad
    >>> dqcad.rotate_z(90).transform_points([1, 0, 0]).round(12).tolist()
    [0.0, 1.0, 0.0]
    """
    return _rotation((0.0, 0.0, 1.0), angle, "rotate_z angle")


def rotate_about(axis: Any, angle: float, point: Any = (0.0, 0.0, 0.0)) -> DualQuaternion:
    """A rotation by ``angle`` degrees about the line through ``point`` (mm) along ``axis``.

    Parameters
    ----------
    axis : array_like, shape (3,)
        Direction of the line, any non-zero length.
    angle : float, degrees
        Right-handed about ``axis``.
    point : array_like, shape (3,), mm
        A point of the line (default the origin).

    Returns
    -------
    DualQuaternion, shape ()

    Raises
    ------
    InputError
        A zero axis or non-finite values.

    Examples
    --------
    >>> import dqcad
    >>> turn = dqcad.rotate_about((0, 0, 1), 180, point=(5, 0, 0))
    >>> (turn.transform_points([0, 0, 0]).round(12) + 0.0).tolist()
    [10.0, 0.0, 0.0]
    """
    ax = _unit(check_vector(axis, "rotation axis"), "rotation axis")
    c = check_vector(point, "rotation point")
    rot = DualQuaternion.from_axis_angle(ax, check_angle(angle, "rotation angle"), degrees=True)
    return DualQuaternion.from_translation(c) * rot * DualQuaternion.from_translation(-c)


def screw(
    angle: float,
    displacement: float,
    axis: Any = (0.0, 0.0, 1.0),
    point: Any = (0.0, 0.0, 0.0),
) -> DualQuaternion:
    """A screw motion: turn about a line while advancing along it.

    Parameters
    ----------
    angle : float, degrees
        Right-handed turn about ``axis``.
    displacement : float, mm
        Advance along ``axis`` (one turn of a spring of pitch ``p`` is ``screw(360, p)``).
    axis : array_like, shape (3,)
        Direction of the screw's line, any non-zero length (default +Z).
    point : array_like, shape (3,), mm
        A point of the line (default the origin).

    Returns
    -------
    DualQuaternion, shape ()
        Apply it to a frame with ``screw(...) * frame``.

    Raises
    ------
    InputError
        A zero axis or non-finite values.

    Examples
    --------
    >>> import dqcad
    >>> (dqcad.screw(90, 1.5) * dqcad.frame((10, 0, 0))).translation.round(12).tolist()
    [0.0, 10.0, 1.5]
    """
    ax = _unit(check_vector(axis, "screw axis"), "screw axis")
    c = check_vector(point, "screw point")
    d = check_angle(displacement, "screw displacement (mm)")
    return DualQuaternion.from_translation(d * ax) * rotate_about(ax, angle, c)


def look_at(position: Any, direction: Any, up: Any = None) -> DualQuaternion:
    """A frame at ``position`` whose Z axis points along ``direction``.

    Profiles lie in a frame's XY plane and sweeps run along its Z axis, so this is the frame a
    section at ``position`` travelling along ``direction`` needs.

    Parameters
    ----------
    position : (3,) mm
    direction : (3,) non-zero
        The frame's Z axis.
    up : (3,), optional
        The frame's Y axis is the part of ``up`` perpendicular to ``direction``. Defaults to the
        world Z axis, or the world Y axis when ``direction`` is vertical. An explicit ``up``
        parallel to ``direction`` is an error.

    Returns
    -------
    DualQuaternion, shape ()

    Raises
    ------
    InputError
        A zero direction or up vector, an ``up`` parallel to ``direction``, or non-finite
        values.

    Examples
    --------
    >>> import dqcad
    >>> f = dqcad.look_at((0, 0, 0), (1, 0, 0))
    >>> f.transform_vectors([0, 0, 1]).round(12).tolist()  # Z along the direction
    [1.0, 0.0, 0.0]
    >>> f.transform_vectors([0, 1, 0]).round(12).tolist()  # Y towards world Z
    [0.0, 0.0, 1.0]
    """
    p = check_vector(position, "look_at position")
    z = _unit(check_vector(direction, "look_at direction"), "look_at direction")
    if up is None:
        up_v = np.array([0.0, 0.0, 1.0])
        if abs(float(z @ up_v)) > math.cos(math.radians(1e-3)):
            up_v = np.array([0.0, 1.0, 0.0])
    else:
        up_v = _unit(check_vector(up, "look_at up"), "look_at up vector")
        if abs(float(z @ up_v)) > math.cos(math.radians(PARALLEL_ANGLE)):
            raise InputError(
                f"expected an up vector not parallel to the direction, got up={up_v.tolist()} "
                f"and direction={z.tolist()}"
            )
    y = up_v - float(up_v @ z) * z
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, p
    return DualQuaternion.from_matrix(m)


def frames(items: Iterable[Any] | Any) -> DualQuaternion:
    """Stack frames into a batch DualQuaternion ``(n,)``.

    Parameters
    ----------
    items : DualQuaternion (n,), array_like (n, 8) or (n, 4, 4), or a sequence whose elements are
        single frames (DualQuaternion, (8,) dual quaternions or (4, 4) matrices).

    Returns
    -------
    DualQuaternion, shape (n,), normalised.

    Raises
    ------
    InputError
        An empty sequence, an element that is not a single frame (the message names its
        index), a batch of another shape, or a non-rigid matrix.

    Examples
    --------
    >>> import dqcad
    >>> dqcad.frames([dqcad.frame((i, 0, 0)) for i in range(4)]).shape
    (4,)
    """
    if isinstance(items, DualQuaternion):
        if items.ndim != 1:
            raise InputError(f"expected a batch of frames with shape (n,), got shape {items.shape}")
        return items.normalized()
    if isinstance(items, np.ndarray) and items.ndim in (2, 3):
        return _stack_array(items)
    try:
        seq = list(items)
    except TypeError:
        raise InputError(f"expected a sequence of frames, got {type(items).__name__}") from None
    if not seq:
        raise InputError("expected at least one frame, got an empty sequence")
    rows = []
    for i, item in enumerate(seq):
        try:
            a = as_dual_quaternion_array(item, "dual quaternion values")
        except DqcadError as exc:
            raise type(exc)(f"control frame {i}: {exc}{points_hint(np.shape(item))}") from None
        except (TypeError, ValueError) as exc:
            raise InputError(f"control frame {i}: expected a frame, got {item!r} ({exc})") from None
        if a.shape != (8,):
            raise InputError(
                f"control frame {i}: expected a single frame (a DualQuaternion, 8 numbers or a "
                f"4x4 matrix), got shape {a.shape}"
            )
        rows.append(a)
    return DualQuaternion(np.stack(rows)).normalized()


def points_hint(shape: tuple[int, ...]) -> str:
    """The advice to append to a frames error when ``shape`` looks like points (..., 3).

    Parameters
    ----------
    shape : tuple of int
        The shape that arrived where frames were expected.

    Returns
    -------
    str
        ``""`` unless the last axis has 3 entries (x, y, z): then how to make frames of points.
    """
    if not shape or shape[-1] != 3:
        return ""
    return (
        " (these look like points (x, y, z), not frames: use dqcad.frame(point) for one frame, "
        "or dqcad.frames_along(points) for frames along a polyline)"
    )


def _stack_array(a: np.ndarray) -> DualQuaternion:
    if a.ndim == 3 and a.shape[1:] != (4, 4):
        raise InputError(f"expected frames with shape (n, 8) or (n, 4, 4), got {a.shape}")
    if a.ndim == 2 and a.shape[1] != 8:
        raise InputError(
            f"expected frames with shape (n, 8) or (n, 4, 4), got {a.shape}{points_hint(a.shape)}"
        )
    return DualQuaternion._trusted(as_dual_quaternion_array(a, "control frames")).normalized()
