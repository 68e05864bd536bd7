"""Adaptive, deterministic parameter sampling of frame curves and nets by the tolerances."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dqcad.algebra import DualQuaternion

#: Bisection passes of the refinement phase (each can double the count locally).
MAX_PASSES = 24

#: Largest number of samples one direction may get; beyond it the tolerance is not met and a
#: :class:`SamplingWarning` says so.
MAX_SAMPLES = 100_000

#: Refinement aims at this fraction of the chordal tolerance: the midpoint probe slightly
#: underestimates the largest deviation across an interval when the speed varies along it.
REFINE_MARGIN = 0.85

#: Two intervals merge only when their union stays within this fraction of the chordal
#: tolerance at every evaluated point (the union's error between those points is larger).
COARSEN_MARGIN = 0.25

#: Most parts one failing interval is split into in one pass.
MAX_SPLIT = 16

#: Initial uniform intervals per control-polygon span (the grid "dense enough to see the curve").
INITIAL_DENSITY = 8


class SamplingWarning(UserWarning):
    """Adaptive sampling stopped at :data:`MAX_SAMPLES` before meeting the tolerance."""


Evaluator = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray | None]]
"""Maps parameters (k,) to raw dual quaternions (k, c, 8) and optional scale factors (k, c)."""


def probe_offsets(extent: float, normal: bool = False) -> np.ndarray:
    """Local probe points (p, 3): the origin and 16 points at ``extent`` in the XY plane.

    With ``normal`` also the two points at ``extent`` along +-Z (for thickened nets).
    """
    if extent <= 0.0:
        return np.zeros((1, 3))
    a = np.arange(16) * (math.pi / 8)
    ring = extent * np.stack([np.cos(a), np.sin(a), np.zeros(16)], axis=1)
    pts = [np.zeros((1, 3)), ring]
    if normal:
        pts.append(np.array([[0.0, 0.0, extent], [0.0, 0.0, -extent]]))
    return np.concatenate(pts)


@dataclass(frozen=True)
class _Probe:
    """Evaluations at parameters ``t`` (k,): raw DQs (k, c, 8), probe points, rotations."""

    t: np.ndarray
    dq: np.ndarray
    points: np.ndarray  # (k, c, p, 3)
    rotations: np.ndarray  # (k, c, 3, 3)


def _evaluate(evaluate: Evaluator, t: np.ndarray, offsets: np.ndarray) -> _Probe:
    dq, scale = evaluate(t)
    m = DualQuaternion._trusted(dq).as_matrix()
    rot = m[..., :3, :3]
    local = offsets if scale is None else scale[..., None, None] * offsets
    pts = np.einsum("kcij,kcpj->kcpi", rot, np.broadcast_to(local, (*dq.shape[:2], *offsets.shape)))
    pts = pts + m[..., None, :3, 3]
    return _Probe(t, dq, pts, rot)


def _take(p: _Probe, idx: np.ndarray) -> _Probe:
    return _Probe(p.t[idx], p.dq[idx], p.points[idx], p.rotations[idx])


def _merge(a: _Probe, b: _Probe) -> tuple[_Probe, np.ndarray]:
    """Union sorted by t, and a mask of which entries came from ``b``."""
    t = np.concatenate([a.t, b.t])
    order = np.argsort(t, kind="stable")
    from_b = np.concatenate([np.zeros(len(a.t), bool), np.ones(len(b.t), bool)])[order]
    merged = _Probe(
        t[order],
        np.concatenate([a.dq, b.dq])[order],
        np.concatenate([a.points, b.points])[order],
        np.concatenate([a.rotations, b.rotations])[order],
    )
    return merged, from_b


def segment_distance(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Distance of points ``q`` from segments ``a``-``b`` (all (..., 3)): shape (...)."""
    ab = b - a
    d = q - a
    den = np.einsum("...i,...i->...", ab, ab)
    s = np.clip(np.einsum("...i,...i->...", d, ab) / np.where(den > 0, den, 1.0), 0.0, 1.0)
    return np.linalg.norm(d - s[..., None] * ab, axis=-1)


