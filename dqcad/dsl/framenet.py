"""FrameNet: a grid of control frames with attributes, evaluated and sampled as a surface."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from dqcad.algebra import DualQuaternion, as_dual_quaternion_array
from dqcad.curves import check_degree
from dqcad.dsl.basis import bernstein_matrix, bspline_matrix
from dqcad.dsl.frameblend import (
    FrameBlend,
    Kind,
    NetSamples,
    _check_attributes,
    _check_extent,
    _check_kind,
    _check_samples,
)
from dqcad.dsl.frames import frames as stack_frames
from dqcad.dsl.profiles import ToleranceLike, resolve_tolerance
from dqcad.dsl.sampling import initial_grid, probe_offsets, refine, refine_cells
from dqcad.errors import DqcadError, InputError
from dqcad.interpolation import check_method
from dqcad.limits import per_sample
from dqcad.surfaces import bezier_surface, bspline_surface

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
