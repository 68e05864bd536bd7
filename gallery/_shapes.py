"""Gallery helper: profiles with long straight edges split, for sweeps that twist them."""

from __future__ import annotations

import numpy as np

import dqcad


def dense_polygons(profile: dqcad.Profile, spacing: float) -> list[np.ndarray]:
    """The profile's loops as polygons whose points are at most ``spacing`` mm apart.

    A twisted flat face is a saddle: each quad of the sweep between two rings is split into two
    triangles along one diagonal, always the same way, which biases the volume by an amount
    proportional to the quad's width. Splitting long line edges keeps every quad narrow.
    """
    out = []
    for loop in profile.polygons():
        points = np.asarray(loop, dtype=float)
        ends = np.roll(points, -1, axis=0)
        pieces = []
        for a, b in zip(points, ends, strict=True):
            n = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing)))
            s = np.arange(n)[:, None] / n
            pieces.append(a + s * (b - a))
        out.append(np.concatenate(pieces))
    return out
