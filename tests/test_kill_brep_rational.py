"""``dqcad.kernels.brep_rational`` against references that share none of its code.

Written for the mutation run of ``brep_rational.py`` (docs/testing.md): the B-spline bases
against scipy's (clamped) and OCCT's own curve evaluation (periodic), the homogeneous pose
against pytransform3d, the arc spans against the conic they trace, the C0 pieces against the
whole spline, the swept patch against the posed circle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import pytransform3d.rotations as pr
import pytransform3d.transformations as pt
from scipy.interpolate import BSpline

from dqcad.curves import bspline_basis
from dqcad.dsl.edges import ArcEdge, LineEdge
from dqcad.kernels import brep_rational as rational

CLAMPED = [
    (1, [0.0, 1.0], [2, 2]),
    (2, [0.0, 0.5, 1.0], [3, 1, 3]),
    (3, [0.0, 0.2, 0.45, 1.0], [4, 2, 1, 4]),
    (4, [0.0, 0.3, 0.6, 1.0], [5, 4, 2, 5]),
]


@pytest.mark.parametrize(("degree", "knots", "mults"), CLAMPED)
def test_clamped_basis_is_scipys_design_matrix(degree, knots, mults):
    axis = rational.KnotAxis(degree, np.array(knots), np.array(mults))
    flat = np.repeat(knots, mults)
    assert np.array_equal(axis.flat, flat)
    assert axis.pole_count == len(flat) - degree - 1
    x = np.r_[np.linspace(0.0, 1.0, 41), knots]  # every knot, both ends included
    reference = BSpline.design_matrix(x, flat, degree).toarray()
    assert np.abs(axis.basis(x) - reference).max() < 1e-14
    assert np.abs(bspline_basis(flat, degree, x) - reference).max() < 1e-14
    # outside [0, 1] the basis is clamped to the ends
    assert np.abs(axis.basis(np.array([-0.5, 1.5])) - reference[[0, 40]]).max() < 1e-14


def _occt_curve(axis: rational.KnotAxis, poles: np.ndarray):
    from OCP.Geom import Geom_BSplineCurve
    from OCP.gp import gp_Pnt

    from dqcad.kernels.brep_occ import collections  # OCCT's array classes, OCP 7.9 or 8

    arrays = collections()
    p = arrays.Array1_gp_Pnt(1, len(poles))
    for i, (x, y, z) in enumerate(poles, 1):
        p.SetValue(i, gp_Pnt(float(x), float(y), float(z)))
    k = arrays.Array1_double(1, len(axis.knots))
    m = arrays.Array1_int(1, len(axis.knots))
    for i, (knot, mult) in enumerate(zip(axis.knots, axis.multiplicities, strict=True), 1):
        k.SetValue(i, float(knot))
        m.SetValue(i, int(mult))
    return Geom_BSplineCurve(p, k, m, axis.degree, axis.periodic)


@pytest.mark.parametrize(
    ("degree", "knots", "mults"),
    [
        (3, [0.0, 0.25, 0.5, 0.75, 1.0], [1, 1, 1, 1, 1]),
        (2, [0.0, 0.3, 0.7, 1.0], [2, 1, 2, 2]),
        (3, [0.0, 0.4, 0.6, 1.0], [3, 1, 2, 3]),
    ],
)
def test_periodic_basis_numbers_its_poles_as_occt_does(degree, knots, mults):
    axis = rational.KnotAxis(degree, np.array(knots), np.array(mults), periodic=True)
    assert axis.pole_count == sum(mults[:-1])
    poles = np.random.default_rng(3).normal(size=(axis.pole_count, 3))
    curve = _occt_curve(axis, poles)
    x = np.linspace(0.0, 1.0, 23)
    ours = axis.basis(x) @ poles
    for xi, point in zip(x, ours, strict=True):
        p = curve.Value(float(xi))
        assert np.abs(point - [p.X(), p.Y(), p.Z()]).max() < 1e-12, xi
    flat = axis.flat
    assert len(flat) == axis.pole_count + 2 * degree + 1
    assert np.allclose(np.diff(flat)[np.diff(flat) > 0].sum(), flat[-1] - flat[0])


def test_homogeneous_pose_is_the_squared_norm_times_the_rigid_transform():
    rng = np.random.default_rng(11)
    for _ in range(10):
        rotation = pr.matrix_from_euler(rng.uniform(-3, 3, 3), 0, 1, 2, extrinsic=True)
        transform = pt.transform_from(rotation, rng.uniform(-20, 20, 3))
        unit = pt.dual_quaternion_from_transform(transform)
        s = rng.uniform(0.3, 3.0)
        matrix, weight = rational.homogeneous_pose(s * unit)
        assert weight == pytest.approx(s * s, rel=1e-14)
        assert np.abs(matrix - s * s * transform[:3]).max() < 1e-12 * max(1.0, s * s * 20)
    # a raw blend (real and dual parts not orthogonal) poses as its normalised frame does
    a = pt.dual_quaternion_from_transform(pt.transform_from(np.eye(3), [1.0, 2.0, 3.0]))
    b = pt.dual_quaternion_from_transform(
        pt.transform_from(pr.active_matrix_from_angle(2, 1.0), [4.0, -1.0, 0.5])
    )
    blend = 0.3 * a + 0.7 * b
    matrix, weight = rational.homogeneous_pose(blend)
    expected = pt.transform_from_dual_quaternion(pt.norm_dual_quaternion(blend))
    assert np.abs(matrix / weight - expected[:3]).max() < 1e-13
    # batches keep their shape
    matrix, weight = rational.homogeneous_pose(np.stack([a, b, blend])[None])
    assert matrix.shape == (1, 3, 3, 4) and weight.shape == (1, 3)


@pytest.mark.parametrize(
    ("sweep", "count"),
    [(2 * math.pi, 3), (2 * math.pi / 3, 1), (2 * math.pi / 3 + 1e-3, 2), (-math.pi / 2, 1),
     (-4.0, 2), (0.1, 1)],
)  # fmt: skip
def test_arc_spans_trace_the_arc_from_start_to_end(sweep, count):
    centre, axes, start = (2.0, -1.0), ((5.0, 1.0), (0.0, 3.0)), 0.4
    edge = ArcEdge(centre, axes, start, sweep)
    factor = np.array([2.0, 0.5])
    spans = rational.edge_spans(edge, factor)
    assert len(spans) == count and all(s.degree == 2 for s in spans)
    a = np.asarray(edge.axes, float)

    def at(angle):
        return (np.asarray(edge.center) + a @ [math.cos(angle), math.sin(angle)]) * factor

    step = float(edge.sweep) / count
    inverse = np.linalg.inv(a)
    for i, span in enumerate(spans):
        a0 = float(edge.start_angle) + i * step
        ends = span.evaluate(np.array([0.0, 0.5, 1.0]))
        # ends at the span's angles, the middle parameter at the middle angle (symmetric weights)
        for point, angle in zip(ends, (a0, a0 + step / 2, a0 + step), strict=True):
            assert np.abs(point - at(angle)).max() < 1e-12
        assert span.weights[1] == pytest.approx(math.cos(step / 2), rel=1e-15)
        # every point on the conic: unscaled, back in the unit circle
        inner = span.evaluate(np.linspace(0.0, 1.0, 17)) / factor - np.asarray(edge.center)
        assert np.abs(np.linalg.norm(inner @ inverse.T, axis=1) - 1.0).max() < 1e-13


def test_a_line_is_one_straight_span_and_other_edges_are_not_rational():
    spans = rational.edge_spans(LineEdge((1.0, 2.0), (4.0, -2.0)), np.array([3.0, 2.0]))
    assert len(spans) == 1 and spans[0].degree == 1
    assert np.array_equal(spans[0].points, [[3.0, 4.0], [12.0, -4.0]])
    assert np.allclose(spans[0].evaluate(np.array([0.25])), [[5.25, 2.0]], atol=1e-14)
    assert rational.edge_spans(object()) is None


def test_c0_pieces_carry_the_whole_splines_values_on_their_intervals():
    # Degree 3, a C0 knot at 0.3 (multiplicity 3) and one at 0.7 (multiplicity 4, a break),
    # a C1 knot at 0.5: three pieces.
    axis = rational.KnotAxis(3, np.array([0.0, 0.3, 0.5, 0.7, 1.0]), np.array([4, 3, 2, 4, 4]))
    poles = np.random.default_rng(5).normal(size=(axis.pole_count, 2))
    whole = BSpline(axis.flat, poles, 3)
    pieces = rational.c0_pieces(axis)
    assert [tuple(p.knots) for p, _ in pieces] == [(0.0, 0.3), (0.3, 0.5, 0.7), (0.7, 1.0)]
    covered = 0
    for piece, first in pieces:
        assert piece.multiplicities[0] == piece.multiplicities[-1] == 4
        # up to the piece's end, not at it: the whole spline jumps at the break 0.7
        x = np.linspace(piece.knots[0], piece.knots[-1] - 1e-9, 15)
        own = piece.basis(x) @ poles[first : first + piece.pole_count]
        assert np.abs(own - whole(x)).max() < 1e-7  # 1e-9 from the end: slopes of about 10
        covered += piece.pole_count
    # the pieces share one pole at the C0 knot 0.3 (multiplicity = degree), none at the break
    assert covered == axis.pole_count + 1
    smooth = rational.KnotAxis(2, np.array([0.0, 0.5, 1.0]), np.array([3, 1, 3]))
    assert rational.c0_pieces(smooth) == [(smooth, 0)]


def _lerp_raw(frames):
    """The raw Bernstein blend of sign-aligned unit dual quaternions (degree len - 1)."""
    q = np.asarray(frames)
    n = len(q) - 1

    def raw(t):
        t = np.asarray(t, float)[:, None]
        return sum(math.comb(n, i) * t**i * (1 - t) ** (n - i) * q[i] for i in range(n + 1))

    return raw


def _posed(raw, t, local, scale=None):
    """Reference points: each raw blend normalised by pytransform3d, carrying ``local``."""
    out = []
    for ti, q in zip(t, raw(t), strict=True):
        m = pt.transform_from_dual_quaternion(pt.norm_dual_quaternion(q))
        s = np.ones(2) if scale is None else scale(np.array([ti]))[0]
        xy = local * s
        out.append(xy @ m[:3, :2].T + m[:3, 3])
    return np.array(out)


FRAMES = [
    pt.dual_quaternion_from_transform(
        pt.transform_from(
            pr.matrix_from_euler([0.2 * i, -0.3 * i, 0.5 * i], 0, 1, 2, True),
            [3.0 * i, 5.0 * math.sin(i), 10.0 * i],
        )  # fmt: skip
    )
    for i in range(3)
]


def test_a_lerp_motion_is_reproduced_by_its_rational_spline():
    raw = _lerp_raw(FRAMES)
    motion = rational.rational_motion(raw, np.array([0.0, 1.0]), np.array([3, 3]), 2, reach=4.0)
    assert motion is not None
    assert (motion.axis.degree, motion.axis.pole_count) == (4, 5)
    assert 0.0 <= motion.residual < 1e-10 * 30
    t = np.linspace(0.0, 1.0, 29)
    local = np.array([[4.0, 0.0], [0.0, 4.0], [-3.0, 1.0]])
    assert np.abs(motion.evaluate(t, local) - _posed(raw, t, local)).max() < 1e-10
    # the poles at the ends are the end poses' points (clamped)
    poles = motion.points(local)
    assert np.abs(poles[0] - _posed(raw, [0.0], local)[0]).max() < 1e-10
    assert np.abs(poles[-1] - _posed(raw, [1.0], local)[0]).max() < 1e-10


def test_a_scaled_lerp_motion_has_degree_3n():
    raw = _lerp_raw(FRAMES[:2])

    def scale(t):
        t = np.asarray(t, float)
        return np.stack([1.0 + t, 2.0 - 1.5 * t], axis=1)

    motion = rational.rational_motion(
        raw, np.array([0.0, 1.0]), np.array([2, 2]), 1, scale=scale, reach=3.0
    )
    assert motion is not None and motion.axis.degree == 3
    t = np.linspace(0.0, 1.0, 17)
    local = np.array([[3.0, 0.0], [0.0, 3.0], [2.0, -1.0]])
    assert np.abs(motion.evaluate(t, local) - _posed(raw, t, local, scale)).max() < 1e-10


def test_a_motion_outside_the_spline_space_is_refused():
    # The normalised blend is not a polynomial: no rational spline of degree 2n holds it exactly.
    lerp = _lerp_raw(FRAMES)

    def unit(t):
        q = lerp(t)
        return q / np.linalg.norm(q[:, :4], axis=1, keepdims=True) ** 0.5

    assert rational.rational_motion(unit, np.array([0.0, 1.0]), np.array([3, 3]), 2) is None


def test_split_motion_pieces_and_the_swept_patch_lie_on_the_posed_circle():
    raw = _lerp_raw(FRAMES[:2])
    motion = rational.rational_motion(raw, np.array([0.0, 1.0]), np.array([2, 2]), 1, reach=2.0)
    pieces = rational.split_at_c0(motion)
    assert len(pieces) == 1 and pieces[0].axis == motion.axis
    arc = ArcEdge((0.0, 0.0), ((2.0, 0.0), (0.0, 2.0)), 0.0, 2 * math.pi / 3)
    (span,) = rational.edge_spans(arc)
    patch = rational.swept_patch(span, motion)
    assert patch.poles.shape == (3, motion.axis.pole_count, 3)
    u, v = np.linspace(0.0, 1.0, 7), np.linspace(0.0, 1.0, 9)
    points = patch.evaluate(u, v)  # (v, u, 3)
    for vi, row in zip(v, points, strict=True):
        m = pt.transform_from_dual_quaternion(pt.norm_dual_quaternion(raw(np.array([vi]))[0]))
        local = (row - m[:3, 3]) @ m[:3, :3]  # back in the frame
        assert np.abs(local[:, 2]).max() < 1e-10
        assert np.abs(np.linalg.norm(local[:, :2], axis=1) - 2.0).max() < 1e-10
        angles = np.arctan2(local[:, 1], local[:, 0])
        assert angles[0] == pytest.approx(0.0, abs=1e-10)
        assert angles[-1] == pytest.approx(2 * math.pi / 3, abs=1e-10)
        assert np.all(np.diff(angles) > 0)


def test_the_residual_is_measured_at_the_reach_asked_for():
    # Probe points at the section's reach (default 1 mm): the residual of an exact motion is
    # rounding at that radius, and the default is the 1 mm one.
    raw = _lerp_raw(FRAMES)
    args = (raw, np.array([0.0, 1.0]), np.array([3, 3]), 2)
    default = rational.rational_motion(*args)
    one = rational.rational_motion(*args, reach=1.0)
    assert default.residual == one.residual
    assert np.array_equal(default.matrices, one.matrices)
    far = rational.rational_motion(*args, reach=1e3)
    assert far.residual != one.residual and far.residual < 1e-10 * 1e3
