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
    point_in_polygon,
    polygon_loop,
    segments_intersect,
)
from dqcad.dsl.planar import signed_area
from dqcad.errors import GeometryError, InputError
from dqcad.limits import count
from dqcad.tolerances import Tolerance, as_tolerance, check_segments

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


def _check_size(name: str, value: object) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"expected a positive size for {name}, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise InputError(f"expected a positive finite size for {name} (mm), got {value!r}")
    return v


def _check_segments(segments: object) -> int | None:
    return check_segments(segments, "the profile")


#: Thinnest profile accepted, as a fraction of its size: float32 files (STL, 3MF) resolve
#: about 6e-8 of a coordinate, so walls thinner than this merge in the file.
THIN_RATIO = 1e-6


def check_thickness(profile: Profile, where: str) -> Profile:
    """Refuse a profile thinner than :data:`THIN_RATIO` of its size; return it unchanged.

    The thickness is the mean width ``2 area / perimeter`` (a strip of width t gives t, an
    annulus its wall), the size the largest side of the bounding box.

    Parameters
    ----------
    profile : Profile
    where : str
        What made it, for the message (``"annulus(5, 4.999999999)"``).

    Returns
    -------
    Profile

    Raises
    ------
    GeometryError
        When the mean width is below ``THIN_RATIO`` times the size.

    Examples
    --------
    >>> import dqcad
    >>> from dqcad.dsl.profiles import check_thickness
    >>> check_thickness(dqcad.annulus(5, 4), "annulus(5, 4)").area > 0
    True
    """
    lo, hi = profile.bounds
    size = float(np.max(hi - lo))
    perimeter = sum(loop.length for loop in profile.loops)
    width = 2.0 * profile.area / perimeter if perimeter > 0 else 0.0
    if not width >= THIN_RATIO * size:
        raise GeometryError(
            f"expected a profile at least {THIN_RATIO:g} of its size thick, got {where}: about "
            f"{width:.3g} mm wide (twice its area over its perimeter) across {size:.6g} mm, which "
            f"no float32 file (STL, 3MF) can keep apart; make it at least "
            f"{THIN_RATIO * size:.3g} mm thick"
        )
    return profile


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


def _check_polygon_points(points: object, where: str) -> np.ndarray:
    try:
        p = np.array(points, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected (n, 2) polygon points for {where}, got {points!r}") from None
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError(f"expected (n, 2) polygon points for {where}, got shape {p.shape}")
    bad = ~np.all(np.isfinite(p), axis=1)
    if np.any(bad):
        raise InputError(
            f"expected finite polygon points for {where}, got {p[bad][0].tolist()} at point "
            f"{int(np.flatnonzero(bad)[0])}"
        )
    if len(p) > 1:
        scale = max(1.0, float(np.abs(p).max()))
        # Drop repeated consecutive points (and a repeated closing point): zero-length edges.
        keep = np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1) > 1e-12 * scale
        p = p[keep]
    if len(p) < 3:
        raise GeometryError(
            f"expected at least 3 distinct polygon points for {where}, got {len(p)}"
        )
    return p


# Coarse discretisation used only to check validity (self-intersections, holes inside).
_CHECK_TOLERANCE_FRACTION = 1e-3
_CHECK_ANGLE = math.radians(10.0)


