"""Chamfered and filleted straight extrusions as B-reps built from their offset sections.

An end treatment of size ``c`` is the family of sections ``profile.offset(-d)`` at height
``s(d)`` from the end face: a 45 degree chamfer has ``s = c - d``, a fillet of radius ``r`` the
quarter circle ``(d, s) = (r - r sin a, r - r cos a)``. Each edge of an offset section lies on a
carrier that moves with ``d``: a line shifted by ``d``, an arc about its centre with radius
``r - d`` (``r + d`` round a hole), a round join of radius ``d`` about a reflex corner. The
treatment's face of one carrier is the surface its offset edges trace; its borders with the
neighbours are the traces of the sections' corners.

The end's section curve (a line for a chamfer, the rational quadratic quarter circle for a
fillet) is cut into pieces. On a piece, a face's poles are the offset edge's rational poles at
the piece's control insets, lifted to their heights and weighted by the piece's weights. Where
the edge's homogeneous poles are affine in ``d`` (lines between lines, whole circles, arcs
tangent to their neighbours, round joins) this is the treatment's surface exactly: planes,
cones, cylinders and tori. Where they are not (a line crossing an arc: the corner runs on a
conic) it is a fit whose distance to the exact offset is measured and halved by splitting the
pieces until it is within the B-rep tolerance. Pieces also break where the offset changes its
edges (a short edge vanishing), and such an edge's face ends in a point there.

Neighbouring faces share their corner traces pole for pole, so the treatment faces, the walls
between the ends and the two caps sew into one closed shell: no Boolean, no OCCT fillet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.dsl.basis import bernstein_matrix
from dqcad.dsl.edges import ArcEdge, LineEdge
from dqcad.kernels import brep_rational as rational

#: Most halvings of an end's pieces while the fit is farther than the B-rep tolerance.
MAX_REFINEMENTS: int = 6

#: Largest deviation, relative to the profile's size, of a treatment face counted as exact.
EXACT_RELATIVE: float = 1e-9

#: Insets sampled to find where the offset changes its edges (then bisected to rounding).
EVENT_SAMPLES: int = 16

#: Relative resolution to which an event must be bisected when the offset cannot be computed
#: closer to it (its vanishing edge is then a few rounding errors long).
EVENT_RELATIVE: float = 1e-6

#: Fraction of the B-rep tolerance the pieces next to an event are fitted to.
EVENT_FIT: float = 1e-4

Label = tuple[str, int]


@dataclass(frozen=True)
class EndProfile:
    """One end treatment's section in the (inset, height) plane.

    Attributes
    ----------
    kind : {"chamfer", "fillet"}
    size : float, mm
        The chamfer's width or the fillet's radius.
    z_end : float, mm
        Height of the end face.
    up : float
        +1 when the treatment rises from a bottom end face, -1 when it falls from a top one.
    """

    kind: str
    size: float
    z_end: float
    up: float

    def _angle(self, u: float) -> float:
        return 0.5 * math.pi * u

    def piece(self, u0: float, u1: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Control insets, heights and weights of the section curve on ``[u0, u1]``.

        ``u = 0`` is the end face (inset ``size``), ``u = 1`` the full section (inset 0).

        Returns
        -------
        (ndarray, ndarray, ndarray)
            Insets (mm), heights z (mm) and weights, each of shape (2,) for a chamfer and
            (3,) for a fillet (a rational quadratic arc).
        """
        c = self.size
        if self.kind == "chamfer":
            d = np.array([c * (1.0 - u0), c * (1.0 - u1)])
            s = np.array([c * u0, c * u1])
            w = np.ones(2)
        else:
            a0, a1 = self._angle(u0), self._angle(u1)
            h, am = 0.5 * (a1 - a0), 0.5 * (a0 + a1)
            sin = np.array([math.sin(a0), math.sin(am) / math.cos(h), math.sin(a1)])
            cos = np.array([math.cos(a0), math.cos(am) / math.cos(h), math.cos(a1)])
            d, s = c * (1.0 - sin), c * (1.0 - cos)
            w = np.array([1.0, math.cos(h), 1.0])
        return np.maximum(d, 0.0), self.z_end + self.up * s, w

    def sample(self, u0: float, u1: float, degree: int) -> tuple[np.ndarray, ...]:
        """Insets, heights and homogeneous weights at ``degree + 1`` uniform parameters of the
        piece ``[u0, u1]`` of the section curve (its own rational parametrisation).

        Returns
        -------
        (ndarray, ndarray, ndarray), each of shape (degree + 1,)
        """
        d, z, w = self.piece(u0, u1)
        basis = bernstein_matrix(len(w), np.linspace(0.0, 1.0, degree + 1)) * w
        weight = basis.sum(axis=1)
        return basis @ d / weight, basis @ z / weight, weight

    def u_of_inset(self, d: float) -> float:
        """The section-curve parameter where the inset is ``d`` mm.

        Parameters
        ----------
        d : float, mm
            An inset from the full section, clipped to [0, size].

        Returns
        -------
        float
            The parameter in [0, 1] along the end's section curve (0 at the end face).
        """
        x = min(max(d / self.size, 0.0), 1.0)
        return 1.0 - x if self.kind == "chamfer" else math.asin(1.0 - x) / (0.5 * math.pi)

    def inset_at(self, z: np.ndarray) -> np.ndarray:
        """The exact treatment's inset at heights along the extrusion.

        Parameters
        ----------
        z : array_like, mm
            Heights, any shape.

        Returns
        -------
        ndarray, mm
            The inset at each height, shape as ``z``: ``size`` at the end face, 0 where the
            treatment meets the full section and beyond it.
        """
        c = self.size
        s = np.clip(self.up * (np.asarray(z, dtype=float) - self.z_end), 0.0, c)
        if self.kind == "chamfer":
            return c - s
        return c - np.sqrt(np.maximum(c * c - (c - s) ** 2, 0.0))


