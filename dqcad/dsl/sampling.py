"""Adaptive, deterministic parameter sampling of frame curves and nets by the tolerances."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dqcad.algebra import DualQuaternion
from dqcad.limits import check_limit, sample_budget

#: Bisection passes of the refinement phase (each can double the count locally).
MAX_PASSES = 24


#: Refinement aims at this fraction of the chordal tolerance: the midpoint probe slightly
#: underestimates the largest deviation across an interval when the speed varies along it.
REFINE_MARGIN = 0.85

#: Equidistribution aims at this fraction of the tolerances (the estimate from the fine
#: samples is accurate to a few percent), and its check accepts up to :data:`VERIFY_MARGIN`.
EQUI_MARGIN = 0.9
VERIFY_MARGIN = 0.97

#: Most parts one failing interval is split into in one pass.
MAX_SPLIT = 16

#: Initial uniform intervals per control-polygon span (the grid "dense enough to see the curve").
INITIAL_DENSITY = 8


class SamplingWarning(UserWarning):
    """Adaptive sampling stopped after :data:`MAX_PASSES` passes before meeting the tolerance."""


Evaluator = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray | None]]
"""Maps parameters (k,) to raw dual quaternions (k, c, 8) and optional scale factors (k, c)."""


def probe_offsets(extent: float, normal: bool = False) -> np.ndarray:
    """Local probe points (p, 3): the origin and 16 points at ``extent`` in the XY plane.

    With ``normal`` also the two points at ``extent`` along +-Z (for thickened nets).

    Parameters
    ----------
    extent : float, mm
        The section's reach; 0 or less gives the origin alone.
    normal : bool

    Returns
    -------
    ndarray, shape (p, 3), mm
        ``(1, 3)``, ``(17, 3)`` or, with ``normal``, ``(19, 3)``.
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
    """Distance of points ``q`` from segments ``a``-``b`` (all (..., 3)): shape (...).

    Parameters
    ----------
    a, b : ndarray, shape (..., 3)
        Segment ends (a zero-length segment is its point).
    q : ndarray, shape (..., 3)

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> import numpy as np
    >>> from dqcad.dsl.sampling import segment_distance
    >>> float(segment_distance(np.zeros(3), np.array([2.0, 0, 0]), np.array([1.0, 1, 0])))
    1.0
    """
    ab = b - a
    d = q - a
    den = np.einsum("...i,...i->...", ab, ab)
    s = np.clip(np.einsum("...i,...i->...", d, ab) / np.where(den > 0, den, 1.0), 0.0, 1.0)
    return np.linalg.norm(d - s[..., None] * ab, axis=-1)


