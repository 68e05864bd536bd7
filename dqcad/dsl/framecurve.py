"""FrameCurve and FrameNet: control frames with per-frame attributes, evaluated and sampled."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from dqcad.algebra import DualQuaternion, as_dual_quaternion_array
from dqcad.curves import (
    bezier_curve,
    bspline_curve,
    bspline_knots,
    check_degree,
    curve_velocity,
)
from dqcad.dsl.basis import bernstein_matrix, bspline_matrix
from dqcad.dsl.frames import frames as stack_frames
from dqcad.dsl.frames import points_hint
from dqcad.dsl.profiles import ToleranceLike, resolve_tolerance
from dqcad.dsl.sampling import initial_grid, probe_offsets, refine, refine_cells
from dqcad.errors import DqcadError, InputError
from dqcad.interpolation import check_method
from dqcad.limits import count, per_sample
from dqcad.surfaces import bezier_surface, bspline_surface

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


class FrameCurve(FrameBlend):
    """A curve of frames: control frames blended by De Casteljau (Bézier) or de Boor (B-spline).

    Parameters
    ----------
    frames : DualQuaternion (n,), array_like (n, 8) or (n, 4, 4), or a list of frames
        ``n >= 2`` control frames (normalised on input).
    method : {"sclerp", "dlb", "lerp"}
        The dual-quaternion interpolation used at every step.
    kind : {"bezier", "bspline"}
        A Bézier curve has degree ``n - 1``; a B-spline any degree below ``n``.
    degree : int, optional
        B-spline degree (default ``min(3, n - 1)``); for a Bézier curve only ``n - 1``.
    closed : bool
        A periodic B-spline through the frames cyclically: ``evaluate(0) == evaluate(1)`` with
        continuous derivatives. A closed curve must be a B-spline (``kind="bspline"``).
    attributes : dict name -> (n,), optional
        Per-control-frame scalars (``"scale"``, ``"thickness"``, ...) interpolated with the same
        basis as the frames (Bernstein or B-spline, periodic when closed).
    knots : array_like, optional
        B-spline knots, as for :func:`dqcad.bspline_curve`.

    Examples
    --------
    >>> import dqcad
    >>> c = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 50), rotate=(0, 0, 90))])
    >>> c.evaluate(0.5).translation.round(9).tolist()
    [0.0, 0.0, 25.0]
    """

    def __init__(
        self,
        frames: Any,
        method: str = "sclerp",
        kind: Kind = "bezier",
        degree: int | None = None,
        closed: bool = False,
        attributes: Mapping[str, Any] | None = None,
        knots: Any = None,
    ) -> None:
        self._method = check_method(method)
        self._kind = _check_kind(kind)
        if not isinstance(closed, bool | np.bool_):
            raise InputError(f"expected closed to be True or False, got {closed!r}")
        self._closed = bool(closed)
        if self._closed and self._kind == "bezier":
            raise InputError(
                "a closed Bézier curve cannot close smoothly; closed=True means a periodic "
                "B-spline: use kind='bspline' (the same frames become its cyclic control polygon)"
            )
        q = _check_frames_array(frames)
        n = len(q)
        if n < 2:
            raise InputError(f"expected at least 2 control frames, got {n}")
        if self._closed and n < 3:
            raise InputError(f"expected at least 3 control frames for a closed curve, got {n}")
        if self._kind == "bezier":
            if degree is not None and degree != n - 1:
                raise InputError(
                    f"a Bézier curve of {n} control frames has degree {n - 1}, got {degree}; "
                    "use kind='bspline' for a lower degree"
                )
            if knots is not None:
                raise InputError("knots= applies to kind='bspline' only")
            self._degree = n - 1
        else:
            self._degree = check_degree(
                min(3, n - 1) if degree is None else degree, n, self._closed
            )
        self._control = DualQuaternion._trusted(q)
        self._knots = None if knots is None else np.array(knots, dtype=float)
        self._attributes = _check_attributes(attributes, (n,), "control frame")
        # Validate knots once now (bspline_curve raises a clear error) rather than at first use.
        if self._kind == "bspline":
            self._raw(np.array([0.0]))

    # ---- properties ---------------------------------------------------------------------------

    @classmethod
    def through(cls, poses: Any, params: Any = None, kind: Kind = "bspline", **options: Any) -> Any:
        """A curve through every pose at ``pose_params`` (:func:`dqcad.dsl.interpolate.through`).

        Parameters
        ----------
        poses : sequence of frames or DualQuaternion (n,)
            n >= 2 poses.
        params : array_like, shape (n,), optional
            Curve parameters of the poses, strictly increasing from 0 to 1 (default: chord
            length of the origins).
        kind : {"bspline", "bezier"}
        **options
            ``method``, ``degree``, ``closed``, ``tolerance``, as for
            :func:`dqcad.dsl.interpolate.through`.

        Returns
        -------
        FrameCurve
            With ``pose_params`` and ``fit_error``.

        Examples
        --------
        >>> import numpy as np
        >>> import dqcad
        >>> poses = [dqcad.frame((10 * i, i % 2, 0), rotate=(0, 0, 20 * i)) for i in range(5)]
        >>> curve = dqcad.FrameCurve.through(poses)
        >>> bool(np.allclose(curve.evaluate(curve.pose_params).translation[2], [20, 0, 0]))
        True
        """
        from dqcad.dsl.interpolate import through

        return through(poses, params, kind, **options)

    @classmethod
    def fit(cls, poses: Any, n_control: int, **options: Any) -> Any:
        """A least-squares curve near the poses: :func:`dqcad.dsl.interpolate.fit`.

        Parameters
        ----------
        poses : sequence of frames or DualQuaternion (n,)
            ``n >= n_control`` poses.
        n_control : int
            Control frames of the fitted B-spline, ``degree < n_control <= n``.
        **options
            ``fairness``, ``params``, ``method``, ``degree``, as for
            :func:`dqcad.dsl.interpolate.fit`.

        Returns
        -------
        FrameCurve
            With ``pose_params`` and ``fit_error`` (the largest residuals).
        """
        from dqcad.dsl.interpolate import fit

        return fit(poses, n_control, **options)

    @property
    def pose_params(self) -> np.ndarray | None:
        """Parameters (n,) of the poses a ``through``/``fit`` curve was made for, else None."""
        return getattr(self, "_pose_params", None)

    @property
    def fit_error(self) -> Any:
        """How far a ``through``/``fit`` curve is from its poses (a ``PoseError``), else None."""
        return getattr(self, "_fit_error", None)

    def __len__(self) -> int:
        return len(self._control)

    def __repr__(self) -> str:
        return (
            f"FrameCurve({len(self)} frames, method={self._method!r}, kind={self._kind!r}, "
            f"degree={self._degree}, closed={self._closed}, attributes={list(self._attributes)})"
        )

    # ---- evaluation ---------------------------------------------------------------------------

    def _raw(self, t: np.ndarray) -> DualQuaternion:
        if self._kind == "bezier":
            return bezier_curve(self._control, t, method=self._method)
        return bspline_curve(
            self._control, t, self._degree, self._knots, self._closed, method=self._method
        )

    def _check_t(self, t: Any) -> tuple[np.ndarray, bool]:
        return self._parameters(t, "t", "curve parameters t", self._closed)

    def evaluate(self, t: Any) -> DualQuaternion:
        """Unit frames at ``t`` (k,) in [0, 1] (wrapping when closed).

        Parameters
        ----------
        t : float or array_like, shape (k,)
            Curve parameters in [0, 1]; any value for a closed curve (taken modulo 1).

        Returns
        -------
        DualQuaternion, shape (k,), or () for a scalar ``t``

        Raises
        ------
        InputError
            Non-finite parameters, or parameters outside [0, 1] on an open curve.

        Examples
        --------
        >>> import dqcad
        >>> c = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 10))])
        >>> c.evaluate([0, 0.5, 1]).translation[:, 2].tolist()
        [0.0, 5.0, 10.0]
        """
        tt, scalar = self._check_t(t)
        out = self._raw(tt).normalized()
        return out[0] if scalar else out

    def velocity(self, t: Any) -> tuple[np.ndarray, np.ndarray]:
        """Derivatives of the frames per unit parameter at ``t`` (k,).

        Parameters
        ----------
        t : float or array_like, shape (k,)
            Curve parameters, as for :meth:`evaluate`.

        Returns
        -------
        linear : ndarray, shape (k, 3), mm per unit t
            Velocity of the frame origin.
        angular : ndarray, shape (k, 3), radians per unit t
            World angular velocity ``w`` with ``dR/dt = [w]x R``.

        Raises
        ------
        InputError
            Parameters as for :meth:`evaluate`.

        Examples
        --------
        >>> import dqcad
        >>> c = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 10))])
        >>> linear, angular = c.velocity(0.5)
        >>> linear.round(6).tolist(), angular.round(6).tolist()
        ([0.0, 0.0, 10.0], [0.0, 0.0, 0.0])
        """
        tt, scalar = self._check_t(t)
        if self._closed:
            tt = np.mod(tt, 1.0)
        lin, ang = curve_velocity(self._raw, tt, closed=self._closed, breaks=self.breaks)
        return (lin[0], ang[0]) if scalar else (lin, ang)

    @property
    def breaks(self) -> np.ndarray | None:
        """Parameters in [0, 1] of a B-spline's distinct knots (None for a Bézier curve).

        The curve is smooth between breaks; velocities never difference across one.
        """
        if self._kind == "bezier":
            return None
        n = len(self._control)
        full = bspline_knots(n, self._degree, self._knots, self._closed)
        n_ext = n + self._degree if self._closed else n
        lo, hi = full[self._degree], full[n_ext]
        inner = full[self._degree : n_ext + 1]
        return np.unique((inner - lo) / (hi - lo))

    def attribute(self, name: str, t: Any) -> np.ndarray:
        """Attribute ``name`` at ``t`` (k,), blended with the frames' basis.

        Parameters
        ----------
        name : str
            One of the curve's ``attributes``.
        t : float or array_like, shape (k,)
            Curve parameters, as for :meth:`evaluate`.

        Returns
        -------
        ndarray, shape (k,), or a float for a scalar ``t``

        Raises
        ------
        InputError
            An unknown name (the message lists the attributes) or bad parameters.

        Examples
        --------
        >>> import dqcad
        >>> ends = [dqcad.frame(), dqcad.frame((0, 0, 10))]
        >>> c = dqcad.FrameCurve(ends, attributes={"scale": [1, 3]})
        >>> c.attribute("scale", [0, 0.5, 1]).tolist()
        [1.0, 2.0, 3.0]
        """
        values = self._attribute_values(name)
        tt, scalar = self._check_t(t)
        out = self.basis(tt) @ values
        return out[0] if scalar else out

    def basis(self, t: np.ndarray) -> np.ndarray:
        """Blending weights ``(k, n)`` of the control frames at ``t`` (k,) in [0, 1].

        Bernstein weights for a Bézier curve, the (periodic) B-spline basis otherwise; the
        attributes and lofted sections are blended with them.

        Parameters
        ----------
        t : ndarray, shape (k,)
            Checked curve parameters.

        Returns
        -------
        ndarray, shape (k, n)
            Each row sums to 1.
        """
        n = len(self._control)
        if self._kind == "bezier":
            return bernstein_matrix(n, t)
        return bspline_matrix(n, self._degree, t, self._knots, self._closed)

    # ---- sampling -----------------------------------------------------------------------------

    def sample(
        self,
        samples: int | None = None,
        tolerance: ToleranceLike = None,
        extent: float = 0.0,
        *,
        velocity: bool = True,
    ) -> CurveSamples:
        """Sample frames, velocities and attributes along the curve.

        Parameters
        ----------
        samples : int, optional
            That many uniform parameters (``>= 2``; ``>= 3`` closed). Otherwise adaptive.
        tolerance : Tolerance, float (chordal mm) or None for the tolerance in force.
        extent : float, mm
            Radius of the section carried by the frames (a sweep passes its profile's
            ``extent``): the chordal tolerance holds for points this far from the frame origin
            in the frame's XY plane, scaled by the ``"scale"`` attribute when there is one.
        velocity : bool
            Also the velocities (``linear``, ``angular``: four more curve evaluations per
            sample); False leaves them None, for a caller that needs the frames only.

        Returns
        -------
        CurveSamples

        Notes
        -----
        Adaptive sampling starts from ``8 (n - 1) + 1`` uniform parameters, bisects every
        interval whose midpoint probes leave the chord by more than the chordal tolerance or
        across which the frame turns more than the angular tolerance, then merges neighbours
        whose union still meets both against every evaluated point. Deterministic.
        """
        ext = _check_extent(extent)
        tol = resolve_tolerance(tolerance)
        if samples is not None:
            k = _check_samples(samples, 3 if self._closed else 2)
            t = np.linspace(0.0, 1.0, k, endpoint=not self._closed)
            raw = self._raw(t)
        else:
            scale = self._attributes.get("scale")

            def evaluate(tt: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
                dq = np.asarray(self._raw(tt))[:, None]
                s = None if scale is None else np.abs(self.basis(tt) @ scale)[:, None]
                return dq, s

            grid = initial_grid(len(self._control), self._closed)
            probe = refine(
                evaluate, grid, tol.chordal, math.radians(tol.angular), probe_offsets(ext)
            )
            t, dq = probe.t, probe.dq[:, 0]
            if self._closed:
                t, dq = t[:-1], dq[:-1]
            raw = DualQuaternion._trusted(dq)
            if self._closed and len(t) < 3:
                # A closed curve that barely moves still needs a triangle of frames.
                t = np.arange(3) / 3.0
                raw = self._raw(t)
        frames = raw.normalized()
        lin = ang = None
        if velocity:
            lin, ang = curve_velocity(self._raw, t, closed=self._closed, breaks=self.breaks)
        basis = self.basis(t) if self._attributes else None
        attrs = {name: basis @ vals for name, vals in self._attributes.items()}
        return CurveSamples(
            t, frames.as_matrix(), lin, self._closed, attrs, frames=frames, angular=ang
        )


#: Share of the chordal tolerance each direction of an adaptively sampled net gets.
NET_LINE_SHARE = 0.5


def _check_grid(grid: Any) -> np.ndarray:
    """A (m, n) net of frames as a normalised (m, n, 8) array."""
    if isinstance(grid, DualQuaternion | np.ndarray):
        a = as_dual_quaternion_array(grid, "control net")
        if a.ndim != 3:
            raise InputError(
                f"expected a control net of shape (m, n), got batch shape {a.shape[:-1]}"
            )
        return np.asarray(DualQuaternion._trusted(a).normalized())
    try:
        rows = list(grid)
    except TypeError:
        raise InputError(f"expected a grid (m, n) of frames, got {type(grid).__name__}") from None
    out = []
    for i, row in enumerate(rows):
        try:
            out.append(np.asarray(stack_frames(row)))
        except DqcadError as exc:
            raise type(exc)(f"row {i} of the control net: {exc}") from None
    lengths = {len(r) for r in out}
    if len(lengths) != 1:
        raise InputError(
            f"expected rows of equal length in the control net, got {[len(r) for r in out]}"
        )
    return np.stack(out)


def _pair(value: Any, name: str) -> tuple[Any, Any]:
    if isinstance(value, tuple | list):
        if len(value) != 2:
            raise InputError(f"expected {name} as one value or a pair (u, v), got {value!r}")
        return value[0], value[1]
    return value, value


class FrameNet(FrameBlend):
    """A tensor-product surface of frames over a grid (m, n) of control frames.

    Parameters
    ----------
    grid : nested lists (m rows of n frames), array_like (m, n, 8) or (m, n, 4, 4), or
        DualQuaternion (m, n). Rows run along u, columns along v.
    method : {"sclerp", "dlb", "lerp"}
    kind : {"bezier", "bspline"}
    degree : int or (int, int), optional
        B-spline degrees in u and v (default ``min(3, m - 1)``, ``min(3, n - 1)``).
    closed : bool or (bool, bool)
        Periodic in u and/or v (B-spline only): a net closed in one direction is a tube.
    attributes : dict name -> (m, n), optional
        Per-control-frame scalars blended with the same tensor-product basis.

    Notes
    -----
    ScLERP/DLB surfaces depend on the order of reduction; dqcad reduces each row at ``v`` first,
    then the resulting column at ``u`` (see :mod:`dqcad.surfaces`).

    Examples
    --------
    >>> import dqcad
    >>> grid = [[dqcad.frame((10 * i, 10 * j, 0)) for j in range(3)] for i in range(2)]
    >>> net = dqcad.FrameNet(grid)
    >>> net.shape, net.evaluate([0.5], [0.5]).translation.round(9).tolist()
    ((2, 3), [[[5.0, 10.0, 0.0]]])
    """

    def __init__(
        self,
        grid: Any,
        method: str = "sclerp",
        kind: Kind = "bezier",
        degree: Any = None,
        closed: Any = (False, False),
        attributes: Mapping[str, Any] | None = None,
    ) -> None:
        self._method = check_method(method)
        self._kind = _check_kind(kind)
        cu, cv = _pair(closed, "closed")
        for c in (cu, cv):
            if not isinstance(c, bool | np.bool_):
                raise InputError(f"expected closed as booleans (u, v), got {closed!r}")
        self._closed = (bool(cu), bool(cv))
        if self._kind == "bezier" and any(self._closed):
            raise InputError(
                "a closed Bézier net cannot close smoothly; closed=... means a periodic "
                "B-spline direction: use kind='bspline'"
            )
        q = _check_grid(grid)
        m, n = q.shape[:2]
        if m < 2 or n < 2:
            raise InputError(f"expected a control net of at least 2 x 2 frames, got {m} x {n}")
        du, dv = _pair(degree, "degree")
        if self._kind == "bezier":
            if (du is not None and du != m - 1) or (dv is not None and dv != n - 1):
                raise InputError(
                    f"a Bézier net of {m} x {n} frames has degrees ({m - 1}, {n - 1}), got "
                    f"{degree!r}; use kind='bspline' for lower degrees"
                )
            self._degree = (m - 1, n - 1)
        else:
            self._degree = (
                check_degree(min(3, m - 1) if du is None else du, m, self._closed[0], "u degree"),
                check_degree(min(3, n - 1) if dv is None else dv, n, self._closed[1], "v degree"),
            )
        self._control = DualQuaternion._trusted(q)
        self._attributes = _check_attributes(attributes, (m, n), "control frame")

    @classmethod
    def from_points(
        cls, grid: Any, closed: Any = (False, False), flip: bool = False, **options: Any
    ) -> FrameNet:
        """A net whose control frames sit on ``grid`` (m, n, 3) with Z along the surface normal.

        The frames come from :func:`dqcad.dsl.moving_frames.frames_on_points` (X along the u
        rows).

        Parameters
        ----------
        grid : array_like, shape (m, n, 3), mm
            Surface points; rows run along u.
        closed : bool or (bool, bool)
            Periodic in u and/or v.
        flip : bool
            Turn every Z to the other side of the surface.
        **options
            As for :class:`FrameNet` (``method``, ``kind``, ``degree``, ``attributes``).

        Returns
        -------
        FrameNet
        """
        from dqcad.dsl.moving_frames import frames_on_points

        return cls(frames_on_points(grid, closed, flip), closed=closed, **options)

    @property
    def shape(self) -> tuple[int, int]:
        """``(m, n)`` control frames."""
        return self._control.shape  # type: ignore[return-value]

    def __repr__(self) -> str:
        m, n = self.shape
        return (
            f"FrameNet({m} x {n} frames, method={self._method!r}, kind={self._kind!r}, "
            f"degree={self._degree}, closed={self._closed})"
        )

    def _raw(self, u: np.ndarray, v: np.ndarray) -> DualQuaternion:
        if self._kind == "bezier":
            return bezier_surface(self._control, u, v, method=self._method)
        return bspline_surface(
            self._control, u, v, self._degree, (None, None), self._closed, method=self._method
        )

    def _check_uv(self, x: Any, name: str, closed: bool) -> np.ndarray:
        return self._parameters(x, name, f"{name} parameters", closed)[0]

    def evaluate(self, u: Any, v: Any) -> DualQuaternion:
        """Unit frames on the grid ``u`` (ku,) x ``v`` (kv,).

        Parameters
        ----------
        u : float or array_like, shape (ku,)
            Parameters along the rows' direction, in [0, 1] (any value when closed in u).
        v : float or array_like, shape (kv,)
            Parameters along the columns' direction, likewise.

        Returns
        -------
        DualQuaternion, shape (ku, kv)

        Raises
        ------
        InputError
            Non-finite parameters, or parameters outside [0, 1] in an open direction.

        Examples
        --------
        >>> import dqcad
        >>> grid = [[dqcad.frame((10 * i, 10 * j, 0)) for j in range(2)] for i in range(2)]
        >>> dqcad.FrameNet(grid).evaluate([0, 1], [0.5]).translation.tolist()
        [[[0.0, 5.0, 0.0]], [[10.0, 5.0, 0.0]]]
        """
        uu = self._check_uv(u, "u", self._closed[0])
        vv = self._check_uv(v, "v", self._closed[1])
        return self._raw(uu, vv).normalized()

    def _basis(self, axis: int, t: np.ndarray) -> np.ndarray:
        count = self.shape[axis]
        if self._kind == "bezier":
            return bernstein_matrix(count, t)
        return bspline_matrix(count, self._degree[axis], t, None, self._closed[axis])

    def attribute(self, name: str, u: Any, v: Any) -> np.ndarray:
        """Attribute ``name`` on the grid ``u`` x ``v``.

        Parameters
        ----------
        name : str
            One of the net's ``attributes``.
        u, v : float or array_like, shapes (ku,) and (kv,)
            Parameters, as for :meth:`evaluate`.

        Returns
        -------
        ndarray, shape (ku, kv)

        Raises
        ------
        InputError
            An unknown name or bad parameters.
        """
        values = self._attribute_values(name)
        uu = self._check_uv(u, "u", self._closed[0])
        vv = self._check_uv(v, "v", self._closed[1])
        return self._basis(0, uu) @ values @ self._basis(1, vv).T

    def sample(
        self, samples: Any = None, tolerance: ToleranceLike = None, extent: float = 0.0
    ) -> NetSamples:
        """Sample the net on a grid, uniform or adaptive per direction.

        Parameters
        ----------
        samples : int or (int, int), optional
            Uniform counts in u and v (``>= 2``, ``>= 3`` in a closed direction). ``None``:
            adaptive in both directions, each with one density from its worst row/column
            (the curve scheme of :meth:`FrameCurve.sample` run on every grid line), then rows
            and columns bisected where a cell's centre leaves the cell's triangles by more than
            the chordal tolerance (the twist a grid-line check cannot see).
        tolerance : Tolerance, float (chordal mm) or None for the tolerance in force.
        extent : float, mm
            Distance from the frames at which the chordal tolerance must hold too (a thickened
            net passes half its thickness): probes in the frame's XY plane and along +-Z.

        Returns
        -------
        NetSamples
        """
        ext = _check_extent(extent)
        tol = resolve_tolerance(tolerance)
        m, n = self.shape
        cu, cv = self._closed
        if samples is not None:
            su, sv = _pair(samples, "samples")
            ku = _check_samples(su, 3 if cu else 2, "u samples")
            kv = _check_samples(sv, 3 if cv else 2, "v samples")
            u = np.linspace(0.0, 1.0, ku, endpoint=not cu)
            v = np.linspace(0.0, 1.0, kv, endpoint=not cv)
        else:
            u, v = self._adaptive(tol.chordal, math.radians(tol.angular), ext)
        frames = self._raw(u, v).normalized()
        attrs = {
            name: self._basis(0, u) @ vals @ self._basis(1, v).T
            for name, vals in self._attributes.items()
        }
        return NetSamples(u, v, frames, frames.as_matrix(), attrs, self._closed)

    def _adaptive(
        self, chordal: float, angular: float, ext: float
    ) -> tuple[np.ndarray, np.ndarray]:
        m, n = self.shape
        cu, cv = self._closed
        # A thickened net's walls lie along the normal (the frames' Z) at +-ext: probe there;
        # the frames' spin about Z does not move them, so neither probes nor the angular
        # tolerance see it.
        offsets = probe_offsets(ext, normal=True)[[0, -2, -1]] if ext > 0 else probe_offsets(0.0)
        u = initial_grid(m, cu)
        v = initial_grid(n, cv)

        def along_u(cross: np.ndarray) -> Any:
            def evaluate(t: np.ndarray) -> tuple[np.ndarray, None]:
                return np.asarray(self._raw(t, cross)), None

            return evaluate

        def along_v(cross: np.ndarray) -> Any:
            def evaluate(t: np.ndarray) -> tuple[np.ndarray, None]:
                return np.swapaxes(np.asarray(self._raw(cross, t)), 0, 1), None

            return evaluate

        # u against the start v grid, v against the chosen u, then u again against the final v.
        # A cell's centre leaves its triangles by about the sum of the two directions' chord
        # errors, so each direction gets its share of the tolerance (the fewest cells for a
        # sum bound split it evenly) instead of all of it and a doubling afterwards.
        line = NET_LINE_SHARE * chordal
        kw = {"frame_angle": False}

        # Each sample along one direction becomes a row of grid points across the other
        # (two triangles each): it costs that many of the triangles budget. One line of v
        # first (cheap) says how long those rows will be, so the u pass is refused early.
        def along(d: str, t: np.ndarray, cross: np.ndarray, make: Any, lines: int) -> np.ndarray:
            what = f"the net (rows of {lines:,} samples across {'v' if d == 'u' else 'u'})"
            with per_sample("triangles", 2 * lines, what):
                return refine(make(cross), t, line, angular, offsets, where=f"net ({d})", **kw).t

        middle = u[len(u) // 2 : len(u) // 2 + 1]
        rows = len(along("v", v, middle, along_v, len(u)))
        u = along("u", u, v, along_u, max(rows, len(v)))
        v = along("v", v, u, along_v, len(u))
        u = along("u", u, v, along_u, len(v))
        # Grid lines within tolerance still leave the twist inside each cell unchecked.
        u, v = refine_cells(lambda a, b: np.asarray(self._raw(a, b)), u, v, chordal, offsets)
        return (u[:-1] if cu else u), (v[:-1] if cv else v)