@dataclass(frozen=True)
class TreatedSolid:
    """The B-rep of an end-treated extrusion.

    Attributes
    ----------
    shape : TopoDS_Solid
    exact : int
        Faces that are the exact surfaces (treatment faces within rounding, walls, caps).
    fitted : int
        Treatment faces fitted within the B-rep tolerance.
    deviation : float
        Largest distance (mm) measured between a treatment face and the exact offsets.
    """

    shape: Any
    exact: int
    fitted: int
    deviation: float


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _plain(edge: Any) -> bool:
    return isinstance(edge, LineEdge) or (isinstance(edge, ArcEdge) and edge.is_circular)


def _arc(edge: Any) -> bool:
    return isinstance(edge, ArcEdge)


def _radius_at(base: ArcEdge, d: float) -> float:
    return base.radius - d if base.sweep > 0 else base.radius + d


def _matches(edge: Any, base: Any, d: float, tol: float) -> bool:
    """Whether ``edge`` lies on the carrier of ``base`` moved inward by ``d``."""
    if isinstance(base, LineEdge):
        if not isinstance(edge, LineEdge):
            return False
        t = _unit(np.subtract(base.p1, base.p0))
        along = np.subtract(edge.p1, edge.p0)
        if float(np.linalg.norm(along)) > tol and float(_unit(along) @ t) < 1.0 - 1e-9:
            return False
        n = np.array([-t[1], t[0]])
        return all(abs(float(np.subtract(p, base.p0) @ n) - d) <= tol for p in (edge.p0, edge.p1))
    if not (isinstance(edge, ArcEdge) and edge.is_circular) or (edge.sweep > 0) != (base.sweep > 0):
        return False
    close = np.linalg.norm(np.subtract(edge.center, base.center)) <= tol
    return bool(close and abs(edge.radius - _radius_at(base, d)) <= tol)