def rotation_angle(ra: np.ndarray, rb: np.ndarray) -> np.ndarray:
    """Angle in radians of the relative rotation between rotation matrices (..., 3, 3).

    Parameters
    ----------
    ra, rb : ndarray, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (...), radians in [0, pi]
    """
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
    frame_angle: bool = True,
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
        After refining, redistribute the samples so each interval carries the same share of
        the measured error (:func:`_equidistribute`): close to the fewest samples meeting the
        tolerances (a straight translation ends with 2 samples).
    where : str
        What is sampled, for the warning.
    frame_angle : bool
        The angular tolerance bounds the turn of the whole frame (sweeps: the section turns
        with it); False bounds the turn of its Z axis only (nets: Z is the surface normal, a
        spin about it does not move the surface).

    Returns
    -------
    _Probe with the chosen parameters (k,) and their evaluations.

    Notes
    -----
    Refinement: each pass evaluates the midpoints of the intervals not yet accepted, in one
    vectorised call, and splits those that fail into as many equal parts as their error
    predicts (at least 2, at most :data:`MAX_SPLIT`); passes are bounded by :data:`MAX_PASSES`.
    Before each pass the final count is estimated from the errors measured (the intervals that
    pass, plus what each failing one needs) and refused past :func:`dqcad.limits.sample_budget`
    with an :class:`~dqcad.errors.InputError`, so memory stays within the budget. Every step is
    deterministic.

    Raises
    ------
    InputError
        When the estimated count passes the sample budget (the ``samples`` limit, or less under
        :func:`dqcad.limits.per_sample`).
    """
    budget = sample_budget(
        f"adaptive sampling of the {where} at chordal tolerance {chordal:g} mm / angular "
        f"tolerance {math.degrees(angular):.3g} deg (estimated from the errors measured)",
        "use a coarser tolerance (dqcad.tolerance(chordal=...)) or give samples=",
    )
    start = _evaluate(evaluate, np.asarray(t0, dtype=float), offsets)
    cur, met = _bisect(
        evaluate, start, REFINE_MARGIN * chordal, angular, offsets, frame_angle, budget
    )
    if not met:
        warnings.warn(
            f"adaptive sampling of the {where} stopped at {len(cur.t)} samples before meeting "
            f"the chordal tolerance {chordal} mm / angular tolerance {math.degrees(angular):.3g} "
            "deg; the path may have a cusp or a near-singular frame",
            SamplingWarning,
            stacklevel=3,
        )
        return cur
    if coarsen:
        cur = _equidistribute(evaluate, cur, chordal, angular, offsets, frame_angle, budget)
    return cur


def _angles(left: _Probe, right: _Probe, frame_angle: bool) -> np.ndarray:
    """Turn (radians) across intervals: of the whole frame, or of its Z axis only."""
    if frame_angle:
        return rotation_angle(left.rotations, right.rotations).reshape(len(left.t), -1).max(1)
    za, zb = left.rotations[..., :, 2], right.rotations[..., :, 2]
    cos = np.clip(np.einsum("...i,...i->...", za, zb), -1.0, 1.0)
    return np.arccos(cos).reshape(len(left.t), -1).max(axis=1)


def _errors(
    evaluate: Evaluator, cur: _Probe, offsets: np.ndarray, frame_angle: bool, pending: np.ndarray
) -> tuple[_Probe, np.ndarray, np.ndarray]:
    """Midpoint evaluations of intervals ``pending`` and their chordal and angular errors."""
    mid = _evaluate(evaluate, 0.5 * (cur.t[pending] + cur.t[pending + 1]), offsets)
    left, right = _take(cur, pending), _take(cur, pending + 1)
    dev = segment_distance(left.points, right.points, mid.points).reshape(len(mid.t), -1)
    return mid, dev.max(axis=1), _angles(left, right, frame_angle)


def _bisect(
    evaluate: Evaluator,
    cur: _Probe,
    target: float,
    angular: float,
    offsets: np.ndarray,
    frame_angle: bool,
    budget: tuple[int, Callable[[float], None]],
) -> tuple[_Probe, bool]:
    """Split failing intervals until every midpoint meets ``target`` / ``angular``.

    Returns the samples and whether the tolerance was met; refuses (``budget``'s check) when
    the count the errors predict passes the budget.
    """
    most, refuse = budget
    pending = np.arange(len(cur.t) - 1)
    for _ in range(MAX_PASSES):
        if len(pending) == 0:
            return cur, True
        mid, dev, ang = _errors(evaluate, cur, offsets, frame_angle, pending)
        fail = (dev > target) | (ang > angular)
        if not fail.any():
            return cur, True
        # Split each failing interval into as many parts as its error predicts (the chord error
        # shrinks with the square of the step, the turn linearly), not just in two.
        need = np.maximum(np.sqrt(dev / target), ang / angular)[fail]
        refuse(len(cur.t) - len(need) + float(need.sum()))
        parts = np.ceil(need * (1.0 + 1e-9))
        parts = np.clip(parts, 2, MAX_SPLIT).astype(np.int64)
        if len(cur.t) + int((parts - 1).sum()) > most:
            return cur, False
        left = cur.t[pending[fail]]
        width = cur.t[pending[fail] + 1] - left
        owner = np.repeat(np.arange(len(parts)), parts - 1)
        step = np.arange(len(owner)) - np.repeat(np.cumsum(parts - 1) - (parts - 1), parts - 1) + 1
        new_t = left[owner] + width[owner] * step / parts[owner]
        pieces = _evaluate(evaluate, new_t, offsets)
        cur, is_new = _merge(cur, pieces)
        pending = np.flatnonzero(is_new[:-1] | is_new[1:])
    return cur, len(pending) == 0


def _equidistribute(
    evaluate: Evaluator,
    fine: _Probe,
    chordal: float,
    angular: float,
    offsets: np.ndarray,
    frame_angle: bool,
    budget: tuple[int, Callable[[float], None]],
) -> _Probe:
    """Near-minimal samples: place them so every interval carries one unit of measured error.

    Each interval of the (refined, fine) samples needs ``max(sqrt(dev / e), turn / a)`` parts
    for a chordal target ``e`` and angular ``a`` (the chord error grows with the square of the
    step, the turn linearly); the cumulative need is cut into equal whole units, which is the
    fewest intervals meeting the tolerances to the accuracy of the fine estimate. A final pass
    splits any interval still over the tolerance; the result is never longer than ``fine``.
    """
    if len(fine.t) <= 2:
        return fine
    _, dev, ang = _errors(evaluate, fine, offsets, frame_angle, np.arange(len(fine.t) - 1))
    need = np.maximum(np.sqrt(dev / (EQUI_MARGIN * chordal)), ang / (EQUI_MARGIN * angular))
    total = np.concatenate([[0.0], np.cumsum(need)])
    budget[1](float(total[-1]))  # refuses a count past the budget, or errors that are not finite
    count = max(1, math.ceil(total[-1] - 1e-9))
    if count >= len(fine.t) - 1:
        return fine
    t = np.interp(np.linspace(0.0, total[-1], count + 1), total, fine.t)
    t[0], t[-1] = fine.t[0], fine.t[-1]
    coarse = _evaluate(evaluate, t, offsets)
    checked, met = _bisect(
        evaluate, coarse, VERIFY_MARGIN * chordal, angular, offsets, frame_angle, budget
    )
    return checked if met and len(checked.t) < len(fine.t) else fine


def initial_grid(n_control: int, closed: bool) -> np.ndarray:
    """Uniform start grid over [0, 1] with both ends: ``INITIAL_DENSITY`` per control span.

    Parameters
    ----------
    n_control : int
        Control frames of the curve.
    closed : bool
        A closed curve has ``n_control`` spans, an open one ``n_control - 1``.

    Returns
    -------
    ndarray, shape (INITIAL_DENSITY * spans + 1,)
    """
    spans = n_control if closed else n_control - 1
    return np.linspace(0.0, 1.0, INITIAL_DENSITY * max(spans, 1) + 1)


def _grid_points(dq: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Probe points (ku, kv, p, 3) of raw dual quaternions (ku, kv, 8)."""
    m = DualQuaternion._trusted(dq).as_matrix()
    return np.einsum("uvij,pj->uvpi", m[..., :3, :3], offsets) + m[..., None, :3, 3]


def _second_derivative(p: np.ndarray, t: np.ndarray, axis: int) -> np.ndarray:
    """Divided second differences of grid points ``p`` along ``axis`` at the nodes (ends copied)."""
    p = np.moveaxis(p, axis, 0)
    if len(t) < 3:
        return np.zeros_like(p).swapaxes(0, axis)
    h = np.diff(t).reshape(-1, *([1] * (p.ndim - 1)))
    slope = np.diff(p, axis=0) / h
    inner = 2.0 * np.diff(slope, axis=0) / (h[1:] + h[:-1])
    out = np.concatenate([inner[:1], inner, inner[-1:]])
    return np.moveaxis(out, 0, axis)


def first_diagonal(points: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Which diagonal splits each cell of a sampled surface: True for ``p00``-``p11``.

    The one whose midpoint lies nearer the surface's centre as estimated from the grid alone
    (the bilinear centre moved by the second differences, ``-(S_uu du^2 + S_vv dv^2) / 8``);
    the adaptive sampler and the mesh kernel use the same choice.

    Parameters
    ----------
    points : (ku, kv, 3) float
        Grid points, mm, with a closed direction's first row or column repeated at its end.
    u, v : (ku,), (kv,) float
        Their parameters.

    Returns
    -------
    (ku - 1, kv - 1) bool
    """
    suu = _second_derivative(points, u, 0)
    svv = _second_derivative(points, v, 1)
    corner = lambda a: 0.25 * (a[:-1, :-1] + a[1:, :-1] + a[:-1, 1:] + a[1:, 1:])  # noqa: E731
    du = np.diff(u)[:, None, None]
    dv = np.diff(v)[None, :, None]
    centre = corner(points) - (corner(suu) * du**2 + corner(svv) * dv**2) / 8.0
    one = 0.5 * (points[:-1, :-1] + points[1:, 1:])
    two = 0.5 * (points[1:, :-1] + points[:-1, 1:])
    return np.einsum("...i,...i->...", one - centre, one - centre) <= np.einsum(
        "...i,...i->...", two - centre, two - centre
    )


def _spread(t: np.ndarray, need: np.ndarray) -> np.ndarray:
    """Parameters over ``[t[0], t[-1]]`` carrying one unit of ``need`` (per interval of t) each.

    Intervals needing 1 keep their width, the others are divided; at least one more parameter
    than before, so the loop of :func:`refine_cells` always moves.
    """
    total = np.concatenate([[0.0], np.cumsum(need)])
    count = max(len(t), math.ceil(total[-1] - 1e-9))
    out = np.interp(np.linspace(0.0, total[-1], count + 1), total, t)
    out[0], out[-1] = t[0], t[-1]
    return out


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
    midpoint of the diagonal :func:`first_diagonal` picks (the mesh kernel splits the quad
    along the same one); the rows and columns
    of failing cells are made denser by the need they measure (equidistributed), a bounded
    number of passes.

    Parameters
    ----------
    evaluate : callable (u (ku,), v (kv,)) -> ndarray (ku, kv, 8)
    u : ndarray, shape (ku,)
    v : ndarray, shape (kv,)
        The starting grid lines.
    chordal : float, mm
    offsets : ndarray, shape (p, 3)
        Probe points (see :func:`probe_offsets`).

    Returns
    -------
    u, v : ndarray
        The refined grid lines, increasing.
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
        first = first_diagonal(p[..., 0, :], u, v)[..., None]
        err = np.where(flat, centre, np.where(first, d1, d2)).max(axis=-1)
        fail = err > target
        if not fail.any():
            return u, v
        # Each grid line already meets its own share (one unit per interval); a failing cell
        # needs its row and column denser by sqrt(err / target) (the centre error shrinks
        # with the product of the steps). Equidistribute that need rather than bisect.
        need = np.sqrt(np.maximum(err, 0.0) / target) * (1.0 + 1e-9)
        need_u, need_v = np.maximum(1.0, need.max(axis=1)), np.maximum(1.0, need.max(axis=0))
        # Refuse before the denser grid (and its evaluations) is allocated.
        check_limit(
            "triangles",
            2.0 * float(need_u.sum()) * float(need_v.sum()),
            f"adaptive sampling of the net at chordal tolerance {chordal:g} mm (about "
            f"{math.ceil(need_u.sum()):,} x {math.ceil(need_v.sum()):,} samples, estimated)",
            "use a coarser tolerance (dqcad.tolerance(chordal=...)) or give samples=",
        )
        u, v = _spread(u, need_u), _spread(v, need_v)
    warnings.warn(
        f"adaptive sampling of the net stopped at {len(u)} x {len(v)} samples before meeting "
        f"the chordal tolerance {chordal} mm inside its cells",
        SamplingWarning,
        stacklevel=3,
    )
    return u, v
