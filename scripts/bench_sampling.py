"""Samples per tolerance: counts against closed-form minima, and the vases' measured deviation.

Torus and helix sweeps (chordal tolerance governing, angular 90 deg): samples along the path and
around the section against the minimum a chordal error eps needs, ``pi / acos(1 - eps / r)``
segments per full turn on radius ``r`` (for the helix, on the outermost line's radius of
curvature, over its total turn).

For a thickened FrameNet, exact points of the net's surface (``FrameNet.evaluate``) at a 5 x 5
grid of parameters inside every sampled cell are compared with the two triangles the mesh
kernel makes of that cell (split along the same diagonal), by ``trimesh``'s closest point on a
triangle; the largest distance is the measured deviation. Cases: the gallery vase
(``gallery/vase.py``) and a twisted hexagonal vase from a 14 x 24 frame net.

Before near-minimal sampling (commit 0275c47) the two vases had 134,204 and 280,896 triangles
at the defaults, with measured deviations of 0.0117 and 0.0084 mm.

Usage: python scripts/bench_sampling.py
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import trimesh

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "gallery"))

import dqcad  # noqa: E402
from dqcad.dsl import sampling  # noqa: E402


def circle_minimum(eps: float, radius: float) -> float:
    """Segments a full circle of ``radius`` needs for the chordal error ``eps``."""
    return math.pi / math.acos(1.0 - eps / radius)


def torus(ring: float, tube: float) -> dqcad.Body:
    """A circle of radius ``tube`` swept around a closed circle of radius ``ring``."""
    control = [
        dqcad.rotate_z(a) * dqcad.frame((ring, 0, 0), rotate=(-90, 0, 0))
        for a in np.arange(0, 360, 45)
    ]
    return dqcad.sweep(dqcad.circle(tube), dqcad.FrameCurve(control, kind="bspline", closed=True))


def helix(radius: float, rise_per_turn: float, turns: int, tube: float) -> dqcad.Body:
    """A tube swept along a helix (co-axial screw frames blend into an exact screw motion)."""
    control = [
        dqcad.frame((0, 0, rise_per_turn * a / 360.0), rotate=(0, 0, a))
        * dqcad.frame((radius, 0, 0), rotate=(-90, 0, 0))
        for a in np.linspace(0.0, 360.0 * turns, 8 * turns + 1)
    ]
    return dqcad.sweep(dqcad.circle(tube), dqcad.FrameCurve(control, kind="bspline"))


def helix_minimum(eps: float, radius: float, rise: float, turns: int, tube: float) -> float:
    """Path intervals the helix tube needs: its outermost line's turn over its chord step."""
    a, c = radius + tube, rise / (2 * math.pi)
    rho = (a * a + c * c) / a
    turn = 2 * math.pi * turns * math.hypot(a, c) / rho
    return turn / (2 * math.acos(1 - eps / rho))


def hex_vase_net(rows: int = 14, columns: int = 24, twist: float = 120.0) -> dqcad.FrameNet:
    """A hexagonal vase 100 mm tall: each row a hexagon (corners 28-40 mm out) turned by twist."""
    grid = []
    for i in range(rows):
        h = i / (rows - 1)
        radius = 30.0 + 10.0 * np.sin(np.pi * h)
        row = []
        for j in range(columns):
            theta = 360.0 * j / columns
            sector = np.radians((theta % 60.0) - 30.0)
            rho = radius * np.cos(np.radians(30.0)) / np.cos(sector)  # on the hexagon
            base = dqcad.frame((rho, 0.0, 100.0 * h), rotate=(90.0, 0.0, 90.0))
            row.append(dqcad.rotate_z(theta + twist * h) * base)
        grid.append(row)
    return dqcad.FrameNet(grid, kind="bspline", closed=(False, True))


