"""Exact B-rep solids of LERP sweeps: rational faces from the motion, caps from their edges."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.kernels import brep_rational as rational


@dataclass(frozen=True)
class ExactSolid:
    """A solid whose faces are the exact rational surfaces of the motion.

    Attributes
    ----------
    shape : TopoDS_Solid
    faces : int
        Number of exact rational side faces (the planar caps come on top).
    deviation : float
        Largest distance (mm) between the faces and the exact evaluation found while building
        them (rounding of the collocation solve).
    poles : int
        Total number of poles of the side faces.
    """

    shape: Any
    faces: int
    deviation: float
    poles: int


def curve_knots(curve: Any) -> tuple[np.ndarray, np.ndarray]:
    """A FrameCurve's distinct knots on [0, 1] and their multiplicities (ends clamped).

    Parameters
    ----------
    curve : FrameCurve

    Returns
    -------
    breaks : ndarray, shape (r,)
        Distinct knots, increasing from 0 to 1.
    multiplicities : ndarray of int, shape (r,)
        ``degree + 1`` at both ends.
    """
    from dqcad.curves import bspline_knots

    p = curve.degree
    if curve.kind == "bezier":
        return np.array([0.0, 1.0]), np.array([p + 1, p + 1])
    n = len(curve)
    full = bspline_knots(n, p, getattr(curve, "_knots", None), curve.closed)
    n_ext = n + p if curve.closed else n
    lo, hi = full[p], full[n_ext]
    inner = (full[p : n_ext + 1] - lo) / (hi - lo)
    breaks, mults = np.unique(np.round(inner, 14), return_counts=True)
    mults[0] = mults[-1] = p + 1
    return breaks, mults


def motion_of(curve: Any, scale: str | None, reach: float) -> rational.RationalMotion | None:
    """The rational motion of a LERP FrameCurve (with its blended scale attribute), or None.

    Parameters
    ----------
    curve : FrameCurve
    scale : str or None
        ``"scale"`` to blend the curve's scale attributes into the motion, None for none.
    reach : float, mm
        Largest distance of a section point from the frame origin (the residual is measured
        there).

    Returns
    -------
    RationalMotion or None
        None for a curve that is not a LERP FrameCurve.
    """
    if getattr(curve, "method", None) != "lerp" or not hasattr(curve, "_raw"):
        return None
    breaks, mults = curve_knots(curve)
    blend = None
    if scale is not None:
        attrs = curve.attributes

        def blend(t: np.ndarray) -> np.ndarray:
            basis = curve.basis(t)
            if "scale" in attrs:
                s = basis @ attrs["scale"]
                return np.column_stack([s, s])
            ones = np.ones(len(t))
            return np.column_stack(
                [
                    basis @ attrs["scale_x"] if "scale_x" in attrs else ones,
                    basis @ attrs["scale_y"] if "scale_y" in attrs else ones,
                ]
            )

    return rational.rational_motion(curve._raw, breaks, mults, curve.degree, blend, reach)


def _loop_spans(profile: Any, factor: np.ndarray) -> list[list[rational.EdgeSpan]] | None:
    """Rational spans of every loop of a profile (outer first), or None if one is not exact."""
    from dqcad.bodies.sections import _polygon_loops, is_profile

    if is_profile(profile):
        loops = []
        for loop in profile.loops:
            spans: list[rational.EdgeSpan] = []
            for edge in loop.edges:
                pieces = rational.edge_spans(edge, factor)
                if pieces is None:
                    return None
                spans.extend(pieces)
            loops.append(spans)
        return loops
    polygons = _polygon_loops(profile, "the sweep")
    return [
        [
            rational.EdgeSpan(np.array([a, b]) * factor, np.ones(2))
            for a, b in zip(p, np.roll(p, -1, axis=0), strict=True)
        ]
        for p in polygons
    ]


def _scale_kind(body: Any) -> tuple[np.ndarray, str | None] | None:
    """(constant factor (2,), blended attribute or None) of a sweep's scale, or None."""
    scale = body.scale
    attrs = body.path.attributes
    if scale is None:
        blended = {"scale", "scale_x", "scale_y"} & set(attrs)
        return np.ones(2), ("scale" if blended else None)
    if callable(scale):
        return None
    value = np.asarray(scale, dtype=float)
    if value.shape == ():
        return np.array([float(value)] * 2), None
    if value.shape == (2,):
        return value.copy(), None
    return None


