"""Bounded B-rep faces of motions that are not rational, fitted to the exact evaluation.

Every frame of a sweep maps its profile's plane affinely (a rotation, a translation and the
section's scale), and an affine map sends a B-spline curve to the B-spline with the mapped
control points.  So once a profile edge is a B-spline ``c(u) = sum_j b_j(u) c_j`` in its plane
(a line exactly; an arc, a spiral or any other edge fitted once, in the plane, within a share
of the tolerance), the face it sweeps is

    S(u, t) = sum_j b_j(u) X_j(t),    X_j(t) = F(t) (s(t) * c_j)

with ``F(t)`` the frame and ``s(t)`` the scale at path parameter ``t``.  Only the
control-point trajectories ``X_j(t)`` need approximating, and since the basis in ``u`` is a
convex combination, the face is off by at most the largest trajectory error at the same ``t``
(plus the edge's own error in the plane).  Arcs are fitted rather than kept rational: a
Boolean cut through a rational face writes section edges that OCCT's STEP reader (so FreeCAD)
finds off their faces.

The trajectories are fitted by cubic B-splines in ``t`` (:mod:`brep_fit`): knots start from the
structure of the curve (its knots, its twist and the turning of its trajectories, the section's
size) and are refined where the deviation measured at parameters the fit never saw exceeds the
B-rep tolerance.  Nothing here samples the mesh: cost grows with the poles of the faces.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.errors import GeometryError
from dqcad.kernels.brep_fit import FIT_DEGREE, SplineAxis, fit_rows

#: Share of the B-rep tolerance the fit aims at, at its own test parameters; the final
#: measurement, at parameters denser still and never used, must then be within the tolerance.
FIT_SHARE: float = 0.5

#: Most rounds of knot refinement before the fit gives up and says so.
ROUNDS: int = 16

#: Fit parameters per knot span (Chebyshev points), and test parameters per span.
FIT_PER_SPAN: int = 6
TEST_PER_SPAN: int = 5
FINAL_PER_SPAN: int = 11

#: Error of a cubic spline round a circular arc of radius rho, per unit rho, as
#: ``ARC_CONSTANT * angle**6`` (2.7e-4 for a quarter turn, the classic cubic arc).
ARC_CONSTANT: float = 2.7e-4 / (math.pi / 2.0) ** 6


@dataclass(frozen=True)
class SpanFace:
    """One profile edge span: where its control points sit in the stacked trajectories.

    Attributes
    ----------
    loop : int
        The profile loop (0 outer, then holes).
    first : int
        Index of its first control point among all spans' control points.
    weights : ndarray, shape (c,)
        The span's weights (all 1: lines and fitted edges are polynomial).
    axis : SplineAxis, optional
        For an edge that is not a line (an arc, a spiral): the cubic B-spline fitted to it in
        the profile's plane (periodic for a full circle).  None for a line, a Bézier span of
        degree 1, which is exact.
    error : float
        Largest distance (mm, in the profile's plane) measured between the fitted edge and
        the edge's own evaluation; 0 for an exact span.
    """

    loop: int
    first: int
    weights: np.ndarray
    axis: SplineAxis | None = None
    error: float = 0.0

    @property
    def count(self) -> int:
        """Number of control points of the span."""
        return len(self.weights)

    def u_axis(self) -> SplineAxis:
        """The span's parameter direction: one Bézier span, or the fitted edge's own axis.

        Returns
        -------
        SplineAxis
            :attr:`axis` when the edge was fitted, else the clamped Bézier axis of degree
            ``count - 1`` on [0, 1].
        """
        if self.axis is not None:
            return self.axis
        d = self.count - 1
        return SplineAxis(d, np.array([0.0, 1.0]), np.array([d + 1, d + 1]), False)


@dataclass(frozen=True)
class BoundedMotion:
    """What a node gives the bounded fitter: its spans and their exact trajectories.

    Attributes
    ----------
    spans : tuple of SpanFace
    trajectories : callable
        ``t (k,) -> ndarray (k, P, 3)``: the exact world positions of all ``P`` span control
        points at path parameters ``t`` (dqcad's own evaluation of the frames and scale).
    breaks : ndarray, shape (r,)
        The curve's distinct knots on [0, 1], 0 and 1 included.
    continuity : ndarray of int, shape (r,)
        Order of continuity of the motion at each break (ends ignored); ``<= 0`` cuts the faces
        there.
    closed : bool
        Whether the motion returns to its start (no caps).
    periodic : bool
        Whether it is smooth across its start as well (a closed curve): the faces are then
        periodic along the path, with no seam.
    gain : float
        Largest factor by which the motion scales the section (1 without a scale): a fitted
        edge's error in the profile's plane grows by it on the face.
    """

    spans: tuple[SpanFace, ...]
    trajectories: Callable[[np.ndarray], np.ndarray]
    breaks: np.ndarray
    continuity: np.ndarray
    closed: bool
    periodic: bool = False
    gain: float = 1.0


@dataclass(frozen=True)
class BoundedFace:
    """The fitted trajectories of one motion piece (between two cuts of the faces).

    Attributes
    ----------
    axis : SplineAxis
        Clamped cubic axis on the piece's own parameter range.
    poles : ndarray, shape (P, m, 3)
        Poles of every control-point trajectory.
    deviation : ndarray, shape (S,)
        Largest distance (mm) from each span's face to the exact surface, measured at
        parameters the fit never saw.
    """

    axis: SplineAxis
    poles: np.ndarray
    deviation: np.ndarray


def _chebyshev(a: np.ndarray, b: np.ndarray, count: int) -> np.ndarray:
    """``count`` Chebyshev points in each interval (a_i, b_i), flattened in order.

    Parameters
    ----------
    a, b : ndarray, shape (s,)
        Interval ends.
    count : int

    Returns
    -------
    ndarray, shape (s * count,)
    """
    nodes = 0.5 * (1.0 - np.cos(np.pi * (np.arange(count) + 0.5) / count))
    return (a[:, None] + nodes[None, :] * (b - a)[:, None]).ravel()


def _tests(a: np.ndarray, b: np.ndarray, count: int, shift: float) -> np.ndarray:
    """``count`` evenly spread points in each interval, shifted off the fit's own points.

    Parameters
    ----------
    a, b : ndarray, shape (s,)
        Interval ends.
    count : int
    shift : float
        Offset of the points within their slots, in (0, 1).

    Returns
    -------
    ndarray, shape (s * count,)
    """
    nodes = (np.arange(count) + shift) / count
    return (a[:, None] + nodes[None, :] * (b - a)[:, None]).ravel()


def _turning(points: np.ndarray) -> tuple[float, float]:
    """Total turning angle (rad) and the longest length of sampled trajectories (k, P, 3).

    Parameters
    ----------
    points : ndarray, shape (k, P, 3)

    Returns
    -------
    angle : float
        Radians, the largest over the trajectories.
    length : float
        mm.
    """
    steps = np.diff(points, axis=0)
    lengths = np.linalg.norm(steps, axis=2)
    longest = float(lengths.sum(axis=0).max())
    a, b = steps[:-1], steps[1:]
    la, lb = lengths[:-1], lengths[1:]
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = np.einsum("kpi,kpi->kp", a, b) / (la * lb)
    cosine = np.where((la > 0) & (lb > 0), np.clip(cosine, -1.0, 1.0), 1.0)
    return float(np.arccos(cosine).sum(axis=0).max()), longest


def initial_knots(motion: BoundedMotion, a: float, b: float, tolerance: float) -> np.ndarray:
    """Distinct knots of one piece [a, b] from the structure of the motion.

    The curve's own breaks inside the piece are kept; each span between them is divided so
    that a cubic follows its trajectories: a trajectory turning by ``theta`` along a length
    ``L`` is an arc of radius ``L / theta`` at worst, and a cubic spans an angle ``phi`` of it
    within ``e`` when ``ARC_CONSTANT * rho * phi**6 <= e``.

    Parameters
    ----------
    motion : BoundedMotion
    a, b : float
        The piece's parameter range.
    tolerance : float
        The share of the B-rep tolerance the fit aims at, mm.

    Returns
    -------
    ndarray, shape (r,)
        Increasing, from ``a`` to ``b``.
    """
    inner = motion.breaks[(motion.breaks > a) & (motion.breaks < b)]
    bounds = np.concatenate([[a], inner, [b]])
    knots = [np.array([a])]
    probe = 17
    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):
        t = np.linspace(lo, hi, probe)
        theta, length = _turning(motion.trajectories(t))
        count = 1
        if theta > 1e-9 and length > 0.0:
            rho = length / theta
            phi = (tolerance / (ARC_CONSTANT * rho)) ** (1.0 / 6.0)
            count = max(1, math.ceil(theta / min(phi, math.pi / 2.0)))
        knots.append(np.linspace(lo, hi, count + 1)[1:])
    return np.concatenate(knots)


def _axis(
    knots: np.ndarray, lo: float, hi: float, multiplicity: dict[float, int], periodic: bool
) -> SplineAxis:
    """A cubic axis on [0, 1] for knots on [lo, hi]: clamped, breaks keeping their multiplicity,
    or periodic (all knots simple).

    Parameters
    ----------
    knots : ndarray, shape (r,)
        Distinct knots on [lo, hi].
    lo, hi : float
    multiplicity : dict of float to int
    periodic : bool

    Returns
    -------
    SplineAxis
    """
    unit = (knots - lo) / (hi - lo)
    if periodic:
        return SplineAxis(FIT_DEGREE, unit, np.ones(len(unit), dtype=np.int64), True)
    mults = np.array([multiplicity.get(float(k), 1) for k in knots], dtype=np.int64)
    mults[0] = mults[-1] = FIT_DEGREE + 1
    return SplineAxis(FIT_DEGREE, unit, mults, False)


def _span_error(
    axis: SplineAxis, poles: np.ndarray, exact: np.ndarray, t: np.ndarray, lo: float, hi: float
) -> np.ndarray:
    """Largest trajectory error (mm) at parameters ``t`` (k,) against the ``exact`` (k, P, 3)
    trajectory points there: shape (k,).

    Parameters
    ----------
    axis : SplineAxis
    poles : ndarray, shape (P, m, 3)
    exact : ndarray, shape (k, P, 3)
    t : ndarray, shape (k,)
    lo, hi : float
        The piece's range of t.

    Returns
    -------
    ndarray, shape (k,)
    """
    fitted = np.einsum("km,pmc->kpc", axis.basis((t - lo) / (hi - lo)), poles)
    return np.linalg.norm(fitted - exact, axis=2).max(axis=1)


def _worst_per_span(knots: np.ndarray, t: np.ndarray, error: np.ndarray) -> np.ndarray:
    """Largest error in each knot span, shape (len(knots) - 1,).

    Parameters
    ----------
    knots : ndarray, shape (r,)
    t : ndarray, shape (k,)
    error : ndarray, shape (k,)

    Returns
    -------
    ndarray, shape (r - 1,)
    """
    span = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)
    out = np.zeros(len(knots) - 1)
    np.maximum.at(out, span, error)
    return out


def fit_piece(
    motion: BoundedMotion,
    lo: float,
    hi: float,
    tolerance: float,
    multiplicity: dict[float, int],
    where: str,
) -> BoundedFace:
    """Fit all trajectories on one piece [lo, hi] within ``tolerance`` of the exact motion.

    Parameters
    ----------
    motion : BoundedMotion
    lo, hi : float
        The piece's range of the path parameter.
    tolerance : float
        The B-rep tolerance, mm.
    multiplicity : dict of float to int
        Knot multiplicities at the curve's breaks (1 elsewhere).
    where : str
        What to name in errors.

    Returns
    -------
    BoundedFace

    Raises
    ------
    GeometryError
        When :data:`ROUNDS` rounds of refinement do not bring the fit within the tolerance.
    """
    periodic = motion.periodic and (lo, hi) == (0.0, 1.0)
    knots = initial_knots(motion, lo, hi, FIT_SHARE * tolerance)
    if periodic and len(knots) < 5:
        knots = np.linspace(0.0, 1.0, 5)  # a periodic cubic needs at least 4 poles
    for _ in range(ROUNDS):
        axis = _axis(knots, lo, hi, multiplicity, periodic)
        a, b = knots[:-1], knots[1:]
        params = _chebyshev(a, b, FIT_PER_SPAN)
        if not periodic:  # clamped ends interpolate the exact end sections
            params = np.concatenate([[lo], params, [hi]])
        test = _tests(a, b, TEST_PER_SPAN, 0.5 + 0.5 / math.pi)
        final = _tests(a, b, FINAL_PER_SPAN, 1.0 / math.e)
        # One evaluation of the exact motion per round: the fit's points, then two sets of
        # test points it never sees (the second only judges a fit that passed the first).
        exact = motion.trajectories(np.concatenate([params, test, final]))
        fit_exact, test_exact, final_exact = np.split(exact, [len(params), len(params) + len(test)])
        poles, _ = fit_rows(np.moveaxis(fit_exact, 0, 1), (params - lo) / (hi - lo), axis)
        error = _span_error(axis, poles, test_exact, test, lo, hi)
        worst = _worst_per_span(knots, test, error)
        bad = worst > FIT_SHARE * tolerance
        if not bad.any():
            face, worst = _judged(
                motion, axis, poles, knots, final_exact, final, (lo, hi), tolerance
            )
            if face is not None:
                return face
            bad = worst > tolerance
        fitted_knots = knots
        knots = np.sort(np.concatenate([knots, 0.5 * (a[bad] + b[bad])]))
    # The refinement stalled short of its margin (FIT_SHARE of the tolerance): the last fit
    # still stands when the final test points find it within the tolerance itself; its
    # deviation is measured and reported as any other's.
    face, worst = _judged(
        motion, axis, poles, fitted_knots, final_exact, final, (lo, hi), tolerance
    )
    if face is not None:
        return face
    raise GeometryError(
        f"expected the B-rep faces of {where} within {tolerance:g} mm of the exact motion, got "
        f"{float(worst.max()):.3g} mm after {ROUNDS} refinements ({len(fitted_knots) - 1} spans on "
        f"t in [{lo:g}, {hi:g}]); use a coarser B-rep tolerance (--brep-tolerance) or export "
        ".stl/.3mf"
    )


def _judged(motion, axis, poles, knots, exact, t, bounds, tolerance):
    """A fit judged at final test points it never saw: (the face or None, worst per span).

    Parameters
    ----------
    motion : BoundedMotion
    axis : SplineAxis
    poles : ndarray
        The fit's poles.
    knots : ndarray, shape (r,)
        The fit's span ends.
    exact : ndarray
        The exact motion's points at ``t``.
    t : ndarray, shape (k,)
        The final test parameters.
    bounds : (float, float)
        The piece's parameter range.
    tolerance : float, mm

    Returns
    -------
    face : BoundedFace or None
        The fit with its measured deviation, when every span is within ``tolerance``.
    worst : ndarray, shape (r - 1,), mm
        The largest deviation found in each span.
    """
    lo, hi = bounds
    worst = _worst_per_span(knots, t, _span_error(axis, poles, exact, t, lo, hi))
    if (worst > tolerance).any():
        return None, worst
    return BoundedFace(axis, poles, _face_deviation(motion, axis, poles, exact, t, lo, hi)), worst


def _face_deviation(
    motion: BoundedMotion,
    axis: SplineAxis,
    poles: np.ndarray,
    exact: np.ndarray,
    t: np.ndarray,
    lo: float,
    hi: float,
) -> np.ndarray:
    """Largest distance (mm) from each span's fitted face to the exact face at (u, t) points.

    The exact face at ``(u, t)`` is the rational combination of the exact trajectories (the
    frame and scale map the edge span affinely), measured at five ``u`` per span; ``exact``
    (k, P, 3) holds the trajectories at ``t`` (k,).

    Parameters
    ----------
    motion : BoundedMotion
    axis : SplineAxis
    poles : ndarray, shape (P, m, 3)
    exact : ndarray, shape (k, P, 3)
    t : ndarray, shape (k,)
    lo, hi : float

    Returns
    -------
    ndarray, shape (S,)
        mm, per span.
    """
    fitted = np.einsum("km,pmc->kpc", axis.basis((t - lo) / (hi - lo)), poles)
    out = np.zeros(len(motion.spans))
    for i, span in enumerate(motion.spans):
        u_axis = span.u_axis()
        u = np.linspace(0.0, 1.0, 4 * u_axis.pole_count + 1, endpoint=not u_axis.periodic)
        weighted = u_axis.basis(u) * span.weights
        weighted /= weighted.sum(axis=1, keepdims=True)
        rows = slice(span.first, span.first + span.count)
        gap = np.einsum("uj,kjc->kuc", weighted, fitted[:, rows] - exact[:, rows])
        # A fitted edge adds its own measured error in the plane, scaled with the section.
        out[i] = float(np.linalg.norm(gap, axis=2).max()) + span.error * motion.gain
    return out


def pieces_of(motion: BoundedMotion) -> list[tuple[float, float]]:
    """The parameter ranges between the motion's C0 breaks (where faces must be cut).

    Parameters
    ----------
    motion : BoundedMotion

    Returns
    -------
    list of (float, float)
    """
    inner = motion.breaks[1:-1][motion.continuity[1:-1] <= 0]
    bounds = np.concatenate([[0.0], inner, [1.0]])
    return list(zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True))


def break_multiplicities(motion: BoundedMotion) -> dict[float, int]:
    """Knot multiplicity of the cubic fit at each interior break: C^k there needs 3 - k.

    Parameters
    ----------
    motion : BoundedMotion

    Returns
    -------
    dict of float to int
    """
    out = {}
    for knot, order in zip(motion.breaks[1:-1], motion.continuity[1:-1], strict=True):
        if order > 0:
            out[float(knot)] = int(min(FIT_DEGREE - 1, max(1, FIT_DEGREE - int(order))))
    return out


@dataclass(frozen=True)
class BoundedSolid:
    """A solid whose side faces are fitted within the B-rep tolerance of the exact motion.

    Attributes
    ----------
    shape : TopoDS_Solid
    faces : int
        Fitted side faces.
    caps : int
        Planar caps (exact).
    deviation : float
        Largest distance (mm) measured between a fitted face and the exact surface.
    poles : int
        Total poles of the fitted faces.
    """

    shape: Any
    faces: int
    caps: int
    deviation: float
    poles: int


def bounded_solid(
    motion: BoundedMotion,
    tolerance: float,
    end_frames: np.ndarray,
    size: float,
    where: str,
) -> BoundedSolid:
    """Build the solid of a motion's spans: fitted side faces, planar caps, one sewn shell.

    Parameters
    ----------
    motion : BoundedMotion
    tolerance : float
        The B-rep tolerance, mm.
    end_frames : ndarray, shape (2, 4, 4)
        The exact first and last frames; the caps lie in their XY planes.
    size : float
        The model's size, mm (for the sewing tolerance).
    where : str
        What to name in errors.

    Returns
    -------
    BoundedSolid
    """
    from dqcad.kernels import brep_occ as occ
    from dqcad.kernels.brep_build import SEWING_RELATIVE

    multiplicity = break_multiplicities(motion)
    # The fitted edges' own error (in the plane, scaled with the section) comes off the
    # tolerance left for the path direction.
    tolerance = tolerance - max(s.error for s in motion.spans) * motion.gain
    loops = 1 + max(s.loop for s in motion.spans)
    groups: list[list] = [[] for _ in range(loops)]
    ends: list[list[list]] = [[[] for _ in range(loops)] for _ in range(2)]
    deviation, poles = 0.0, 0
    pieces = pieces_of(motion)
    fitted = [fit_piece(motion, lo, hi, tolerance, multiplicity, where) for lo, hi in pieces]
    for i, span in enumerate(motion.spans):
        u = span.u_axis()
        for index, piece in enumerate(fitted):
            v = piece.axis
            face_poles = piece.poles[span.first : span.first + span.count]
            weights = np.broadcast_to(span.weights[:, None], face_poles.shape[:2])
            surface = occ.rational_surface(face_poles, weights, u, v)
            groups[span.loop].append(occ.face_of_surface(surface))
            poles += face_poles.shape[0] * face_poles.shape[1]
            deviation = max(deviation, float(piece.deviation[i]))
            if index == 0:
                ends[0][span.loop].append(surface.VIso(0.0))
            if index == len(fitted) - 1:
                ends[1][span.loop].append(surface.VIso(1.0))
    faces = sum(len(g) for g in groups)
    tolerance_sew = SEWING_RELATIVE * max(1.0, size)
    if motion.closed:
        shape = occ.sew_solid(groups, tolerance_sew, where)
        return BoundedSolid(shape, faces, 0, deviation, poles)
    caps = []
    for curves, frame in zip(ends, end_frames, strict=True):
        wires = [occ.wire_of_edges([occ.edge_of_curve(c) for c in loop]) for loop in curves]
        caps.append(occ.planar_face(frame[:3, 3], frame[:3, 2], wires[0], wires[1:]))
    all_faces = [f for g in groups for f in g] + caps
    shape = occ.sew_solid([all_faces], tolerance_sew, where)
    return BoundedSolid(shape, faces, len(caps), deviation, poles)
