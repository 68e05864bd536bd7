"""Profile edges (lines, circular and elliptic arcs) and closed loops in the XY plane.

The polygon predicates ``segments_intersect`` and ``point_in_polygon`` live in
:mod:`dqcad.dsl.planar` and are re-exported here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from dqcad.dsl.planar import _cross, point_in_polygon, segments_intersect, signed_area
from dqcad.errors import GeometryError, InputError
from dqcad.limits import count

EdgeKind = Literal["line", "arc", "smooth"]

TAU = 2.0 * math.pi

#: Fewest segments a full turn of a closed edge is cut into, whatever the tolerance, so that
#: small circles stay round.
MIN_SEGMENTS_PER_TURN = 12

#: Sub-steps per full turn used to integrate the sampling density of an elliptic arc.
_DENSITY_STEPS = 512


def check_finite_point(value: object, name: str) -> tuple[float, float]:
    """Return ``value`` as a finite 2D point ``(x, y)`` or raise :class:`InputError`.

    Parameters
    ----------
    value : array_like, shape (2,)
    name : str
        What the point is, for the message.

    Returns
    -------
    tuple of float
        ``(x, y)``.

    Raises
    ------
    InputError
        A non-numeric value, another shape, or non-finite coordinates.
    """
    try:
        p = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected a 2D point (x, y) for {name}, got {value!r}") from None
    if p.shape != (2,):
        raise InputError(f"expected a 2D point (x, y) for {name}, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise InputError(f"expected finite coordinates for {name}, got {p.tolist()}")
    return float(p[0]), float(p[1])


def check_parameters(s: object) -> np.ndarray:
    """Return edge parameters as a float array, raising when outside [0, 1] or not finite.

    Parameters
    ----------
    s : float or array_like

    Returns
    -------
    ndarray, the shape of ``s``

    Raises
    ------
    InputError
        A non-numeric value, or a value outside [0, 1] or not finite (the message names the
        first).
    """
    try:
        arr = np.asarray(s, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected edge parameters s in [0, 1], got {s!r}") from None
    bad = ~np.isfinite(arr) | (arr < 0.0) | (arr > 1.0)
    if np.any(bad):
        first = np.flatnonzero(bad.ravel())[0]
        raise InputError(
            f"expected edge parameters s in [0, 1], got {float(arr.ravel()[first])!r} at "
            f"index {first}"
        )
    return arr


def _arc_step(radius: float, chordal: float, angular_rad: float) -> float:
    """Largest angle step on a circle of ``radius`` meeting both tolerances."""
    if chordal >= 2.0 * radius:
        chord_step = math.pi
    else:
        chord_step = 2.0 * math.acos(1.0 - chordal / radius)
    return min(chord_step, angular_rad)


def mapped_frame(
    edge: Edge, matrix: np.ndarray, offset: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The centre and axes of an arc-like edge mapped by ``p -> matrix @ p + offset``.

    Parameters
    ----------
    edge : ArcEdge or SpiralEdge
        An edge with ``center`` (2,) and ``axes`` (2, 2).
    matrix : ndarray, shape (2, 2)
    offset : ndarray, shape (2,), mm

    Returns
    -------
    center : ndarray, shape (2,), mm
    axes : ndarray, shape (2, 2)
    """
    return matrix @ np.array(edge.center) + offset, matrix @ np.array(edge.axes)


def dense_points(edge: Edge) -> np.ndarray:
    """4097 points along ``edge`` (for bounds of curves without closed-form extremes), mm.

    Parameters
    ----------
    edge : Edge

    Returns
    -------
    ndarray, shape (4097, 2), mm
        Points at parameters evenly spaced over [0, 1], both ends included.
    """
    return edge._points(np.linspace(0.0, 1.0, 4097))


