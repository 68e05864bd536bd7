"""Immutable 2D profiles (outer loop and holes) in a frame's XY plane, and their constructors."""

from __future__ import annotations

import importlib
import math
from collections.abc import Iterable, Sequence
from typing import Literal

import numpy as np

from dqcad.dsl.edges import (
    TAU,
    ArcEdge,
    Edge,
    LineEdge,
    Loop,
    polygon_loop,
)
from dqcad.dsl.planar import signed_area
from dqcad.dsl.profile_checks import (
    THIN_RATIO,
    _check_polygon_points,
    _check_radii,
    _check_segments,
    _check_size,
    _validate_loops,
    check_thickness,
)
from dqcad.errors import GeometryError, InputError
from dqcad.limits import count
from dqcad.tolerances import Tolerance, as_tolerance

Join = Literal["round", "miter"]

ToleranceLike = Tolerance | float | None


def resolve_tolerance(tolerance: ToleranceLike) -> Tolerance:
    """A :class:`Tolerance` from ``None`` (the one in force), a chordal float, or a Tolerance.

    Parameters
    ----------
    tolerance : Tolerance, float (chordal, mm) or None

    Returns
    -------
    Tolerance

    Raises
    ------
    InputError
        A number that is not finite and positive.
    """
    return as_tolerance(tolerance, "tolerance")


class ProfilePolygons(tuple):
    """Discretised loops of a profile: a tuple of (n_i, 2) point arrays, outer loop first.

    Each loop is closed implicitly (the last point is not repeated) and every edge's start point
    is one of its points. ``edge_index[i]`` (n_i,) gives the edge of ``profile.loops[i].edges``
    each point starts, ``edge_parameter[i]`` (n_i,) its parameter in [0, 1) on that edge.
    """

    edge_index: tuple[np.ndarray, ...]
    edge_parameter: tuple[np.ndarray, ...]

    def __new__(
        cls,
        points: Sequence[np.ndarray],
        edge_index: Sequence[np.ndarray],
        edge_parameter: Sequence[np.ndarray],
    ) -> ProfilePolygons:
        self = super().__new__(cls, points)
        self.edge_index = tuple(edge_index)
        self.edge_parameter = tuple(edge_parameter)
        return self


def _as_loop(value: object, where: str) -> Loop:
    if isinstance(value, Loop):
        return value
    if isinstance(value, Profile):
        if len(value.loops) != 1:
            raise InputError(f"expected a profile without holes as {where}, got one with holes")
        return value.loops[0]
    if isinstance(value, Edge):
        return Loop((value,))
    if isinstance(value, Sequence) and value and all(isinstance(e, Edge) for e in value):
        return Loop(tuple(value))
    return polygon_loop(_check_polygon_points(value, where))


def validate_polygon_loops(loops: Sequence[np.ndarray], where: str) -> None:
    """Check raw polygon loops (outer first, then holes) exactly as a :class:`Profile` is checked.

    The one validation every path into a profile goes through: orientation, self-intersection
    of each loop, crossings between loops, holes inside the outer loop and outside each other,
    zero area. Raises GeometryError naming ``where``.

    Parameters
    ----------
    loops : sequence of ndarray, each (n_i, 2), mm
        Outer loop first, then the holes.
    where : str
        What the loops are, for the message.

    Raises
    ------
    GeometryError
        A self-intersecting or zero-area loop, crossing loops, or a hole outside the outer
        loop or inside another hole.
    """
    try:
        Profile(loops[0], loops[1:])
    except GeometryError as exc:
        raise GeometryError(f"{where}: {exc}") from None