def rotation_angle(ra: np.ndarray, rb: np.ndarray) -> np.ndarray:
    """Angle in radians of the relative rotation between rotation matrices (..., 3, 3)."""
    cos = 0.5 * (np.einsum("...ij,...ij->...", ra, rb) - 1.0)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def _interval_error(left: _Probe, right: _Probe, mid: _Probe) -> tuple[np.ndarray, np.ndarray]:
    dev = segment_distance(left.points, right.points, mid.points).reshape(len(mid.t), -1)
    ang = rotation_angle(left.rotations, right.rotations).reshape(len(mid.t), -1)
    return dev.max(axis=1), ang.max(axis=1)


def refine(
    evaluate: Evaluator,
    t0: np.ndarray,
    chordal: float,
    angular: float,
    offsets: np.ndarray,
    coarsen: bool = True,
    where: str = "curve",
) -> _Probe:
    """Adaptive samples of ``[t0[0], t0[-1]]`` meeting the tolerances.

    Parameters
    ----------
    evaluate : Evaluator
    t0 : (k0,) increasing initial parameters, including both ends of the domain.
    chordal : float, mm
        Largest distance of a probe point's path at an interval's midpoint from the chord of
        its end points.
    angular : float, radians
        Largest rotation of the frame across one interval.
    offsets : (p, 3) local probe points (see :func:`probe_offsets`).
    coarsen : bool
        After refining, merge neighbouring intervals whose union stays within
        :data:`COARSEN_MARGIN` of the chordal tolerance at every point evaluated inside it
        (a straight translation ends with 2 samples).

    Returns
    -------
    _Probe with the chosen parameters (k,) and their evaluations.

    Notes
    -----
    Refinement: each pass evaluates the midpoints of the intervals not yet accepted, in one
    vectorised call, and splits those that fail into as many equal parts as their error
    predicts (at least 2, at most :data:`MAX_SPLIT`); passes are bounded by :data:`MAX_PASSES` and
    the count by :data:`MAX_SAMPLES`. Every step is deterministic.
    """
    target = REFINE_MARGIN * chordal
    cur = _evaluate(evaluate, np.asarray(t0, dtype=float), offsets)
    pool = cur
    pending = np.arange(len(cur.t) - 1)
    met = True
    for _ in range(MAX_PASSES):
        if len(pending) == 0:
            break
        mid = _evaluate(evaluate, 0.5 * (cur.t[pending] + cur.t[pending + 1]), offsets)
        dev, ang = _interval_error(_take(cur, pending), _take(cur, pending + 1), mid)
        fail = (dev > target) | (ang > angular)
        pool = _merge(pool, mid)[0]
        if not fail.any():
            pending = pending[:0]
            break
        # Split each failing interval into as many parts as its error predicts (the chord error
        # shrinks with the square of the step, the turn linearly), not just in two.
        parts = np.maximum(
            np.ceil(np.sqrt(dev / target) * (1.0 + 1e-9)), np.ceil(ang / angular * (1.0 + 1e-9))
        )
        parts = np.clip(parts, 2, MAX_SPLIT).astype(np.int64)[fail]
        if len(cur.t) + int((parts - 1).sum()) > MAX_SAMPLES:
            met = False
            break
        left = cur.t[pending[fail]]
        width = cur.t[pending[fail] + 1] - left
        owner = np.repeat(np.arange(len(parts)), parts - 1)
        step = np.arange(len(owner)) - np.repeat(np.cumsum(parts - 1) - (parts - 1), parts - 1) + 1
        new_t = left[owner] + width[owner] * step / parts[owner]
        pieces = _evaluate(evaluate, new_t, offsets)
        pool = _merge(pool, pieces)[0]
        cur, is_new = _merge(cur, pieces)
        pending = np.flatnonzero(is_new[:-1] | is_new[1:])
    else:
        met = len(pending) == 0
    if not met:
        warnings.warn(
            f"adaptive sampling of the {where} stopped at {len(cur.t)} samples before meeting "
            f"the chordal tolerance {chordal} mm / angular tolerance {math.degrees(angular):.3g} "
            "deg; the path may have a cusp or a near-singular frame",
            SamplingWarning,
            stacklevel=3,
        )
    if coarsen:
        cur = _coarsen(cur, pool, COARSEN_MARGIN * chordal, angular)
    return cur


