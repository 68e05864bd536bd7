"""Bounded motions of sweeps and lofts through a FrameCurve, for :mod:`brep_bounded`.

What a node gives the fitter: the spans of its profiles as B-splines in the plane (lines
exact, other edges fitted once), and the exact trajectories of their control points from
dqcad's own evaluation of the frames (aligned as the node aligns them), the scale and the
loft's blend; the curve's knots with their continuity measured.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from dqcad.kernels.brep_bounded import (
    FIT_DEGREE,
    BoundedMotion,
    BoundedSolid,
    SpanFace,
    bounded_solid,
)
from dqcad.kernels.brep_fit import SplineAxis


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