def _is_join(edge: Any, vertex: np.ndarray, d: float, tol: float) -> bool:
    return (
        isinstance(edge, ArcEdge)
        and edge.is_circular
        and abs(edge.radius - d) <= tol
        and float(np.linalg.norm(np.subtract(edge.center, vertex))) <= tol
    )


def _label_loop(base: tuple, edges: tuple, d: float, tol: float) -> tuple | None:
    """Which carrier each offset edge lies on, in loop order from the first base edge.

    Returns
    -------
    (labels, edges) or None
        ``("edge", i)`` for an edge on base edge i's carrier, ``("join", i)`` for the round
        join at the end of base edge i; None when the edges do not follow the base loop.
    """
    n, m = len(base), len(edges)
    for j0 in range(min(m, 2)):
        for i0 in range(n):
            if not _matches(edges[j0], base[i0], d, tol):
                continue
            labels, p = [("edge", i0)], i0
            for k in range(1, m):
                e = edges[(j0 + k) % m]
                nxt = None
                for step in range(n):
                    q = (p + step) % n
                    if step and q == i0:
                        break
                    if _is_join(e, base[q].end, d, tol):
                        nxt = ("join", q)
                        break
                    if step and _matches(e, base[q], d, tol):
                        nxt = ("edge", q)
                        break
                if nxt is None:
                    break
                labels.append(nxt)
                p = nxt[1]
            if len(labels) != m or len(set(labels)) != m:
                continue
            order = list(np.roll(np.arange(m), -labels.index(min(labels))))
            rolled = [edges[(j0 + k) % m] for k in range(m)]
            return tuple(labels[k] for k in order), tuple(rolled[k] for k in order)
    return None


class _Sections:
    """The profile's exact inward offsets, labelled by carrier, cached by inset."""

    def __init__(self, base: Any) -> None:
        self.base = base
        lo, hi = base.bounds
        self.scale = max(1.0, float(np.max(np.abs(np.concatenate([lo, hi])))))
        self.cache: dict[float, Any] = {}

    def at(self, d: float) -> list | None:
        """Per base loop ``(labels, edges)`` of the offset by ``d`` > 0, or None."""
        if d not in self.cache:
            self.cache[d] = self._compute(d)
        return self.cache[d]

    def _compute(self, d: float) -> list | None:
        from dqcad.errors import GeometryError

        try:
            off = self.base.offset(-d)
        except GeometryError:
            return None
        loops = list(off.loops)
        if len(loops) != len(self.base.loops):
            return None
        if not all(_plain(e) for lp in loops for e in lp.edges):
            return None
        out = []
        tol = 1e-9 * self.scale
        for lp in self.base.loops:
            for k, cand in enumerate(loops):
                found = _label_loop(lp.edges, cand.edges, d, tol)
                if found is not None:
                    out.append(found)
                    del loops[k]
                    break
            else:
                return None
        return out

    def signature(self, d: float) -> tuple | None:
        """The labels of every loop at inset ``d``, or None."""
        found = self.at(d)
        return None if found is None else tuple(labels for labels, _ in found)


def _intervals(sections: _Sections, size: float) -> list[tuple[float, float, tuple]] | None:
    """Inset intervals ``(d_lo, d_hi, labels)`` on which the offset keeps its edges."""
    ds = size * np.linspace(0.0, 1.0, EVENT_SAMPLES + 1)
    ds[0] = size * 1e-7
    sigs = [sections.signature(float(d)) for d in ds]
    if any(s is None for s in sigs):
        return None
    events: list[float] = []

    def split(lo: float, s_lo: tuple, hi: float, s_hi: tuple) -> bool:
        if s_lo == s_hi:
            return True
        if hi - lo <= 1e-13 * size:
            events.append(hi)
            return True
        for f in (0.5, 0.375, 0.625):
            mid = lo + f * (hi - lo)
            s_mid = sections.signature(mid)
            if s_mid is not None:
                return split(lo, s_lo, mid, s_mid) and split(mid, s_mid, hi, s_hi)
        if hi - lo <= EVENT_RELATIVE * size:
            # within rounding of the event the vanishing edge's crossings are ill-conditioned;
            # this close, the faces on either side meet within the sewing tolerance
            events.append(hi)
            return True
        return False

    for k in range(EVENT_SAMPLES):
        if not split(float(ds[k]), sigs[k], float(ds[k + 1]), sigs[k + 1]):
            return None
    bounds = [0.0, *events, size]
    out = []
    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):
        sig = sections.signature(0.5 * (lo + hi))
        if sig is None:
            return None
        out.append((lo, hi, sig))
    return out


