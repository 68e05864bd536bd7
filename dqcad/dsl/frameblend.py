"""What FrameCurve and FrameNet share: the FrameBlend base, their checks, their samples."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from dqcad.algebra import DualQuaternion, as_dual_quaternion_array
from dqcad.dsl.frames import frames as stack_frames
from dqcad.dsl.frames import points_hint
from dqcad.errors import InputError
from dqcad.limits import count

Kind = Literal["bezier", "bspline"]


def _check_kind(kind: Any) -> str:
    if kind not in ("bezier", "bspline"):
        raise InputError(f"expected kind 'bezier' or 'bspline', got {kind!r}")
    return kind


def _check_extent(extent: Any) -> float:
    try:
        e = float(extent)
    except (TypeError, ValueError):
        raise InputError(f"expected extent as a distance in mm >= 0, got {extent!r}") from None
    if not math.isfinite(e) or e < 0.0:
        raise InputError(f"expected a finite extent >= 0 (mm), got {extent!r}")
    return e


def _check_samples(samples: Any, minimum: int, name: str = "samples") -> int:
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer):
        raise InputError(f"expected an integer {name} >= {minimum}, got {samples!r}")
    if samples < minimum:
        raise InputError(f"expected {name} >= {minimum}, got {samples}")
    from dqcad.limits import check_limit

    check_limit("samples", int(samples), f"{name}={samples}", "ask for fewer samples")
    return int(samples)


def _check_attributes(attributes: Any, shape: tuple[int, ...], what: str) -> dict[str, np.ndarray]:
    if attributes is None:
        return {}
    if not isinstance(attributes, Mapping):
        raise InputError(
            f"expected attributes as a dict name -> per-control-point values, got "
            f"{type(attributes).__name__}"
        )
    out = {}
    for name, values in attributes.items():
        if not isinstance(name, str) or not name:
            raise InputError(f"expected attribute names as non-empty strings, got {name!r}")
        try:
            a = np.array(values, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"expected numbers for attribute {name!r}, got {values!r}") from None
        if a.shape != shape:
            raise InputError(
                f"expected attribute {name!r} with one value per {what}, shape {shape}, "
                f"got shape {a.shape}"
            )
        bad = ~np.isfinite(a)
        if bad.any():
            i = np.unravel_index(int(np.flatnonzero(bad)[0]), shape)
            idx = int(i[0]) if len(i) == 1 else tuple(int(x) for x in i)
            raise InputError(
                f"expected finite values for attribute {name!r}, got {a[i]} at {what} {idx}"
            )
        a.flags.writeable = False
        out[name] = a
    return out


def _check_frames_array(frames: Any) -> np.ndarray:
    """Control frames (n,) as a normalised (n, 8) array; errors name the control frame."""
    if isinstance(frames, DualQuaternion | np.ndarray):
        try:
            a = as_dual_quaternion_array(frames, "control frames")
        except InputError as exc:
            raise InputError(f"{exc}{points_hint(np.shape(frames))}") from None
        if a.ndim != 2:
            raise InputError(
                f"expected control frames with shape (n,), got batch shape {a.shape[:-1]}"
            )
        return np.asarray(DualQuaternion._trusted(a).normalized())
    return np.asarray(stack_frames(frames))


@dataclass(frozen=True)
class CurveSamples:
    """Frames sampled along a path: a :class:`FrameCurve`, or a batch of frames given as is.

    The one samples type of paths: :meth:`FrameCurve.sample` returns it, and sweeps and lofts
    carry it through closing, refinement and tangent alignment.

    Attributes
    ----------
    t : (k,) parameters in [0, 1] (in [0, 1) for a closed curve: the last frame is not repeated)
    matrices : (k, 4, 4) homogeneous matrices of the frames
    linear : (k, 3) d origin / dt in mm per unit parameter, or None for a given batch
    closed : bool
    attributes : dict name -> (k,) interpolated attribute values
    kind : str
        Where the frames came from (``"FrameCurve"``, ``"matrices"``, ...; for messages).
    seam_turn : float
        For a closed path whose end frame is its start frame turned about its own Z axis (a
        Möbius-like seam), that angle in radians; 0 for a path that closes exactly (or is open).
    frames : DualQuaternion (k,), unit, or None when only the matrices are kept
    angular : (k, 3) world angular velocity in rad per unit parameter, or None
    """

    t: np.ndarray
    matrices: np.ndarray
    linear: np.ndarray | None
    closed: bool = False
    attributes: dict[str, np.ndarray] = field(default_factory=dict)
    kind: str = "FrameCurve"
    seam_turn: float = 0.0
    frames: DualQuaternion | None = None
    angular: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.t)

    @property
    def positions(self) -> np.ndarray:
        """Frame origins (k, 3) in mm."""
        return self.matrices[:, :3, 3]


@dataclass(frozen=True)
class NetSamples:
    """Frames sampled on a grid over a :class:`FrameNet`.

    Attributes
    ----------
    u : (ku,), v : (kv,) grid parameters (a closed direction covers [0, 1) without repeat)
    frames : DualQuaternion (ku, kv), unit
    matrices : (ku, kv, 4, 4)
    attributes : dict name -> (ku, kv)
    closed : (bool, bool)
    """

    u: np.ndarray
    v: np.ndarray
    frames: DualQuaternion
    matrices: np.ndarray
    attributes: dict[str, np.ndarray] = field(default_factory=dict)
    closed: tuple[bool, bool] = (False, False)

    @property
    def positions(self) -> np.ndarray:
        """Frame origins (ku, kv, 3) in mm."""
        return self.matrices[..., :3, 3]


class FrameBlend:
    """What FrameCurve and FrameNet share: control frames blended by a method and a kind.

    Subclasses set ``_control``, ``_method``, ``_kind``, ``_degree``, ``_closed`` and
    ``_attributes`` in their constructor.
    """

    _control: DualQuaternion
    _method: str
    _kind: str
    _degree: Any
    _closed: Any
    _attributes: dict[str, np.ndarray]

    @property
    def control(self) -> DualQuaternion:
        """Control frames, unit: (n,) for a curve, (m, n) for a net."""
        return self._control

    @property
    def method(self) -> str:
        """Interpolation method."""
        return self._method

    @property
    def kind(self) -> str:
        """``"bezier"`` or ``"bspline"``."""
        return self._kind

    @property
    def degree(self) -> Any:
        """Polynomial degree of the blend (a pair (u, v) for a net)."""
        return self._degree

    @property
    def closed(self) -> Any:
        """Periodic (closed): a bool for a curve, a pair (u, v) for a net."""
        return self._closed

    @property
    def attributes(self) -> dict[str, np.ndarray]:
        """Per-control-frame attribute values, name -> array of the control shape (read-only)."""
        return dict(self._attributes)

    def _attribute_values(self, name: str) -> np.ndarray:
        if name not in self._attributes:
            raise InputError(
                f"expected an attribute name among {sorted(self._attributes)}, got {name!r}"
            )
        return self._attributes[name]

    @staticmethod
    def _parameters(x: Any, name: str, what: str, closed: bool) -> tuple[np.ndarray, bool]:
        """Parameters as a 1-D array (and whether a scalar was given), checked in [0, 1]."""
        try:
            a = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"expected {what} in [0, 1], got {x!r}") from None
        if a.ndim > 1:
            raise InputError(f"expected {name} as a scalar or 1-D array, got shape {a.shape}")
        flat = np.atleast_1d(a)
        count("samples", flat.size, f"{flat.size:,} {what}", "evaluate fewer at a time")
        bad = ~np.isfinite(flat) if closed else ~np.isfinite(flat) | (flat < 0.0) | (flat > 1.0)
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            raise InputError(f"expected {what} in [0, 1], got {float(flat[i])!r} at index {i}")
        return flat, a.ndim == 0
