"""Tensor-product frame surfaces against reference evaluators in the documented order."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pytransform3d.transformations as pt
from scipy.interpolate import BSpline
from scipy.special import comb

from dqcad import (
    DualQuaternion,
    InputError,
    bezier_curve,
    bezier_surface,
    bspline_curve,
    bspline_surface,
)

METHODS = ("lerp", "dlb", "sclerp")
U = np.linspace(0.0, 1.0, 7)
V = np.linspace(0.0, 1.0, 5)


def bernstein(n: int, t: np.ndarray) -> np.ndarray:
    i = np.arange(n + 1)
    return comb(n, i) * t[:, None] ** i * (1 - t[:, None]) ** (n - i)


def make_step(method, normalize):
    if method == "sclerp":
        return pt.dual_quaternion_sclerp

    def dlb_step(a, b, t):
        if np.dot(a[:4], b[:4]) < 0:
            b = -b
        return normalize((1 - t) * a + t * b)

    return dlb_step


def de_casteljau(points, t, step):
    level = list(points)
    while len(level) > 1:
        level = [step(level[i], level[i + 1], t) for i in range(len(level) - 1)]
    return level[0]


def de_boor(points, knots, degree, t, step):
    n = len(points)
    u = knots[degree] + t * (knots[n] - knots[degree])
    k = min(max(int(np.searchsorted(knots, u, side="right") - 1), degree), n - 1)
    d = [points[j + k - degree] for j in range(degree + 1)]
    for r in range(1, degree + 1):
        for j in range(degree, r - 1, -1):
            left = knots[j + k - degree]
            d[j] = step(d[j - 1], d[j], (u - left) / (knots[j + 1 + k - r] - left))
    return d[degree]


def reference_surface(net, u, v, reduce):
    """The documented order: each row net[i, :] at v first, then the column of results at u."""
    out = np.empty((len(u), len(v), 8))
    for b, vb in enumerate(v):
        column = np.array([reduce(net[i], vb, axis="v") for i in range(net.shape[0])])
        for a, ua in enumerate(u):
            out[a, b] = reduce(column, ua, axis="u")
    return out


def quarter_turn_net(rng) -> np.ndarray:
    """A 4x4 net whose orientations turn by up to 90 degrees, positions on a wavy grid."""
    i, j = np.meshgrid(np.arange(4), np.arange(4), indexing="ij")
    positions = np.stack((10.0 * i, 10.0 * j, 3.0 * np.sin(i + 2 * j)), axis=-1)
    angles = np.deg2rad(30.0) * np.stack((i, j, (i * j) % 3), axis=-1)
    rotation = DualQuaternion.from_euler("xyz", angles)
    return np.asarray(DualQuaternion.from_translation(positions) * rotation)


# ---- against references ------------------------------------------------------------------------


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_bezier_surface_follows_the_documented_order(rng, oracle, method):
    net = quarter_turn_net(rng)
    step = make_step(method, oracle.normalize)
    got = bezier_surface(net, U, V, method=method)
    assert got.shape == (len(U), len(V))
    expected = reference_surface(net, U, V, lambda p, t, axis: de_casteljau(p, t, step))
    assert oracle.same_transform(got, expected) < 1e-12 * 40
    # The other order really is different here, so the check above discriminates.
    other = np.swapaxes(
        reference_surface(
            np.swapaxes(net, 0, 1), V, U, lambda p, t, axis: de_casteljau(p, t, step)
        ),
        0,
        1,
    )
    assert oracle.same_transform(other, expected) > 1e-5


def test_lerp_surface_is_the_tensor_bernstein_sum_in_either_order(rng, oracle):
    net = quarter_turn_net(rng)
    raw = np.einsum("ai,bj,ijk->abk", bernstein(3, U), bernstein(3, V), net)
    got = bezier_surface(net, U, V, method="lerp")
    assert oracle.same_transform(got, raw) < 1e-12 * 40
    transposed = bezier_surface(np.swapaxes(net, 0, 1), V, U, method="lerp")
    np.testing.assert_allclose(
        np.swapaxes(transposed.as_matrix(), 0, 1), got.as_matrix(), atol=1e-12 * 40
    )


@pytest.mark.parametrize("method", METHODS)
def test_bspline_surface_matches_reference_de_boor(rng, oracle, method):
    # Half a radian at most from the identity: one hemisphere, so LERP needs no sign alignment.
    net = oracle.random_frames(rng, (5, 4), max_angle=0.5, scale=30)
    knots_u = np.r_[0, 0, 0, 0.3, 1.7, 2, 2, 2]  # degree 2 over 5 rows
    knots_v = np.r_[0, 0, 0.4, 2.0, 3.0, 3.0]  # degree 1 over 4 columns
    if method == "lerp":

        def step(a, b, t):
            return (1 - t) * a + t * b
    else:
        step = make_step(method, oracle.normalize)

    def reduce(points, t, axis):
        knots, degree = (knots_u, 2) if axis == "u" else (knots_v, 1)
        return de_boor(points, knots, degree, t, step)

    got = bspline_surface(net, U, V, degree=(2, 1), knots=(knots_u, knots_v), method=method)
    expected = reference_surface(net, U, V, reduce)
    assert oracle.same_transform(got, expected) < 1e-12 * 30


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
def test_closed_bspline_surface_matches_periodic_reference(rng, oracle, method):
    net = oracle.random_frames(rng, (4, 5), max_angle=1.0, scale=30)
    step = make_step(method, oracle.normalize)
    # Closed in v (a tube): wrap the columns and use uniform extended knots.
    ext = np.concatenate((net, net[:, :2]), axis=1)
    knots_v = (np.arange(5 + 2 * 2 + 1) - 2) / 5
    knots_u = np.r_[0, 0, 0, 0, 1, 1, 1, 1.0]

    def reduce(points, t, axis):
        return (
            de_boor(points, knots_u, 3, t, step)
            if axis == "u"
            else de_boor(points, knots_v, 2, t, step)
        )

    v = np.linspace(0.0, 0.999, 6)
    got = bspline_surface(net, U, v, degree=(3, 2), closed=(False, True), method=method)
    expected = reference_surface(ext, U, v, reduce)
    assert oracle.same_transform(got, expected) < 1e-12 * 30


# ---- properties --------------------------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_boundary_is_the_boundary_curves_and_corners_interpolate(rng, oracle, method):
    net = quarter_turn_net(rng)
    s = bezier_surface(net, U, V, method=method)
    np.testing.assert_allclose(
        s[0].as_matrix(), bezier_curve(net[0], V, method=method).as_matrix(), atol=1e-12 * 40
    )
    np.testing.assert_allclose(
        s[-1].as_matrix(), bezier_curve(net[-1], V, method=method).as_matrix(), atol=1e-12 * 40
    )
    np.testing.assert_allclose(
        s[:, 0].as_matrix(), bezier_curve(net[:, 0], U, method=method).as_matrix(), atol=1e-12 * 40
    )
    np.testing.assert_allclose(
        s[:, -1].as_matrix(),
        bezier_curve(net[:, -1], U, method=method).as_matrix(),
        atol=1e-12 * 40,
    )
    for a, b, i, j in ((0, 0, 0, 0), (0, -1, 0, -1), (-1, 0, -1, 0), (-1, -1, -1, -1)):
        assert oracle.same_transform(s[a, b], net[i, j]) < 1e-12 * 40


@pytest.mark.parametrize("method", METHODS)
def test_translation_only_net_is_the_tensor_bezier_of_positions(rng, method):
    points = rng.normal(size=(3, 4, 3)) * 50
    rotation = DualQuaternion.from_axis_angle([0.3, -1.0, 0.2], 2.0)
    net = DualQuaternion.from_translation(points) * rotation
    s = bezier_surface(net, U, V, method=method)
    expected = np.einsum("ai,bj,ijk->abk", bernstein(2, U), bernstein(3, V), points)
    np.testing.assert_allclose(s.translation, expected, atol=1e-12 * 50)
    np.testing.assert_allclose(
        s.as_rotation_matrix(),
        np.broadcast_to(rotation.as_rotation_matrix(), (7, 5, 3, 3)),
        atol=1e-14,
    )


@pytest.mark.parametrize("method", METHODS)
def test_translation_only_bspline_surface_is_scipys_tensor_bspline(rng, method):
    points = rng.normal(size=(6, 5, 3)) * 50
    net = DualQuaternion.from_translation(points)
    knots_u = np.r_[0, 0, 0, 0, 0.2, 0.7, 1, 1, 1, 1.0]
    knots_v = (np.arange(5 + 2 * 2 + 1) - 2) / 5  # closed in v, degree 2
    s = bspline_surface(
        net, U, V, degree=(3, 2), knots=(knots_u, None), closed=(False, True), method=method
    )
    basis_u = BSpline.design_matrix(U, knots_u, 3).toarray()
    wrapped = np.concatenate((points, points[:, :2]), axis=1)
    basis_v = np.stack(
        [BSpline(knots_v, np.eye(7)[c], 2, extrapolate="periodic")(V) for c in range(7)], axis=1
    )
    expected = np.einsum("ai,bj,ijk->abk", basis_u, basis_v, wrapped)
    np.testing.assert_allclose(s.translation, expected, atol=1e-12 * 50)


@pytest.mark.parametrize("method", METHODS)
def test_bspline_surface_with_bezier_knots_is_the_bezier_surface(rng, oracle, method):
    net = quarter_turn_net(rng)[:, :3]
    bezier = bezier_surface(net, U, V, method=method).as_matrix()
    knots = (np.r_[np.zeros(4), np.ones(4)], np.r_[np.zeros(3), np.ones(3)] * 5.0)
    explicit = bspline_surface(net, U, V, degree=(3, 2), knots=knots, method=method)
    default = bspline_surface(net, U, V, degree=(3, 2), method=method)
    np.testing.assert_allclose(explicit.as_matrix(), bezier, atol=1e-12 * 40)
    np.testing.assert_allclose(default.as_matrix(), bezier, atol=1e-12 * 40)


@pytest.mark.parametrize("method", METHODS)
def test_closed_directions_close_exactly(rng, oracle, method):
    net = oracle.random_frames(rng, (5, 6), max_angle=0.8, scale=30)
    tube = bspline_surface(net, U, [0.0, 1.0], closed=(False, True), method=method)
    assert oracle.same_transform(tube[:, 0], tube[:, 1]) < 1e-12 * 30
    ring = bspline_surface(net, [0.0, 1.0], V, closed=(True, False), method=method)
    assert oracle.same_transform(ring[0], ring[1]) < 1e-12 * 30
    torus = bspline_surface(net, [0.0, 1.0], [0.0, 1.0], closed=True, method=method)
    corners = np.asarray(torus).reshape(4, 8)
    for k in range(1, 4):
        assert oracle.same_transform(corners[0], corners[k]) < 1e-12 * 30


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", ["bezier", "bspline"])
def test_bi_invariance_and_negation(rng, oracle, method, kind):
    net = DualQuaternion(oracle.random_frames(rng, (4, 4), max_angle=1.0, scale=30))
    c = DualQuaternion(oracle.random_frames(rng, scale=30))
    d = DualQuaternion(oracle.random_frames(rng, scale=30))
    evaluate = bezier_surface if kind == "bezier" else bspline_surface
    base = evaluate(net, U, V, method=method)
    np.testing.assert_allclose(
        (c * base * d).as_matrix(),
        evaluate(c * net * d, U, V, method=method).as_matrix(),
        atol=1e-12 * 100,
    )
    signs = np.where(rng.uniform(size=(4, 4, 1)) < 0.5, -1.0, 1.0)
    flipped = evaluate(np.asarray(net) * signs, U, V, method=method)
    np.testing.assert_allclose(flipped.as_matrix(), base.as_matrix(), atol=1e-12 * 30)


def test_surface_of_one_row_direction_matches_curve_of_bspline(rng, oracle):
    net = oracle.random_frames(rng, (2, 5), max_angle=1.0, scale=30)
    s = bspline_surface(net, [0.0, 1.0], U, degree=(1, 3))
    np.testing.assert_allclose(
        s[0].as_matrix(), bspline_curve(net[0], U).as_matrix(), atol=1e-12 * 30
    )
    np.testing.assert_allclose(
        s[1].as_matrix(), bspline_curve(net[1], U).as_matrix(), atol=1e-12 * 30
    )


# ---- accepted forms and bad input -------------------------------------------------------------


def test_accepts_matrices_and_dual_quaternions(rng, oracle):
    net = oracle.random_frames(rng, (3, 3), max_angle=1.0)
    reference = bezier_surface(net, U, V).as_matrix()
    for form in (DualQuaternion(net), oracle.matrices(net)):
        np.testing.assert_allclose(
            bezier_surface(form, U, V).as_matrix(), reference, atol=1e-12 * 10
        )
        np.testing.assert_allclose(
            bspline_surface(form, U, V, degree=2).as_matrix(),
            bspline_surface(net, U, V, degree=2).as_matrix(),
            atol=1e-12 * 10,
        )


GOOD = np.tile(np.eye(8)[0], (3, 4, 1))
GOOD[..., 5] = np.arange(3)[:, None]
GOOD[..., 6] = np.arange(4)[None, :]


def with_value(index, value):
    net = GOOD.copy()
    net[index] = value
    return net


@pytest.mark.parametrize(
    "net, match",
    [
        (GOOD[0], r"shape \(m, n, 8\), got \(4, 8\)"),
        (GOOD[:, :1], "at least 2 columns"),
        (GOOD[:1], "at least 2 control net"),
        (GOOD[..., :6], r"shape \(\.\.\., 8\), got \(3, 4, 6\)"),
        (with_value((1, 2, 4), np.nan), r"finite control net.*index \(1, 2\)"),
        (with_value((2, 3, slice(0, 4)), 0.0), r"zero quaternion at index \(2, 3\)"),
    ],
)
@pytest.mark.parametrize("evaluator", [bezier_surface, bspline_surface])
def test_bad_nets(net, match, evaluator):
    kwargs = {} if evaluator is bezier_surface else {"degree": 1}
    with pytest.raises(InputError, match=match):
        evaluator(net, U, V, **kwargs)


@pytest.mark.parametrize("evaluator", [bezier_surface, bspline_surface])
def test_bad_parameters_and_method(evaluator):
    kwargs = {} if evaluator is bezier_surface else {"degree": 1}
    with pytest.raises(InputError, match=r"parameters u in \[0, 1\], got 1.5 at index 1"):
        evaluator(GOOD, [0.0, 1.5], V, **kwargs)
    with pytest.raises(InputError, match=r"parameters v in \[0, 1\], got -1.0 at index 0"):
        evaluator(GOOD, U, [-1.0], **kwargs)
    with pytest.raises(InputError, match="finite curve parameters v"):
        evaluator(GOOD, U, [np.nan], **kwargs)
    with pytest.raises(InputError, match="method one of"):
        evaluator(GOOD, U, V, method="nlerp", **kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"degree": (2, 4)}, "v degree <= 3 for 4 control frames, got 4"),
        ({"degree": (3, 1)}, "u degree <= 2 for 3 control frames, got 3"),
        ({"degree": (1, 2, 3)}, "degree as one value or a pair"),
        ({"degree": 1, "closed": (True, False, True)}, "closed as one value or a pair"),
        (
            {"degree": 1, "knots": ([0, 0, 1, 1], None)},
            "expected 5 knots for 3 control frames of degree 1, got 4",
        ),
    ],
)
def test_bad_bspline_surface_parameters(kwargs, match):
    with pytest.raises(InputError, match=match):
        bspline_surface(GOOD, U, V, **kwargs)


@pytest.mark.parametrize("method", METHODS)
def test_large_grids_equal_small_ones(rng, oracle, method):
    # More samples than the evaluators' chunk size: chunk boundaries must not show.
    net = oracle.random_frames(rng, (4, 3), max_angle=1.0, scale=30)
    u = np.linspace(0.0, 1.0, 130)
    v = np.linspace(0.0, 1.0, 70)
    for evaluate in (bezier_surface, bspline_surface):
        kwargs = {} if evaluate is bezier_surface else {"degree": 2}
        big = np.asarray(evaluate(net, u, v, method=method, **kwargs))
        rows = [0, 58, 59, 117, 129]
        small = np.stack(
            [np.asarray(evaluate(net, u[r : r + 1], v, method=method, **kwargs))[0] for r in rows]
        )
        np.testing.assert_allclose(big[rows], small, atol=1e-13 * 30)


@pytest.mark.parametrize("method", METHODS)
def test_closed_tube_net_turning_a_full_circle(method):
    # Rows are rings of 8 frames turning 360 degrees about z (neighbours 45 degrees apart), stacked
    # along z: a torus-like tube closed in v.  Nothing is ill-defined for any method, so no
    # SignWarning even though the whole net spans 360 degrees.
    angles = np.arange(8) * 2 * np.pi / 8
    ring = np.c_[10 * np.cos(angles), 10 * np.sin(angles), np.zeros(8)]
    positions = (
        ring[None, :, :] + np.array([0.0, 0.0, 5.0])[None, None, :] * np.arange(4)[:, None, None]
    )
    net = DualQuaternion.from_axis_angle([0.0, 0.0, 1.0], angles[None, :], translation=positions)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = bspline_surface(
            net, U, [0.0, 0.3, 1.0], degree=(3, 3), closed=(False, True), method=method
        )
    np.testing.assert_allclose(s[:, 0].as_matrix(), s[:, 2].as_matrix(), atol=1e-12 * 30)