@dataclass(frozen=True)
class _Member:
    """One offset edge: the edge itself, or a point where it has shrunk to nothing."""

    label: Label
    edge: Any = None
    point: np.ndarray | None = None
    sweep: float = 0.0


def _members(sections: _Sections, d: float, sig: tuple, joins: dict) -> list | None:
    """Per loop, the members of labels ``sig`` at inset ``d`` (points where edges vanished)."""
    base = sections.base
    if d <= 0.0:
        out = []
        for loop, (lp, labels) in enumerate(zip(base.loops, sig, strict=True)):
            row = []
            for kind, i in labels:
                if kind == "edge":
                    row.append(_Member((kind, i), edge=lp.edges[i]))
                else:
                    point = np.asarray(lp.edges[i].end, dtype=float)
                    row.append(_Member((kind, i), point=point, sweep=joins[(loop, kind, i)]))
            out.append(row)
        return out
    found = sections.at(d)
    if found is None:
        return None
    out = []
    tol = 1e-9 * sections.scale
    for (labels, edges), want in zip(found, sig, strict=True):
        have = dict(zip(labels, edges, strict=True))
        for label, e in have.items():
            if label not in want and e.length > tol:
                return None  # an edge the interval does not have
        row: list[_Member | None] = [
            _Member(lab, edge=have[lab]) if lab in have else None for lab in want
        ]
        for k, member in enumerate(row):
            if member is None:  # vanished: a point where its neighbours meet
                nxt = next(
                    (
                        row[(k + s) % len(row)]
                        for s in range(1, len(row))
                        if row[(k + s) % len(row)]
                    ),
                    None,
                )
                if nxt is None or nxt.edge is None:
                    return None
                row[k] = _Member(want[k], point=np.asarray(nxt.edge.start, dtype=float))
        out.append(row)
    return out


def _spans(member: _Member, count: int, line: bool) -> list[tuple[np.ndarray, np.ndarray]]:
    """A member's rational spans ``(points (k, 2), weights (k,))``, ``count`` for an arc."""
    if member.edge is not None:
        spans = rational.edge_spans(member.edge, count=None if line else count)
        return [(s.points, s.weights) for s in spans]
    p = member.point
    if line:
        return [(np.array([p, p]), np.ones(2))]
    w = math.cos(member.sweep / count / 2.0)
    return [(np.array([p, p, p]), np.array([1.0, w, 1.0]))] * count


def _patch(rows: list, z: np.ndarray, w: np.ndarray) -> rational.RationalPatch | None:
    """The patch interpolating span rows (one ``(points, weights)`` per sampled inset).

    Row j is the offset edge's span at the piece's j-th uniform parameter, at height
    ``z[j]`` with the section curve's homogeneous weight ``w[j]``: the homogeneous poles are
    interpolated by a Bezier of degree ``len(rows) - 1`` along the piece, which reproduces
    them exactly where they are polynomials of that degree. None when a weight is not positive.
    """
    homogeneous = np.stack(
        [
            np.column_stack([pts, np.full(len(pts), zk), np.ones(len(pts))]) * (wts * wk)[:, None]
            for (pts, wts), zk, wk in zip(rows, z, w, strict=True)
        ]
    )  # (Q + 1, poles, 4)
    q = len(rows) - 1
    coeffs = np.linalg.solve(
        bernstein_matrix(q + 1, np.linspace(0.0, 1.0, q + 1)), homogeneous.reshape(q + 1, -1)
    )
    coeffs = np.moveaxis(coeffs.reshape(homogeneous.shape), 0, 1)  # (poles, Q + 1, 4)
    weights = coeffs[..., 3]
    if (weights <= 0.0).any():
        return None
    poles = coeffs[..., :3] / weights[..., None]
    du, dv = poles.shape[0] - 1, poles.shape[1] - 1
    u = rational.KnotAxis(du, np.array([0.0, 1.0]), np.array([du + 1, du + 1]))
    v = rational.KnotAxis(dv, np.array([0.0, 1.0]), np.array([dv + 1, dv + 1]))
    return rational.RationalPatch(poles, weights, u, v)


