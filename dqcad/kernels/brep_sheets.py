"""Offset sheets of a thickened FrameNet for the B-rep: exact points, fitted, checked between.

The mesh offsets its samples along normals estimated from neighbouring samples; the B-rep
needs the offset surface itself, independent of how densely the mesh sampled it.  Here the
normal is the cross product of the net's own parameter derivatives (differences of exact
evaluations ``1e-7`` apart), so the points the sheets are fitted to, and those they are checked
against between the samples, are points of one surface.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np

#: Parameter step of the one-sided differences that give the net's derivatives.
STEP: float = 1e-7

#: How many times the sample grid is refined (midpoints inserted) while a fit strays.
REFINEMENTS: int = 3


def _origins(net: Any, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frame origins (ku, kv, 3) and Z axes of a FrameNet on the grid ``u x v``."""
    matrices = np.asarray(net.evaluate(u, v).as_matrix())
    return matrices[..., :3, 3], matrices[..., :3, 2]


def _shifted(t: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Parameters ``STEP`` further (or back at an open end) and the signed steps taken."""
    if closed:
        return np.mod(t + STEP, 1.0), np.full(t.shape, STEP)
    step = np.where(t + STEP <= 1.0, STEP, -STEP)
    return t + step, step


def exact_sheets(body: Any, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The outer and inner offset points (ku, kv, 3) of a thickened FrameNet at ``u x v``.

    Parameters
    ----------
    body : Thicken
        A thickened FrameNet (its ``net``, ``side``, ``thickness``, ``along`` and
        ``wraps``).
    u, v : ndarray
        Net parameters.

    Returns
    -------
    outer, inner : ndarray, shape (ku, kv, 3), mm
        Offset along the net's unit normal, or along the frames' Z with ``along="z"``.
    """
    net = body.net
    closed = tuple(bool(c) for c in body.wraps)
    points, z = _origins(net, u, v)
    u1, hu = _shifted(u, closed[0])
    v1, hv = _shifted(v, closed[1])
    du = (_origins(net, u1, v)[0] - points) / hu[:, None, None]
    dv = (_origins(net, u, v1)[0] - points) / hv[None, :, None]
    normal = np.cross(du, dv)
    length = np.linalg.norm(normal, axis=-1)
    small = length <= 1e-9 * max(float(length.max()), 1e-300)
    unit = np.where(small[..., None], z, normal / np.where(small, 1.0, length)[..., None])
    if float(np.sum(unit * z)) < 0.0:
        unit = -unit
    if getattr(body, "along", "normal") == "z":
        unit = z
    if getattr(body, "varying", False):
        thick = np.asarray(net.attribute("thickness", u, v), dtype=float)
    else:
        thick = np.full(points.shape[:2], float(body.thickness))
    a, b = {"both": (0.5, 0.5), "out": (1.0, 0.0), "in": (0.0, 1.0)}[body.side]
    return points + a * thick[..., None] * unit, points - b * thick[..., None] * unit


def _refined(t: np.ndarray, closed: bool) -> np.ndarray:
    """The parameters with every interval's midpoint inserted."""
    ends = np.append(t, 1.0) if closed else t
    return np.sort(np.concatenate([t, 0.5 * (ends[1:] + ends[:-1])]))


def fit_net_sheets(body: Any, share: float, transpose: bool) -> tuple[list, float]:
    """Fit the two sheets of a thickened FrameNet within ``share`` mm of the exact offsets.

    Fitted at 80 % of ``share`` on :data:`dqcad.dsl.sampling.INITIAL_DENSITY` samples per
    control span of the net, checked against exact offsets at the midpoints of the samples,
    refined there while the fit strays.

    Parameters
    ----------
    body : Thicken
    share : float
        Largest deviation allowed, mm.
    transpose : bool
        Swap the net's directions (so that the closed one runs across the fitted faces).

    Returns
    -------
    sheets : list of two SplineSurface
    deviation : float
        The largest distance measured between the sheets and exact offset points, mm.
    """
    from dqcad.dsl.sampling import initial_grid
    from dqcad.kernels.brep_nodes import _fit_sheets, _sheet_stray

    # Start from the net's structure (a fixed number of samples per control span), not from
    # the mesh's samples: the fit is checked between its samples and refined where it strays.
    closed = tuple(bool(c) for c in body.wraps)
    net = body.net
    u, v = (
        initial_grid(count, bool(own))[: -1 if wraps else None]
        for count, own, wraps in zip(net.shape, net.closed, closed, strict=True)
    )

    def sampled(uu: np.ndarray, vv: np.ndarray) -> SimpleNamespace:
        outer, inner = exact_sheets(body, uu, vv)
        if transpose:
            return SimpleNamespace(
                u=vv,
                v=uu,
                outer=np.swapaxes(outer, 0, 1),
                inner=np.swapaxes(inner, 0, 1),
                closed=(closed[1], closed[0]),
            )
        return SimpleNamespace(u=uu, v=vv, outer=outer, inner=inner, closed=closed)

    data = sampled(u, v)
    sheets = _fit_sheets(data, 0.8 * share)
    deviation = max(s.max_error for s in sheets)
    for _ in range(REFINEMENTS):
        u2, v2 = _refined(u, closed[0]), _refined(v, closed[1])
        dense = sampled(u2, v2)
        deviation = max(deviation, _sheet_stray(sheets, dense))
        if deviation <= share:
            break
        u, v, data = u2, v2, dense
        sheets = _fit_sheets(data, 0.8 * share)
        deviation = max(s.max_error for s in sheets)
    return sheets, deviation