class Profile:
    """An immutable planar region: one outer loop and optional holes, in mm in the XY plane.

    Parameters
    ----------
    outer : Loop, sequence of Edge, Profile without holes, or (n, 2) polygon points.
    holes : iterable of the same kinds; each must lie inside ``outer`` and apart from the others.
    segments : int >= 3 or None
        Default number of segments per full turn for :meth:`polygons` (like OpenSCAD's ``$fn``);
        ``None`` lets the tolerance choose.

    Orientation is normalised on construction: ``loops[0]`` (the outer boundary) runs
    counter-clockwise and the holes clockwise, so the material is always on the left.

    Examples
    --------
    >>> import dqcad
    >>> washer = dqcad.Profile(dqcad.circle(10), holes=[dqcad.circle(4)])
    >>> round(washer.area / 3.141592653589793, 9)
    84.0
    >>> [loop.is_counterclockwise for loop in washer.loops]
    [True, False]
    """

    __slots__ = ("_loops", "_segments")

    def __init__(
        self, outer: object, holes: Iterable[object] = (), *, segments: int | None = None
    ) -> None:
        loops = [_as_loop(outer, "the outer loop")]
        loops += [_as_loop(h, f"hole {i}") for i, h in enumerate(holes)]
        object.__setattr__(self, "_loops", _validate_loops(tuple(loops)))
        object.__setattr__(self, "_segments", _check_segments(segments))
        check_thickness(self, "a profile")

    @classmethod
    def _trusted(cls, loops: tuple[Loop, ...], segments: int | None) -> Profile:
        """Build from loops already oriented and known to be valid."""
        self = object.__new__(cls)
        object.__setattr__(self, "_loops", tuple(loops))
        object.__setattr__(self, "_segments", segments)
        return self

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"Profile is immutable; cannot set {name!r}")

    def __add__(self, other: object) -> Profile:
        """Union with another profile (see :func:`dqcad.dsl.profile_ops.boolean`)."""
        return importlib.import_module("dqcad.dsl.profile_ops").boolean(self, other, "+")

    def __sub__(self, other: object) -> Profile:
        """This profile with ``other`` removed (see :func:`dqcad.dsl.profile_ops.boolean`)."""
        return importlib.import_module("dqcad.dsl.profile_ops").boolean(self, other, "-")

    def __and__(self, other: object) -> Profile:
        """Intersection with another profile (see :func:`dqcad.dsl.profile_ops.boolean`)."""
        return importlib.import_module("dqcad.dsl.profile_ops").boolean(self, other, "&")

    def __repr__(self) -> str:
        kinds = [
            "+".join(sorted({e.kind for e in lp.edges})) + f"×{len(lp.edges)}" for lp in self.loops
        ]
        return f"Profile(area={self.area:.6g}, loops=[{', '.join(kinds)}])"

    @property
    def loops(self) -> tuple[Loop, ...]:
        """All loops: ``loops[0]`` the outer one (counter-clockwise), then the holes (clockwise)."""
        return self._loops

    @property
    def outer(self) -> Loop:
        """The outer loop (counter-clockwise)."""
        return self._loops[0]

    @property
    def holes(self) -> tuple[Loop, ...]:
        """The holes (clockwise)."""
        return self._loops[1:]

    @property
    def segments(self) -> int | None:
        """Default segments per full turn for :meth:`polygons`, or None (tolerance decides)."""
        return self._segments

    @property
    def area(self) -> float:
        """Exact area in mm^2 (lines and conic arcs integrate in closed form), holes removed."""
        return float(sum(lp.signed_area for lp in self._loops))

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact bounding box ``(min (2,), max (2,))`` in mm."""
        return self._loops[0].bounds()

    @property
    def extent(self) -> float:
        """Largest distance in mm of any point of the profile from the origin (the frame origin)."""
        return self._loops[0].extent()

    def polygons(
        self, tolerance: ToleranceLike = None, segments: int | None = None
    ) -> ProfilePolygons:
        """Discretise every loop into a polygon.

        Parameters
        ----------
        tolerance : Tolerance, float (chordal, mm) or None for the tolerance in force.
            Curved edges are cut so that the chord stays within the chordal tolerance of the
            edge and the tangent turns at most the angular tolerance per segment, with at least
            :data:`~dqcad.dsl.edges.MIN_SEGMENTS_PER_TURN` segments per full turn.
        segments : int >= 3 or None
            Segments per full turn of curved edges (overrides the tolerance); defaults to the
            profile's own ``segments``.

        Returns
        -------
        ProfilePolygons
            One (n_i, 2) array per loop (outer first, counter-clockwise; holes clockwise), plus
            ``edge_index`` and ``edge_parameter`` per loop. Edge start points (corners) are exact.
        """
        tol = resolve_tolerance(tolerance)
        seg = _check_segments(segments)
        if seg is None:
            seg = self._segments
        out = [lp.discretize(tol.chordal, math.radians(tol.angular), seg) for lp in self._loops]
        return ProfilePolygons([o[0] for o in out], [o[1] for o in out], [o[2] for o in out])

    def transformed(self, matrix: object, offset: object = (0.0, 0.0)) -> Profile:
        """The profile mapped by ``p -> matrix @ p + offset``; matrix (2, 2) invertible.

        Parameters
        ----------
        matrix : array_like, shape (2, 2)
            Any invertible linear map (a mirror reverses the loops back to the profile's
            orientation rule).
        offset : array_like, shape (2,), mm

        Returns
        -------
        Profile

        Raises
        ------
        InputError
            A matrix or offset of the wrong shape, non-finite, or a singular matrix.
        """
        m = np.asarray(matrix, dtype=float)
        o = np.asarray(offset, dtype=float)
        if m.shape != (2, 2) or not np.all(np.isfinite(m)):
            raise InputError(f"expected a finite (2, 2) matrix, got {matrix!r}")
        if o.shape != (2,) or not np.all(np.isfinite(o)):
            raise InputError(f"expected a finite (2,) offset, got {offset!r}")
        det = float(np.linalg.det(m))
        if not abs(det) > 1e-12 * max(1.0, float(np.abs(m).max()) ** 2):
            raise InputError(f"expected an invertible transform, got {m.tolist()} (det {det:.3g})")
        loops = tuple(lp.transformed(m, o) for lp in self._loops)
        if det < 0.0:
            loops = tuple(lp.reversed() for lp in loops)
        out = Profile._trusted(loops, self._segments)
        stretch = np.linalg.svd(m, compute_uv=False)
        if stretch[1] < stretch[0] * (1.0 - 1e-12):  # not a similarity: it may thin the profile
            check_thickness(out, f"a profile transformed by {m.tolist()}")
        return out

    def scaled(self, s: float | Sequence[float]) -> Profile:
        """The profile scaled about the origin by ``s`` or ``(sx, sy)``; negative mirrors.

        Parameters
        ----------
        s : float or (float, float)
            One factor, or one per axis; non-zero.

        Returns
        -------
        Profile

        Raises
        ------
        InputError
            A zero or non-finite factor, or more than two.

        Examples
        --------
        >>> import dqcad
        >>> dqcad.rect(10, 4).scaled((2, 0.5)).area
        40.0
        """
        f = np.broadcast_to(np.asarray(s, dtype=float), (2,)) if np.ndim(s) == 0 else None
        if f is None:
            f = np.asarray(s, dtype=float)
            if f.shape != (2,):
                raise InputError(f"expected a scale factor or (sx, sy), got {s!r}")
        if not np.all(np.isfinite(f)) or np.any(f == 0.0):
            raise InputError(
                f"expected finite non-zero scale factors, got {np.asarray(s).tolist()}"
            )
        return self.transformed(np.diag(f))

    def translated(self, x: float, y: float) -> Profile:
        """The profile moved by ``(x, y)`` mm in its plane.

        Parameters
        ----------
        x, y : float, mm

        Returns
        -------
        Profile

        Raises
        ------
        InputError
            Non-finite values.
        """
        return self.transformed(np.eye(2), (x, y))

    def rotated(self, angle: float) -> Profile:
        """The profile rotated counter-clockwise by ``angle`` degrees about the origin.

        Parameters
        ----------
        angle : float, degrees

        Returns
        -------
        Profile

        Raises
        ------
        InputError
            A non-finite angle.
        """
        a = math.radians(float(angle))
        if not math.isfinite(a):
            raise InputError(f"expected a finite angle in degrees, got {angle!r}")
        c, s = math.cos(a), math.sin(a)
        return self.transformed(np.array([[c, -s], [s, c]]))

    def offset(self, d: float, join: Join = "round", tolerance: ToleranceLike = None) -> Profile:
        """The region grown by ``d`` mm (shrunk when ``d < 0``); holes shrink as the region grows.

        Exact (still lines and arcs, exact area) when every loop can be offset edge by edge:
        circles, annuli, rectangles and rounded rectangles, polygons whose offset does not
        collide with itself. Otherwise the discretised profile is offset by manifold3d and the
        result is a polygon profile. A hole that closes up disappears.

        Parameters
        ----------
        d : float, mm
            Offset distance; negative shrinks.
        join : {"round", "miter"}
            How convex corners are filled when growing: ``"round"`` (the true distance offset) or
            ``"miter"`` (lines extended to meet).
        tolerance : Tolerance, float (chordal, mm) or None
            Sampling of the curved edges for the polygonal fallback.

        Returns
        -------
        Profile

        Raises
        ------
        InputError
            A non-finite distance or an unknown ``join``.
        GeometryError
            When the whole region vanishes or splits into several pieces.

        Examples
        --------
        >>> import dqcad
        >>> round(dqcad.circle(5).offset(1).area / 3.141592653589793, 9)
        36.0
        """
        try:
            d = float(d)
        except (TypeError, ValueError):
            raise InputError(f"expected an offset distance in mm, got {d!r}") from None
        if not math.isfinite(d):
            raise InputError(f"expected a finite offset distance, got {d!r}")
        if join not in ("round", "miter"):
            raise InputError(f"expected join 'round' or 'miter', got {join!r}")
        lo, hi = self.bounds
        if abs(d) <= 1e-12 * float(np.max(hi - lo)):
            return self  # below rounding of the coordinates: nothing to move
        from dqcad.dsl.profile_offset import _offset_exact, _offset_polygonal

        exact = _offset_exact(self, d, join)
        if exact is not None:
            return exact
        return _offset_polygonal(self, d, join, resolve_tolerance(tolerance))


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def circle(r: float, segments: int | None = None) -> Profile:
    """A circle of radius ``r`` mm about the origin: one closed smooth edge starting at (r, 0).

    The edge stays an exact circle for B-rep export and :attr:`Profile.area`.

    Parameters
    ----------
    r : float, mm
        Positive radius.
    segments : int >= 3, optional
        Default number of polygon segments per turn (OpenSCAD's ``$fn``); the tolerance decides
        without it.

    Returns
    -------
    Profile

    Raises
    ------
    InputError
        A radius that is not a positive finite number, or a bad ``segments``.

    Examples
    --------
    >>> import dqcad
    >>> round(dqcad.circle(2).area, 9)
    12.566370614
    """
    r = _check_size(r, "circle radius r")
    return Profile._trusted((Loop((ArcEdge.circular((0.0, 0.0), r),)),), _check_segments(segments))


def ellipse(a: float, b: float, segments: int | None = None) -> Profile:
    """An ellipse with semi-axes ``a`` (along x) and ``b`` (along y) mm: one closed smooth edge.

    Parameters
    ----------
    a, b : float, mm
        Positive semi-axes.
    segments : int >= 3, optional
        Default number of polygon segments per turn.

    Returns
    -------
    Profile

    Raises
    ------
    InputError
        A semi-axis that is not a positive finite number, or a bad ``segments``.

    Examples
    --------
    >>> import dqcad
    >>> round(dqcad.ellipse(4, 2).area / 3.141592653589793, 9)
    8.0
    """
    a = _check_size(a, "ellipse semi-axis a")
    b = _check_size(b, "ellipse semi-axis b")
    edge = ArcEdge((0.0, 0.0), ((a, 0.0), (0.0, b)), 0.0, TAU)
    made = Profile._trusted((Loop((edge,)),), _check_segments(segments))
    return check_thickness(made, f"ellipse({a:g}, {b:g})")


def annulus(r_outer: float, r_inner: float, segments: int | None = None) -> Profile:
    """A ring between radii ``r_inner < r_outer`` (mm): an outer circle and one circular hole.

    Parameters
    ----------
    r_outer, r_inner : float, mm
        Positive radii.
    segments : int >= 3, optional
        Default number of polygon segments per turn.

    Returns
    -------
    Profile

    Raises
    ------
    InputError
        A radius that is not a positive finite number.
    GeometryError
        ``r_inner >= r_outer``.

    Examples
    --------
    >>> import dqcad
    >>> ring = dqcad.annulus(5, 3)
    >>> len(ring.holes), round(ring.area / 3.141592653589793, 9)
    (1, 16.0)
    """
    ro = _check_size(r_outer, "annulus r_outer")
    ri = _check_size(r_inner, "annulus r_inner")
    if not ri < ro:
        raise GeometryError(f"expected r_inner < r_outer for an annulus, got {ri} >= {ro}")
    outer = Loop((ArcEdge.circular((0.0, 0.0), ro),))
    hole = Loop((ArcEdge.circular((0.0, 0.0), ri, 0.0, -TAU),))
    made = Profile._trusted((outer, hole), _check_segments(segments))
    return check_thickness(made, f"annulus({ro:.12g}, {ri:.12g})")


def rect(w: float, h: float, radius: float = 0.0) -> Profile:
    """A ``w`` x ``h`` mm rectangle centred on the origin, corners rounded by ``radius`` mm.

    Four line edges counter-clockwise from the bottom edge, and a quarter-circle arc edge at
    each corner when ``radius > 0`` (lines of zero length are left out when ``2 radius``
    equals a side).

    Parameters
    ----------
    w, h : float, mm
        Width along x and height along y; positive.
    radius : float, mm
        Corner radius, ``0 <= radius <= min(w, h) / 2``.

    Returns
    -------
    Profile

    Raises
    ------
    InputError
        A size that is not a positive finite number, or a negative or non-finite radius.
    GeometryError
        A radius larger than half the shorter side.

    Examples
    --------
    >>> import dqcad
    >>> dqcad.rect(20, 10).area
    200.0
    >>> [e.kind for e in dqcad.rect(20, 10, radius=2).outer.edges][:2]
    ['line', 'arc']
    """
    w = _check_size(w, "rect width w")
    h = _check_size(h, "rect height h")
    try:
        r = float(radius)
    except (TypeError, ValueError):
        raise InputError(f"expected a corner radius in mm, got {radius!r}") from None
    if not math.isfinite(r) or r < 0.0:
        raise InputError(f"expected a finite corner radius >= 0, got {radius!r}")
    if r > 0.5 * min(w, h) * (1.0 + 1e-12):
        raise GeometryError(
            f"corner radius {r} is too large for a {w} x {h} rectangle (at most {0.5 * min(w, h)})"
        )
    if min(w, h) < THIN_RATIO * max(w, h):  # before any edge of the sliver is made
        corners = np.array([(-w, -h), (w, -h), (w, h), (-w, h)]) * 0.5
        sliver = Profile._trusted((polygon_loop(corners),), None)
        return check_thickness(sliver, f"rect({w:g}, {h:g})")
    r = min(r, 0.5 * min(w, h))
    if r <= 1e-12 * max(w, h):
        r = 0.0  # a fillet below coordinate rounding is a sharp corner
    x, y = 0.5 * w, 0.5 * h
    corners = [(x, -y), (x, y), (-x, y), (-x, -y)]
    edges: list[Edge] = []
    for k in range(4):
        cx, cy = corners[k]
        sx, sy = math.copysign(1.0, cx), math.copysign(1.0, cy)
        # The side arriving at corner k, shortened by r at both ends, then the corner arc.
        start = np.array(corners[k - 1], dtype=float)
        end = np.array([cx, cy], dtype=float)
        direction = _unit(end - start)
        a, b = start + r * direction, end - r * direction
        if np.linalg.norm(b - a) > 1e-12 * max(w, h):
            edges.append(LineEdge(a, b))
        if r > 0.0:
            center = (cx - sx * r, cy - sy * r)
            start_angle = math.atan2(-direction[0], direction[1])
            edges.append(ArcEdge.circular(center, r, start_angle, 0.5 * math.pi))
    return check_thickness(Profile._trusted((Loop(tuple(edges)),), None), f"rect({w:g}, {h:g})")


def regular_polygon(n: int, r: float) -> Profile:
    """A regular ``n``-gon inscribed in a circle of radius ``r`` mm, first vertex at (r, 0).

    Parameters
    ----------
    n : int >= 3
        Number of sides.
    r : float, mm
        Circumradius; positive.

    Returns
    -------
    Profile

    Raises
    ------
    InputError
        ``n`` not an integer >= 3, or a radius that is not a positive finite number.

    Examples
    --------
    >>> import dqcad
    >>> round(dqcad.regular_polygon(4, 1).area, 12)
    2.0
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 3:
        raise InputError(f"expected an integer number of sides n >= 3, got {n!r}")
    r = _check_size(r, "regular_polygon radius r")
    n = count("segments", int(n), f"regular_polygon(n={n})", "give fewer sides")
    a = np.arange(n) * (TAU / n)
    return Profile._trusted((polygon_loop(r * np.stack([np.cos(a), np.sin(a)], axis=1)),), None)


def polygon(points: object, radius: float | Sequence[float] = 0.0) -> Profile:
    """A polygon profile through ``points`` (n, 2) mm, n >= 3, simple (no self-intersection).

    Either orientation is accepted (it is made counter-clockwise); a repeated closing point
    is dropped.

    Parameters
    ----------
    points : array_like, shape (n, 2), mm
        The corners in order.
    radius : float or array_like, shape (n,), mm
        Fillet radius of every corner, or one per point: exact tangent arcs, like BOSL2's
        ``round_corners``; straight (collinear) points need none.

    Returns
    -------
    Profile

    Raises
    ------
    InputError
        Malformed points or radii.
    GeometryError
        Fewer than 3 distinct points, a self-intersecting or zero-area polygon, or fillets
        that do not fit their corners.

    Examples
    --------
    >>> import dqcad
    >>> dqcad.polygon([(0, 0), (4, 0), (0, 3)]).area
    6.0
    """
    p = _check_polygon_points(points, "the polygon")
    r = _check_radii(radius, len(p))
    if not np.any(r > 0.0):
        return Profile(p)
    if signed_area(p) < 0.0:
        p, r = p[::-1].copy(), r[::-1].copy()
    return Profile(_filleted_loop(p, r))


def _filleted_loop(p: np.ndarray, r: np.ndarray) -> Loop:
    """Lines and tangent arcs of a counter-clockwise polygon ``p`` with corner radii ``r``."""
    n = len(p)
    d_in = p - np.roll(p, 1, axis=0)
    length_in = np.linalg.norm(d_in, axis=1)
    d_in = d_in / length_in[:, None]
    d_out = np.roll(d_in, -1, axis=0)
    turn = np.arctan2(d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0], np.sum(d_in * d_out, 1))
    r = np.where(np.abs(turn) < 1e-12, 0.0, r)
    setback = r * np.tan(0.5 * np.abs(turn))
    # Edge i runs from point i to point i + 1: both its corners' setbacks must fit on it.
    length_out = np.roll(length_in, -1)
    need = setback + np.roll(setback, -1)
    over = need > length_out * (1.0 + 1e-12)
    if np.any(over):
        i = int(np.flatnonzero(over)[0])
        raise GeometryError(
            f"corner radii {r[i]} and {r[(i + 1) % n]} at points {i} and {(i + 1) % n} do not fit "
            f"on the {length_out[i]:.6g} mm edge between them (they need {need[i]:.6g} mm)"
        )
    start = p - setback[:, None] * d_in  # where each corner's arc begins
    end = p + setback[:, None] * d_out  # and ends
    edges: list[Edge] = []
    for i in range(n):
        if r[i] > 0.0:
            left = np.array([-d_in[i, 1], d_in[i, 0]])
            centre = start[i] + r[i] * math.copysign(1.0, turn[i]) * left
            a0 = math.atan2(start[i, 1] - centre[1], start[i, 0] - centre[0])
            edges.append(ArcEdge.circular(centre, float(r[i]), a0, float(turn[i])))
        j = (i + 1) % n
        a, b = (end[i] if r[i] > 0.0 else p[i]), (start[j] if r[j] > 0.0 else p[j])
        if np.linalg.norm(b - a) > 1e-12 * max(1.0, float(np.abs(p).max())):
            edges.append(LineEdge(a, b))
    return Loop(tuple(edges))