class Edge:
    """One edge of a profile loop, parametrised by ``s`` in [0, 1] in loop direction.

    Subclasses: :class:`LineEdge` and :class:`ArcEdge`. ``kind`` is ``"line"``, ``"arc"``
    (a circular arc shorter than a full turn) or ``"smooth"`` (a full circle, an ellipse or an
    elliptic arc), so a B-rep kernel can choose one face type per edge.
    """

    kind: EdgeKind

    def evaluate(self, s: object) -> np.ndarray:
        """Points at parameters ``s`` in [0, 1].

        Parameters
        ----------
        s : float or array_like
            Edge parameters in [0, 1], in loop direction.

        Returns
        -------
        ndarray, shape ``s.shape + (2,)``, mm

        Raises
        ------
        InputError
            Parameters outside [0, 1] or not finite.

        Examples
        --------
        >>> from dqcad.dsl.edges import LineEdge
        >>> LineEdge((0, 0), (10, 0)).evaluate([0, 0.5, 1]).tolist()
        [[0.0, 0.0], [5.0, 0.0], [10.0, 0.0]]
        """
        return self._points(check_parameters(s))

    def derivative(self, s: object) -> np.ndarray:
        """Derivative d point / d s at ``s`` in [0, 1].

        Parameters
        ----------
        s : float or array_like
            Edge parameters in [0, 1].

        Returns
        -------
        ndarray, shape ``s.shape + (2,)``, mm per unit ``s``

        Raises
        ------
        InputError
            Parameters outside [0, 1] or not finite.
        """
        return self._derivative(check_parameters(s))

    @property
    def start(self) -> np.ndarray:
        """First point, shape (2,)."""
        return self._points(np.asarray(0.0))

    @property
    def end(self) -> np.ndarray:
        """Last point, shape (2,)."""
        return self._points(np.asarray(1.0))

    @property
    def closed(self) -> bool:
        """True when the edge alone is a closed curve (a full circle or ellipse)."""
        return False

    def _points(self, s: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _derivative(self, s: np.ndarray) -> np.ndarray:
        raise NotImplementedError


@dataclass(frozen=True)
class LineEdge(Edge):
    """A straight edge from ``p0`` to ``p1`` (each ``(x, y)`` in mm).

    Parameters
    ----------
    p0, p1 : array_like, shape (2,), mm
        Start and end point.

    Raises
    ------
    InputError
        A point that is not two finite numbers.
    """

    p0: tuple[float, float]
    p1: tuple[float, float]

    kind = "line"

    def __post_init__(self) -> None:
        object.__setattr__(self, "p0", check_finite_point(self.p0, "line start"))
        object.__setattr__(self, "p1", check_finite_point(self.p1, "line end"))

    @classmethod
    def _trusted(cls, p0: tuple[float, float], p1: tuple[float, float]) -> LineEdge:
        """Build from finite ``(x, y)`` float tuples without re-validating them."""
        edge = object.__new__(cls)
        object.__setattr__(edge, "p0", p0)
        object.__setattr__(edge, "p1", p1)
        return edge

    def _points(self, s: np.ndarray) -> np.ndarray:
        a, b = np.array(self.p0), np.array(self.p1)
        return a + s[..., None] * (b - a)

    def _derivative(self, s: np.ndarray) -> np.ndarray:
        d = np.array(self.p1) - np.array(self.p0)
        return np.broadcast_to(d, s.shape + (2,)).copy()

    @property
    def length(self) -> float:
        """Length in mm."""
        return math.dist(self.p0, self.p1)

    def reversed(self) -> LineEdge:
        """The same edge traversed the other way.

        Returns
        -------
        LineEdge
        """
        return LineEdge._trusted(self.p1, self.p0)

    def transformed(self, matrix: np.ndarray, offset: np.ndarray) -> LineEdge:
        """The edge mapped by ``p -> matrix @ p + offset``.

        Parameters
        ----------
        matrix : ndarray, shape (2, 2)
        offset : ndarray, shape (2,), mm

        Returns
        -------
        LineEdge
        """
        return LineEdge(matrix @ self.p0 + offset, matrix @ self.p1 + offset)

    def signed_area_term(self) -> float:
        """This edge's share of the loop's signed area, (1/2) integral of x dy - y dx.

        Returns
        -------
        float, mm^2
        """
        (x0, y0), (x1, y1) = self.p0, self.p1
        return 0.5 * (x0 * y1 - x1 * y0)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact axis-aligned bounds of the edge.

        Returns
        -------
        min, max : ndarray, shape (2,), mm
        """
        pts = np.array([self.p0, self.p1])
        return pts.min(axis=0), pts.max(axis=0)

    def extent(self) -> float:
        """Largest distance of the edge from the origin.

        Returns
        -------
        float, mm
        """
        return max(math.hypot(*self.p0), math.hypot(*self.p1))

    def sample_parameters(
        self, chordal: float, angular_rad: float, segments: int | None
    ) -> np.ndarray:
        """Parameters in [0, 1) of the discretisation: a line needs only its start.

        Parameters
        ----------
        chordal : float, mm
        angular_rad : float, radians
        segments : int or None
            Unused by a line (its start is exact).

        Returns
        -------
        ndarray, shape (1,)
        """
        return np.zeros(1)


@dataclass(frozen=True)
class ArcEdge(Edge):
    """A conic arc ``center + axes @ (cos a, sin a)``, ``a`` from ``start_angle`` by ``sweep``.

    Parameters
    ----------
    center : (2,) mm
    axes : (2, 2) row-major matrix whose columns are the two conjugate semi-axes; a circle of
        radius r has ``axes = r * I``.  Stored with a positive determinant (a mirrored input is
        re-parametrised so that the same points are traced in the same order).
    start_angle, sweep : float, radians; ``sweep > 0`` runs counter-clockwise, ``|sweep| <= 2 pi``.
    """

    center: tuple[float, float]
    axes: tuple[tuple[float, float], tuple[float, float]]
    start_angle: float
    sweep: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", check_finite_point(self.center, "arc centre"))
        a = np.asarray(self.axes, dtype=float)
        if a.shape != (2, 2) or not np.all(np.isfinite(a)):
            raise InputError(f"expected finite (2, 2) arc axes, got {self.axes!r}")
        start, sweep = float(self.start_angle), float(self.sweep)
        if not (math.isfinite(start) and math.isfinite(sweep)):
            raise InputError(f"expected finite arc angles, got start={start}, sweep={sweep}")
        if sweep == 0.0 or abs(sweep) > TAU * (1.0 + 1e-12):
            raise InputError(f"expected an arc sweep in (0, 2 pi] in magnitude, got {sweep}")
        det = float(np.linalg.det(a))
        if not abs(det) > 1e-300:
            raise GeometryError(f"arc axes {a.tolist()} are degenerate (zero determinant)")
        if det < 0.0:
            # (cos a, sin a) -> (cos -a, sin -a) flips the axes' handedness: same points.
            a = a @ np.diag([1.0, -1.0])
            start, sweep = -start, -sweep
        object.__setattr__(self, "axes", tuple(map(tuple, a.tolist())))
        object.__setattr__(self, "start_angle", start)
        object.__setattr__(self, "sweep", max(-TAU, min(TAU, sweep)))

    @classmethod
    def circular(
        cls, center: object, radius: float, start: float = 0.0, sweep: float = TAU
    ) -> ArcEdge:
        """A circular arc of ``radius`` (mm) about ``center``; angles in radians.

        Parameters
        ----------
        center : array_like, shape (2,), mm
        radius : float, mm
        start : float, radians
            Angle of the first point, from +X.
        sweep : float, radians
            Positive runs counter-clockwise; a full turn by default.

        Returns
        -------
        ArcEdge

        Raises
        ------
        InputError
            Non-finite values or a sweep of zero or beyond a full turn.
        GeometryError
            A zero radius.

        Examples
        --------
        >>> import math
        >>> from dqcad.dsl.edges import ArcEdge
        >>> arc = ArcEdge.circular((0, 0), 10, 0, math.pi / 2)
        >>> arc.evaluate(1.0).round(12).tolist(), round(arc.length, 9)
        ([0.0, 10.0], 15.707963268)
        """
        return cls(center, ((radius, 0.0), (0.0, radius)), start, sweep)

    @property
    def kind(self) -> EdgeKind:  # type: ignore[override]
        """``"arc"`` for a circular arc short of a full turn, else ``"smooth"``."""
        return "arc" if self.is_circular and not self.closed else "smooth"

    @property
    def closed(self) -> bool:
        """True for a full turn."""
        return abs(self.sweep) >= TAU * (1.0 - 1e-12)

    @property
    def is_circular(self) -> bool:
        """True when the axes are a rotation times a radius (a circle, not an ellipse)."""
        a = np.array(self.axes)
        g = a.T @ a
        scale = g[0, 0] + g[1, 1]
        return abs(g[0, 0] - g[1, 1]) <= 1e-12 * scale and abs(g[0, 1]) <= 1e-12 * scale

    @property
    def radius(self) -> float | None:
        """Radius in mm of a circular arc, ``None`` for an elliptic one."""
        if not self.is_circular:
            return None
        return math.sqrt(float(np.linalg.det(np.array(self.axes))))

    def _angles(self, s: np.ndarray) -> np.ndarray:
        return self.start_angle + s * self.sweep

    def _points(self, s: np.ndarray) -> np.ndarray:
        ang = self._angles(s)
        u = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        return np.array(self.center) + u @ np.array(self.axes).T

    def _derivative(self, s: np.ndarray) -> np.ndarray:
        ang = self._angles(s)
        du = np.stack([-np.sin(ang), np.cos(ang)], axis=-1) * self.sweep
        return du @ np.array(self.axes).T

    @property
    def end(self) -> np.ndarray:
        """Last point, shape (2,); exactly the start for a full turn."""
        if self.closed:
            return self._points(np.asarray(0.0))
        return self._points(np.asarray(1.0))

    @property
    def length(self) -> float:
        """Arc length in mm (exact for circles, 2048-point Simpson rule for ellipses)."""
        r = self.radius
        if r is not None:
            return r * abs(self.sweep)
        s = np.linspace(0.0, 1.0, 2049)
        speed = np.linalg.norm(self._derivative(s), axis=-1)
        simpson = speed[0] + speed[-1] + 4 * speed[1:-1:2].sum() + 2 * speed[2:-1:2].sum()
        return float(simpson) / (3 * 2048)

    def reversed(self) -> ArcEdge:
        """The same arc traversed the other way.

        Returns
        -------
        ArcEdge
        """
        return ArcEdge(self.center, self.axes, self.start_angle + self.sweep, -self.sweep)

    def transformed(self, matrix: np.ndarray, offset: np.ndarray) -> ArcEdge:
        """The arc mapped by ``p -> matrix @ p + offset``.

        Parameters
        ----------
        matrix : ndarray, shape (2, 2)
            Any invertible matrix (a circle may become an ellipse).
        offset : ndarray, shape (2,), mm

        Returns
        -------
        ArcEdge
        """
        return ArcEdge(*mapped_frame(self, matrix, offset), self.start_angle, self.sweep)

    def signed_area_term(self) -> float:
        """Exact share of the loop's signed area, (1/2) integral of x dy - y dx.

        Returns
        -------
        float, mm^2
        """
        a = np.array(self.axes)
        c = np.array(self.center)
        a0, a1 = self.start_angle, self.start_angle + self.sweep
        du = np.array([math.cos(a1) - math.cos(a0), math.sin(a1) - math.sin(a0)])
        return 0.5 * (float(_cross(c, a @ du)) + float(np.linalg.det(a)) * self.sweep)

    def _contains_angle(self, angles: np.ndarray) -> np.ndarray:
        if self.sweep > 0:
            frac = np.mod(angles - self.start_angle, TAU) / self.sweep
        else:
            frac = np.mod(self.start_angle - angles, TAU) / -self.sweep
        return frac <= 1.0

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact axis-aligned bounds of the arc.

        Returns
        -------
        min, max : ndarray, shape (2,), mm
        """
        a = np.array(self.axes)
        crit = np.arctan2(a[:, 1], a[:, 0])
        cand = np.concatenate([crit, crit + math.pi])
        cand = cand[self._contains_angle(cand)]
        s = np.concatenate([[0.0, 1.0], np.mod(cand - self.start_angle, TAU) / abs(self.sweep)])
        if self.sweep < 0:
            s[2:] = np.mod(self.start_angle - cand, TAU) / -self.sweep
        pts = self._points(np.clip(s, 0.0, 1.0))
        return pts.min(axis=0), pts.max(axis=0)

    def extent(self) -> float:
        """Largest distance of the arc from the origin (exact for circles).

        Returns
        -------
        float, mm
        """
        r = self.radius
        c = np.array(self.center)
        if r is not None:
            a = np.array(self.axes) / r
            # In the arc's own angle the farthest point lies in the direction of the centre.
            local = a.T @ c
            phi = math.atan2(local[1], local[0]) if np.any(local) else self.start_angle
            cand = np.array([phi])
            best = [math.hypot(*self.start), math.hypot(*self.end)]
            if self._contains_angle(cand)[0]:
                best.append(float(np.linalg.norm(c)) + r)
            return max(best)
        return float(np.linalg.norm(dense_points(self), axis=1).max())

    def sample_parameters(
        self, chordal: float, angular_rad: float, segments: int | None
    ) -> np.ndarray:
        """Parameters in [0, 1) of a discretisation meeting the tolerances.

        With ``segments`` (per full turn) the arc is cut uniformly in angle; otherwise a circle is
        cut uniformly with the exact sagitta bound and an ellipse by equidistributing the number
        of steps its local curvature needs.

        Parameters
        ----------
        chordal : float, mm
            Largest distance between the arc and its chords.
        angular_rad : float, radians
            Largest tangent turn per segment.
        segments : int or None
            Segments per full turn (overrides the tolerances).

        Returns
        -------
        ndarray, shape (n,)
            Increasing, starting at 0; at least :data:`MIN_SEGMENTS_PER_TURN` per full turn
            without ``segments``.
        """
        turns = abs(self.sweep) / TAU
        floor = 3 if self.closed else 1
        if segments is not None:
            n = max(floor, math.ceil(segments * turns - 1e-9))
            return np.arange(n) / n
        minimum = max(floor, math.ceil(MIN_SEGMENTS_PER_TURN * turns - 1e-9))
        r = self.radius
        what = (
            f"an arc of {math.degrees(abs(self.sweep)):.4g} deg at chordal tolerance {chordal:g} "
            f"mm / angular tolerance {math.degrees(angular_rad):.3g} deg"
        )
        fix = "give segments= or a coarser tolerance (dqcad.tolerance(chordal=..., angular=...))"
        if r is not None:
            steps = abs(self.sweep) / _arc_step(r, chordal, angular_rad)
            n = max(minimum, count("segments", steps, f"{what} (radius {r:g} mm)", fix))
            return np.arange(n) / n
        m = max(16, math.ceil(_DENSITY_STEPS * turns))
        s = np.linspace(0.0, 1.0, m + 1)
        d = self._derivative(s)
        speed2 = np.einsum("...i,...i->...", d, d)
        det = float(np.linalg.det(np.array(self.axes)))
        # Tangent turning per unit s, and local radius of curvature.
        turn = det * abs(self.sweep) ** 3 / speed2
        rho = speed2**1.5 / (det * abs(self.sweep) ** 3)
        step = np.array([_arc_step(float(r_), chordal, angular_rad) for r_ in rho])
        density = turn / step
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) / m)])
        n = max(minimum, count("segments", cum[-1] - 1e-9, f"{what} (an ellipse)", fix))
        return np.interp(np.arange(n) * (cum[-1] / n), cum, s)


