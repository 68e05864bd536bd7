"""Exact rational faces of lofts whose sections are blended along a LERP FrameCurve.

A loft through a FrameCurve blends its profiles with the curve's own basis: the section at
``t`` is ``c(t, s) = sum_i B_i(t) c_i(s)``, edge ``j`` of profile ``i`` being a line or an arc.
Carried by the LERP frame read without normalising (see :mod:`brep_rational`), a point of the
section goes to

    ``X(t, s) = sum_i B_i(t) (M(P(t)) c_i(s) + 2 vec(D conj(P))) / |P(t)|^2``.

When every profile's edge ``j`` is a rational curve with the same weights in the same
parameter (lines; arcs with one start angle and sweep), the numerator is, for each pole of the
edge, a polynomial of degree ``3 n`` per span and the denominator one of degree ``2 n``: the
face is rational of degree ``3 n`` along the curve (knot multiplicities raised by ``2 n``) and
of the edge's degree across.  :func:`exact_loft` finds the coefficients by collocation in that
space, checks them against dqcad's own evaluation, and sews the faces with planar caps bounded
by the faces' own end curves, as :func:`brep_exact.exact_sweep` does for sweeps.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dqcad.kernels import brep_rational as rational
from dqcad.kernels.brep_exact import ExactSolid, curve_knots, sewn_patches


def _matched_spans(profiles: tuple) -> list[list[list[rational.EdgeSpan]]] | None:
    """Per profile, per loop, the rational spans of its edges, or None when they do not match.

    Matching: every profile has the same loops and edges, and edge ``j`` of each is a line, or
    an arc with the same start angle and sweep (so the spans share weights and parameters).

    Parameters
    ----------
    profiles : tuple of Profile

    Returns
    -------
    list (profiles) of list (loops) of list of EdgeSpan, or None
    """
    from dqcad.bodies.sections import is_profile

    if not all(is_profile(p) for p in profiles):
        return None
    first = profiles[0]
    out = []
    for profile in profiles:
        if len(profile.loops) != len(first.loops):
            return None
        loops = []
        for loop, model in zip(profile.loops, first.loops, strict=True):
            if len(loop.edges) != len(model.edges):
                return None
            spans = []
            for edge, other in zip(loop.edges, model.edges, strict=True):
                if type(edge) is not type(other):
                    return None
                if hasattr(edge, "sweep") and not (
                    abs(float(edge.sweep) - float(other.sweep)) <= 1e-12
                    and abs(float(edge.start_angle) - float(other.start_angle)) <= 1e-12
                ):
                    return None
                pieces = rational.edge_spans(edge)
                if pieces is None:
                    return None
                spans.extend(pieces)
            loops.append(spans)
        out.append(loops)
    return out


def _loft_axis(curve: Any) -> rational.KnotAxis:
    """Degree ``3 n`` with the curve's knots raised by ``2 n``, clamped on [0, 1].

    Parameters
    ----------
    curve : FrameCurve

    Returns
    -------
    KnotAxis
    """
    n = curve.degree
    breaks, mults = curve_knots(curve)
    raised = np.minimum(np.asarray(mults) + 2 * n, 3 * n)
    raised[0] = raised[-1] = 3 * n + 1
    return rational.KnotAxis(3 * n, np.asarray(breaks, dtype=float), raised)


def loft_patches(curve: Any, profiles: tuple) -> tuple[list, float] | None:
    """The exact rational faces of a LERP loft, per loop, or None when it is not rational.

    Parameters
    ----------
    curve : FrameCurve
        A LERP curve with one control frame per profile.
    profiles : tuple of Profile

    Returns
    -------
    loops : list of list of list of RationalPatch
        Per loop, per edge span, the patches of the C1 pieces along the curve (first index of
        each patch's poles across the edge, second along the curve).
    residual : float
        Largest distance (mm) between the patches and dqcad's evaluation of the loft at
        independent parameters.
    """
    if getattr(curve, "method", None) != "lerp" or len(profiles) != len(curve):
        return None
    spans = _matched_spans(profiles)
    if spans is None:
        return None
    layout = [[len(s.weights) for s in loop] for loop in spans[0]]
    for profile in spans[1:]:
        for loop, model in zip(profile, spans[0], strict=True):
            for span, other in zip(loop, model, strict=True):
                if not np.allclose(span.weights, other.weights, rtol=0.0, atol=1e-12):
                    return None
    # Section poles (n_profiles, P, 2) and their weights (P,), all spans of all loops in a row.
    poles = np.stack(
        [np.concatenate([s.points for loop in profile for s in loop]) for profile in spans]
    )
    weights = np.concatenate([s.weights for loop in spans[0] for s in loop])
    axis = _loft_axis(curve)

    def values(t: np.ndarray) -> np.ndarray:
        matrix, weight = rational.homogeneous_pose(np.asarray(curve._raw(t), dtype=float))
        blend = np.asarray(curve.basis(t), dtype=float)  # (k, n)
        local = np.einsum("ki,ipj->kpj", blend, poles)  # (k, P, 2)
        points = np.einsum("kaj,kpj->kpa", matrix[..., :2], local) + matrix[:, None, :, 3]
        return np.concatenate([points.reshape(len(t), -1), weight[:, None]], axis=1)

    per_span = axis.degree + 3
    nodes = 0.5 * (1.0 - np.cos(np.pi * (np.arange(per_span) + 0.5) / per_span))
    knots = axis.knots
    t = np.concatenate(
        [a + nodes * (b - a) for a, b in zip(knots[:-1], knots[1:], strict=True) if b > a]
        + [knots[:1], knots[-1:]]
    )
    basis = axis.basis(t)
    solved = np.linalg.solve(basis.T @ basis, basis.T @ values(t))
    denominator = solved[:, -1]
    if not np.all(denominator > 0.0):
        return None
    numerators = solved[:, :-1].reshape(len(solved), -1, 3)  # (m, P, 3)
    # Check against dqcad's own evaluation: normalised frames carrying the blended sections.
    check = np.sort(np.random.default_rng(13).uniform(0.0, 1.0, 4 * len(t)))
    frames = np.asarray(curve.evaluate(check).as_matrix())
    local = np.einsum("ki,ipj->kpj", np.asarray(curve.basis(check)), poles)
    theirs = np.einsum("kaj,kpj->kpa", frames[:, :3, :2], local) + frames[:, None, :3, 3]
    b = axis.basis(check)
    ours = np.einsum("km,mpa->kpa", b, numerators) / (b @ denominator)[:, None, None]
    residual = float(np.linalg.norm(ours - theirs, axis=-1).max())
    size = max(1.0, float(np.abs(theirs).max()))
    if residual > rational.EXACT_RELATIVE * size:
        return None
    pieces = rational.c0_pieces(axis)
    out, start = [], 0
    for loop in layout:
        patches = []
        for degree_plus_one in loop:
            rows = slice(start, start + degree_plus_one)
            start += degree_plus_one
            d = degree_plus_one - 1
            u = rational.KnotAxis(d, np.array([0.0, 1.0]), np.array([d + 1, d + 1]))
            span_patches = []
            for piece, first in pieces:
                cols = slice(first, first + piece.pole_count)
                homogeneous = np.moveaxis(numerators[cols, rows], 0, 1)  # (d + 1, m, 3)
                w = denominator[cols]
                span_patches.append(
                    rational.RationalPatch(
                        homogeneous / w[None, :, None],
                        weights[rows, None] * w[None, :],
                        u,
                        piece,
                    )
                )
            patches.append(span_patches)
        out.append(patches)
    return out, residual


def exact_loft(body: Any, where: str = "the loft") -> ExactSolid | None:
    """The exact B-rep of a loft along a LERP FrameCurve, or None when it is not rational.

    Rational: the frames are a LERP FrameCurve used as they are (``align="frame"``), the
    profiles match edge for edge (lines, and arcs with one start angle and sweep), and a
    closed curve closes without a turned seam.

    Parameters
    ----------
    body : Loft
    where : str
        What to name in errors.

    Returns
    -------
    ExactSolid or None
    """
    curve = getattr(body, "frame_curve", None)
    if curve is None or getattr(body, "align", None) != "frame" or body.grid.seam is not None:
        return None
    if body.matched_by_resampling:
        return None
    found = loft_patches(curve, body.profiles)
    if found is None:
        return None
    loops, residual = found
    grid = body.grid
    reach = max(float(np.abs(lp).max()) for lp in grid.local)
    shape, faces, poles = sewn_patches(loops, grid.matrices, grid.closed_path, reach, where)
    count = faces + (0 if grid.closed_path else 2)
    return ExactSolid(shape, count, residual, poles)
