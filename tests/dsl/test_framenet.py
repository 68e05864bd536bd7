"""FrameNet: grid input forms, closed forms of flat nets, closed directions, sampling, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad import InputError
from dqcad.dsl.sampling import first_diagonal


def bump_grid(m=3, n=4):
    return [
        [
            dqcad.frame(
                (10 * i, 10 * j, 4 * ((i - 1) ** 2 + (j - 1.5) ** 2)), rotate=(8 * j, -8 * i, 0)
            )
            for j in range(n)
        ]
        for i in range(m)
    ]


def tube_grid(count=6, rows=3, radius=5.0):
    return [
        [
            dqcad.frame((0, 0, 10 * j), rotate=(0, 0, 360 * i / count))
            * dqcad.translate(radius, 0, 0)
            for j in range(rows)
        ]
        for i in range(count)
    ]


def bernstein(n, t):
    return np.stack([math.comb(n - 1, i) * t**i * (1 - t) ** (n - 1 - i) for i in range(n)], axis=1)


def test_input_forms_agree():
    g = bump_grid()
    ref = dqcad.FrameNet(g).evaluate([0, 0.3, 1], [0, 0.6, 1])
    arr = np.stack([np.asarray(dqcad.frames(row)) for row in g])
    mats = np.stack([dqcad.frames(row).as_matrix() for row in g])
    for form in (arr, mats, dqcad.DualQuaternion(arr)):
        assert dqcad.FrameNet(form).evaluate([0, 0.3, 1], [0, 0.6, 1]).allclose(ref, atol=1e-10)
    assert ref.shape == (3, 3)


@pytest.mark.parametrize("method", ["sclerp", "dlb", "lerp"])
def test_identical_orientations_give_the_bernstein_surface_of_positions(method):
    p = np.array([[[10 * i, 10 * j, 3 * (i * j % 2)] for j in range(3)] for i in range(4)], float)
    net = dqcad.FrameNet(
        [[dqcad.translate(*p[i, j]) for j in range(3)] for i in range(4)], method=method
    )
    u, v = np.linspace(0, 1, 5), np.linspace(0, 1, 4)
    expected = np.einsum("ui,ijk,vj->uvk", bernstein(4, u), p, bernstein(3, v))
    np.testing.assert_allclose(net.evaluate(u, v).translation, expected, atol=1e-10)


def test_corners_interpolate_and_frames_are_unit():
    g = bump_grid()
    net = dqcad.FrameNet(g)
    f = net.evaluate([0, 1], [0, 1])
    for (a, b), (i, j) in zip(
        [(0, 0), (0, 1), (1, 0), (1, 1)], [(0, 0), (0, 3), (2, 0), (2, 3)], strict=True
    ):
        assert f[a, b].allclose(g[i][j], atol=1e-10)
    q = np.asarray(net.evaluate(np.linspace(0, 1, 4), np.linspace(0, 1, 4)))
    np.testing.assert_allclose(np.linalg.norm(q[..., :4], axis=-1), 1.0, atol=1e-12)


def test_closed_direction_is_a_tube():
    net = dqcad.FrameNet(tube_grid(), kind="bspline", closed=(True, False), degree=(3, 2))
    v = np.linspace(0, 1, 5)
    assert net.evaluate([0.0], v).allclose(net.evaluate([1.0], v), atol=1e-12)
    s = net.sample()
    assert s.closed == (True, False)
    assert s.u[0] == 0.0 and s.u[-1] < 1.0 and s.v[-1] == 1.0
    # Every frame stays on the 5 mm cylinder: the blends of frames turned about z are turns
    # about z, which keep the radius exactly (to rounding).
    r = np.linalg.norm(s.positions[..., :2], axis=-1)
    np.testing.assert_allclose(r, 5.0, rtol=1e-12)
    assert s.frames.shape == (len(s.u), len(s.v))
    np.testing.assert_allclose(s.matrices, s.frames.as_matrix())


def test_flat_translation_net_gets_few_samples_and_a_bump_many(helpers):
    flat = dqcad.FrameNet(
        [[dqcad.translate(10 * i, 10 * j, 0) for j in range(3)] for i in range(3)]
    )
    s = flat.sample()
    assert s.frames.shape == (2, 2)
    bump = dqcad.FrameNet(bump_grid(), kind="bspline")
    b = bump.sample()
    assert len(b.u) > 4 and len(b.v) > 4


def test_adaptive_net_meets_tolerance_along_grid_lines(helpers):
    net = dqcad.FrameNet(bump_grid())
    tol = dqcad.Tolerance(chordal=0.02, angular=5.0)
    s = net.sample(tolerance=tol)
    dense = np.linspace(0, 1, 801)
    # All grid lines at once: (dense u) x (sampled v) and (sampled u) x (dense v).
    along_u = net.evaluate(dense, s.v).translation  # (801, kv, 3)
    along_v = net.evaluate(s.u, dense).translation  # (ku, 801, 3)
    for samples, exact, grid in (
        (s.u, along_u, s.positions),
        (s.v, along_v.swapaxes(0, 1), s.positions.swapaxes(0, 1)),
    ):
        i = np.clip(np.searchsorted(samples, dense, side="right") - 1, 0, len(samples) - 2)
        a, b = grid[i], grid[i + 1]  # (801, lines, 3)
        ab, d = b - a, exact - a
        t = np.clip(np.einsum("kli,kli->kl", d, ab) / np.einsum("kli,kli->kl", ab, ab), 0, 1)
        err = np.linalg.norm(d - t[..., None] * ab, axis=-1).max()
        assert err <= tol.chordal
    turn_u = np.degrees(helpers.relative_angles(s.matrices[:, 0])).max()
    turn_v = np.degrees(helpers.relative_angles(s.matrices[0, :])).max()
    assert max(turn_u, turn_v) <= tol.angular * (1 + 1e-9)


def test_uniform_samples_and_attributes():
    thick = np.array([[1.0, 2, 3, 4], [1, 2, 3, 4], [1, 2, 3, 4]])
    net = dqcad.FrameNet(bump_grid(), attributes={"thickness": thick, "c": np.full((3, 4), 2.5)})
    s = net.sample(samples=(5, 7))
    np.testing.assert_allclose(s.u, np.linspace(0, 1, 5))
    np.testing.assert_allclose(s.v, np.linspace(0, 1, 7))
    np.testing.assert_allclose(s.attributes["c"], 2.5, rtol=1e-14)
    # Values i + 1 along v, constant along u: Bernstein reproduces the linear 1 + 3 v.
    np.testing.assert_allclose(s.attributes["thickness"], np.tile(1 + 3 * s.v, (5, 1)), atol=1e-13)
    np.testing.assert_allclose(net.attribute("thickness", [0.5], [0.0, 1.0]), [[1.0, 4.0]])
    assert net.sample(samples=4).frames.shape == (4, 4)


def test_properties_and_repr():
    net = dqcad.FrameNet(bump_grid(), kind="bspline", degree=(2, 3))
    assert net.shape == (3, 4) and net.degree == (2, 3) and net.closed == (False, False)
    assert net.kind == "bspline" and net.method == "sclerp" and "FrameNet" in repr(net)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: dqcad.FrameNet([[dqcad.frame(), dqcad.frame()]]), "at least 2 x 2"),
        (lambda: dqcad.FrameNet([[dqcad.frame()] * 3, [dqcad.frame()] * 2]), "equal length"),
        (lambda: dqcad.FrameNet(bump_grid(), closed=(True, False)), "bspline"),
        (lambda: dqcad.FrameNet(bump_grid(), closed=(1, 0), kind="bspline"), "booleans"),
        (lambda: dqcad.FrameNet(bump_grid(), closed=(True, False, True), kind="bspline"), "pair"),
        (lambda: dqcad.FrameNet(bump_grid(), degree=(1, 1)), "degrees"),
        (lambda: dqcad.FrameNet(bump_grid(), kind="bspline", degree=(3, 3)), "u degree"),
        (lambda: dqcad.FrameNet(bump_grid(), kind="surface"), "kind"),
        (lambda: dqcad.FrameNet(5), "grid"),
        (lambda: dqcad.FrameNet(np.asarray(dqcad.frames([dqcad.frame()] * 3))), "shape \\(m, n\\)"),
        (
            lambda: dqcad.FrameNet([[dqcad.frame()] * 2, [dqcad.frame(), np.full(8, np.nan)]]),
            "row 1",
        ),
        (
            lambda: dqcad.FrameNet(bump_grid(), attributes={"t": np.ones((4, 3))}),
            "shape \\(3, 4\\)",
        ),
        (
            lambda: dqcad.FrameNet(bump_grid(), attributes={"t": np.full((3, 4), np.inf)}),
            "control frame \\(0, 0\\)",
        ),
        (lambda: dqcad.FrameNet(bump_grid()).evaluate([1.5], [0]), "u parameters"),
        (lambda: dqcad.FrameNet(bump_grid()).evaluate([0], [np.nan]), "v parameters"),
        (lambda: dqcad.FrameNet(bump_grid()).attribute("t", 0, 0), "attribute name"),
        (lambda: dqcad.FrameNet(bump_grid()).sample(samples=(1, 4)), "u samples"),
        (lambda: dqcad.FrameNet(bump_grid()).sample(samples=(3, 4, 5)), "pair"),
        (lambda: dqcad.FrameNet(bump_grid()).sample(extent=-2), "extent"),
    ],
)
def test_errors(make, match):
    with pytest.raises(InputError, match=match):
        make()


@pytest.mark.parametrize("seed", range(3))
def test_adaptive_net_meets_tolerance_inside_cells(seed):
    rng = np.random.default_rng(77 + seed)
    g = [
        [
            dqcad.frame(
                (10 * i + rng.normal() * 3, 10 * j + rng.normal() * 3, rng.normal() * 5),
                rotate=rng.uniform(-40, 40, 3),
            )
            for j in range(4)
        ]
        for i in range(3)
    ]
    net = dqcad.FrameNet(g, kind=["bezier", "bspline"][seed % 2])
    tol = dqcad.Tolerance(chordal=0.05, angular=10.0)
    s = net.sample(tolerance=tol)
    p = s.positions
    p00, p10, p01, p11 = p[:-1, :-1], p[1:, :-1], p[:-1, 1:], p[1:, 1:]
    # The diagonal the mesh kernel splits each cell along (picked from the grid alone).
    first = first_diagonal(p, s.u, s.v)[..., None]
    for fu, fv in [(0.5, 0.5), (0.25, 0.75), (0.75, 0.25), (0.3, 0.3), (0.8, 0.6)]:
        exact = net.evaluate(s.u[:-1] + fu * np.diff(s.u), s.v[:-1] + fv * np.diff(s.v)).translation
        # Distance from the plane of the triangle holding (fu, fv).
        one = [p00, p10, p11] if fu >= fv else [p00, p11, p01]
        two = [p00, p10, p01] if fu + fv <= 1 else [p10, p11, p01]
        a, b, c = (np.where(first, x, y) for x, y in zip(one, two, strict=True))
        normal = np.cross(b - a, c - a)
        normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
        err = np.abs(np.einsum("...i,...i->...", exact - a, normal)).max()
        assert err <= tol.chordal