def _distance(patch: rational.RationalPatch, base_edge: Any, kind: str, end: EndProfile) -> float:
    """Largest horizontal distance from the patch to its carrier's exact offset."""
    grid = np.linspace(0.0, 1.0, 7)
    pts = patch.evaluate(grid, grid).reshape(-1, 3)
    d = end.inset_at(pts[:, 2])
    xy = pts[:, :2]
    if kind == "join":
        gap = np.linalg.norm(xy - np.asarray(base_edge.end), axis=1) - d
    elif isinstance(base_edge, LineEdge):
        t = _unit(np.subtract(base_edge.p1, base_edge.p0))
        gap = (xy - np.asarray(base_edge.p0)) @ np.array([-t[1], t[0]]) - d
    else:
        rad = base_edge.radius - d if base_edge.sweep > 0 else base_edge.radius + d
        gap = np.linalg.norm(xy - np.asarray(base_edge.center), axis=1) - rad
    return float(np.abs(gap).max())


def _end_patches(
    sections: _Sections, end: EndProfile, counts: dict, tolerance: float
) -> tuple[list, float] | None:
    """Patches of one end treatment: per piece (from the end face up), per loop, per label,
    the list of span patches; and the largest measured deviation. None when not exact."""
    intervals = _intervals(sections, end.size)
    if intervals is None:
        return None
    base = sections.base
    joins: dict = {}
    ref = sections.at(0.5 * intervals[0][1])
    for k, (labels, edges) in enumerate(ref):
        for label, e in zip(labels, edges, strict=True):
            if label[0] == "join":
                joins[(k, *label)] = float(e.sweep)
                counts[(k, *label)] = max(1, math.ceil(abs(e.sweep) / rational.ARC_SPAN - 1e-9))
    native = 1 if end.kind == "chamfer" else 2

    def piece_at(u0: float, u1: float, sig: tuple, degree: int) -> tuple[list, float] | None:
        d, z, w = end.sample(u0, u1, degree)
        members = [_members(sections, float(dk), sig, joins) for dk in d]
        if any(m is None for m in members):
            return None
        piece, worst = [], 0.0
        for k, (lp, labels) in enumerate(zip(base.loops, sig, strict=True)):
            row = []
            for p, (kind, i) in enumerate(labels):
                line = kind == "edge" and isinstance(lp.edges[i], LineEdge)
                spans = [_spans(m[k][p], counts[(k, kind, i)], line) for m in members]
                patches = [_patch([s[j] for s in spans], z, w) for j in range(len(spans[0]))]
                if any(pt is None for pt in patches):
                    return None
                gaps = [_distance(pt, lp.edges[i], kind, end) for pt in patches]
                worst = max(worst, *gaps)
                row.append(list(zip(patches, gaps, strict=True)))
            piece.append(row)
        return piece, worst

    # u runs from the end face (largest inset) to the full section; a piece whose faces stray
    # beyond the tolerance is halved (all faces of a piece share its breaks, so they still meet)
    breaks = sorted({end.u_of_inset(d) for lo, hi, _ in intervals for d in (lo, hi)})
    sigs = [sig for *_, sig in reversed(intervals)]
    pieces, worst = [], 0.0
    spans = list(zip(breaks[:-1], breaks[1:], strict=True))
    for j, ((u_lo, u_hi), sig) in enumerate(zip(spans, sigs, strict=True)):
        # the breaks where one of this interval's edges ends in a point (vanishes beyond)
        ends = [
            u
            for u, other in ((u_lo, j - 1), (u_hi, j + 1))
            if 0 <= other < len(sigs) and _loses(sig, sigs[other])
        ]
        found = piece_at(u_lo, u_hi, sig, native)
        degree = native
        if found is None or found[1] > EXACT_RELATIVE * sections.scale:
            degree = native + 2  # not affine in the inset: fit with room to spare
        todo = [(u_lo, u_hi, 0)]
        while todo:
            u0, u1, depth = todo.pop(0)
            found = piece_at(u0, u1, sig, degree)
            # next to an event a vanishing edge's face narrows to a point: its two corner
            # traces must be fitted much closer than the face is wide, or they cross there
            near = any(min(abs(u0 - e), abs(u1 - e)) <= 1e-12 for e in ends)
            if found is not None and found[1] <= tolerance * (EVENT_FIT if near else 1.0):
                pieces.append(found[0])
                worst = max(worst, found[1])
            elif depth < MAX_REFINEMENTS:
                mid = 0.5 * (u0 + u1)
                todo[:0] = [(u0, mid, depth + 1), (mid, u1, depth + 1)]
            else:
                return None
    return pieces, worst