def _validate_loops(loops: tuple[Loop, ...]) -> tuple[Loop, ...]:
    """Orient the loops (outer CCW, holes CW) and check the profile is a valid region."""
    lo, hi = loops[0].bounds()
    size = float(np.max(hi - lo))
    areas = [lp.signed_area for lp in loops]
    oriented = tuple(
        lp if (area > 0) == (i == 0) else lp.reversed()
        for i, (lp, area) in enumerate(zip(loops, areas, strict=True))
    )
    if len(oriented) > 1 and all(_circle_of(lp) is not None for lp in oriented):
        _validate_circles([_circle_of(lp) for lp in oriented])
        return oriented
    chord = max(size * _CHECK_TOLERANCE_FRACTION, 1e-9)
    polys = [lp.discretize(chord, _CHECK_ANGLE)[0] for lp in oriented]
    segs, nxt, owner, first = [], [], [], 0
    for k, p in enumerate(polys):
        n = len(p)
        segs.append(np.stack([p, np.roll(p, -1, axis=0)], axis=1))
        nxt.append(first + (np.arange(n) + 1) % n)
        owner.append(np.stack([np.full(n, k), np.arange(n)], axis=1))
        first += n
    hit = segments_intersect(np.concatenate(segs), np.concatenate(nxt))
    if hit is not None:
        owner_all = np.concatenate(owner)
        (la, sa), (lb, sb) = owner_all[hit[0]], owner_all[hit[1]]
        name = ["outer loop" if k == 0 else f"hole {k - 1}" for k in (la, lb)]
        at = _crossing_point(np.concatenate(segs)[hit[0]], np.concatenate(segs)[hit[1]])
        where = f"at ({at[0]:.4g}, {at[1]:.4g})"
        if la == lb:
            raise GeometryError(
                f"the {name[0]} of the profile intersects itself {where} (segments {sa} and "
                f"{sb} of the discretised loop)"
            )
        raise GeometryError(f"the {name[0]} and the {name[1]} of the profile intersect {where}")
    for i, (lp, area) in enumerate(zip(loops, areas, strict=True)):
        lo_i, hi_i = lp.bounds()
        if not abs(area) > 1e-12 * max(float(np.max(hi_i - lo_i)), 1e-300) ** 2:
            what = "outer loop" if i == 0 else f"hole {i - 1}"
            raise GeometryError(f"the {what} of the profile has zero area")
    for k in range(1, len(polys)):
        if not point_in_polygon(polys[k][0], polys[0]):
            raise GeometryError(f"hole {k - 1} of the profile lies outside the outer loop")
        for m in range(1, len(polys)):
            if m != k and point_in_polygon(polys[k][0], polys[m]):
                raise GeometryError(f"hole {k - 1} of the profile lies inside hole {m - 1}")
    return oriented


