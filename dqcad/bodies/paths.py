"""Sweep paths as sampled rigid frames: coercion, closing, tangent alignment, fold checks."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from dqcad.algebra import DualQuaternion
from dqcad.dsl.framecurve import CurveSamples
from dqcad.errors import GeometryError, InputError
from dqcad.limits import sample_budget
from dqcad.tolerances import Tolerance

from .tree import check_rigid_matrices, frame_matrices, is_frame_curve

__all__ = [
    "align_to_tangent",
    "check_folds",
    "check_overlaps",
    "following_rings",
    "lengths",
    "path_samples",
    "place_rings",
    "refine_for_scale",
    "refine_for_tangent",
]


def _matrices_of(path: Any, where: str) -> tuple[np.ndarray, str]:
    expected = (
        "a FrameCurve, a DualQuaternion batch (k,), (k, 8) dual quaternions or (k, 4, 4) matrices"
    )
    m = frame_matrices(path, where, expected)
    if m.ndim == 2:
        raise GeometryError(_one_frame(where))
    if m.ndim != 3:
        raise InputError(f"expected {expected} for {where}, got frames of shape {m.shape[:-2]}")
    try:
        given = () if isinstance(path, DualQuaternion) else np.shape(path)
    except ValueError:  # a list mixing kinds of frames
        given = ()
    return m, "matrices" if given[-2:] == (4, 4) else "DualQuaternion batch"


def _one_frame(where: str) -> str:
    return (
        f"expected at least 2 frames for {where}, got a single frame (one frame has no length "
        f"to run along)"
    )


def _size(matrices: np.ndarray) -> float:
    return max(1.0, float(np.abs(matrices[:, :3, 3]).max(initial=0.0)))


def lengths(d: np.ndarray) -> np.ndarray:
    """Euclidean lengths of vectors along the last axis: ``(..., m) -> (...)``.

    The same as ``np.linalg.norm(d, axis=-1)``, several times faster on short vectors (2 or
    3 coordinates), where numpy's norm reduces each tiny row in a loop of its own.

    Parameters
    ----------
    d : ndarray, shape (..., m)

    Returns
    -------
    ndarray, shape (...)
    """
    return np.sqrt(np.einsum("...i,...i->...", d, d))


def _seam_turn(matrices: np.ndarray) -> float:
    """The angle (radians) turning the first frame about its own Z onto the last, else 0.

    Nonzero only when the two frames share their origin and Z axis but not their X axis.
    """
    first, last = matrices[0], matrices[-1]
    if np.linalg.norm(last[:3, 3] - first[:3, 3]) > 1e-9 * _size(matrices):
        return 0.0
    if np.linalg.norm(last[:3, 2] - first[:3, 2]) > 1e-9:
        return 0.0
    rel = first[:3, :3].T @ last[:3, :3]
    angle = math.atan2(rel[1, 0], rel[0, 0])
    return 0.0 if abs(angle) <= 1e-12 else angle


def path_samples(
    path: Any,
    closed: bool | None,
    samples: int | None,
    tol: Tolerance,
    where: str,
    extent: float = 0.0,
    seam_ok: Callable[[float], bool] | None = None,
    velocity: bool = True,
) -> CurveSamples:
    """Sample ``path`` into rigid frames for ``where``.

    A FrameCurve is sampled by the tolerance (or ``samples``) so that points ``extent`` mm from
    the path (the section's reach) stay within the chordal tolerance; a batch or matrices are
    used as given. ``closed=True`` joins the last frame to the first; a repeated first frame at
    the end is dropped so the join has no seam.

    With ``seam_ok`` (a test of whether a turn by an angle in radians about Z maps the section
    onto itself), an end frame that is the start frame turned about its own Z axis is a seam
    turn: with ``closed=True``, or with ``closed=None`` when ``seam_ok`` accepts the angle, the
    end frame is dropped and ``seam_turn`` records the angle (the caller joins the rings with
    the matching shift, or says why it cannot).

    Parameters
    ----------
    path : FrameCurve, DualQuaternion (k,), (k, 8) or (k, 4, 4) array_like
    closed : bool or None
        Join the last frame to the first; None follows the FrameCurve (False for batches).
    samples : int >= 2, optional
        Samples of a FrameCurve (overrides the tolerance).
    tol : Tolerance
    where : str
        The operation, for messages.
    extent : float, mm
        The section's reach from the path.
    seam_ok : callable float -> bool, optional
        Whether a turn by this angle (radians) about Z maps the section onto itself.
    velocity : bool
        Sample a FrameCurve's velocities too (``linear``; False leaves it None, for a path
        that does not follow its tangent).

    Returns
    -------
    CurveSamples
        Rigid frames, with ``closed`` and ``seam_turn`` set.

    Raises
    ------
    InputError
        A bad ``samples`` (or any ``samples`` with a frame batch), malformed or non-rigid
        frames, or ``closed=False`` with a closed FrameCurve.
    GeometryError
        A single frame, or fewer than 2 (3 closed) distinct frames.
    """
    if samples is not None and (
        isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < 2
    ):
        raise InputError(f"expected an integer samples >= 2 for {where}, got {samples!r}")
    if is_frame_curve(path):
        s = path.sample(samples=samples, tolerance=tol, extent=extent, velocity=velocity)
        matrices = check_rigid_matrices(s.matrices, f"{where} sampled frames")
        t = np.asarray(s.t, dtype=np.float64)
        linear = None if s.linear is None else np.asarray(s.linear, dtype=np.float64)
        attributes = {k: np.asarray(v, dtype=np.float64) for k, v in dict(s.attributes).items()}
        is_closed = bool(s.closed) or bool(closed)
        kind = "FrameCurve"
    else:
        if samples is not None:
            raise InputError(
                f"samples= applies to FrameCurve paths; a frame batch for {where} is used as "
                f"given (got samples={samples})"
            )
        matrices, kind = _matrices_of(path, where)
        matrices = check_rigid_matrices(matrices, where)
        if len(matrices) < 2:
            raise GeometryError(
                f"expected at least 2 frames for {where}, got {len(matrices)} (a single frame "
                f"has no length to sweep along)"
            )
        is_closed = bool(closed)
        t = np.linspace(0.0, 1.0, len(matrices), endpoint=not is_closed)
        linear = None
        attributes = {}
    if closed is False and kind == "FrameCurve" and bool(s.closed):
        raise InputError(f"closed=False contradicts the closed FrameCurve given for {where}")
    ends_meet = np.abs(matrices[-1] - matrices[0]).max() <= 1e-9 * _size(matrices)
    periodic = kind == "FrameCurve" and bool(s.closed)
    turn = 0.0
    if seam_ok is not None and not ends_meet and not periodic and len(matrices) > 3:
        turn = _seam_turn(matrices)
    if turn != 0.0 and (closed is True or (closed is None and seam_ok(turn))):
        # The end frame is the start frame turned: the last frame joins the start turned.
        matrices, t = matrices[:-1], t[:-1]
        linear = None if linear is None else linear[:-1]
        attributes = {k: v[:-1] for k, v in attributes.items()}
        if kind != "FrameCurve":
            t = np.linspace(0.0, 1.0, len(matrices), endpoint=False)
        return CurveSamples(t, matrices, linear, True, attributes, kind, turn)
    if closed is None and ends_meet and len(matrices) > 3:
        # An open path that returns onto its first frame would put two caps on one another:
        # it is a loop, so join it (closed=False keeps it open on purpose).
        is_closed = True
    if is_closed and len(matrices) > 2:
        if ends_meet:
            matrices, t = matrices[:-1], t[:-1]
            linear = None if linear is None else linear[:-1]
            attributes = {k: v[:-1] for k, v in attributes.items()}
            if kind != "FrameCurve":
                t = np.linspace(0.0, 1.0, len(matrices), endpoint=False)
    if len(matrices) < (3 if is_closed else 2):
        raise GeometryError(
            f"expected at least {3 if is_closed else 2} distinct frames for a "
            f"{'closed' if is_closed else 'open'} {where}, got {len(matrices)}"
        )
    return CurveSamples(t, matrices, linear, is_closed, attributes, kind)


def _insert_samples(curve: Any, path: CurveSamples, mids: np.ndarray) -> CurveSamples:
    """``path`` with the FrameCurve evaluated at the extra parameters ``mids``, in order."""
    t, m, lin = path.t, path.matrices, path.linear
    order = np.argsort(np.concatenate([t, mids]), kind="stable")
    m_new = check_rigid_matrices(curve.evaluate(mids).as_matrix(), "sampled frames")
    attrs = {
        k: np.concatenate([v, np.asarray(curve.attribute(k, mids))])[order]
        for k, v in path.attributes.items()
    }
    return CurveSamples(
        np.concatenate([t, mids])[order],
        np.concatenate([m, m_new])[order],
        None if lin is None else np.concatenate([lin, np.asarray(curve.velocity(mids)[0])])[order],
        path.closed,
        attrs,
        path.kind,
        path.seam_turn,
    )


def _step_mids(path: CurveSamples, split: np.ndarray) -> np.ndarray:
    ends = np.append(path.t, 1.0) if path.closed else path.t
    return (0.5 * (ends[1:] + ends[:-1]))[split]


def refine_for_tangent(
    curve: Any, path: CurveSamples, tol: Tolerance, extent: float
) -> CurveSamples:
    """Bisect steps of a sampled FrameCurve until its tangent turns within the tolerances.

    The curve's own sampling follows its frames; with ``align="tangent"`` the section follows
    the tangent instead, so a step is split while the tangent turns more than the angular
    tolerance or moves section points ``extent`` mm out by more than the chordal tolerance.

    Parameters
    ----------
    curve : FrameCurve
    path : CurveSamples
        The curve's own samples.
    tol : Tolerance
    extent : float, mm
        The section's reach.

    Returns
    -------
    CurveSamples
        ``path`` with the extra samples inserted (at most 16 rounds of bisection).
    """
    max_turn = min(math.radians(tol.angular), math.sqrt(8.0 * tol.chordal / max(extent, 1e-300)))
    _, refuse = sample_budget(
        f"following the path's tangent at chordal tolerance {tol.chordal:g} mm / angular "
        f"tolerance {tol.angular:g} deg",
        "use a coarser tolerance (dqcad.tolerance(...)) or give samples=",
    )
    for _ in range(16):
        lin = path.linear
        unit = lin / np.maximum(np.linalg.norm(lin, axis=1, keepdims=True), 1e-300)
        nxt = np.roll(unit, -1, axis=0) if path.closed else unit[1:]
        here = unit if path.closed else unit[:-1]
        turn = np.arccos(np.clip(np.einsum("ki,ki->k", here, nxt), -1.0, 1.0))
        split = turn > max_turn
        if not split.any():
            break
        refuse(len(path.t) + int(split.sum()))
        path = _insert_samples(curve, path, _step_mids(path, split))
    return path


def refine_for_scale(
    curve: Any,
    path: CurveSamples,
    scale_of: Callable[[CurveSamples, np.ndarray], np.ndarray],
    tol: Tolerance,
    extent: float,
) -> CurveSamples:
    """Bisect steps of a sampled FrameCurve until the section's scale is linear within tolerance.

    The curve's own sampling sees its frames (and its ``scale`` attribute) only; a scale given
    as a callable or as ``scale_x``/``scale_y`` attributes can bulge between samples of a
    straight path. ``scale_of(path, t)`` gives the (len(t), 2) scale at parameters ``t``; a step
    is split while the scale at its midpoint moves section points ``extent`` mm out by more than
    the chordal tolerance from the mean of its ends.

    Parameters
    ----------
    curve : FrameCurve
    path : CurveSamples
    scale_of : callable (CurveSamples, ndarray (m,)) -> ndarray (m, 2)
    tol : Tolerance
    extent : float, mm

    Returns
    -------
    CurveSamples
        ``path`` with the extra samples inserted.
    """
    limit = tol.chordal / max(extent, 1e-300)
    _, refuse = sample_budget(
        f"following the section's scale at chordal tolerance {tol.chordal:g} mm",
        "use a coarser tolerance (dqcad.tolerance(chordal=...)) or give samples=",
    )
    for _ in range(16):
        s = scale_of(path, path.t)
        nxt = np.roll(s, -1, axis=0) if path.closed else s[1:]
        here = s if path.closed else s[:-1]
        mids = _step_mids(path, np.ones(len(here), dtype=bool))
        error = np.abs(scale_of(path, mids) - 0.5 * (here + nxt)).max(axis=1)
        split = error > limit
        if not split.any():
            break
        refuse(len(path.t) + int(split.sum()))
        path = _insert_samples(curve, path, mids[split])
    return path


def _tangents(path: CurveSamples) -> np.ndarray:
    c = path.matrices[:, :3, 3]
    if path.linear is not None:
        return path.linear
    if path.closed:
        return 0.5 * (np.roll(c, -1, axis=0) - np.roll(c, 1, axis=0))
    return np.gradient(c, axis=0)


def align_to_tangent(path: CurveSamples, where: str) -> CurveSamples:
    """Turn each frame minimally so its Z axis follows the path tangent, keeping its roll.

    The turn is the smallest rotation taking the frame's Z onto the unit tangent (Rodrigues with
    axis z x T); the origin stays. A frame whose Z points backwards (more than 120 degrees off
    the tangent) is first turned half a turn about its own X axis.

    Parameters
    ----------
    path : CurveSamples
    where : str
        The operation, for messages.

    Returns
    -------
    CurveSamples
        The same samples with turned frames.

    Raises
    ------
    GeometryError
        Where the path does not move (no tangent), naming the parameter.
    """
    tangent = _tangents(path)
    speed = np.linalg.norm(tangent, axis=1)
    scale = max(float(speed.max(initial=0.0)), 1e-300)
    still = speed <= 1e-12 * scale
    if still.any():
        j = int(np.flatnonzero(still)[0])
        raise GeometryError(
            f"align='tangent' needs the path to move, but it does not at t = {path.t[j]:.6g} "
            f"(frame {j}); use align='frame' or remove repeated frames"
        )
    tangent = tangent / speed[:, None]
    rot = path.matrices[:, :3, :3].copy()
    # Rodrigues' minimal turn loses accuracy as Z nears -T; a frame facing backwards is first
    # turned half a turn about its own X axis, after which the remaining turn is small.
    back = np.einsum("ki,ki->k", rot[:, :, 2], tangent) < -0.5
    if back.any():
        x = rot[back, :, 0]
        half = 2.0 * np.einsum("ki,kj->kij", x, x) - np.eye(3)
        rot[back] = np.einsum("kij,kjl->kil", half, rot[back])
    z = rot[:, :, 2]
    v = np.cross(z, tangent)
    c = np.einsum("ki,ki->k", z, tangent)
    vx = np.zeros((len(z), 3, 3))
    vx[:, 0, 1], vx[:, 0, 2], vx[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    vx[:, 1, 0], vx[:, 2, 0], vx[:, 2, 1] = v[:, 2], -v[:, 1], v[:, 0]
    turn = np.eye(3) + vx + np.einsum("kij,kjl->kil", vx, vx) / (1.0 + c)[:, None, None]
    out = path.matrices.copy()
    out[:, :3, :3] = np.einsum("kij,kjl->kil", turn, rot)
    return CurveSamples(
        path.t, out, path.linear, path.closed, path.attributes, path.kind, path.seam_turn
    )


def place_rings(
    matrices: np.ndarray, points: np.ndarray, scale: np.ndarray | None = None
) -> np.ndarray:
    """World points ``(k, n, 3)`` of profile ``points`` (n, 2) or (k, n, 2) scaled by (k, 2).

    Parameters
    ----------
    matrices : ndarray, shape (k, 4, 4)
        The section frames.
    points : ndarray, shape (n, 2) or (k, n, 2), mm
        Profile points, the same for every frame or per frame.
    scale : ndarray, shape (k, 2), optional
        Per-frame ``(sx, sy)``; None for points placed as they are.

    Returns
    -------
    ndarray, shape (k, n, 3), mm
    """
    if scale is None:
        local = points
    else:
        local = points * scale[:, None, :] if points.ndim == 3 else points[None] * scale[:, None, :]
    # matmul, not einsum: this runs on every point of every section.
    rings = np.matmul(local, np.swapaxes(matrices[:, :3, :2], 1, 2))
    rings += matrices[:, None, :3, 3]
    return rings


def following_rings(
    rings: list[np.ndarray], closed: bool, seam: np.ndarray | None = None
) -> list[np.ndarray]:
    """For each loop, the points ``(steps, n_i, 3)`` that the points of its rings join.

    Ring ``j`` joins ring ``j + 1``; a closed path's last ring joins the first, through the
    ``seam`` permutation when one is given (``(sum n_i,)`` over the stacked loops of one ring:
    point ``p`` of the last ring joins point ``seam[p]`` of the first).

    Parameters
    ----------
    rings : list of ndarray, each (k, n_i, 3)
        One array per profile loop.
    closed : bool
    seam : ndarray, shape (sum n_i,), int, optional

    Returns
    -------
    list of ndarray
        Per loop, ``(k - 1, n_i, 3)`` open or ``(k, n_i, 3)`` closed.
    """
    if not closed:
        return [r[1:] for r in rings]
    out = [np.roll(r, -1, axis=0) for r in rings]
    if seam is not None:
        first = np.concatenate([r[0] for r in rings])
        start = 0
        for o, r in zip(out, rings, strict=True):
            n = r.shape[1]
            o[-1] = first[seam[start : start + n]]
            start += n
    return out


def check_folds(
    rings: list[np.ndarray],
    matrices: np.ndarray,
    t: np.ndarray,
    closed: bool,
    extent: float,
    where: str,
    seam: np.ndarray | None = None,
) -> int:
    """Return the sweep's orientation (+1 along the frames' Z, -1 against) or raise on a fold.

    Between consecutive frames every profile point moves by ``d``; ``J = z . d`` (z the mean
    frame Z) is the discrete Jacobian of (profile point, path parameter) -> space. It is affine
    in the profile point, so its sign on the polygon vertices decides it on the whole section. A
    sign change means the surface folds over itself (the section is larger than the local radius
    of the frames' turning); ``J = 0`` for a whole step means the frames did not advance.
    ``seam`` is the permutation of a closed path's last join (see :func:`following_rings`).

    Parameters
    ----------
    rings : list of ndarray, each (k, n_i, 3)
        World points of every profile loop at every frame.
    matrices : ndarray, shape (k, 4, 4)
    t : ndarray, shape (k,)
        The frames' path parameters, for the message.
    closed : bool
    extent : float, mm
        The section's reach, for the message.
    where : str
    seam : ndarray, optional

    Returns
    -------
    int
        +1 or -1.

    Raises
    ------
    GeometryError
        A fold (the message names the t range, the section's reach and the frames' turning
        radius, and the fixes) or a step in which the frames do not advance.
    """
    nxt = np.roll(np.arange(len(matrices)), -1)
    steps = len(matrices) if closed else len(matrices) - 1
    nxt = nxt[:steps]
    z = matrices[:, :3, 2]
    zmid = z[:steps] + z[nxt]
    zmid /= np.maximum(lengths(zmid), 1e-300)[:, None]
    jmin = np.full(steps, np.inf)
    jmax = np.full(steps, -np.inf)
    jsum = np.zeros(steps)
    for ring, following in zip(rings, following_rings(rings, closed, seam), strict=True):
        d = following - ring[:steps]
        j = np.einsum("kni,ki->kn", d, zmid)
        jmin = np.minimum(jmin, j.min(axis=1))
        jmax = np.maximum(jmax, j.max(axis=1))
        jsum += j.sum(axis=1)
    size = max(_size(matrices), extent)
    eps = 1e-9 * size
    stalled = np.maximum(np.abs(jmin), np.abs(jmax)) <= eps
    if stalled.any():
        i = int(np.flatnonzero(stalled)[0])
        raise GeometryError(
            f"frames {i} and {int(nxt[i])} of {where} (t = {t[i]:.6g} to "
            f"{_t_end(t, i, closed):.6g}) do not move the section out of its plane: coincident "
            f"consecutive frames, a zero-length path, or a pure turn about the frame's Z axis; "
            f"remove repeated frames or give the path some length"
        )
    sign = 1 if jsum.sum() > 0.0 else -1
    folded = sign * (jmin if sign > 0 else jmax) < -eps
    if folded.any():
        idx = np.flatnonzero(folded)
        first = int(idx[0])
        last = first
        while last + 1 < steps and folded[last + 1]:
            last += 1
        dc = np.einsum("ki,ki->k", matrices[nxt, :3, 3] - matrices[:steps, :3, 3], zmid)
        rel = np.einsum("kji,kjl->kil", matrices[:steps, :3, :3], matrices[nxt, :3, :3])
        cos = np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
        angle = np.arccos(cos)
        span = slice(first, last + 1)
        with np.errstate(divide="ignore"):
            radius = np.abs(dc[span]) / angle[span]
        radius_text = (
            f"but the frames turn about a radius of {float(radius.min()):.4g} mm there"
            if np.isfinite(radius.min())
            else "but the frames turn against the direction of travel there"
        )
        raise GeometryError(
            f"the surface of {where} folds over itself for path parameter t in "
            f"[{t[first]:.4g}, {_t_end(t, last, closed):.4g}] (frames {first} to "
            f"{int(nxt[last])}, {len(idx)} of {steps} steps): the section reaches "
            f"{extent:.4g} mm from the path {radius_text}; use a smaller section, or gentler "
            f"frames (less turning per unit of path length, or align='tangent')"
        )
    return sign


def _t_end(t: np.ndarray, i: int, closed: bool) -> float:
    return 1.0 if closed and i + 1 >= len(t) else float(t[i + 1])


def _inside_sections(q: np.ndarray, polygons: list[np.ndarray]) -> np.ndarray:
    """Even-odd test of points ``q`` (m, 2) against per-point polygon loops, each (m, n_i, 2)."""
    crossings = np.zeros(len(q), dtype=np.int64)
    for poly in polygons:
        a = poly
        b = np.roll(poly, -1, axis=1)
        y = q[:, None, 1]
        straddle = (a[..., 1] > y) != (b[..., 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = a[..., 0] + (y - a[..., 1]) * (b[..., 0] - a[..., 0]) / (
                b[..., 1] - a[..., 1]
            )
        crossings += np.count_nonzero(straddle & (x_cross > q[:, None, 0]), axis=1)
    return crossings % 2 == 1


def check_overlaps(
    loops: list[np.ndarray],
    local: list[np.ndarray],
    matrices: np.ndarray,
    t: np.ndarray,
    closed: bool,
    where: str,
    parameter: str = "path parameter t",
    advice: str = "for a spring: a pitch larger than the wire's width",
) -> None:
    """Raise when parts of a sweep far apart along the path run into each other.

    The fold check sees neighbouring sections only; this one catches a spring whose coils
    touch or a path that crosses itself. Sections whose centres are closer than their reaches
    allow, and which lie more than half a turn of the section's reach apart along the path, are
    tested point by point: a section point inside another section's slab (its polygon,
    extruded half a step each way along its frame's Z) is an overlap. ``parameter`` names the
    parameter of ``t`` and ``advice`` ends the message (the thickened nets use their own).

    Parameters
    ----------
    loops : list of ndarray, each (k, n_i, 3)
        World points of every profile loop at every frame.
    local : list of ndarray, each (k, n_i, 2)
        The same points in the frames' XY planes.
    matrices : ndarray, shape (k, 4, 4)
    t : ndarray, shape (k,)
    closed : bool
    where : str
    parameter : str
        Name of ``t`` in the message.
    advice : str
        How the message ends.

    Raises
    ------
    GeometryError
        When two far-apart sections overlap (the message names both parameter values).
    """
    k = len(matrices)
    c = matrices[:, :3, 3]
    reach = np.sqrt(np.max([np.einsum("kni,kni->kn", p, p).max(axis=1) for p in local], axis=0))
    steps = lengths(np.diff(c, axis=0))
    closing = float(np.linalg.norm(c[0] - c[-1])) if closed else 0.0
    s = np.concatenate([[0.0], np.cumsum(steps)])
    total = float(s[-1]) + closing
    step_max = float(max(steps.max(initial=0.0), closing))
    local_span = math.pi * float(reach.max()) + 2.0 * step_max
    if total <= 2.0 * local_span:
        return
    stride = max(1, math.ceil(k / 384))
    block = np.arange(k) // stride
    nb = int(block[-1]) + 1
    centre = c[::stride]
    spread = np.zeros(nb)
    np.maximum.at(spread, block, lengths(c - centre[block]) + reach)
    s_lo = s[::stride]
    s_hi = np.maximum.reduceat(s, np.arange(0, k, stride))
    gap = np.zeros((nb, nb))  # block centre distances, one coordinate at a time (no (nb, nb, 3))
    for axis in range(3):
        along = np.subtract.outer(centre[:, axis], centre[:, axis])
        along *= along
        gap += along
    np.sqrt(gap, out=gap)
    near = gap <= spread[:, None] + spread[None]
    apart = s_lo[None] - s_hi[:, None]
    if closed:
        apart = np.minimum(apart, total - (s_hi[None] - s_lo[:, None]))
    pairs = np.argwhere(np.triu(near & (apart > local_span), 1))
    if len(pairs) == 0:
        return
    # Blocks are runs of `stride` consecutive rings: expand block pairs to ring pairs.
    offset = np.arange(stride)
    a = (pairs[:, 0, None, None] * stride + offset[:, None]).repeat(stride, axis=2)
    b = (pairs[:, 1, None, None] * stride + offset[None, :]).repeat(stride, axis=1)
    a, b = a.ravel(), b.ravel()
    valid = (a < k) & (b < k)
    a, b = a[valid], b[valid]
    ra, fb = np.concatenate([a, b]), np.concatenate([b, a])
    sep = np.abs(s[ra] - s[fb])
    if closed:
        sep = np.minimum(sep, total - sep)
    keep = (sep > local_span) & (lengths(c[ra] - c[fb]) <= reach[ra] + reach[fb])
    ra, fb = ra[keep], fb[keep]
    if len(ra) == 0:
        return
    half = np.concatenate([[steps[0]], np.maximum(steps[1:], steps[:-1]), [steps[-1]]]) / 2
    if closed:
        half[0] = half[-1] = max(half[0], half[-1], closing / 2)
    points = np.concatenate([lp[ra] for lp in loops], axis=1)
    rel = points - c[fb][:, None, :]
    q = np.einsum("kji,knj->kni", matrices[fb, :3, :3], rel)
    in_slab = np.abs(q[..., 2]) < half[fb][:, None]
    hit_pair, hit_point = np.nonzero(in_slab)
    for chunk in range(0, len(hit_pair), 20000):
        hp = hit_pair[chunk : chunk + 20000]
        qq = q[hp, hit_point[chunk : chunk + 20000], :2]
        inside = _inside_sections(qq, [lp[fb[hp]] for lp in local])
        if inside.any():
            first = int(hp[np.flatnonzero(inside)[0]])
            i, j = sorted((int(ra[first]), int(fb[first])))
            short = parameter.split()[-1]
            raise GeometryError(
                f"{where} runs into itself: the section at {parameter} = {t[i]:.4g} "
                f"(frame {i}) overlaps the one at {short} = {t[j]:.4g} (frame {j}), whose "
                f"centres are {float(np.linalg.norm(c[i] - c[j])):.4g} mm apart while the "
                f"section reaches {float(reach.max()):.4g} mm; use a smaller section or move "
                f"those parts of the path apart ({advice})"
            )