def measured_deviation(body: dqcad.Body, net: dqcad.FrameNet, inside: int = 5) -> float:
    """Largest distance (mm) of exact surface points inside the cells from the cells' triangles."""
    grid = body.grid
    u, v = np.asarray(grid.u, float), np.asarray(grid.v, float)
    points = np.asarray(grid.points)
    cu, cv = grid.closed
    if cu:
        points, u = np.concatenate([points, points[:1]]), np.append(u, 1.0)
    if cv:
        points, v = np.concatenate([points, points[:, :1]], axis=1), np.append(v, 1.0)
    choose = getattr(sampling, "first_diagonal", None)
    first = np.ones((len(u) - 1, len(v) - 1), bool) if choose is None else choose(points, u, v)
    f = (np.arange(inside) + 0.5) / inside
    uu = (u[:-1, None] + np.diff(u)[:, None] * f).ravel()
    vv = (v[:-1, None] + np.diff(v)[:, None] * f).ravel()
    exact = np.asarray(net.evaluate(np.minimum(uu, 1.0), np.minimum(vv, 1.0)).translation)
    exact = exact.reshape(len(u) - 1, inside, len(v) - 1, inside, 3).transpose(0, 2, 1, 3, 4)
    p00, p10 = points[:-1, :-1], points[1:, :-1]
    p01, p11 = points[:-1, 1:], points[1:, 1:]
    pick = first[..., None, None]
    a = np.where(pick, np.stack([p00, p10, p11], -2), np.stack([p00, p10, p01], -2))
    b = np.where(pick, np.stack([p00, p11, p01], -2), np.stack([p10, p11, p01], -2))
    q = exact.reshape(*first.shape, -1, 3)
    worst = 0.0
    for tri in (a, b):
        t = np.broadcast_to(tri[:, :, None], (*q.shape[:3], 3, 3)).reshape(-1, 3, 3)
        closest = trimesh.triangles.closest_point(t, q.reshape(-1, 3))
        d = np.linalg.norm(closest - q.reshape(-1, 3), axis=1).reshape(q.shape[:3])
        worst = d if isinstance(worst, float) else np.minimum(worst, d)
    return float(worst.max())


def cases() -> dict[str, tuple[dqcad.Body, dqcad.FrameNet]]:
    import vase

    gallery = vase.net(120.0, 40.0, 4, 0.15, 90.0)
    hexagon = hex_vase_net()
    return {
        "gallery vase": (dqcad.thicken(gallery, 1.6, side="in", bottom=True), gallery),
        "twisted hexagonal vase (14x24 net)": (dqcad.thicken(hexagon, 1.6, side="in"), hexagon),
    }


def main() -> None:
    for eps in (0.02, 0.005):
        with dqcad.tolerance(chordal=eps, angular=90.0):
            k, n = torus(20.0, 3.0).grid.loops[0].shape[:2]
            path, section = circle_minimum(eps, 23.0), circle_minimum(eps, 3.0)
            print(
                f"torus 20/3 mm at {eps} mm: path {k} = {k / path:.2f}x min {path:.1f}, "
                f"section {n} = {n / section:.2f}x min {section:.1f}"
            )
            h = helix(10.0, 8.0, 3, 2.0).grid.loops[0].shape
            least = helix_minimum(eps, 10.0, 8.0, 3, 2.0)
            print(
                f"helix r 10, pitch 8, 3 turns, tube 2 at {eps} mm: path {h[0] - 1} intervals "
                f"= {(h[0] - 1) / least:.2f}x min {least:.1f}, section {h[1]} = "
                f"{h[1] / circle_minimum(eps, 2.0):.2f}x min {circle_minimum(eps, 2.0):.1f}"
            )
    tol = dqcad.get_tolerance()
    print(f"defaults: chordal {tol.chordal} mm, angular {tol.angular} deg")
    for name, (body, net) in cases().items():
        ku, kv = body.grid.points.shape[:2]
        deviation = measured_deviation(body, net)
        print(
            f"{name}: {ku} x {kv} samples, {body.triangle_count} triangles, "
            f"measured deviation {deviation:.4f} mm"
        )


if __name__ == "__main__":
    main()