def _loses(sig: tuple, other: tuple) -> bool:
    """Whether labels of ``sig`` are missing from the neighbouring interval's ``other``."""
    return any(set(a) - set(b) for a, b in zip(sig, other, strict=True))


def _plane_of(points: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray] | None:
    """(origin, normal) of the plane through ``points`` (n, 3), or None if they are not
    coplanar to rounding (a face with coplanar poles lies in their plane)."""
    centre = points.mean(axis=0)
    _, sig, vt = np.linalg.svd(points - centre)
    if sig[1] <= 1e-9 * scale or sig[2] > 1e-12 * scale:
        return None
    return centre, vt[2]


def _planar(surface: Any, plane: tuple[np.ndarray, np.ndarray]) -> Any:
    """A face of the analytic plane bounded by the patch's four boundary curves (the points a
    boundary has shrunk to are left out), so Booleans meet it as a plane."""
    from dqcad.kernels import brep_occ as occ

    u0, u1, v0, v1 = surface.Bounds()
    curves = [surface.VIso(v0), surface.UIso(u1), surface.VIso(v1).Reversed()]
    curves.append(surface.UIso(u0).Reversed())
    edges = []
    for curve in curves:
        a, b = curve.Value(curve.FirstParameter()), curve.Value(curve.LastParameter())
        mid = curve.Value(0.5 * (curve.FirstParameter() + curve.LastParameter()))
        if a.Distance(b) + a.Distance(mid) > 1e-12 * max(1.0, abs(a.X()) + abs(a.Y())):
            edges.append(occ.edge_of_curve(curve))
    return occ.planar_face(plane[0], plane[1], occ.wire_of_edges(edges))


