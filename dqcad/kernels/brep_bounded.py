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
        """The span's parameter direction: one Bézier span, or the fitted edge's own axis."""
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
            error = _span_error(axis, poles, final_exact, final, lo, hi)
            worst = _worst_per_span(knots, final, error)
            bad = worst > tolerance
            if not bad.any():
                deviation = _face_deviation(motion, axis, poles, final_exact, final, lo, hi)
                return BoundedFace(axis, poles, deviation)
        knots = np.sort(np.concatenate([knots, 0.5 * (a[bad] + b[bad])]))
    raise GeometryError(
        f"expected the B-rep faces of {where} within {tolerance:g} mm of the exact motion, got "
        f"{float(worst.max()):.3g} mm after {ROUNDS} refinements ({len(knots) - 1} spans on "
        f"t in [{lo:g}, {hi:g}]); use a coarser B-rep tolerance (--brep-tolerance) or export "
        ".stl/.3mf"
    )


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


# -- sweeps -----------------------------------------------------------------------------------
def _frame_function(body: Any, where: str) -> Callable[[np.ndarray], np.ndarray]:
    """The node's exact frames ``t (k,) -> (k, 4, 4)``, aligned as the sweep or loft does.

    Parameters
    ----------
    body : Sweep or Loft
    where : str

    Returns
    -------
    callable
    """
    from dqcad.bodies.paths import align_to_tangent
    from dqcad.dsl.framecurve import CurveSamples

    path = body.frame_curve

    def frames(t: np.ndarray) -> np.ndarray:
        matrices = np.asarray(path.evaluate(t).as_matrix(), dtype=float)
        if body.align != "tangent":
            return matrices
        linear = np.asarray(path.velocity(t)[0], dtype=float)
        samples = CurveSamples(t, matrices, linear, bool(path.closed), {}, "FrameCurve")
        return align_to_tangent(samples, where).matrices

    return frames


def _scale_function(body: Any, where: str) -> Callable[[np.ndarray], np.ndarray] | None:
    """The sweep's scale ``t (k,) -> (k, 2)`` at any parameter, or None (per-frame arrays).

    Parameters
    ----------
    body : Sweep
    where : str

    Returns
    -------
    callable or None
    """
    from dqcad.bodies.sweep import _scale_values
    from dqcad.dsl.framecurve import CurveSamples

    scale, path = body.scale, body.path
    if scale is not None and not callable(scale) and np.shape(scale) not in ((), (2,)):
        return None  # given per sampled frame: nothing to evaluate between them

    def values(t: np.ndarray) -> np.ndarray:
        attributes = {}
        if scale is None:
            attributes = {n: path.attribute(n, t) for n in ("scale", "scale_x", "scale_y")
                          if n in path.attributes}  # fmt: skip
        samples = CurveSamples(t, np.zeros((len(t), 4, 4)), None, False, attributes)
        return _scale_values(scale, samples, where)

    return values


#: Share of the B-rep tolerance given to an edge that is not a conic, fitted in its plane.
EDGE_SHARE: float = 0.25

#: Points per edge at which a non-conic edge is fitted (its own evaluation), and then judged
#: half-way between them.
EDGE_SAMPLES: int = 257


def sweep_motion(body: Any, tolerance: float, where: str = "the sweep") -> BoundedMotion | None:
    """The bounded motion of a sweep through a FrameCurve, or None when it has none.

    None for a frame batch (no evaluation between its frames), a per-frame scale array or a
    Möbius-like seam.

    Parameters
    ----------
    body : Sweep
    tolerance : float
        The B-rep tolerance, mm (a non-conic edge gets :data:`EDGE_SHARE` of it).
    where : str
        What to name in errors.

    Returns
    -------
    BoundedMotion or None
    """
    if body.frame_curve is None or body.grid.seam is not None:
        return None
    scale = _scale_function(body, where)
    if scale is None:
        return None
    gain = max(1.0, float(np.max(scale(np.linspace(0.0, 1.0, 65)))))
    section = section_spans([body.profile], EDGE_SHARE * tolerance / gain)
    if section is None:
        return None
    spans, control = section

    def local(t: np.ndarray) -> np.ndarray:
        return control[0][None] * scale(t)[:, None, :]  # (k, P, 2)

    return _motion(body, spans, local, where, gain)


