"""frames_along (RMF by double reflection, Frenet, up) and FrameNet.from_points."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import dqcad
import dqcad.dsl.moving_frames as moving_frames

R, C = 10.0, 3.0


def _helix(n):
    s = np.linspace(0.0, 4.0 * np.pi, n)
    p = np.stack([R * np.cos(s), R * np.sin(s), C * s], axis=1)
    d = np.stack([-R * np.sin(s), R * np.cos(s), np.full_like(s, C)], axis=1)
    return s, p, d


def _closed_form_rmf(s):
    """The rotation-minimising normal of the helix: r = cos(phi) N + sin(phi) B with
    phi' = -torsion * speed, i.e. phi = -C s / sqrt(R^2 + C^2) (from N' = -k T + tau B)."""
    speed = np.hypot(R, C)
    t = np.stack([-R * np.sin(s), R * np.cos(s), np.full_like(s, C)], axis=1) / speed
    n = np.stack([-np.cos(s), -np.sin(s), 0.0 * s], axis=1)
    b = np.cross(t, n)
    phi = -C * s / speed
    return np.cos(phi)[:, None] * n + np.sin(phi)[:, None] * b, t, n


def test_rmf_matches_the_closed_form_on_a_helix_to_fourth_order():
    errors = []
    for n in (50, 100, 200):
        s, p, d = _helix(n)
        m = dqcad.frames_along(p, up=(-1, 0, 0), tangents=d).as_matrix()
        r, t, _ = _closed_form_rmf(s)
        assert np.abs(m[:, :3, 2] - t).max() < 1e-12
        errors.append(np.abs(m[:, :3, 0] - r).max())
    assert errors[-1] < 1e-8
    # Fourth order: halving the spacing divides the error by about 16.
    assert errors[0] / errors[1] > 12 and errors[1] / errors[2] > 12


def test_rmf_angular_velocity_has_no_tangent_component():
    s, p, d = _helix(400)
    m = dqcad.frames_along(p, tangents=d).as_matrix()
    rot = m[:, :3, :3]
    h = s[1] - s[0]
    # Angular velocity of the frames by central differences: [w]x = dR/ds R^T.
    dr = (rot[2:] - rot[:-2]) / (2 * h)
    w_hat = dr @ np.swapaxes(rot[1:-1], 1, 2)
    w = np.stack([w_hat[:, 2, 1], w_hat[:, 0, 2], w_hat[:, 1, 0]], axis=1)
    tangent = rot[1:-1, :, 2]
    along = np.abs(np.sum(w * tangent, axis=1))
    # The Frenet frame of this helix turns at torsion * speed about the tangent: C / |x'|.
    frenet = C / np.hypot(R, C)
    # (central differences of the frames are second order: h = 0.03 leaves ~3e-4 of noise)
    assert along.max() < 1e-3 * frenet
    # while the Frenet frames do turn about the tangent at exactly that rate
    mf = dqcad.frames_along(p, mode="frenet").as_matrix()
    rot = mf[:, :3, :3]
    dr = (rot[2:] - rot[:-2]) / (2 * h)
    w_hat = dr @ np.swapaxes(rot[1:-1], 1, 2)
    w = np.stack([w_hat[:, 2, 1], w_hat[:, 0, 2], w_hat[:, 1, 0]], axis=1)
    np.testing.assert_allclose(np.sum(w * rot[1:-1, :, 2], axis=1)[5:-5], frenet, rtol=2e-3)


def test_rmf_from_points_estimates_tangents_to_second_order():
    s, p, _ = _helix(400)
    m = dqcad.frames_along(p, up=(-1, 0, 0)).as_matrix()
    r, t, _ = _closed_form_rmf(s)
    assert np.abs(m[:, :3, 0] - r).max() < 1e-3


def test_frames_along_a_curve_uses_its_exact_velocity():
    curve = dqcad.FrameCurve(
        [dqcad.frame((0, 0, 0)), dqcad.frame((30, 0, 10)), dqcad.frame((30, 30, 20))],
        method="lerp",
    )
    f = dqcad.frames_along(curve, samples=50)
    lin, _ = curve.velocity(np.linspace(0, 1, 50))
    t = lin / np.linalg.norm(lin, axis=1, keepdims=True)
    np.testing.assert_allclose(f.as_matrix()[:, :3, 2], t, atol=1e-12)
    body = dqcad.sweep(dqcad.circle(2), f)
    assert body.volume > 0


def test_frenet_normal_points_to_the_centre_and_up_mode_keeps_y_up():
    s, p, _ = _helix(200)
    m = dqcad.frames_along(p, mode="frenet").as_matrix()
    _, _, n = _closed_form_rmf(s)
    assert np.abs(m[5:-5, :3, 0] - n[5:-5]).max() < 1e-3
    u = dqcad.frames_along(p, mode="up").as_matrix()
    y = u[:, :3, 1]
    # Y is world +Z made perpendicular to the tangent: its z-component is the largest possible.
    t = u[:, :3, 2]
    expected = np.array([0, 0, 1.0]) - t[:, 2:3] * t
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    np.testing.assert_allclose(y, expected, atol=1e-12)


@pytest.mark.parametrize(
    ("call", "kind", "match"),
    [
        (lambda: dqcad.frames_along("abc"), dqcad.InputError, "points"),
        (lambda: dqcad.frames_along([[0, 0, 0]]), dqcad.InputError, "at least 2"),
        (
            lambda: dqcad.frames_along([[0, 0, 0], [0, 0, 0], [1, 0, 0]]),
            dqcad.GeometryError,
            "coincide",
        ),
        (lambda: dqcad.frames_along([[0, 0, 0], [1, 0, 0]], mode="x"), dqcad.InputError, "mode"),
        (
            lambda: dqcad.frames_along([[0, 0, 0], [0, 0, 1], [0, 0, 2]], mode="frenet"),
            dqcad.GeometryError,
            "does not curve",
        ),
        (
            lambda: dqcad.frames_along([[0, 0, 0], [0, 0, 1]], mode="up"),
            dqcad.GeometryError,
            "parallel",
        ),
        (
            lambda: dqcad.frames_along([[0, 0, 0], [0, 0, 1]], tangents=[[0, 0, 0], [0, 0, 1]]),
            dqcad.InputError,
            "non-zero",
        ),
        (lambda: dqcad.frames_along([[0, 0, 0], [np.nan, 0, 1]]), dqcad.InputError, "finite"),
    ],
)
def test_frames_along_rejects_bad_input(call, kind, match):
    with pytest.raises(kind, match=match):
        call()


def test_frame_net_from_points_puts_z_on_the_sphere_normal():
    theta, phi = np.meshgrid(
        np.linspace(0.3, 2.8, 9), np.linspace(0, 2 * np.pi, 16, endpoint=False), indexing="ij"
    )
    p = 20 * np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1)
    net = dqcad.FrameNet.from_points(p, closed=(False, True), kind="bspline")
    m = net.control.as_matrix()
    outward = p / 20.0
    np.testing.assert_allclose(m[..., :3, 3], p, atol=1e-9)
    cos = np.sum(m[..., :3, 2] * outward, axis=-1)
    assert (cos[1:-1] > 0.999).all() and (cos > 0.98).all()  # one-sided at the open rows
    flipped = dqcad.FrameNet.from_points(p, closed=(False, True), kind="bspline", flip=True)
    np.testing.assert_allclose(flipped.control.as_matrix()[..., :3, 2], -m[..., :3, 2], atol=1e-12)
    body = dqcad.thicken(net, 1.0)
    assert body.volume > 0


def test_frame_net_from_points_rejects_degenerate_grids():
    with pytest.raises(dqcad.InputError, match="grid"):
        dqcad.FrameNet.from_points(np.zeros((1, 3, 3)))
    flat = np.zeros((3, 3, 3))
    flat[..., 0] = np.arange(3)[:, None]
    with pytest.raises(dqcad.GeometryError, match="normal is undefined"):
        dqcad.FrameNet.from_points(flat)


def test_doctests():
    assert doctest.testmod(moving_frames).failed == 0
