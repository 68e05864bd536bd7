"""How body nodes take their fields: frozen arrays, frames as rigid matrices, segment counts.

The one frame coercion of bodies (:func:`frame_matrices`) and the rigidity check
(:func:`check_rigid_matrices`) live here; :mod:`dqcad.bodies.tree` re-exports these names.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dqcad.algebra import DualQuaternion, first_non_rigid
from dqcad.dsl.framecurve import FrameBlend, FrameCurve
from dqcad.dsl.frames import frames as stack_frames
from dqcad.dsl.frames import points_hint
from dqcad.errors import DqcadError, InputError
from dqcad.tolerances import Tolerance

__all__ = [
    "FRAMES_EXPECTED",
    "check_rigid_matrices",
    "circle_segments",
    "control_matrices",
    "frame_matrices",
    "frozen_array",
    "is_frame_curve",
    "matrix_of_frame",
    "read_only",
]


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

    A rigid motion has a rotation block with ``R^T R = I`` and ``det R = +1`` and the last row
    ``(0, 0, 0, 1)``, within :data:`dqcad.algebra.MATRIX_TOLERANCE`
    (:func:`dqcad.algebra.first_non_rigid`, the same test as ``DualQuaternion.from_matrix``).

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
        Another shape, NaN/inf, or a non-rigid matrix (the message names the first index and
        why, and says to put scaling in the profile or the sweep's ``scale=``).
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
    found = first_non_rigid(flat)
    if found is not None:
        raise InputError(
            f"expected rigid motions (orthonormal rotation with det +1, last row 0 0 0 1) for "
            f"{name}, got a non-rigid matrix at index {found[0]}: {found[1]}; put scaling in the "
            f"profile or the sweep's scale= instead"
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
    >>> from dqcad.bodies.fields import circle_segments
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
        max(by_chord, by_angle),
        f"a circle of radius {radius:g} mm at chordal tolerance {tol.chordal:g} mm / angular "
        f"tolerance {tol.angular:g} deg",
        "give segments= or a coarser tolerance (dqcad.tolerance(chordal=..., angular=...))",
    )
    return max(8, math.ceil(by_chord - 1e-9), math.ceil(by_angle - 1e-9))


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