def section_spans(
    profiles: list, tolerance: float
) -> tuple[tuple[SpanFace, ...], np.ndarray] | None:
    """The spans of matching profiles and their control points, or None when they differ.

    Corresponding edges that are lines in every profile give exact spans of degree 1; other
    edges (arcs, spirals) are fitted together, at the same edge parameter, by one cubic
    B-spline axis within ``tolerance`` of their own evaluation.  Blending the profiles'
    control points then blends the edges point by point at the same parameter, as a loft
    does.

    Parameters
    ----------
    profiles : list of Profile or polygons
        One for a sweep; a loft's profiles.
    tolerance : float
        Largest distance (mm, in the plane) of a fitted edge from the edge.

    Returns
    -------
    (spans, control) or None
        ``control`` has shape (len(profiles), P, 2).
    """
    from dqcad.bodies.sections import _polygon_loops, is_profile
    from dqcad.kernels.brep_rational import EdgeSpan, edge_spans

    layouts = []
    for profile in profiles:
        if is_profile(profile):
            layouts.append([[(e, edge_spans(e)) for e in lp.edges] for lp in profile.loops])
            continue
        layouts.append(
            [
                [
                    (None, [EdgeSpan(np.array([a, b]), np.ones(2))])
                    for a, b in zip(p, np.roll(p, -1, 0), strict=True)
                ]
                for p in _polygon_loops(profile, "the section")
            ]
        )
    shape = [len(lp) for lp in layouts[0]]
    if any([len(lp) for lp in layout] != shape for layout in layouts):
        return None
    spans: list[SpanFace] = []
    control: list[np.ndarray] = []
    first = 0
    for li, count in enumerate(shape):
        for ei in range(count):
            items = [layout[li][ei] for layout in layouts]
            if _same_conics([pieces for _, pieces in items]):
                for k, span in enumerate(items[0][1]):
                    spans.append(SpanFace(li, first, np.asarray(span.weights, dtype=float)))
                    control.append(np.stack([pieces[k].points for _, pieces in items]))
                    first += len(span.weights)
                continue
            if any(edge is None for edge, _ in items):
                return None
            fitted = _fit_edges([edge for edge, _ in items], tolerance)
            if fitted is None:
                return None
            axis, poles, error = fitted
            spans.append(SpanFace(li, first, np.ones(poles.shape[1]), axis, error))
            control.append(poles)
            first += poles.shape[1]
    return tuple(spans), np.concatenate(control, axis=1)


def _same_conics(pieces: list) -> bool:
    """Whether every profile's edge is made of lines (exact, polynomial spans of weight 1).

    Arcs are fitted like any other edge: a rational face (an arc's weights) that a Boolean
    cuts writes section edges that OCCT's STEP reader, and so FreeCAD, finds off their faces
    (InvalidCurveOnSurface), while the same cut through a polynomial face reads back clean.

    Parameters
    ----------
    pieces : list of (list of EdgeSpan or None)
        One edge's spans per profile.

    Returns
    -------
    bool
    """
    if any(p is None for p in pieces):
        return False
    if any(np.any(span.weights != 1.0) for p in pieces for span in p):
        return False
    head = pieces[0]
    return all(
        len(p) == len(head)
        and all(
            np.allclose(a.weights, b.weights, rtol=0.0, atol=1e-12)
            for a, b in zip(p, head, strict=True)
        )
        for p in pieces[1:]
    )


def _fit_edges(edges: list, tolerance: float) -> tuple[SplineAxis, np.ndarray, float] | None:
    """One cubic axis and the poles (n, m, 2) of corresponding edges, and the measured error.

    Fitted at :data:`EDGE_SAMPLES` edge parameters (clamped ends on the edges' ends, so
    neighbouring edges still meet; periodic for a closed edge, a full circle), judged half-way
    between them; None when that judgement is off by more than ``tolerance``.

    Parameters
    ----------
    edges : list of Edge
        Corresponding edges, one per profile.
    tolerance : float
        mm.

    Returns
    -------
    (SplineAxis, ndarray of shape (n, m, 2), float) or None
    """
    from dqcad.kernels.brep_fit import fit_direction

    periodic = all(bool(getattr(e, "closed", False)) for e in edges)
    s = np.linspace(0.0, 1.0, EDGE_SAMPLES, endpoint=not periodic)
    rows = np.stack([np.asarray(e.evaluate(s), dtype=float) for e in edges])
    poles, axis, _ = fit_direction(rows, s, periodic, 0.8 * tolerance, FIT_DEGREE)
    ends = np.append(s, 1.0) if periodic else s
    middle = 0.5 * (ends[1:] + ends[:-1])
    exact = np.stack([np.asarray(e.evaluate(middle), dtype=float) for e in edges])
    fitted = np.einsum("km,nmc->nkc", axis.basis(middle), poles)
    error = float(np.linalg.norm(fitted - exact, axis=2).max())
    if error > tolerance:
        return None
    return axis, poles, error