def _coarsen(cur: _Probe, pool: _Probe, chordal: float, angular: float) -> _Probe:
    """Drop every other interior sample where the merged interval still meets the tolerance."""
    while len(cur.t) > 2:
        cand = np.arange(1, len(cur.t) - 1, 2)
        left, right = cand - 1, cand + 1
        lt, rt = cur.t[left], cur.t[right]
        slot = np.clip(np.searchsorted(lt, pool.t, side="right") - 1, 0, len(cand) - 1)
        inside = (pool.t > lt[slot]) & (pool.t < rt[slot])
        worst = np.zeros(len(cand))
        if inside.any():
            k = slot[inside]
            dev = segment_distance(
                cur.points[left[k]], cur.points[right[k]], pool.points[inside]
            ).reshape(len(k), -1)
            np.maximum.at(worst, k, dev.max(axis=1))
        ang = rotation_angle(cur.rotations[left], cur.rotations[right])
        ang = ang.reshape(len(cand), -1).max(axis=1)
        drop = (worst <= chordal) & (ang <= angular)
        if not drop.any():
            break
        keep = np.ones(len(cur.t), bool)
        keep[cand[drop]] = False
        cur = _take(cur, np.flatnonzero(keep))
    return cur


def initial_grid(n_control: int, closed: bool) -> np.ndarray:
    """Uniform start grid over [0, 1] with both ends: ``INITIAL_DENSITY`` per control span."""
    spans = n_control if closed else n_control - 1
    return np.linspace(0.0, 1.0, INITIAL_DENSITY * max(spans, 1) + 1)


def _grid_points(dq: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Probe points (ku, kv, p, 3) of raw dual quaternions (ku, kv, 8)."""
    m = DualQuaternion._trusted(dq).as_matrix()
    return np.einsum("uvij,pj->uvpi", m[..., :3, :3], offsets) + m[..., None, :3, 3]


def refine_cells(
    evaluate: Callable[[np.ndarray, np.ndarray], np.ndarray],
    u: np.ndarray,
    v: np.ndarray,
    chordal: float,
    offsets: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Bisect the grid lines around cells whose centre leaves the triangulated cell.

    ``evaluate(u (ku,), v (kv,))`` returns raw dual quaternions (ku, kv, 8). A cell's error is
    the distance, along the cell's normal, of the surface at its parameter centre from the
    midpoint of either diagonal (a mesh may split the quad along either); rows and columns of
    failing cells are bisected, a bounded number of passes.
    """
    target = REFINE_MARGIN * chordal
    for _ in range(MAX_PASSES):
        p = _grid_points(evaluate(u, v), offsets)
        uc, vc = 0.5 * (u[1:] + u[:-1]), 0.5 * (v[1:] + v[:-1])
        c = _grid_points(evaluate(uc, vc), offsets)
        p00, p10, p01, p11 = p[:-1, :-1], p[1:, :-1], p[:-1, 1:], p[1:, 1:]
        normal = np.cross(p11 - p00, p01 - p10)
        length = np.linalg.norm(normal, axis=-1, keepdims=True)
        flat = length[..., 0] <= 1e-300
        normal = normal / np.where(length > 1e-300, length, 1.0)
        d1 = np.abs(np.einsum("...i,...i->...", c - 0.5 * (p00 + p11), normal))
        d2 = np.abs(np.einsum("...i,...i->...", c - 0.5 * (p01 + p10), normal))
        centre = np.linalg.norm(c - 0.25 * (p00 + p10 + p01 + p11), axis=-1)
        err = np.where(flat, centre, np.maximum(d1, d2)).max(axis=-1)
        fail = err > target
        if not fail.any():
            return u, v
        split_u = np.flatnonzero(fail.any(axis=1))
        split_v = np.flatnonzero(fail.any(axis=0))
        if len(u) + len(split_u) > MAX_SAMPLES or len(v) + len(split_v) > MAX_SAMPLES:
            break
        u = np.sort(np.concatenate([u, uc[split_u]]))
        v = np.sort(np.concatenate([v, vc[split_v]]))
    warnings.warn(
        f"adaptive sampling of the net stopped at {len(u)} x {len(v)} samples before meeting "
        f"the chordal tolerance {chordal} mm inside its cells",
        SamplingWarning,
        stacklevel=3,
    )
    return u, v