@dataclass(frozen=True)
class Loop:
    """A closed chain of edges, each starting where the previous one ends.

    Parameters
    ----------
    edges : sequence of Edge
        In loop order; the last one ends where the first starts. Orientation is the edges'
        order; a :class:`Profile` stores its outer loop counter-clockwise and its holes
        clockwise.

    Raises
    ------
    InputError
        No edges, or an item that is not an :class:`Edge`.
    GeometryError
        When an edge does not end where the next one starts (the message names both and the
        gap).
    """

    edges: tuple[Edge, ...]

    def __post_init__(self) -> None:
        edges = tuple(self.edges)
        if not edges:
            raise InputError("expected at least one edge in a loop, got none")
        for i, e in enumerate(edges):
            if not isinstance(e, Edge):
                raise InputError(f"expected Edge objects in a loop, got {type(e).__name__} at {i}")
        object.__setattr__(self, "edges", edges)
        ends = np.array([_end_points(e) for e in edges])  # (n, 2 [start, end], 2)
        size = max(1.0, float(np.abs(ends).max()))
        gaps = np.linalg.norm(ends[:, 1] - np.roll(ends[:, 0], -1, axis=0), axis=1)
        if np.any(gaps > 1e-9 * size):
            i = int(np.flatnonzero(gaps > 1e-9 * size)[0])
            j = (i + 1) % len(edges)
            raise GeometryError(
                f"loop is not closed: edge {i} ends at {ends[i, 1].tolist()} but edge {j} "
                f"starts at {ends[j, 0].tolist()} (gap {gaps[i]:.3g} mm)"
            )

    @property
    def is_polygon(self) -> bool:
        """True when every edge is a line."""
        return all(type(e) is LineEdge for e in self.edges)

    @property
    def signed_area(self) -> float:
        """Exact signed area in mm^2: positive when counter-clockwise."""
        if self.is_polygon:
            return signed_area(np.array([e.p0 for e in self.edges]))
        return float(sum(e.signed_area_term() for e in self.edges))

    @property
    def is_counterclockwise(self) -> bool:
        """True when the loop runs counter-clockwise (positive signed area)."""
        return self.signed_area > 0.0

    @property
    def length(self) -> float:
        """Perimeter in mm."""
        return float(sum(e.length for e in self.edges))

    def reversed(self) -> Loop:
        """The loop traversed the other way.

        Returns
        -------
        Loop
        """
        return Loop(tuple(e.reversed() for e in reversed(self.edges)))

    def transformed(self, matrix: np.ndarray, offset: np.ndarray) -> Loop:
        """The loop mapped by ``p -> matrix @ p + offset``.

        Parameters
        ----------
        matrix : ndarray, shape (2, 2)
        offset : ndarray, shape (2,), mm

        Returns
        -------
        Loop
        """
        return Loop(tuple(e.transformed(matrix, offset) for e in self.edges))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact axis-aligned bounds of the loop.

        Returns
        -------
        min, max : ndarray, shape (2,), mm
        """
        if self.is_polygon:
            p = np.array([e.p0 for e in self.edges])
            return p.min(axis=0), p.max(axis=0)
        b = [e.bounds() for e in self.edges]
        return np.min([x[0] for x in b], axis=0), np.max([x[1] for x in b], axis=0)

    def extent(self) -> float:
        """Largest distance of the loop from the origin.

        Returns
        -------
        float, mm
        """
        return max(e.extent() for e in self.edges)

    def discretize(
        self, chordal: float, angular_rad: float, segments: int | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points, edge index and edge parameter of a polygon meeting the tolerances.

        Returns
        -------
        points : (n, 2) float, the last point not repeated; every edge's start point is exact.
        edge_index : (n,) int, the edge each point lies on (the edge it starts).
        edge_parameter : (n,) float in [0, 1), the point's parameter on that edge.
        """
        if self.is_polygon:
            n = len(self.edges)
            pts = np.array([e.p0 for e in self.edges])
            return pts, np.arange(n, dtype=np.int64), np.zeros(n)
        pts, idx, par = [], [], []
        for i, e in enumerate(self.edges):
            s = e.sample_parameters(chordal, angular_rad, segments)
            pts.append(e._points(s))
            idx.append(np.full(len(s), i, dtype=np.int64))
            par.append(s)
        return np.concatenate(pts), np.concatenate(idx), np.concatenate(par)


def polygon_loop(points: np.ndarray) -> Loop:
    """A loop of line edges through ``points`` (n, 2), closing back to the first.

    Parameters
    ----------
    points : ndarray, shape (n, 2), mm
        Corners in order; the first is not repeated at the end.

    Returns
    -------
    Loop
    """
    p = [tuple(map(float, x)) for x in np.asarray(points, dtype=float)]
    n = len(p)
    return Loop(tuple(LineEdge._trusted(p[i], p[(i + 1) % n]) for i in range(n)))


def _end_points(edge: Edge) -> tuple[tuple[float, float], tuple[float, float]]:
    if type(edge) is LineEdge:
        return edge.p0, edge.p1
    return tuple(edge.start.tolist()), tuple(edge.end.tolist())


__all__ = [
    "ArcEdge",
    "Edge",
    "LineEdge",
    "Loop",
    "point_in_polygon",
    "polygon_loop",
    "segments_intersect",
]