def exact_sweep(body: Any, where: str) -> ExactSolid | None:
    """The exact B-rep of a sweep through a LERP FrameCurve, or None when it is not rational.

    Rational: the path is a LERP FrameCurve used as it is (``align="frame"``), the profile is
    made of lines and arcs, the scale is constant or the curve's own blended attribute, and a
    closed path closes without a turned seam.

    Parameters
    ----------
    body : Sweep
    where : str
        What is built, for messages.

    Returns
    -------
    ExactSolid or None

    Raises
    ------
    KernelError, GeometryError
        When OCCT cannot sew the exact faces into one valid closed solid.
    """
    path = getattr(body, "path", None)
    if getattr(path, "method", None) != "lerp" or getattr(body, "align", None) != "frame":
        return None
    grid = body.grid
    if grid.seam is not None:
        return None
    kind = _scale_kind(body)
    if kind is None:
        return None
    factor, blended = kind
    loops = _loop_spans(body.profile, factor)
    if loops is None:
        return None
    reach = max(float(np.abs(s.points).max()) for lp in loops for s in lp)
    motion = motion_of(path, blended, reach)
    if motion is None:
        return None
    pieces = rational.split_at_c0(motion)
    patches = [
        [[rational.swept_patch(span, piece) for piece in pieces] for span in spans]
        for spans in loops
    ]
    shape, count, poles = sewn_patches(patches, grid.matrices, grid.closed_path, reach, where)
    return ExactSolid(shape, count, motion.residual, poles)


def sewn_patches(
    loops: list, matrices: np.ndarray, closed: bool, reach: float, where: str
) -> tuple[Any, int, int]:
    """Sew rational patches into a solid, capped by their own end curves on an open path.

    Parameters
    ----------
    loops : list of list of list of RationalPatch
        Per profile loop (the outer one first), per profile edge, the patches of the edge's
        face along the path in order (one per C0-free piece).
    matrices : ndarray, shape (n, 4, 4)
        The path's frames: the first and last place the caps, and their reach sizes the
        sewing tolerance.
    closed : bool
        Whether the path closes (no caps; the faces meet at the coincident ends).
    reach : float
        The section's largest coordinate, mm.
    where : str
        What to name in an error.

    Returns
    -------
    (TopoDS_Solid, int, int)
        The sewn solid, the number of patch faces (caps not counted) and their total poles.

    Raises
    ------
    KernelError, GeometryError
        When OCCT cannot sew one valid closed solid of positive volume.
    """
    from dqcad.kernels import brep_occ as occ
    from dqcad.kernels.brep_build import SEWING_RELATIVE

    faces, groups, poles = [], [], 0
    first_curves, last_curves = [], []
    for spans in loops:
        group, starts, ends = [], [], []
        for span_patches in spans:
            surfaces = []
            for patch in span_patches:
                surface = occ.rational_surface(patch.poles, patch.weights, patch.u, patch.v)
                poles += patch.poles.shape[0] * patch.poles.shape[1]
                surfaces.append(surface)
                group.append(occ.face_of_surface(surface))
            starts.append(surfaces[0].VIso(float(span_patches[0].v.knots[0])))
            ends.append(surfaces[-1].VIso(float(span_patches[-1].v.knots[-1])))
        faces.extend(group)
        groups.append(group)
        first_curves.append(starts)
        last_curves.append(ends)
    size = max(1.0, float(np.abs(matrices[:, :3, 3]).max()) + reach)
    if closed:
        return occ.sew_solid(groups, SEWING_RELATIVE * size, where), len(faces), poles
    caps = []
    for curves, frame in ((first_curves, matrices[0]), (last_curves, matrices[-1])):
        wires = [occ.wire_of_edges([occ.edge_of_curve(c) for c in loop]) for loop in curves]
        caps.append(occ.planar_face(frame[:3, 3], frame[:3, 2], wires[0], wires[1:]))
    return occ.sew_solid([faces + caps], SEWING_RELATIVE * size, where), len(faces), poles
