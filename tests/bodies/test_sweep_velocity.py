"""A sweep evaluates its path's velocities only when it follows the tangent; path helpers."""

from __future__ import annotations

import numpy as np
import pytest

import dqcad
import dqcad.dsl.framecurve as framecurve


def curve():
    return dqcad.FrameCurve(
        [dqcad.frame((0, 0, 0)), dqcad.frame((0, 10, 30), rotate=(-20, 0, 0)),
         dqcad.frame((30, 10, 50), rotate=(-20, 40, 30))],
        method="sclerp",
    )  # fmt: skip


def test_sampling_without_velocities_gives_the_same_frames():
    with_v = curve().sample(samples=33)
    without = curve().sample(samples=33, velocity=False)
    assert without.linear is None and without.angular is None
    assert with_v.linear.shape == (33, 3) and with_v.angular.shape == (33, 3)
    np.testing.assert_array_equal(without.matrices, with_v.matrices)
    np.testing.assert_array_equal(without.t, with_v.t)


@pytest.fixture
def counted_velocities(monkeypatch):
    calls = []
    original = framecurve.curve_velocity

    def counting(*args, **kwargs):
        calls.append(len(args[1]))
        return original(*args, **kwargs)

    monkeypatch.setattr(framecurve, "curve_velocity", counting)
    return calls


@pytest.mark.parametrize("samples", [None, 64])
def test_a_sweep_along_its_frames_takes_no_velocity(counted_velocities, samples):
    body = dqcad.sweep(dqcad.circle(3), curve(), samples=samples, segments=32)
    assert body.volume > 0
    assert counted_velocities == []


def test_a_sweep_along_the_tangent_takes_the_velocities_and_follows_them(counted_velocities):
    body = dqcad.sweep(dqcad.circle(3), curve(), samples=64, segments=32, align="tangent")
    assert counted_velocities and counted_velocities[0] == 64
    # Each ring's frame Z is the path's unit tangent there (the closed form of a ScLERP curve's
    # velocity is not at hand: the central difference of the ring centres judges it).
    grid = body.grid
    centres = np.stack([loop.mean(axis=1) for loop in grid.loops]).mean(axis=0)
    step = np.gradient(centres, axis=0)
    step /= np.linalg.norm(step, axis=1, keepdims=True)
    rings = grid.loops[0]
    normal = np.cross(rings[:, 1] - rings[:, 0], rings[:, 2] - rings[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    assert np.abs(np.einsum("ki,ki->k", normal, step))[2:-2].min() > 0.999


def test_lengths_are_numpys_norms_along_the_last_axis():
    from dqcad.bodies.paths import lengths

    rng = np.random.default_rng(3)
    for shape in [(7, 3), (4, 5, 2), (3,), (0, 3)]:
        d = rng.normal(size=shape) * 1e3
        np.testing.assert_allclose(lengths(d), np.linalg.norm(d, axis=-1), rtol=1e-15)
