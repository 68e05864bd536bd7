"""Exact rational B-spline data of LERP motions and the surfaces they sweep (numpy only).

A LERP frame curve blends its (sign-aligned) control dual quaternions linearly:
``C(t) = sum_i B_i(t) Q_i`` with ``Q_i = p_i + eps d_i`` and ``B_i`` the Bernstein or B-spline
basis of degree ``n``.  Read without normalising, the pose of ``C(t)`` maps a point ``c`` of the
frame's XY plane to ``(M(P) c + 2 vec(D conj(P))) / |P|^2`` where ``M(P) = |P|^2 R`` is the
rotation matrix scaled by ``|P|^2``.  Numerator and denominator are polynomials of degree ``2n``
in ``t`` (``3n`` when a blended ``scale`` attribute multiplies the section), piecewise on the
curve's spans, with the curve's own continuity at its knots: the motion is a rational B-spline
of degree ``2n`` (or ``3n``) whose knots are the curve's knots with multiplicity raised by ``n``
(by ``2n`` with a scale).

:func:`rational_motion` finds its homogeneous coefficients by collocation in that spline space.
The space contains the motion exactly, so the solve reproduces it to rounding; the residual at
independent parameters is measured and returned, and a motion whose residual is not at rounding
level is refused (the caller fits it within the B-rep tolerance instead).

A profile edge is a rational curve too (a line: degree 1; a circular or elliptic arc: rational
quadratic spans of at most 120 degrees), so the swept face is the tensor product: poles
``(A_k c_j + b_k) / W_k`` with weights ``omega_j W_k`` (:func:`swept_patch`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dqcad.algebra._kernels import _qmul
from dqcad.curves import bspline_basis

#: Largest relative residual (to the motion's size) at which a collocated motion counts as exact.
EXACT_RELATIVE: float = 1e-10

#: Largest turn, in radians, of one rational quadratic arc span (weights cos 60 deg = 0.5 > 0).
ARC_SPAN: float = 2.0 * math.pi / 3.0


@dataclass(frozen=True)
class KnotAxis:
    """A B-spline parameter direction on [0, 1]: distinct knots with multiplicities.

    Attributes
    ----------
    degree : int
    knots : ndarray, shape (r,)
        Distinct increasing knots from 0 to 1.  Clamped: the first and last have multiplicity
        ``degree + 1``.  Periodic: the first and last are one knot and have equal multiplicity.
    multiplicities : ndarray of int, shape (r,)
    periodic : bool
        A closed direction whose poles wrap (OCCT's periodic flag).
    """

    degree: int
    knots: np.ndarray
    multiplicities: np.ndarray
    periodic: bool = False

    @property
    def flat(self) -> np.ndarray:
        """The full knot vector; a periodic one is unwrapped by ``degree + 1`` knots each side.

        Returns
        -------
        ndarray, shape (sum(multiplicities),) clamped, (pole_count + 2 degree + 1,) periodic
        """
        if not self.periodic:
            return np.repeat(self.knots, self.multiplicities)
        inner = np.repeat(self.knots[:-1], self.multiplicities[:-1])
        m, p = len(inner), self.degree
        return np.concatenate([inner[m - p :] - 1.0, inner, inner[: p + 1] + 1.0])

    @property
    def pole_count(self) -> int:
        """Number of poles (basis functions); a periodic axis counts its wrapped ones once."""
        if self.periodic:
            return int(self.multiplicities[:-1].sum())
        return int(self.multiplicities.sum()) - self.degree - 1

    def basis(self, x: np.ndarray) -> np.ndarray:
        """Basis matrix, shape (len(x), pole_count), at parameters ``x`` in [0, 1].

        Parameters
        ----------
        x : ndarray, shape (k,)

        Returns
        -------
        ndarray, shape (k, pole_count)
            A periodic axis folds the unwrapped functions onto their poles, in OCCT's order.
        """
        raw = bspline_basis(self.flat, self.degree, np.asarray(x, dtype=float))
        if not self.periodic:
            return raw
        m = self.pole_count
        folded = np.zeros((raw.shape[0], m))
        np.add.at(folded.T, np.arange(raw.shape[1]) % m, raw.T)
        # OCCT numbers a periodic direction's poles from the last copy of its first knot.
        return np.roll(folded, 1 - int(self.multiplicities[0]), axis=1)


# -- the quadratic pose map -----------------------------------------------------------------------
def homogeneous_pose(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pose of raw dual quaternions without normalising: ``|P|^2 [R | t]`` and ``|P|^2``.

    Parameters
    ----------
    q : ndarray, shape (..., 8)
        ``(w, x, y, z, dw, dx, dy, dz)``, any norm.

    Returns
    -------
    matrix : ndarray, shape (..., 3, 4)
        ``[M(P) | 2 vec(D conj(P))]``, quadratic in ``q``.
    weight : ndarray, shape (...,)
        ``|P|^2``.
    """
    p, d = q[..., :4], q[..., 4:]
    w, x, y, z = np.moveaxis(p, -1, 0)
    rotation = np.stack(
        [
            np.stack([w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z], -1),
        ],
        axis=-2,
    )
    conj = p * np.array([1.0, -1.0, -1.0, -1.0])
    translation = 2.0 * _qmul(d, conj)[..., 1:]
    matrix = np.concatenate([rotation, translation[..., None]], axis=-1)
    return matrix, np.einsum("...i,...i->...", p, p)


@dataclass(frozen=True)
class RationalMotion:
    """A rational B-spline motion: point ``c`` (x, y) of the XY plane moves to X(t) / W(t).

    ``X(t) = sum_k N_k(t) (A_k[:, 0] x + A_k[:, 1] y + b_k)`` and ``W(t) = sum_k N_k(t) W_k``.

    Attributes
    ----------
    axis : KnotAxis
        The parameter direction (the curve's own parameter t).
    matrices : ndarray, shape (m, 3, 3)
        Homogeneous coefficients ``[A_k[:, 0], A_k[:, 1], b_k]`` as columns.
    weights : ndarray, shape (m,)
        ``W_k``, all positive.
    residual : float
        Largest distance (mm) between the spline and the curve's own poses at independent
        parameters, for points at the section's reach.
    """

    axis: KnotAxis
    matrices: np.ndarray
    weights: np.ndarray
    residual: float

    def points(self, local: np.ndarray) -> np.ndarray:
        """Euclidean poles (m, n, 3) for section points ``local`` (n, 2).

        Parameters
        ----------
        local : ndarray, shape (n, 2), mm
            Points of the section in the frame's XY plane.

        Returns
        -------
        ndarray, shape (m, n, 3), mm
            The poles of each point's trajectory (one per motion pole).
        """
        homogeneous = np.einsum("mij,nj->mni", self.matrices[..., :2], local)
        homogeneous += self.matrices[:, None, :, 2]
        return homogeneous / self.weights[:, None, None]

    def evaluate(self, t: np.ndarray, local: np.ndarray) -> np.ndarray:
        """Points (k, n, 3) of section points ``local`` (n, 2) at parameters ``t`` (k,).

        Parameters
        ----------
        t : array_like, shape (k,)
            Curve parameters.
        local : ndarray, shape (n, 2), mm
            Points of the section in the frame's XY plane.

        Returns
        -------
        ndarray, shape (k, n, 3), mm
        """
        basis = self.axis.basis(t)
        matrices = np.einsum("km,mij->kij", basis, self.matrices)
        weights = basis @ self.weights
        out = np.einsum("kij,nj->kni", matrices[..., :2], local) + matrices[:, None, :, 2]
        return out / weights[:, None, None]


def _target_axis(breaks: np.ndarray, source_mults: np.ndarray, degree: int, raise_by: int):
    """The spline space of the product: knot multiplicities raised by ``raise_by``."""
    mults = np.asarray(source_mults, dtype=np.int64) + raise_by
    mults[0] = mults[-1] = degree + 1
    return KnotAxis(degree, np.asarray(breaks, dtype=float), np.minimum(mults, degree + 1))


def _collocation(axis: KnotAxis, per_span: int) -> np.ndarray:
    """Parameters for the solve: ``per_span`` Chebyshev points in every non-empty span."""
    knots = axis.knots
    nodes = 0.5 * (1.0 - np.cos(np.pi * (np.arange(per_span) + 0.5) / per_span))
    spans = [a + nodes * (b - a) for a, b in zip(knots[:-1], knots[1:], strict=True) if b > a]
    return np.concatenate(spans + [knots[:1], knots[-1:]])


def rational_motion(
    raw,
    breaks: np.ndarray,
    source_mults: np.ndarray,
    degree: int,
    scale=None,
    reach: float = 1.0,
) -> RationalMotion | None:
    """The rational B-spline of a LERP motion, or None when the solve is not exact.

    Parameters
    ----------
    raw : callable t (k,) -> ndarray (k, 8)
        The curve's raw (unnormalised) LERP blend: a polynomial of degree ``degree`` per span.
    breaks : ndarray, shape (r,)
        The curve's distinct knots in [0, 1], 0 and 1 included.
    source_mults : ndarray of int, shape (r,)
        Their multiplicities in the curve's knot vector (interior ones matter).
    degree : int
        The curve's degree ``n``.
    scale : callable t (k,) -> ndarray (k, 2), optional
        A polynomial per-axis scale of the same degree and knots (a blended attribute).
    reach : float
        Radius (mm) of the section, for the residual measured in mm.

    Returns
    -------
    RationalMotion or None
    """
    factor = 3 if scale is not None else 2
    target = _target_axis(breaks, source_mults, factor * degree, (factor - 1) * degree)

    def values(t: np.ndarray) -> np.ndarray:
        matrix, weight = homogeneous_pose(np.asarray(raw(t), dtype=float))
        columns = matrix[..., [0, 1, 3]].copy()
        if scale is not None:
            s = np.asarray(scale(t), dtype=float)
            columns[..., 0] *= s[:, 0:1]
            columns[..., 1] *= s[:, 1:2]
        return np.concatenate([columns.reshape(len(t), 9), weight[:, None]], axis=1)

    t = _collocation(target, 2 * (target.degree + 1))
    basis = target.basis(t)
    solution = np.linalg.lstsq(basis, values(t), rcond=None)[0]
    weights = solution[:, 9]
    if not np.all(weights > 0.0):
        return None
    motion = RationalMotion(target, solution[:, :9].reshape(-1, 3, 3), weights, 0.0)
    check = np.sort(np.random.default_rng(7).uniform(0.0, 1.0, 4 * len(t)))
    exact = values(check)
    exact_points = exact[:, :9].reshape(-1, 3, 3) / exact[:, 9, None, None]
    probe = reach * np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    ours = motion.evaluate(check, probe)
    theirs = np.einsum("kij,nj->kni", exact_points[..., :2], probe) + exact_points[:, None, :, 2]
    residual = float(np.linalg.norm(ours - theirs, axis=2).max())
    size = max(1.0, float(np.abs(theirs).max()))
    if residual > EXACT_RELATIVE * size:
        return None
    return RationalMotion(target, motion.matrices, weights, residual)


def c0_pieces(axis: KnotAxis) -> list[tuple[KnotAxis, int]]:
    """The clamped pieces of a clamped axis between its C0 knots (multiplicity >= degree).

    Parameters
    ----------
    axis : KnotAxis
        Clamped.

    Returns
    -------
    list of (KnotAxis, int)
        Each piece's axis and the index of its first pole among the axis's poles.
    """
    inner = [i for i in range(1, len(axis.knots) - 1) if axis.multiplicities[i] >= axis.degree]
    if not inner:
        return [(axis, 0)]
    pieces = []
    bounds = [0, *inner, len(axis.knots) - 1]
    flat_index = np.cumsum(axis.multiplicities)  # end (exclusive) of each knot in the flat vector
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        knots = axis.knots[a : b + 1]
        mults = axis.multiplicities[a : b + 1].copy()
        mults[0] = mults[-1] = axis.degree + 1
        # The poles of a clamped piece start at the first pole of the piece's first span.
        pieces.append((KnotAxis(axis.degree, knots, mults), int(flat_index[a]) - axis.degree - 1))
    return pieces


def split_at_c0(motion: RationalMotion) -> list[RationalMotion]:
    """Cut a motion into pieces at its C0 knots (multiplicity = degree), each clamped.

    A face must be at least C1 inside (FreeCAD and OCCT's argument analyzer refuse C0 faces).

    Parameters
    ----------
    motion : RationalMotion

    Returns
    -------
    list of RationalMotion
    """
    return [
        RationalMotion(
            piece,
            motion.matrices[first : first + piece.pole_count],
            motion.weights[first : first + piece.pole_count],
            motion.residual,
        )
        for piece, first in c0_pieces(motion.axis)
    ]


# -- profile edges as rational curves -------------------------------------------------------------
@dataclass(frozen=True)
class EdgeSpan:
    """One rational Bézier span of a profile edge in its frame's XY plane.

    Attributes
    ----------
    points : ndarray, shape (d + 1, 2)
        Euclidean poles, mm.
    weights : ndarray, shape (d + 1,)
    """

    points: np.ndarray
    weights: np.ndarray

    @property
    def degree(self) -> int:
        """1 for a line, 2 for an arc span."""
        return len(self.weights) - 1

    def evaluate(self, s: np.ndarray) -> np.ndarray:
        """Points (len(s), 2) at Bézier parameters ``s`` in [0, 1].

        Parameters
        ----------
        s : array_like, shape (k,)
            Bézier parameters in [0, 1].

        Returns
        -------
        ndarray, shape (k, 2), mm
        """
        d = self.degree
        s = np.asarray(s, dtype=float)[:, None]
        basis = np.concatenate(
            [math.comb(d, i) * s**i * (1.0 - s) ** (d - i) for i in range(d + 1)], axis=1
        )
        weighted = basis * self.weights
        return (weighted @ self.points) / weighted.sum(axis=1, keepdims=True)


def edge_spans(
    edge, scale: np.ndarray | None = None, count: int | None = None
) -> list[EdgeSpan] | None:
    """The rational spans of a dqcad profile edge, or None for an edge of another kind.

    Lines are one degree-1 span; arcs (circular or elliptic, any turn) are split into equal
    rational quadratic spans of at most :data:`ARC_SPAN`.  ``scale`` (2,) scales x and y.

    Parameters
    ----------
    edge : Edge
    scale : ndarray, shape (2,), optional
    count : int, optional
        Split an arc into exactly this many spans (each must turn less than 180 degrees)
        instead of the fewest within :data:`ARC_SPAN`.

    Returns
    -------
    list of EdgeSpan or None
    """
    from dqcad.dsl.edges import ArcEdge, LineEdge

    factor = np.ones(2) if scale is None else np.asarray(scale, dtype=float)
    if not isinstance(edge, LineEdge | ArcEdge):
        return None  # a spiral has a centre, axes and a sweep too, but is not a conic
    if hasattr(edge, "p0") and hasattr(edge, "p1"):
        points = np.array([edge.p0, edge.p1], dtype=float) * factor
        return [EdgeSpan(points, np.ones(2))]
    if not all(hasattr(edge, a) for a in ("center", "axes", "start_angle", "sweep")):
        return None
    sweep = float(edge.sweep)
    if count is None:
        count = max(1, math.ceil(abs(sweep) / ARC_SPAN - 1e-9))
    half = sweep / count / 2.0
    centre = np.asarray(edge.center, dtype=float)
    axes = np.asarray(edge.axes, dtype=float)
    spans = []
    for i in range(count):
        a0 = float(edge.start_angle) + i * 2.0 * half
        unit = np.array(
            [
                [math.cos(a0), math.sin(a0)],
                [math.cos(a0 + half) / math.cos(half), math.sin(a0 + half) / math.cos(half)],
                [math.cos(a0 + 2 * half), math.sin(a0 + 2 * half)],
            ]
        )
        points = (centre + unit @ axes.T) * factor
        spans.append(EdgeSpan(points, np.array([1.0, math.cos(half), 1.0])))
    return spans


@dataclass(frozen=True)
class RationalPatch:
    """An exact rational tensor-product face: an edge span swept by a motion piece.

    Attributes
    ----------
    poles : ndarray, shape (d + 1, m, 3)
        First index across the profile (u, Bézier of degree d), second along the motion (v).
    weights : ndarray, shape (d + 1, m)
    u : KnotAxis
        ``[0, 1]``, one Bézier span.
    v : KnotAxis
        The motion piece's axis.
    """

    poles: np.ndarray
    weights: np.ndarray
    u: KnotAxis
    v: KnotAxis

    def evaluate(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Points (len(v), len(u), 3) on the grid ``u x v``.

        Parameters
        ----------
        u : array_like, shape (ku,)
            Parameters across the profile, in [0, 1].
        v : array_like, shape (kv,)
            Parameters along the motion piece's axis.

        Returns
        -------
        ndarray, shape (kv, ku, 3), mm
        """
        bu = self.u.basis(u)
        bv = self.v.basis(v)
        homogeneous = self.poles * self.weights[..., None]
        numerator = np.einsum("ui,ij...,vj->vu...", bu, homogeneous, bv)
        denominator = np.einsum("ui,ij,vj->vu", bu, self.weights, bv)
        return numerator / denominator[..., None]


def swept_patch(span: EdgeSpan, motion: RationalMotion) -> RationalPatch:
    """The exact face swept by one edge span under a rational motion piece.

    Parameters
    ----------
    span : EdgeSpan
    motion : RationalMotion
        One piece of the motion (no C0 knot inside).

    Returns
    -------
    RationalPatch
    """
    poles = np.moveaxis(motion.points(span.points), 0, 1)  # (d + 1, m, 3)
    weights = span.weights[:, None] * motion.weights[None, :]
    d = span.degree
    u = KnotAxis(d, np.array([0.0, 1.0]), np.array([d + 1, d + 1]))
    return RationalPatch(poles, weights, u, motion.axis)
