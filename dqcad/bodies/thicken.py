"""Thickening a frame net (a sampled surface) into a closed solid: plates, tubes and vases."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from dqcad.dsl.framecurve import FrameNet
from dqcad.errors import GeometryError, InputError
from dqcad.tolerances import Tolerance, as_tolerance, check_positive

from .paths import check_overlaps
from .tree import (
    Body,
    NodeFrames,
    check_rigid_matrices,
    control_matrices,
    frame_matrices,
    frozen_array,
    read_only,
)

__all__ = ["Side", "Thicken", "ThickenGrid", "thicken"]

Side = Literal["both", "out", "in"]


@dataclass(frozen=True, eq=False)
class ThickenGrid:
    """The sampled net of a thickened surface and its two offset sheets.

    Attributes
    ----------
    u, v : (ku,), (kv,) float
        Net parameters of the samples (a closed direction covers [0, 1) without repeating).
    matrices : (ku, kv, 4, 4) float
        Sampled frames of the net.
    points : (ku, kv, 3) float
        Surface points (the frames' origins).
    normals : (ku, kv, 3) float
        Unit surface normals, oriented to agree with the frames' Z axes.
    outer, inner : (ku, kv, 3) float
        The offset sheets ``points + a n`` and ``points - b n``.
    closed : (bool, bool)
        Whether the net wraps in u and in v.
    thickness : (ku, kv) float
        Wall thickness at each sample in mm.
    """

    u: np.ndarray
    v: np.ndarray
    matrices: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    outer: np.ndarray
    inner: np.ndarray
    closed: tuple[bool, bool]
    thickness: np.ndarray

    def __post_init__(self) -> None:
        # Read-only views, not copies: the factory samples from a frozen copy of its input.
        for name in ("u", "v", "matrices", "points", "normals", "outer", "inner", "thickness"):
            object.__setattr__(self, name, read_only(getattr(self, name)))

    def bottom_rim(self) -> BottomRim:
        """The mid-wall ring at the open start of a tube, where a vase's bottom plate goes.

        Both kernels build the plate from this one description: the mesh kernel triangulates
        the ring's plane polygon, the B-rep kernel fits a planar B-spline face to it.

        Returns
        -------
        BottomRim
            The ring's points, centre, axis and plane basis.
        """
        mid = 0.5 * (self.outer + self.inner)
        ring = mid[0] if not self.closed[0] else mid[:, 0]
        following = mid[1] if not self.closed[0] else mid[:, 1]
        centre = ring.mean(axis=0)
        # The plate's normal is the ring's best-fit plane normal, pointing into the tube.
        _, _, vt = np.linalg.svd(ring - centre)
        axis = vt[2]
        if float(np.dot(following.mean(axis=0) - centre, axis)) < 0.0:
            axis = -axis
        e1 = vt[0]
        e2 = np.cross(axis, e1)
        return BottomRim(ring, centre, axis, np.stack([e1, e2]))


@dataclass(frozen=True, eq=False)
class BottomRim:
    """The ring a vase's bottom plate closes (see :meth:`ThickenGrid.bottom_rim`).

    Attributes
    ----------
    ring : (k, 3) float
        Mid-wall points of the open start, in the net's order.
    centre : (3,) float
        Their mean.
    axis : (3,) float
        Unit normal of their best-fit plane, pointing into the tube (the plate grows along it).
    basis : (2, 3) float
        Two unit vectors spanning that plane (``basis[0] x basis[1] = axis``).
    """

    ring: np.ndarray
    centre: np.ndarray
    axis: np.ndarray
    basis: np.ndarray

    def flat(self) -> np.ndarray:
        """The ring in plane coordinates ``(k, 2)`` about :attr:`centre`.

        Returns
        -------
        ndarray, shape (k, 2), mm
        """
        return (self.ring - self.centre) @ self.basis.T

    def flatness(self) -> float:
        """Largest distance in mm of a ring point from the plane.

        Returns
        -------
        float, mm
        """
        return float(np.abs((self.ring - self.centre) @ self.axis).max())


def _derivative(p: np.ndarray, axis: int, closed: bool) -> np.ndarray:
    if closed:
        return 0.5 * (np.roll(p, -1, axis=axis) - np.roll(p, 1, axis=axis))
    return np.gradient(p, axis=axis)


def _is_frame_net(net: Any) -> bool:
    """True for a :class:`~dqcad.FrameNet` (it samples itself), False for a given frame grid."""
    return isinstance(net, FrameNet)


def _check_side(side: Any) -> str:
    if side not in ("both", "out", "in"):
        raise InputError(f"expected side='both', 'out' or 'in', got {side!r}")
    return str(side)


def _check_along(along: Any) -> str:
    """The offset direction: ``"normal"`` (the surface's) or ``"z"`` (the frames' own Z)."""
    if along not in ("normal", "z"):
        raise InputError(f"expected along='normal' or 'z', got {along!r}")
    return str(along)


def _net_samples(
    net: Any, samples: Any, tol: Tolerance, closed: Any, extent: float
) -> tuple[Any, ...]:
    if _is_frame_net(net):
        if closed is not None:
            raise InputError("closed= applies to frame grids; a FrameNet knows if it is closed")
        s = net.sample(samples=samples, tolerance=tol, extent=extent)
        matrices = check_rigid_matrices(s.matrices, "the thickened net's sampled frames")
        closed = tuple(bool(c) for c in s.closed)
        attrs = {k: np.asarray(a, dtype=np.float64) for k, a in dict(s.attributes).items()}
        u, v = np.asarray(s.u, float), np.asarray(s.v, float)
        join = _net_wraps(net, samples)
        return _join_meeting_ends(u, v, matrices, closed, attrs, uniform=False, join=join)
    if samples is not None:
        raise InputError(f"samples= applies to FrameNet surfaces, got samples={samples!r}")
    expected = "a FrameNet, a (ku, kv) DualQuaternion grid or (ku, kv, 4, 4) matrices"
    matrices = frame_matrices(net, "the thickened frame grid", expected)
    if matrices.ndim != 4:
        raise InputError(
            f"expected a (ku, kv) grid of frames to thicken, got frames of shape "
            f"{matrices.shape[:-2]}"
        )
    matrices = check_rigid_matrices(matrices, "the thickened frame grid")
    ku, kv = matrices.shape[:2]
    join = closed is None
    if closed is None:
        closed = (False, False)
    elif isinstance(closed, bool | np.bool_):
        closed = (bool(closed), bool(closed))
    elif not (
        isinstance(closed, tuple | list)
        and len(closed) == 2
        and all(isinstance(c, bool | np.bool_) for c in closed)
    ):
        raise InputError(f"expected closed as a bool or a pair (u, v) of bools, got {closed!r}")
    closed = (bool(closed[0]), bool(closed[1]))
    u = np.linspace(0, 1, ku, endpoint=not closed[0])
    v = np.linspace(0, 1, kv, endpoint=not closed[1])
    if join:
        return _join_meeting_ends(u, v, matrices, closed, {}, uniform=True)
    return u, v, matrices, closed, {}


def _ends_meet(matrices: np.ndarray, axis: int, size: float) -> bool:
    """True when the last row of frames along ``axis`` is the first one (within rounding)."""
    first = np.take(matrices, 0, axis=axis)
    last = np.take(matrices, matrices.shape[axis] - 1, axis=axis)
    return bool(np.abs(last - first).max() <= MEET_RELATIVE * size)


#: How close (relative to the net's size) the last row of frames must come to the first for an
#: open direction to wrap.
MEET_RELATIVE: float = 1e-9


def _net_wraps(net: FrameNet, samples: Any) -> tuple[bool, bool]:
    """Which directions a thickened FrameNet wraps in, decided from the net, not its samples.

    A closed direction wraps; so does an open one whose end frames coincide along the other
    direction (checked at the start grid of that direction's adaptive sampling) when more
    than 3 samples are taken along it.

    Parameters
    ----------
    net : FrameNet
    samples : int, (int, int) or None
        As given to :func:`thicken`.

    Returns
    -------
    (bool, bool)
    """
    from dqcad.dsl.sampling import initial_grid

    counts = (None, None) if samples is None else _pair(samples)
    closed = tuple(bool(c) for c in net.closed)
    size = max(1.0, float(np.abs(np.asarray(net.control.translation)).max()))
    out = []
    for axis in (0, 1):
        if closed[axis] or (counts[axis] is not None and int(counts[axis]) <= 3):
            out.append(closed[axis])
            continue
        other = 1 - axis
        across = initial_grid(net.shape[other], closed[other])
        ends = np.array([0.0, 1.0])
        frames = net.evaluate(ends, across) if axis == 0 else net.evaluate(across, ends)
        out.append(_ends_meet(np.asarray(frames.as_matrix()), axis, size))
    return out[0], out[1]


def _pair(value: Any) -> tuple[Any, Any]:
    return (value[0], value[1]) if isinstance(value, tuple | list) else (value, value)


def _join_meeting_ends(
    u: np.ndarray,
    v: np.ndarray,
    matrices: np.ndarray,
    closed: tuple[bool, ...],
    attrs: dict[str, np.ndarray],
    uniform: bool,
    join: tuple[bool, bool] | None = None,
) -> tuple[Any, ...]:
    """Close an open direction whose last row of frames is its first one, as sweeps do.

    Two coincident end walls would be one wall on another (the overlap check refuses them):
    the repeated row is dropped and the direction wraps. ``uniform`` re-spaces a frame grid's
    parameters; a FrameNet's sampled ones are kept. ``join`` says which directions wrap (a
    FrameNet decides it from the net, see :func:`_net_wraps`); by default the rows are compared.
    """
    size = max(1.0, float(np.abs(matrices[..., :3, 3]).max()))
    params = [u, v]
    closed = list(closed)
    for axis in (0, 1):
        k = matrices.shape[axis]
        if closed[axis] or k <= 3:
            continue
        if not (_ends_meet(matrices, axis, size) if join is None else join[axis]):
            continue
        keep = np.arange(k - 1)
        matrices = np.take(matrices, keep, axis=axis)
        attrs = {name: np.take(a, keep, axis=axis) for name, a in attrs.items()}
        params[axis] = np.linspace(0, 1, k - 1, endpoint=False) if uniform else params[axis][:-1]
        closed[axis] = True
    return params[0], params[1], matrices, (closed[0], closed[1]), attrs


def _thickness_values(
    thickness: float | None, attributes: dict[str, np.ndarray], u: np.ndarray, v: np.ndarray
) -> np.ndarray:
    if thickness is not None:
        return np.full((len(u), len(v)), thickness)
    if "thickness" not in attributes:
        raise InputError(
            "expected a thickness in mm, or a FrameNet with a 'thickness' attribute, got "
            "thickness=None and no such attribute"
        )
    t = attributes["thickness"]
    bad = ~np.isfinite(t) | (t <= 0.0)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise InputError(
            f"expected a positive 'thickness' attribute everywhere on the net, got "
            f"{float(t[i, j]):.4g} mm at u = {u[i]:.4g}, v = {v[j]:.4g}"
        )
    return t


def _thicken_grid(
    net: Any,
    thickness: float | None,
    side: str,
    samples: Any,
    tol: Tolerance,
    closed: Any = None,
    along: str = "normal",
) -> ThickenGrid:
    a, b = {"both": (0.5, 0.5), "out": (1.0, 0.0), "in": (0.0, 1.0)}[side]
    if thickness is None:
        control = net.attributes.get("thickness") if _is_frame_net(net) else None
        nominal = 0.0 if control is None else float(np.nanmax(np.abs(control)))
    else:
        nominal = thickness
    u, v, matrices, closed, attrs = _net_samples(net, samples, tol, closed, max(a, b) * nominal)
    ku, kv = matrices.shape[:2]
    for name, k, c in (("u", ku, closed[0]), ("v", kv, closed[1])):
        if k < (3 if c else 2):
            raise GeometryError(
                f"expected at least {3 if c else 2} samples in {name} to thicken a net, got {k}"
            )
    points = matrices[..., :3, 3]
    su = _derivative(points, 0, closed[0])
    sv = _derivative(points, 1, closed[1])
    normal = np.cross(su, sv)
    length = np.linalg.norm(normal, axis=-1)
    size = max(1.0, float(np.abs(points).max()))
    z = matrices[..., :3, 2]
    if float(length.max()) <= 1e-12 * size * size:
        raise GeometryError(
            "expected a net that spans a surface to thicken, got frames whose origins are "
            "coincident or collinear (zero area); move the frames apart in two directions"
        )
    # At poles (a row collapsing to a point) the cross product vanishes: take the frame's Z.
    small = length <= 1e-9 * float(length.max())
    unit = np.where(small[..., None], z, normal / np.where(small, 1.0, length)[..., None])
    if float(np.sum(unit * z)) < 0.0:
        unit = -unit
    if along == "z":
        unit = z
    thick = _thickness_values(thickness, attrs, u, v)
    outer = points + a * thick[..., None] * unit
    inner = points - b * thick[..., None] * unit
    _check_pinched(points, u, v, closed, tol)
    _check_offset_folds(points, outer, inner, u, v, closed, float(thick.max()), side)
    _check_sheet_overlaps(outer, inner, u, v, closed)
    return ThickenGrid(u, v, matrices, points, unit, outer, inner, closed, thick)


def _check_pinched(
    points: np.ndarray, u: np.ndarray, v: np.ndarray, closed: tuple[bool, bool], tol: Tolerance
) -> None:
    """Raise when the net's surface narrows to zero width along a row inside it.

    Each row of samples (fixed u, or fixed v) spans a width, its length across the net. At a
    row inside the net where the width has a local minimum, the parabola through that width
    and its neighbours' gives the narrowest width between samples; at or below the chordal
    tolerance the surface degenerates to a line there (two sheets joined along it), which no
    thickness makes a solid. Rows at the net's edge may shrink to a point (a pole).
    """
    for axis, (name, params) in enumerate((("u", u), ("v", v))):
        across = points if axis == 0 else np.swapaxes(points, 0, 1)
        ring = np.concatenate([across, across[:, :1]], axis=1) if closed[1 - axis] else across
        width = np.linalg.norm(np.diff(ring, axis=1), axis=2).sum(axis=1)
        k = len(width)
        for i in range(k) if closed[axis] else range(1, k - 1):
            a, b, c = width[i - 1], width[i], width[(i + 1) % k]
            if b > a or b > c:
                continue
            curve = a - 2 * b + c  # the parabola through the three, per sample squared
            narrowest = b - (a - c) ** 2 / (8 * curve) if curve > 0 else b
            if narrowest <= tol.chordal:
                shift = 0.5 * (a - c) / curve if curve > 0 else 0.0
                step = (
                    params[min(i + 1, k - 1)] - params[i]
                    if shift > 0
                    else params[i] - params[i - 1]
                )
                at = params[i] + shift * step
                raise GeometryError(
                    f"the thickened net's surface narrows to zero width near {name} = "
                    f"{at:.4g} (about {max(narrowest, 0.0):.3g} mm across, within the "
                    f"chordal tolerance {tol.chordal:g} mm): the net's rows there fold back on "
                    "each other, so the thickened part would be two plates joined along a "
                    "line; reorder the frames so that every row of the net runs the same way"
                )


def _cell_normals(p: np.ndarray, closed: tuple[bool, bool]) -> np.ndarray:
    if closed[0]:
        p = np.concatenate([p, p[:1]], axis=0)
    if closed[1]:
        p = np.concatenate([p, p[:, :1]], axis=1)
    return np.cross(p[1:, 1:] - p[:-1, :-1], p[:-1, 1:] - p[1:, :-1])


def _check_offset_folds(
    points: np.ndarray,
    outer: np.ndarray,
    inner: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    closed: tuple[bool, bool],
    thickness: float,
    side: str,
) -> None:
    base = _cell_normals(points, closed)
    area = np.linalg.norm(base, axis=-1)
    live = area > 1e-9 * max(float(area.max()), 1e-300)
    for sheet in (outer, inner):
        dots = np.einsum("...i,...i->...", _cell_normals(sheet, closed), base)
        bad = live & (dots <= 0.0)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            rows = np.flatnonzero(bad.any(axis=1))
            cols = np.flatnonzero(bad.any(axis=0))
            uu = np.append(u, 1.0) if closed[0] else u
            vv = np.append(v, 1.0) if closed[1] else v
            raise GeometryError(
                f"the thickened surface folds over itself for u in [{uu[rows.min()]:.4g}, "
                f"{uu[rows.max() + 1]:.4g}], v in [{vv[cols.min()]:.4g}, "
                f"{vv[cols.max() + 1]:.4g}] (first at cell {int(i)}, {int(j)}): the thickness "
                f"{thickness:.4g} mm (side={side!r}) exceeds the surface's local radius of "
                f"curvature there; use a smaller thickness, the other side, or a flatter net"
            )


def _section_frames(rings: list[np.ndarray]) -> np.ndarray:
    """Per section ``(k, n_i, 3)``, a frame at its centroid with Z normal to its best-fit plane."""
    pts = np.concatenate(rings, axis=1)
    centre = pts.mean(axis=1)
    _, _, vt = np.linalg.svd(pts - centre[:, None], full_matrices=False)
    m = np.zeros((len(pts), 4, 4))
    m[:, :3, 0], m[:, :3, 2] = vt[:, 0], vt[:, 2]
    m[:, :3, 1] = np.cross(vt[:, 2], vt[:, 0])
    m[:, :3, 3], m[:, 3, 3] = centre, 1.0
    return m


def _check_sheet_overlaps(
    outer: np.ndarray,
    inner: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    closed: tuple[bool, bool],
) -> None:
    """Raise when parts of the wall far apart on the net run into each other.

    The fold check sees neighbouring cells only; this one catches the legs of a thick U or the
    ends of an arc of more than a turn. The wall is read as a sweep along u (its sections are
    the wall across v) and as one along v, and each goes through the sweep's overlap check.
    Rows collapsed to a point (poles, where every section meets) are left out of the sections.
    """
    size = max(1.0, float(np.abs(outer).max()))
    for axis, name, other in ((0, "u", "v"), (1, "v", "u")):
        o, i = np.moveaxis(outer, axis, 0), np.moveaxis(inner, axis, 0)
        spread = np.maximum(np.ptp(o, axis=0), np.ptp(i, axis=0)).max(axis=-1)
        keep = spread > 1e-9 * size
        if keep.sum() < 2:
            continue
        o, i = o[:, keep], i[:, keep]
        if closed[1 - axis] and keep.all():
            rings = [o, i]  # a tube's section: the outer ring, the inner ring as its hole
        else:
            rings = [np.concatenate([o, i[:, ::-1]], axis=1)]
        m = _section_frames(rings)
        rel = [r - m[:, None, :3, 3] for r in rings]
        local = [np.einsum("kni,kij->knj", r, m[:, :3, :2]) for r in rel]
        check_overlaps(
            rings,
            local,
            m,
            u if axis == 0 else v,
            closed[axis],
            f"the thickened net (along {name})",
            parameter=name,
            advice=f"a thinner wall, or the net's far parts further apart across {other}",
        )


@dataclass(frozen=True, eq=False)
class Thicken(Body):
    """A frame net thickened into a solid (see :func:`thicken`, which builds and checks it).

    Parameters
    ----------
    net : FrameNet or ndarray
        The net, or the frame grid ``(ku, kv, 4, 4)`` given to :func:`thicken` (stored
        read-only).
    thickness : float, mm
        Positive wall thickness (the mean one when it varies).
    side : {"both", "out", "in"}
    bottom : bool
        Whether a vase's bottom plate closes the open start.
    samples : int, (int, int) or None
    closed : bool, (bool, bool) or None
    tolerance : Tolerance
    wraps : (bool, bool)
        Whether the solid wraps in u and in v (the net's closedness, or an open direction
        whose ends meet).
    varying : bool
        True when the thickness comes from the net's ``"thickness"`` attribute.
    along : {"normal", "z"}
        Offset along the surface normal, or along the frames' own Z axes.
    sampled : ThickenGrid or None
        The sampled net, when it is already known (a frame grid's); otherwise :attr:`grid`
        samples the FrameNet on first use.

    Raises
    ------
    InputError
        A non-positive thickness, an unknown side, or ``sampled`` that is not a ThickenGrid.
    """

    net: Any
    thickness: float
    side: str
    bottom: bool
    samples: Any
    closed: Any
    tolerance: Tolerance
    wraps: tuple[bool, bool]
    varying: bool = False
    along: str = "normal"
    sampled: ThickenGrid | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "along", _check_along(self.along))
        object.__setattr__(self, "thickness", check_positive(self.thickness, "thickness"))
        object.__setattr__(self, "side", _check_side(self.side))
        object.__setattr__(self, "bottom", bool(self.bottom))
        object.__setattr__(self, "varying", bool(self.varying))
        object.__setattr__(self, "tolerance", as_tolerance(self.tolerance))
        object.__setattr__(self, "wraps", (bool(self.wraps[0]), bool(self.wraps[1])))
        if isinstance(self.net, np.ndarray) and self.net.flags.writeable:
            object.__setattr__(self, "net", frozen_array(self.net))
        if self.sampled is not None and not isinstance(self.sampled, ThickenGrid):
            raise InputError(
                f"expected a ThickenGrid as the grid of thicken, got {type(self.sampled).__name__}"
            )

    @property
    def grid(self) -> ThickenGrid:
        """The sampled net with its offset sheets, sampled on first use and kept.

        A FrameNet is sampled (adaptively, for the node's tolerance) when something asks for
        its samples, the mesh above all; the exact B-rep of a LERP net does not, and checks
        its sheets on a grid of its own (:meth:`section_grid` with ``samples``).

        Raises
        ------
        GeometryError
            The offset folds, far parts of the wall run into each other, or the net has no
            area (see :func:`thicken`).
        """
        if self.sampled is None:
            thickness = None if self.varying else self.thickness
            grid = _thicken_grid(
                self.net, thickness, self.side, self.samples, self.tolerance, None, self.along
            )
            object.__setattr__(self, "sampled", grid)
        return self.sampled  # type: ignore[return-value]

    def section_grid(
        self, tolerance: float | Tolerance | None = None, samples: Any = None
    ) -> ThickenGrid:
        """The sampled net and offset sheets of this node, or of it resampled.

        Parameters
        ----------
        tolerance : float or Tolerance, optional
            Sample for this tolerance instead of the node's own.
        samples : int or (int, int), optional
            Sample the FrameNet on this grid instead (the B-rep kernel asks for denser grids
            of the same node to check its fit).

        Returns
        -------
        ThickenGrid
            The node's own :attr:`grid` when neither argument changes anything.
        """
        tol = self.tolerance if tolerance is None else as_tolerance(tolerance)
        if tol == self.tolerance and samples is None:
            return self.grid
        thickness = None if self.varying else self.thickness
        samples = self.samples if samples is None else samples
        return _thicken_grid(self.net, thickness, self.side, samples, tol, self.closed, self.along)

    @property
    def frame_net(self) -> Any:
        """The FrameNet the node samples (its exact surface), or None for a given frame grid."""
        return self.net if _is_frame_net(self.net) else None

    def node_frames(self) -> NodeFrames:
        """The net's control frames (or the given grid) and a sub-grid of the sampled frames.

        Returns
        -------
        NodeFrames
        """
        control, shape = control_matrices(self.net)
        return NodeFrames(control, self.grid.matrices, tuple(self.grid.closed), shape)

    def _sampling_info(self) -> dict[str, Any]:
        ku, kv = self.grid.points.shape[:2]
        return {
            "samples": [ku, kv],
            "closed": list(self.grid.closed),
            "chordal_tolerance": self.tolerance.chordal,
            "angular_tolerance": self.tolerance.angular,
        }


def thicken(
    net: Any,
    thickness: float | None,
    side: Side = "both",
    bottom: bool = False,
    samples: Any = None,
    closed: Any = None,
    tolerance: float | Tolerance | None = None,
    along: str = "normal",
) -> Thicken:
    """Thicken a frame net (a surface) into a closed solid.

    The surface is offset along its unit normal (from the sampled points, oriented to agree with
    the frames' Z axes), or with ``along="z"`` along the frames' own Z axes. An open net
    becomes a plate with side walls; a net closed in one direction becomes a tube, and
    ``bottom=True`` closes the start of its open direction with a plate of the same thickness
    (a vase); a net closed in both directions becomes a hollow shell.

    Parameters
    ----------
    net : FrameNet, (ku, kv) DualQuaternion grid or (ku, kv, 4, 4) array_like
        A FrameNet is sampled by the tolerance (or ``samples``); a grid is used as given.
    thickness : float or None
        Wall thickness in mm, > 0; None takes it from the FrameNet's ``thickness`` attribute
        (blended like the frames, so the wall can vary). A vase's bottom plate then gets the
        mean thickness along the open start, which is also the node's ``thickness``.
    side : {"both", "out", "in"}
        Centre the wall on the surface, or put it all on the frames' +Z ("out") or -Z ("in")
        side.
    bottom : bool
        Close the open end at the start of the net's open direction (needs a net closed in
        exactly one direction).
    samples : int or (int, int), optional
        Samples of a FrameNet (overrides the tolerance).
    closed : bool or (bool, bool), optional
        For a frame grid: whether it wraps in u and v (a FrameNet knows it itself). By default
        an open direction whose last row of frames repeats its first wraps, without the repeat
        (as a sweep path that returns onto its first frame).
    tolerance : float, optional
        Chordal tolerance in mm.
    along : {"normal", "z"}
        The direction of the offset: the surface's unit normal, or the frames' own Z axes
        (the frames' Z need not be normal to the surface). With ``along="z"`` the sheets of a
        LERP FrameNet of constant thickness are exact rational faces in the STEP.

    Raises
    ------
    GeometryError
        The offset folds (thickness beyond the local radius of curvature; the message names the
        u, v range), parts of the wall far apart on the net run into each other (the legs of a
        thick U, an arc of more than a turn), or the net has no area. A FrameNet sampled
        adaptively (no ``samples``) is sampled when the body is first evaluated, so these come
        from its mesh or its STEP export (which checks its own grid of the net), not from here.
    InputError
        Negative or zero thickness, an unknown side, ``bottom`` on a net that is not a tube.

    Examples
    --------
    A flat 20 x 20 mm patch thickened into a 2 mm plate centred on it:

    >>> import dqcad
    >>> grid = [[dqcad.frame((10 * i, 10 * j, 0)) for j in range(3)] for i in range(3)]
    >>> plate = dqcad.thicken(dqcad.FrameNet(grid), 2.0)
    >>> round(plate.volume, 6), round(float(plate.bounding_box[0][2]), 6)
    (800.0, -1.0)
    """
    if thickness is not None:
        try:
            thickness = check_positive(thickness, "thickness")
        except InputError:
            raise InputError(
                f"expected a positive finite thickness in mm, got {thickness!r}"
            ) from None
    side = _check_side(side)
    along = _check_along(along)
    if isinstance(net, np.ndarray):
        net = frozen_array(net)
    tol = as_tolerance(tolerance)
    varying = thickness is None
    if _is_frame_net(net) and samples is None:
        # Sampled adaptively when first asked for (Thicken.grid); checked here is what needs
        # no samples.
        grid = None
        wraps = _check_frame_net(net, thickness, closed)
        if varying:
            thickness = _rim_thickness(net, wraps)
    else:
        grid = _thicken_grid(net, thickness, side, samples, tol, closed, along)
        wraps = grid.closed
        if varying:
            # The node's scalar thickness is the bottom plate's: the mean along the open start.
            rim = grid.thickness[:, 0] if grid.closed[0] else grid.thickness[0]
            thickness = float(rim.mean())
    if bottom and sum(wraps) != 1:
        raise InputError(
            f"bottom=True needs a net closed in exactly one direction (a tube), got closed={wraps}"
        )
    return Thicken(
        net, thickness, str(side), bool(bottom), samples, closed, tol, wraps, varying, along, grid
    )


def _check_frame_net(net: FrameNet, thickness: float | None, closed: Any) -> tuple[bool, bool]:
    """What :func:`thicken` checks of a FrameNet before it is sampled; returns its wraps.

    Raises
    ------
    InputError
        ``closed=`` given, or (with ``thickness=None``) a thickness attribute that is missing
        or not positive on the start grid of the adaptive sampling.
    """
    from dqcad.dsl.sampling import initial_grid

    if closed is not None:
        raise InputError("closed= applies to frame grids; a FrameNet knows if it is closed")
    if thickness is None:
        u = initial_grid(net.shape[0], net.closed[0])
        v = initial_grid(net.shape[1], net.closed[1])
        known = "thickness" in net.attributes
        _thickness_values(
            None, {"thickness": net.attribute("thickness", u, v)} if known else {}, u, v
        )
    return _net_wraps(net, None)


def _rim_thickness(net: FrameNet, wraps: tuple[bool, bool]) -> float:
    """Mean of the blended thickness along the open start of a FrameNet (a vase's floor).

    Averaged over :data:`RIM_SAMPLES` uniform parameters along the start: the ``v = 0`` ring
    of a net that wraps in u, else the ``u = 0`` row.
    """
    axis = 0 if wraps[0] else 1
    ring = np.linspace(0.0, 1.0, RIM_SAMPLES, endpoint=not wraps[axis])
    start = np.zeros(1)
    values = (
        net.attribute("thickness", ring, start)
        if axis == 0
        else net.attribute("thickness", start, ring)
    )
    return float(np.mean(values))


#: Parameters along the open start at which a varying wall's floor thickness is averaged.
RIM_SAMPLES: int = 256
