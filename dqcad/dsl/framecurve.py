"""FrameCurve: control frames with per-frame attributes, evaluated and sampled as a curve.

FrameNet (:mod:`dqcad.dsl.framenet`) and the base both share (:mod:`dqcad.dsl.frameblend`)
are re-exported here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from dqcad.algebra import DualQuaternion
from dqcad.curves import bezier_curve, bspline_curve, bspline_knots, check_degree, curve_velocity
from dqcad.dsl.basis import bernstein_matrix, bspline_matrix
from dqcad.dsl.frameblend import (
    CurveSamples,
    FrameBlend,
    Kind,
    NetSamples,
    _check_attributes,
    _check_extent,
    _check_frames_array,
    _check_kind,
    _check_samples,
)
from dqcad.dsl.framenet import FrameNet
from dqcad.dsl.profiles import ToleranceLike, resolve_tolerance
from dqcad.dsl.sampling import initial_grid, probe_offsets, refine
from dqcad.errors import InputError
from dqcad.interpolation import check_method

__all__ = ["CurveSamples", "FrameBlend", "FrameCurve", "FrameNet", "Kind", "NetSamples"]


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
        self, samples: int | None = None, tolerance: ToleranceLike = None, extent: float = 0.0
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
        lin, ang = curve_velocity(self._raw, t, closed=self._closed, breaks=self.breaks)
        basis = self.basis(t) if self._attributes else None
        attrs = {name: basis @ vals for name, vals in self._attributes.items()}
        return CurveSamples(
            t, frames.as_matrix(), lin, self._closed, attrs, frames=frames, angular=ang
        )