def _motion(
    body: Any, spans: tuple[SpanFace, ...], local: Callable, where: str, gain: float = 1.0
) -> BoundedMotion:
    """The bounded motion of section control points ``local(t) (k, P, 2)`` in the node's frames.

    Parameters
    ----------
    body : Sweep or Loft
    spans : tuple of SpanFace
    local : callable
    where : str
    gain : float

    Returns
    -------
    BoundedMotion
    """
    from dqcad.kernels.brep_exact import curve_knots

    path = body.frame_curve
    frames = _frame_function(body, where)

    def trajectories(t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        m = frames(t)
        return np.einsum("kij,kpj->kpi", m[:, :3, :2], local(t)) + m[:, None, :3, 3]

    breaks, mults = curve_knots(path)
    continuity = int(path.degree) - np.asarray(mults, dtype=np.int64)
    if body.align == "tangent":
        continuity = continuity - 1  # the turn follows the velocity: one order less
    continuity = measured_continuity(trajectories, breaks, continuity)
    closed = bool(body.grid.closed_path)
    periodic = closed and bool(path.closed) and not np.any(continuity[1:-1] <= 0)
    return BoundedMotion(spans, trajectories, breaks, continuity, closed, periodic, gain)


#: Relative jumps of the first and second derivatives across a break below which the motion
#: counts as C1 and C2 there (one-sided differences of second order; a real kink is many
#: orders of magnitude larger).
C1_JUMP: float = 1e-6
C2_JUMP: float = 1e-3


def measured_continuity(
    trajectories: Callable[[np.ndarray], np.ndarray], breaks: np.ndarray, continuity: np.ndarray
) -> np.ndarray:
    """Raise the continuity of C0 breaks where the motion is in fact smooth across them.

    A degree-1 ScLERP B-spline through frames of one screw motion is that screw, smooth at
    every knot although its knots say C0: the one-sided first and second derivatives of the
    trajectories are compared across each such break, and the faces are cut only at a real
    kink.

    Parameters
    ----------
    trajectories : callable
        As :attr:`BoundedMotion.trajectories`.
    breaks : ndarray, shape (r,)
    continuity : ndarray of int, shape (r,)
        From the knots.

    Returns
    -------
    ndarray of int, shape (r,)
        0 where a kink is measured, 1 or 2 where the derivatives agree, else unchanged.
    """
    out = np.asarray(continuity).copy()
    for i in range(1, len(breaks) - 1):
        if out[i] > 0:
            continue
        t = float(breaks[i])
        width = min(t - breaks[i - 1], breaks[i + 1] - t)
        h1, h2 = 1e-5 * width, 1e-3 * width
        steps = np.arange(4)
        points = trajectories(np.concatenate([t - h1 * steps, t + h1 * steps]))
        left, right = points[:4], points[4:]
        d_left = (3 * left[0] - 4 * left[1] + left[2]) / (2 * h1)
        d_right = -(3 * right[0] - 4 * right[1] + right[2]) / (2 * h1)
        speed = max(float(np.abs(d_left).max()), float(np.abs(d_right).max()), 1e-300)
        if float(np.abs(d_left - d_right).max()) > C1_JUMP * speed:
            out[i] = 0
            continue
        points = trajectories(np.concatenate([t - h2 * steps, t + h2 * steps]))
        left, right = points[:4], points[4:]
        a_left = (2 * left[0] - 5 * left[1] + 4 * left[2] - left[3]) / h2**2
        a_right = (2 * right[0] - 5 * right[1] + 4 * right[2] - right[3]) / h2**2
        bend = max(float(np.abs(a_left).max()), float(np.abs(a_right).max()), 1e-300)
        out[i] = 2 if float(np.abs(a_left - a_right).max()) <= C2_JUMP * bend else 1
    return out


def loft_motion(body: Any, tolerance: float, where: str = "the loft") -> BoundedMotion | None:
    """The bounded motion of a loft through a FrameCurve, or None when it has none.

    The loft blends its profiles with the curve's own basis, point by point at the same edge
    parameter; :func:`section_spans` gives spans whose control points blend the same way.
    None for a frame batch, or profiles resampled into matched loops (their correspondence
    is by arc length, not by edge).

    Parameters
    ----------
    body : Loft
    tolerance : float
        The B-rep tolerance, mm.
    where : str
        What to name in errors.

    Returns
    -------
    BoundedMotion or None
    """
    curve = body.frame_curve
    if curve is None or body.matched_by_resampling:
        return None
    section = section_spans(list(body.profiles), EDGE_SHARE * tolerance)
    if section is None:
        return None
    spans, control = section  # (n profiles, P, 2)

    def local(t: np.ndarray) -> np.ndarray:
        return np.einsum("kn,npj->kpj", np.asarray(curve.basis(t), dtype=float), control)

    return _motion(body, spans, local, where)


def bounded_sweep(body: Any, tolerance: float, where: str = "the sweep") -> BoundedSolid | None:
    """The B-rep of a sweep or loft through a FrameCurve, faces bounded by ``tolerance``, or None.

    Parameters
    ----------
    body : Sweep or Loft
    tolerance : float
        The B-rep tolerance, mm.
    where : str
        What to name in errors.

    Returns
    -------
    BoundedSolid or None
        None when :func:`sweep_motion` (:func:`loft_motion`) has no motion for the node.
    """
    motion = (sweep_motion if hasattr(body, "profile") else loft_motion)(body, tolerance, where)
    if motion is None:
        return None
    ends = motion.trajectories(np.array([0.0, 1.0]))
    frames = _frame_function(body, where)(np.array([0.0, 1.0]))
    size = float(np.abs(ends).max())
    return bounded_solid(motion, tolerance, frames, size, where)
