"""Independent checks for the DSL tests: polygon distances, shoelace areas, dense chord errors."""

from __future__ import annotations

import numpy as np
import pytest


def shoelace(points: np.ndarray) -> float:
    """Signed area of a closed polygon (n, 2), positive counter-clockwise."""
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def distance_to_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Distance of each point (k, 2) from the boundary of a closed polygon (n, 2)."""
    a = polygon
    b = np.roll(polygon, -1, axis=0)
    ab = b - a
    d = points[:, None, :] - a[None]
    s = np.clip(np.einsum("kni,ni->kn", d, ab) / np.einsum("ni,ni->n", ab, ab), 0.0, 1.0)
    return np.linalg.norm(d - s[..., None] * ab[None], axis=-1).min(axis=1)


def dense_chord_error(t_samples: np.ndarray, t_dense: np.ndarray, points_at) -> float:
    """Largest distance of the exact path at ``t_dense`` from the chords between samples.

    ``points_at(t)`` returns (k, p, 3) points (p probe points per parameter); each dense
    parameter is compared with the chord of the sample interval that contains it.
    """
    samples = points_at(t_samples)
    dense = points_at(t_dense)
    i = np.clip(np.searchsorted(t_samples, t_dense, side="right") - 1, 0, len(t_samples) - 2)
    a, b = samples[i], samples[i + 1]
    ab = b - a
    d = dense - a
    den = np.einsum("kpi,kpi->kp", ab, ab)
    s = np.clip(np.einsum("kpi,kpi->kp", d, ab) / np.where(den > 0, den, 1.0), 0.0, 1.0)
    return float(np.linalg.norm(d - s[..., None] * ab, axis=-1).max())


def ring(extent: float, count: int = 16) -> np.ndarray:
    """Local probe points (count + 1, 3): the origin and a ring of radius ``extent`` in XY."""
    a = np.linspace(0.0, 2 * np.pi, count, endpoint=False)
    return np.vstack([np.zeros(3), extent * np.stack([np.cos(a), np.sin(a), 0 * a], axis=1)])


def world_points(matrices: np.ndarray, local: np.ndarray, scale=None) -> np.ndarray:
    """Points (k, p, 3) of local points (p, 3) carried by frames (k, 4, 4), optionally scaled."""
    loc = local[None] if scale is None else scale[:, None, None] * local[None]
    return np.einsum("kij,kpj->kpi", matrices[:, :3, :3], loc) + matrices[:, None, :3, 3]


def relative_angles(matrices: np.ndarray) -> np.ndarray:
    """Rotation angle (radians) between consecutive frames (k, 4, 4): shape (k - 1,)."""
    from scipy.spatial.transform import Rotation

    r = Rotation.from_matrix(matrices[:, :3, :3])
    return (r[:-1].inv() * r[1:]).magnitude()


@pytest.fixture
def helpers():
    """The helper functions above, as one namespace for the tests."""

    class H:
        pass

    h = H()
    for f in (shoelace, distance_to_polygon, dense_chord_error, ring, world_points):
        setattr(h, f.__name__, staticmethod(f))
    h.relative_angles = staticmethod(relative_angles)
    return h
