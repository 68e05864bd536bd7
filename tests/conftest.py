"""Root fixtures: a seeded generator and independent (pytransform3d-based) reference helpers."""

from __future__ import annotations

import os
import types

import numpy as np
import pytest
from hypothesis import settings

# CI runs Hypothesis derandomized, so a run is reproducible; locally it explores new examples.
if os.environ.get("CI"):
    settings.register_profile("ci", derandomize=True, print_blob=True)
    settings.load_profile("ci")


def _random_frames(rng: np.random.Generator, shape=(), max_angle=np.pi, scale=10.0) -> np.ndarray:
    """Unit dual quaternions ``(*shape, 8)`` built by pytransform3d, not by dqcad."""
    import pytransform3d.rotations as pr
    import pytransform3d.transformations as pt

    shape = (shape,) if isinstance(shape, int) else tuple(shape)
    out = np.empty((*shape, 8))
    for index in np.ndindex(*shape):
        axis = rng.normal(size=3)
        angle = rng.uniform(0.0, max_angle)
        rotation = pr.matrix_from_axis_angle(np.r_[axis / np.linalg.norm(axis), angle])
        matrix = pt.transform_from(rotation, rng.normal(size=3) * scale)
        out[index] = pt.dual_quaternion_from_transform(matrix)
    return out


def _matrices(dq) -> np.ndarray:
    """Homogeneous matrices ``(..., 4, 4)`` of unit dual quaternions, by pytransform3d."""
    from pytransform3d.trajectories import transforms_from_dual_quaternions

    return transforms_from_dual_quaternions(np.asarray(dq, dtype=float))


def _normalize(dq) -> np.ndarray:
    """MATH.md's normalisation, written out here independently of dqcad."""
    dq = np.asarray(dq, dtype=float)
    r, d = dq[..., :4], dq[..., 4:]
    n = np.linalg.norm(r, axis=-1, keepdims=True)
    r, d = r / n, d / n
    d = d - np.sum(r * d, axis=-1, keepdims=True) * r
    return np.concatenate((r, d), axis=-1)


def _same_transform(a, b) -> float:
    """Largest component difference of two batches of dual quaternions, up to per-item sign."""
    a = _normalize(a)
    b = _normalize(b)
    plus = np.abs(a - b).max(axis=-1)
    minus = np.abs(a + b).max(axis=-1)
    return float(np.minimum(plus, minus).max())


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)


@pytest.fixture(scope="session")
def oracle() -> types.SimpleNamespace:
    """Reference helpers that do not go through dqcad's own arithmetic."""
    return types.SimpleNamespace(
        random_frames=_random_frames,
        matrices=_matrices,
        normalize=_normalize,
        same_transform=_same_transform,
    )


@pytest.fixture(autouse=True)
def _private_build_cache(tmp_path_factory, monkeypatch):
    """Every test (and every `dqcad` it runs) gets its own build cache, never ~/.cache/dqcad."""
    monkeypatch.setenv("DQCAD_CACHE_DIR", str(tmp_path_factory.mktemp("dqcad-cache")))
