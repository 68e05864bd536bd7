"""FrameCurve: input forms, closed forms of special curves, attributes, velocity, errors."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import dqcad
from dqcad import InputError

METHODS = ["sclerp", "dlb", "lerp"]


def wavy(n=4):
    return [
        dqcad.frame((20 * i, 10 * (-1) ** i, 3 * i), rotate=(10 * i, 25 * i, 40 * i))
        for i in range(n)
    ]


def ring_frames(n=6, radius=10.0):
    angles = np.linspace(0, 360, n, endpoint=False)
    return [
        dqcad.frame(
            (radius * math.cos(math.radians(a)), radius * math.sin(math.radians(a)), 0),
            rotate=(90, 0, a + 90),
        )
        for a in angles
    ]


def test_every_input_form_gives_the_same_curve():
    fs = wavy()
    batch = dqcad.frames(fs)
    t = np.linspace(0, 1, 11)
    ref = dqcad.FrameCurve(fs).evaluate(t)
    for form in (batch, np.asarray(batch), batch.as_matrix(), list(batch.as_matrix())):
        assert dqcad.FrameCurve(form).evaluate(t).allclose(ref, atol=1e-10)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind", ["bezier", "bspline"])
def test_endpoints_interpolate(method, kind):
    fs = wavy(5)
    c = dqcad.FrameCurve(fs, method=method, kind=kind)
    assert c.evaluate(0.0).allclose(fs[0], atol=1e-10)
    assert c.evaluate(1.0).allclose(fs[-1], atol=1e-10)
    assert c.evaluate([0.0, 1.0]).shape == (2,)
    q = np.asarray(c.evaluate(np.linspace(0, 1, 7)))
    np.testing.assert_allclose(np.linalg.norm(q[:, :4], axis=1), 1.0, atol=1e-12)  # unit frames


@pytest.mark.parametrize("method", METHODS)
def test_pure_translation_bezier_is_the_bernstein_curve_of_positions(method):
    p = np.array([[0, 0, 0], [10, 5, 0], [20, -5, 8], [30, 0, 2]], float)
    c = dqcad.FrameCurve([dqcad.translate(*x) for x in p], method=method)
    t = np.linspace(0, 1, 9)
    b = np.stack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t**2 * (1 - t), t**3], axis=1)
    np.testing.assert_allclose(c.evaluate(t).translation, b @ p, atol=1e-10)


def test_two_frame_sclerp_is_a_screw_with_constant_velocity():
    # Rotate 90 degrees about z while rising 10 mm: a helix about the z axis through the origin.
    a = dqcad.frame((5, 0, 0))
    b = dqcad.frame((0, 5, 10), rotate=(0, 0, 90))
    c = dqcad.FrameCurve([a, b])
    t = np.linspace(0, 1, 5)
    pos = c.evaluate(t).translation
    ang = np.radians(90) * t
    np.testing.assert_allclose(
        pos, np.stack([5 * np.cos(ang), 5 * np.sin(ang), 10 * t], axis=1), atol=1e-10
    )
    lin, omega = c.velocity(t)
    np.testing.assert_allclose(omega, np.tile([0, 0, math.pi / 2], (5, 1)), atol=1e-7)
    expected_lin = np.stack(
        [-5 * np.sin(ang) * math.pi / 2, 5 * np.cos(ang) * math.pi / 2, 10 + 0 * t], 1
    )
    np.testing.assert_allclose(lin, expected_lin, atol=1e-6)
    l0, w0 = c.velocity(0.5)
    assert l0.shape == (3,) and w0.shape == (3,)


def test_velocity_matches_finite_differences_of_evaluate():
    c = dqcad.FrameCurve(wavy(), kind="bspline", degree=2)
    t = np.array([0.2, 0.45, 0.8])  # away from the knot at 0.5, where differences blur
    h = 1e-6
    lin, omega = c.velocity(t)
    fd = (c.evaluate(t + h).translation - c.evaluate(t - h).translation) / (2 * h)
    np.testing.assert_allclose(lin, fd, rtol=1e-5, atol=1e-5)
    r0 = Rotation.from_matrix(c.evaluate(t - h).as_rotation_matrix())
    r1 = Rotation.from_matrix(c.evaluate(t + h).as_rotation_matrix())
    np.testing.assert_allclose(omega, (r1 * r0.inv()).as_rotvec() / (2 * h), rtol=1e-5, atol=1e-5)


@pytest.mark.filterwarnings("ignore::dqcad.curves.SignWarning")  # LERP round a full turn
@pytest.mark.parametrize("method", METHODS)
def test_closed_curve_closes_exactly(method):
    c = dqcad.FrameCurve(ring_frames(), method=method, kind="bspline", closed=True)
    assert c.evaluate(0.0).allclose(c.evaluate(1.0), atol=1e-12)
    s = c.sample()
    assert s.closed and s.t[0] == 0.0 and s.t[-1] < 1.0
    assert np.all(np.diff(s.t) > 0)
    gap = np.linalg.norm(s.positions[-1] - s.positions[0])
    assert 0 < gap < 2 * np.linalg.norm(s.positions[1] - s.positions[0]) + 1e-9  # no repeated frame
    u = c.sample(samples=12)
    np.testing.assert_allclose(u.t, np.arange(12) / 12)
    # Velocity is continuous across the seam.
    lin, _ = c.velocity([1e-9, 1 - 1e-9])
    np.testing.assert_allclose(lin[0], lin[1], rtol=1e-5, atol=1e-6)


def test_attributes_interpolate_with_the_frames_basis():
    fs = wavy(4)
    scale = np.array([1.0, 3.0, 0.5, 2.0])
    c = dqcad.FrameCurve(
        fs, attributes={"scale": scale, "thickness": [2, 2, 2, 2], "t": [0, 1 / 3, 2 / 3, 1]}
    )
    t = np.linspace(0, 1, 21)
    assert c.attribute("scale", 0.0) == pytest.approx(1.0)
    assert c.attribute("scale", 1.0) == pytest.approx(2.0)
    np.testing.assert_allclose(c.attribute("thickness", t), 2.0, rtol=1e-14)
    # Bernstein polynomials reproduce linear functions: values i / 3 give t itself.
    np.testing.assert_allclose(c.attribute("t", t), t, atol=1e-14)
    b = np.stack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t**2 * (1 - t), t**3], axis=1)
    np.testing.assert_allclose(c.attribute("scale", t), b @ scale, atol=1e-14)
    s = c.sample()
    np.testing.assert_allclose(s.attributes["scale"], c.attribute("scale", s.t), atol=1e-14)
    assert set(s.attributes) == {"scale", "thickness", "t"}


def test_bspline_attributes_endpoints_constants_and_locality():
    fs = wavy(6)
    values = np.array([1.0, 2, 3, 4, 5, 6])
    c = dqcad.FrameCurve(fs, kind="bspline", degree=3, attributes={"a": values, "one": np.ones(6)})
    t = np.linspace(0, 1, 31)
    assert c.attribute("a", 0.0) == pytest.approx(1.0)
    assert c.attribute("a", 1.0) == pytest.approx(6.0)
    np.testing.assert_allclose(c.attribute("one", t), 1.0, atol=1e-14)
    # Linear control values i on a clamped uniform cubic: monotone, inside [1, 6].
    a = c.attribute("a", t)
    assert np.all(np.diff(a) > 0) and a.min() >= 1 - 1e-12 and a.max() <= 6 + 1e-12
    # Changing the first value leaves the last span alone (local support).
    bumped = dqcad.FrameCurve(
        fs, kind="bspline", attributes={"a": values + np.r_[10, 0, 0, 0, 0, 0]}
    )
    late = np.linspace(0.7, 1, 5)
    np.testing.assert_allclose(bumped.attribute("a", late), c.attribute("a", late), atol=1e-13)


def test_closed_bspline_attributes_are_periodic():
    c = dqcad.FrameCurve(
        ring_frames(),
        kind="bspline",
        closed=True,
        attributes={"scale": [1, 2, 1, 2, 1, 2], "k": [4] * 6},
    )
    assert c.attribute("scale", 0.0) == pytest.approx(c.attribute("scale", 1.0))
    np.testing.assert_allclose(c.attribute("k", np.linspace(0, 1, 13)), 4.0, rtol=1e-14)
    s = c.sample(samples=12)
    # Symmetric control values: the blend repeats every third of the turn.
    np.testing.assert_allclose(s.attributes["scale"][:4], s.attributes["scale"][4:8], atol=1e-13)


def test_degree_and_kind_handling():
    fs = wavy(5)
    assert dqcad.FrameCurve(fs).degree == 4
    assert dqcad.FrameCurve(fs, kind="bspline").degree == 3
    assert dqcad.FrameCurve(fs[:2], kind="bspline").degree == 1
    lin = dqcad.FrameCurve(fs, kind="bspline", degree=1)
    # Degree 1 passes through every control frame.
    assert lin.evaluate(0.25).allclose(fs[1], atol=1e-10)
    assert "FrameCurve" in repr(lin) and len(lin) == 5


def test_lerp_warns_on_wide_nets():
    fs = [dqcad.frame(), dqcad.frame(rotate=(0, 0, 120)), dqcad.frame(rotate=(0, 0, 240))]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        dqcad.FrameCurve(fs, method="lerp").sample(samples=5)
    assert any("180" in str(w.message) for w in caught)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: dqcad.FrameCurve([dqcad.frame()]), "at least 2"),
        (lambda: dqcad.FrameCurve(wavy(2), kind="bspline", closed=True), "at least 3"),
        (lambda: dqcad.FrameCurve(wavy(4), closed=True), "bspline"),
        (lambda: dqcad.FrameCurve(wavy(4), kind="nurbs"), "kind"),
        (lambda: dqcad.FrameCurve(wavy(4), method="slerp"), "method"),
        (lambda: dqcad.FrameCurve(wavy(4), degree=2), "degree 3"),
        (lambda: dqcad.FrameCurve(wavy(4), kind="bspline", degree=4), "degree"),
        (lambda: dqcad.FrameCurve(wavy(4), kind="bspline", degree=0), "degree"),
        (lambda: dqcad.FrameCurve(wavy(4), knots=[0, 1]), "bspline"),
        (lambda: dqcad.FrameCurve(wavy(4), kind="bspline", knots=[0, 1]), "knots"),
        (lambda: dqcad.FrameCurve(wavy(4), closed="yes"), "closed"),
        (lambda: dqcad.FrameCurve([*wavy(3), np.full(8, np.nan)]), "(control frame|index) 3"),
        (
            lambda: dqcad.FrameCurve(np.vstack([np.asarray(dqcad.frames(wavy(3))), np.zeros(8)])),
            "(control frame|index) 3",
        ),
        (
            lambda: dqcad.FrameCurve(np.stack([np.eye(4), np.eye(4), 2 * np.eye(4)])),
            "(control frame|index) 2",
        ),
        (lambda: dqcad.FrameCurve(np.zeros((3, 7))), "shape"),
        (lambda: dqcad.FrameCurve(wavy(3), attributes={"scale": [1, 2]}), "scale.*shape \\(3,\\)"),
        (
            lambda: dqcad.FrameCurve(wavy(3), attributes={"scale": [1, np.nan, 2]}),
            "control frame 1",
        ),
        (lambda: dqcad.FrameCurve(wavy(3), attributes={"scale": ["a", "b", "c"]}), "numbers"),
        (lambda: dqcad.FrameCurve(wavy(3), attributes=[1, 2, 3]), "dict"),
        (lambda: dqcad.FrameCurve(wavy(3), attributes={"": [1, 2, 3]}), "names"),
        (lambda: dqcad.FrameCurve(wavy(3)).evaluate(1.5), r"\[0, 1\]"),
        (lambda: dqcad.FrameCurve(wavy(3)).evaluate([0.5, np.nan]), "index 1"),
        (lambda: dqcad.FrameCurve(wavy(3)).evaluate(np.zeros((2, 2))), "1-D"),
        (lambda: dqcad.FrameCurve(wavy(3)).velocity(-0.1), r"\[0, 1\]"),
        (lambda: dqcad.FrameCurve(wavy(3)).attribute("scale", 0.5), "attribute name"),
        (
            lambda: dqcad.FrameCurve(wavy(3), attributes={"s": [1, 2, 3]}).attribute("s", 2.0),
            r"\[0, 1\]",
        ),
    ],
)
def test_errors(make, match):
    with pytest.raises(InputError, match=match):
        make()