def treated_extrusion(
    base: Any, ends: tuple, z0: float, z1: float, tolerance: float, where: str
) -> TreatedSolid | None:
    """The B-rep of a straight extrusion of ``base`` from ``z0`` to ``z1`` with end treatments.

    Parameters
    ----------
    base : Profile
        The untreated section (lines and circular arcs).
    ends : ((kind, size), (kind, size))
        The bottom and top treatments, ``kind`` "chamfer" or "fillet", size in mm (0: none).
    z0, z1 : float, mm
        Heights of the bottom and top faces.
    tolerance : float, mm
        The B-rep tolerance the fitted treatment faces must keep to.
    where : str
        What to name in an error.

    Returns
    -------
    TreatedSolid or None
        None when the profile has edges other than lines and circular arcs, when its offsets
        are not exact (a hole closing up, a polygonal fallback) or a fit stays out of
        tolerance; the caller then uses the fitted loft.

    Raises
    ------
    KernelError, GeometryError
        When OCCT cannot sew one valid closed solid.
    """
    from dqcad.kernels import brep_occ as occ
    from dqcad.kernels.brep_build import SEWING_RELATIVE

    if not all(_plain(e) for lp in base.loops for e in lp.edges):
        return None
    sections = _Sections(base)
    counts: dict = {}
    for k, lp in enumerate(base.loops):
        for i, e in enumerate(lp.edges):
            count = math.ceil(abs(e.sweep) / rational.ARC_SPAN - 1e-9) if _arc(e) else 1
            counts[(k, "edge", i)] = max(1, count)
    treated, worst, exact, fitted = [], 0.0, 0, 0
    wall = [z0, z1]
    for k, ((kind, size), z_end, up) in enumerate(zip(ends, (z0, z1), (1.0, -1.0), strict=True)):
        if size <= 0.0:
            treated.append(None)
            continue
        found = _end_patches(sections, EndProfile(kind, float(size), z_end, up), counts, tolerance)
        if found is None:
            return None
        pieces, dev = found
        worst = max(worst, dev)
        treated.append(pieces)
        wall[k] = z_end + up * float(size)
    faces: list = []
    cap_curves: list = [None, None]

    def add(patch: rational.RationalPatch) -> None:
        surface = occ.rational_surface(patch.poles, patch.weights, patch.u, patch.v)
        plane = _plane_of(patch.poles.reshape(-1, 3), sections.scale)
        faces.append(occ.face_of_surface(surface) if plane is None else _planar(surface, plane))

    for pieces in (p for p in treated if p is not None):
        for piece in pieces:
            for row in piece:
                for patches in row:
                    for patch, gap in patches:
                        add(patch)
                        if gap <= EXACT_RELATIVE * sections.scale:
                            exact += 1
                        else:
                            fitted += 1
    walls = None
    if wall[1] - wall[0] > 1e-12 * max(1.0, abs(z1 - z0)):
        walls = []
        for k, lp in enumerate(base.loops):
            row = []
            for i, e in enumerate(lp.edges):
                line = isinstance(e, LineEdge)
                spans = _spans(_Member(("edge", i), edge=e), counts[(k, "edge", i)], line)
                row.append([(_patch([s, s], np.array(wall), np.ones(2)), 0.0) for s in spans])
            walls.append(row)
    for k in range(2):
        pieces = treated[k]
        if pieces is not None:
            rows, v = pieces[0], 0.0
        elif walls is not None:
            rows, v = walls, float(k)
        else:  # the other end's treatment spans the whole height: its full section
            rows, v = treated[1 - k][-1], 1.0
        loops = []
        for row in rows:
            curves = []
            for patches in row:
                for patch, _ in patches:
                    at = 0 if v == 0.0 else -1
                    if np.ptp(patch.poles[:, at], axis=0).max() <= 1e-12 * sections.scale:
                        continue  # shrunk to a point: no edge on the cap
                    surface = occ.rational_surface(patch.poles, patch.weights, patch.u, patch.v)
                    curves.append(surface.VIso(v))
            loops.append(curves)
        cap_curves[k] = loops
    if walls is not None:
        for row in walls:
            for patches in row:
                for patch, _ in patches:
                    add(patch)
                    exact += 1
    for k, z in enumerate((z0, z1)):
        wires = [occ.wire_of_edges([occ.edge_of_curve(c) for c in lp]) for lp in cap_curves[k]]
        up = np.array([0.0, 0.0, 1.0])
        faces.append(occ.planar_face(np.array([0.0, 0.0, z]), up, wires[0], wires[1:]))
        exact += 1
    size = max(1.0, sections.scale + abs(z0) + abs(z1))
    shape = occ.sew_solid([faces], SEWING_RELATIVE * size, where)
    return TreatedSolid(shape, exact, fitted, worst)