def _crossing_point(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Where segments ``p`` and ``q`` (each (2, 2)) meet; for overlapping collinear ones, a
    shared point."""
    d, e = p[1] - p[0], q[1] - q[0]
    den = d[0] * e[1] - d[1] * e[0]
    w = q[0] - p[0]
    if abs(den) > 1e-12 * max(float(np.abs(d).max() * np.abs(e).max()), 1e-300):
        s = (w[0] * e[1] - w[1] * e[0]) / den
        return p[0] + min(max(s, 0.0), 1.0) * d
    # Parallel: the end point of one that lies nearest the other is on both (they touch).
    ends = np.array([p[0], p[1], q[0], q[1]])
    other = [q, q, p, p]
    dist = [float(np.linalg.norm(x - _nearest_on(o, x))) for x, o in zip(ends, other, strict=True)]
    return ends[int(np.argmin(dist))]


def _nearest_on(seg: np.ndarray, x: np.ndarray) -> np.ndarray:
    d = seg[1] - seg[0]
    s = float(np.dot(x - seg[0], d)) / max(float(np.dot(d, d)), 1e-300)
    return seg[0] + min(max(s, 0.0), 1.0) * d


def _circle_of(loop: Loop) -> tuple[np.ndarray, float] | None:
    """``(centre, radius)`` when the loop is one full circle, else None."""
    if len(loop.edges) != 1:
        return None
    e = loop.edges[0]
    if not (isinstance(e, ArcEdge) and e.closed and e.is_circular):
        return None
    return np.array(e.center), float(e.radius)


def _validate_circles(circles: list[tuple[np.ndarray, float]]) -> None:
    """Exact checks for an outer circle with circular holes."""
    (c0, r0), holes = circles[0], circles[1:]
    for k, (c, r) in enumerate(holes):
        gap = r0 - float(np.linalg.norm(c - c0)) - r
        if gap <= 1e-12 * r0:
            if float(np.linalg.norm(c - c0)) - r >= r0:
                raise GeometryError(f"hole {k} of the profile lies outside the outer loop")
            raise GeometryError(f"the outer loop and the hole {k} of the profile intersect")
        for m in range(k):
            cm, rm = holes[m]
            dist = float(np.linalg.norm(c - cm))
            if dist <= r + rm:
                if dist + min(r, rm) <= max(r, rm):
                    inner, outer = (k, m) if r < rm else (m, k)
                    raise GeometryError(f"hole {inner} of the profile lies inside hole {outer}")
                raise GeometryError(f"the hole {m} and the hole {k} of the profile intersect")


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
        exact = _offset_exact(self, d, join)
        if exact is not None:
            return exact
        return _offset_polygonal(self, d, join, resolve_tolerance(tolerance))


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _offset_loop(loop: Loop, d: float, join: Join) -> list[Edge] | None | Literal["vanished"]:
    """Offset one loop edge by edge (material on the left); None when not possible exactly."""
    edges = loop.edges
    if len(edges) == 1 and isinstance(edges[0], ArcEdge) and edges[0].is_circular:
        e = edges[0]
        r = e.radius
        new_r = r + d if e.sweep > 0 else r - d
        if new_r <= 1e-12 * r:
            return "vanished"
        return [ArcEdge(e.center, np.array(e.axes) * (new_r / r), e.start_angle, e.sweep)]
    moved: list[list] = []
    collapsed_first = False
    for e in edges:
        if isinstance(e, LineEdge):
            t = _unit(np.subtract(e.p1, e.p0))
            n = np.array([t[1], -t[0]])
            moved.append(["line", np.add(e.p0, d * n), np.add(e.p1, d * n), e])
        elif isinstance(e, ArcEdge) and e.is_circular:
            r = e.radius
            new_r = r + d if e.sweep > 0 else r - d
            if new_r <= 1e-9 * r:
                # A fillet smaller than the offset collapses: its neighbours meet at a corner.
                if moved:
                    moved[-1][4] = True
                else:
                    collapsed_first = True
                continue
            moved.append(
                [
                    "arc",
                    ArcEdge(e.center, np.array(e.axes) * (new_r / r), e.start_angle, e.sweep),
                    None,
                    e,
                    False,
                ]
            )
            continue
        else:
            return None
        moved[-1].append(False)  # whether a collapsed arc follows this edge
    if not moved:
        return "vanished"
    if collapsed_first:
        moved[-1][4] = True
    # The offset's generators in order (the moved edges and the round joins between them) and,
    # for each and the next, the corner their carriers must cross near (None: they already meet).
    gens: list[list] = []
    meets: list[np.ndarray | None] = []
    m = len(moved)
    size = max(1.0, float(np.max(np.abs(np.concatenate(loop.bounds())))))
    for i in range(m):
        a, b = moved[i], moved[(i + 1) % m]
        if m == 1 and a[4]:
            return None
        vertex = a[3].end
        t1 = _unit(a[3].derivative(1.0))
        t2 = _unit(b[3].derivative(0.0))
        cross = float(t1[0] * t2[1] - t1[1] * t2[0])
        dot = float(t1 @ t2)
        end_a = a[2] if a[0] == "line" else a[1].end
        start_b = b[1] if b[0] == "line" else b[1].start
        gens.append(a)
        meets.append(None)
        if abs(cross) < 1e-9 and dot > 0 and not a[4]:
            if np.linalg.norm(end_a - start_b) > 1e-9 * size:
                return None
            continue
        if abs(cross) < 1e-9:
            return None  # a cusp: the offset is not local
        gap = (cross > 0) == (d > 0)
        if gap and join == "miter" and a[0] == "line" and b[0] == "line":
            gap = False
        if gap and a[4]:
            return None
        if gap:
            u0, u1 = _unit(end_a - vertex), _unit(start_b - vertex)
            sweep = math.atan2(u0[0] * u1[1] - u0[1] * u1[0], float(u0 @ u1))
            arc = ArcEdge.circular(vertex, abs(d), math.atan2(u0[1], u0[0]), sweep)
            gens.append(["arc", arc, None, None, False])
            meets.append(None)
            continue
        meets[-1] = vertex  # the offset edges overlap (or meet beyond the corner)
    return _trimmed(gens, meets)


def _trimmed(gens: list[list], meets: list) -> list[Edge] | None:
    """The offset loop's edges: each generator trimmed to where it crosses its neighbours.

    A generator that the trimming turns round (it vanished at a smaller offset, as a short
    edge between two others does) is dropped and its neighbours are crossed instead, near
    where it vanished. None when a crossing does not exist or too little is left.
    """
    gens, meets = list(gens), list(meets)
    while len(gens) >= 2:
        work = [list(g) for g in gens]
        n = len(work)
        failed, where = None, None
        for k, vertex in enumerate(meets):
            if vertex is None:
                continue
            a, b = work[k], work[(k + 1) % n]
            meet = _crossing(a, b, vertex)
            if meet is None:
                return None
            if not _trim(a, meet, end=True):
                failed, where = k, meet
                break
            if not _trim(b, meet, end=False):
                failed, where = (k + 1) % n, meet
                break
        for k, item in enumerate(work if failed is None else ()):
            if item[0] == "line":
                orig = np.subtract(item[3].p1, item[3].p0)
                new = item[2] - item[1]
                if float(new @ orig) <= 1e-9 * float(orig @ orig):
                    failed, where = k, 0.5 * (item[1] + item[2])  # it turned round
                    break
        if failed is None:
            return [LineEdge(g[1], g[2]) if g[0] == "line" else g[1] for g in work]
        meets[(failed - 1) % n] = where
        del gens[failed], meets[failed]
    return None


def _carrier(item: list) -> tuple[str, np.ndarray, np.ndarray | float]:
    """The line (point, direction) or circle (centre, radius) an offset edge lies on."""
    if item[0] == "line":
        return "line", np.asarray(item[1], dtype=float), np.subtract(item[2], item[1])
    arc = item[1]
    return "circle", np.asarray(arc.center, dtype=float), arc.radius


def _crossing(a: list, b: list, vertex: np.ndarray) -> np.ndarray | None:
    """Where the carriers of two offset edges cross nearest the original corner, or None.

    Line-line, line-circle and circle-circle crossings; None when they do not cross (the
    offset is then not local and the caller falls back to the polygonal offset).
    """
    ka, pa, qa = _carrier(a)
    kb, pb, qb = _carrier(b)
    if ka == "line" and kb == "line":
        den = float(qa[0] * qb[1] - qa[1] * qb[0])
        if abs(den) <= 1e-12 * float(np.linalg.norm(qa) * np.linalg.norm(qb)):
            return None
        w = pb - pa
        return pa + float(w[0] * qb[1] - w[1] * qb[0]) / den * qa
    if ka == "circle" and kb == "circle":
        gap = pb - pa
        dist = float(np.linalg.norm(gap))
        if dist <= 1e-12 * max(qa, qb):
            return None
        along = (dist * dist + qa * qa - qb * qb) / (2.0 * dist)
        h2 = qa * qa - along * along
        if h2 < 0.0:
            return None
        mid = pa + along / dist * gap
        perp = np.array([-gap[1], gap[0]]) / dist
        points = [mid + math.sqrt(h2) * perp, mid - math.sqrt(h2) * perp]
    else:
        (p, q), (c, r) = ((pa, qa), (pb, qb)) if ka == "line" else ((pb, qb), (pa, qa))
        qq = float(q @ q)
        w = p - c
        half = float(w @ q) / qq
        disc = half * half - (float(w @ w) - r * r) / qq
        if disc < 0.0:
            return None
        root = math.sqrt(disc)
        points = [p + (-half + root) * q, p + (-half - root) * q]
    return min(points, key=lambda x: float(np.linalg.norm(x - vertex)))


def _trim(item: list, point: np.ndarray, end: bool) -> bool:
    """Move the end (or start) of an offset edge to ``point`` on its carrier.

    An arc keeps its direction of travel; False when the trimmed arc would vanish or turn
    round (the offset is not local there).
    """
    if item[0] == "line":
        item[2 if end else 1] = point
        return True
    arc = item[1]
    local = np.linalg.solve(np.asarray(arc.axes, dtype=float), point - np.asarray(arc.center))
    angle = math.atan2(local[1], local[0])
    if end:
        start = arc.start_angle
        sweep = (angle - start) % TAU if arc.sweep > 0 else -((start - angle) % TAU)
    else:
        stop = arc.start_angle + arc.sweep
        start = angle
        sweep = (stop - angle) % TAU if arc.sweep > 0 else -((angle - stop) % TAU)
    if sweep == 0.0 or abs(sweep) > abs(arc.sweep) * (1.0 + 1e-9) + 1e-12:
        return False
    item[1] = ArcEdge(arc.center, arc.axes, start, sweep)
    return True


def _offset_exact(profile: Profile, d: float, join: Join) -> Profile | None:
    loops = []
    for k, lp in enumerate(profile.loops):
        edges = _offset_loop(lp, d, join)
        if edges == "vanished":
            if k == 0:
                raise GeometryError(
                    f"offset by {d} mm consumes the whole profile (a circle of radius "
                    f"{lp.edges[0].radius} mm)"
                )
            continue
        if edges is None:
            return None
        try:
            loops.append(Loop(tuple(edges)))
        except GeometryError:
            return None
    try:
        oriented = _validate_loops(tuple(loops))
    except GeometryError:
        return None
    if [lp.signed_area > 0 for lp in oriented] != [lp.signed_area > 0 for lp in loops]:
        return None
    return Profile._trusted(oriented, profile.segments)


def _offset_polygonal(profile: Profile, d: float, join: Join, tol: Tolerance) -> Profile:
    manifold3d = importlib.import_module("manifold3d")
    polys = profile.polygons(tol)
    section = manifold3d.CrossSection([np.asarray(p) for p in polys])
    step = min(2.0 * math.acos(max(-1.0, 1.0 - tol.chordal / abs(d))), math.radians(tol.angular))
    join_type = manifold3d.JoinType.Round if join == "round" else manifold3d.JoinType.Miter
    result = section.offset(d, join_type, 2.0, max(12, math.ceil(TAU / step)))
    contours = [np.asarray(c, dtype=float) for c in result.to_polygons()]
    contours = [c for c in contours if len(c) >= 3]
    areas = [signed_area(c) for c in contours]
    # Slivers thinner than the chordal tolerance are discretisation noise, not material.
    perimeters = [float(np.linalg.norm(c - np.roll(c, 1, axis=0), axis=1).sum()) for c in contours]
    kept = [
        k
        for k, (a, p) in enumerate(zip(areas, perimeters, strict=True))
        if abs(a) > tol.chordal * p
    ]
    contours = [contours[k] for k in kept]
    areas = [areas[k] for k in kept]
    if not any(a > 0 for a in areas):
        raise GeometryError(f"offset by {d} mm consumes the whole profile")
    outers = [c for c, a in zip(contours, areas, strict=True) if a > 0]
    holes = [c for c, a in zip(contours, areas, strict=True) if a <= 0]
    if len(outers) != 1:
        raise GeometryError(
            f"offset by {d} mm splits the profile into {len(outers)} separate pieces; "
            "a profile has one outer loop"
        )
    return Profile(outers[0], holes, segments=profile.segments)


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
    r = _check_size("circle radius r", r)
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
    a = _check_size("ellipse semi-axis a", a)
    b = _check_size("ellipse semi-axis b", b)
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
    ro = _check_size("annulus r_outer", r_outer)
    ri = _check_size("annulus r_inner", r_inner)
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
    w = _check_size("rect width w", w)
    h = _check_size("rect height h", h)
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
    r = _check_size("regular_polygon radius r", r)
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


def _check_radii(radius: object, n: int) -> np.ndarray:
    try:
        r = np.array(radius, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected a corner radius or one per point, got {radius!r}") from None
    if r.ndim == 0:
        r = np.full(n, float(r))
    if r.shape != (n,):
        raise InputError(f"expected a corner radius or {n} of them (one per point), got {r.shape}")
    bad = ~np.isfinite(r) | (r < 0.0)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"expected corner radii >= 0 (mm), got {r[i]} at point {i}")
    return r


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
