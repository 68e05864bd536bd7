"""LERP B-splines evaluated as basis values times controls, against de Boor's triangle.

A LERP blend is linear in the control dual quaternions, so dqcad evaluates LERP B-spline curves
and nets as ``sum_i N_i(t) q_i`` with the non-zero basis values of each sample
(:func:`dqcad.curves.bspline_basis_local`). The oracle here is the generic de Boor triangle of
``dqcad._compiled.de_boor`` (the LERP step ``a + t (b - a)`` at every level, as ScLERP and DLB
run it) and, for the basis itself, scipy's ``BSpline.design_matrix``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import BSpline

import dqcad
from dqcad._compiled import de_boor as de_boor_triangle
from dqcad.curves import (
    _align_signs,
    _de_boor,
    _periodic_extension,
    bspline_basis,
    bspline_basis_local,
    bspline_knots,
    check_control,
)


def random_frames(rng, shape) -> np.ndarray:
    """Unit dual quaternions near the identity (LERP needs them within 180 degrees)."""
    real = np.concatenate([np.ones((*shape, 1)), 0.2 * rng.normal(size=(*shape, 3))], axis=-1)
    real /= np.linalg.norm(real, axis=-1, keepdims=True)
    t = np.concatenate([np.zeros((*shape, 1)), 5.0 * rng.normal(size=(*shape, 3))], axis=-1)
    w, x, y, z = np.moveaxis(t, -1, 0)
    a, b, c, d = np.moveaxis(real, -1, 0)
    # dual part 0.5 t * r (quaternion product with the pure translation t)
    dual = 0.5 * np.stack(
        [
            w * a - x * b - y * c - z * d,
            w * b + x * a + y * d - z * c,
            w * c - x * d + y * a + z * b,
            w * d + x * c - y * b + z * a,
        ],
        axis=-1,
    )
    return np.concatenate([real, dual], axis=-1)


def repeated_knots(rng, n: int, degree: int) -> np.ndarray:
    """A clamped knot vector of n controls with random interior knots, some repeated."""
    inner_count = n - degree - 1
    inner = np.sort(rng.uniform(0.05, 0.95, inner_count))
    if inner_count >= 2:
        # repeat knots up to the degree (a C^(degree - multiplicity) joint)
        for i in range(1, min(degree, inner_count)):
            inner[i] = inner[0]
    return np.concatenate([np.zeros(degree + 1), np.sort(inner), np.ones(degree + 1)])


@pytest.mark.parametrize("degree", [1, 2, 3])
@pytest.mark.parametrize("layout", ["uniform", "repeated", "closed"])
def test_the_basis_sum_is_de_boors_triangle(degree, layout):
    rng = np.random.default_rng(100 * degree + len(layout))
    n = 9
    if layout == "closed":
        knots = bspline_knots(n, degree, None, True)
        control = _periodic_extension(_align_signs(random_frames(rng, (n, 4)), 0), degree, "lerp")
    else:
        knots = bspline_knots(n, degree) if layout == "uniform" else repeated_knots(rng, n, degree)
        control = random_frames(rng, (n, 4))  # a batch of 4 curves (a net's rows)
    t = np.concatenate([[0.0, 1.0], rng.uniform(0.0, 1.0, 60)])
    if layout == "repeated":
        lo, hi = knots[degree], knots[n]
        t = np.concatenate([t, (np.unique(knots) - lo) / (hi - lo)])  # at every knot
    ours = _de_boor(control, knots, degree, t, "lerp")
    theirs = de_boor_triangle(control, knots, degree, t, "lerp")
    assert ours.shape == theirs.shape == (len(t), 4, 8)
    np.testing.assert_allclose(ours, theirs, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("degree", [1, 2, 3])
@pytest.mark.parametrize("closed", [False, True])
def test_public_lerp_curves_and_nets_are_the_triangle(degree, closed):
    rng = np.random.default_rng(7 + degree + 10 * closed)
    n, m = 8, 6
    t = rng.uniform(0.0, 1.0, 40)
    q = random_frames(rng, (n,))
    curve = dqcad.bspline_curve(q, t, degree=degree, closed=closed, method="lerp")
    aligned = check_control(q, "lerp")
    if closed:
        aligned = _periodic_extension(aligned, degree, "lerp")
    knots = bspline_knots(n, degree, None, closed)
    np.testing.assert_allclose(
        np.asarray(curve), de_boor_triangle(aligned, knots, degree, t, "lerp"), atol=1e-12
    )
    # A net, closed in v: each row reduced at v, then the columns at u, by the triangle.
    net = random_frames(rng, (m, n))
    u, v = rng.uniform(0.0, 1.0, 11), rng.uniform(0.0, 1.0, 13)
    surface = dqcad.bspline_surface(
        net, u, v, degree=(2, degree), closed=(False, closed), method="lerp"
    )
    qn = check_control(net, "lerp", warn=False)
    cols = np.swapaxes(qn, 0, 1)
    if closed:
        cols = _periodic_extension(cols, degree, "lerp")
    rows = de_boor_triangle(cols, knots, degree, v, "lerp")
    expected = de_boor_triangle(np.swapaxes(rows, 0, 1), bspline_knots(m, 2), 2, u, "lerp")
    np.testing.assert_allclose(np.asarray(surface), expected, atol=1e-12)
    framenet = dqcad.FrameNet(net, method="lerp", kind="bspline", degree=(2, degree),
                              closed=(False, closed))  # fmt: skip
    unit = np.asarray(dqcad.DualQuaternion(expected).normalized())
    np.testing.assert_allclose(np.asarray(framenet.evaluate(u, v)), unit, atol=1e-12)


@pytest.mark.parametrize("degree", [0, 1, 2, 3, 5])
def test_the_basis_is_scipys_design_matrix_with_repeated_and_periodic_knots(degree):
    rng = np.random.default_rng(degree)
    n = 10
    layouts = [bspline_knots(n, degree, None, True)] if degree else []
    if degree:
        layouts.append(repeated_knots(rng, n, degree))
    layouts.append(
        np.concatenate([np.zeros(degree + 1), [0.3] * (degree + 1), np.ones(degree + 1)])
    )
    for knots in layouts:
        count = len(knots) - degree - 1
        lo, hi = knots[degree], knots[count]
        x = np.concatenate([[lo, hi], rng.uniform(lo, hi, 50), np.unique(knots[degree:count])])
        ours = bspline_basis(knots, degree, x)
        theirs = BSpline.design_matrix(x, knots, degree).toarray()
        np.testing.assert_allclose(ours, theirs, rtol=0.0, atol=1e-13)
        np.testing.assert_allclose(ours.sum(axis=1), 1.0, atol=1e-13)
        first, values = bspline_basis_local(knots, degree, x)
        assert values.shape == (len(x), degree + 1) and first.min() >= 0
        assert (first + degree).max() < count
