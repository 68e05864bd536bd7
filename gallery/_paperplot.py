"""Shared matplotlib helpers for the paper-figure scripts (axis triads, hulls, equal aspect)."""

from __future__ import annotations

from typing import Any

import numpy as np

from dqcad import DualQuaternion, bezier_curve

#: Colours of the x, y and z axes of a triad (red, green, blue, as in dqcad.render).
AXIS_COLOURS = ("#d81f1f", "#1a9e29", "#1f47e6")
#: One colour per interpolation method, used in every figure.
METHOD_COLOURS = {"lerp": "#e08a00", "dlb": "#7b3fb5", "sclerp": "#0a7d8c"}
METHOD_LABELS = {"lerp": "LERP", "dlb": "DLB", "sclerp": "ScLERP"}


def new_figure(width: float, height: float, dpi: int = 80) -> Any:
    """A figure on the Agg backend (no display needed), ``width`` x ``height`` inches."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.figure(figsize=(width, height), dpi=dpi)


def draw_triads(ax: Any, frames: DualQuaternion, length: float, width: float = 1.6) -> None:
    """Draw each frame of a (k,) batch as three axis segments (x red, y green, z blue)."""
    m = np.asarray(frames.as_matrix()).reshape(-1, 4, 4)
    origins = m[:, :3, 3]
    for axis, colour in enumerate(AXIS_COLOURS):
        ends = origins + length * m[:, :3, axis]
        for a, b in zip(origins, ends, strict=True):
            ax.plot(*np.stack([a, b]).T, color=colour, linewidth=width, solid_capstyle="round")


def draw_hull(ax: Any, points: np.ndarray, colour: str = "#8a8a8a", alpha: float = 0.12) -> None:
    """Shade the convex hull of 3 or more control positions (a triangle or a polytope)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    from scipy.spatial import ConvexHull

    points = np.asarray(points, dtype=float)
    centred = points - points.mean(axis=0)
    rank = np.linalg.matrix_rank(centred, tol=1e-9 * max(1.0, np.abs(points).max()))
    if rank == 3:
        faces = [points[s] for s in ConvexHull(points).simplices]
    else:
        # coplanar control points: the hull is one polygon; order it around its centroid
        _, _, vt = np.linalg.svd(centred)
        uv = centred @ vt[:2].T
        order = ConvexHull(uv).vertices if len(points) > 3 else np.arange(len(points))
        faces = [points[order]]
    ax.add_collection3d(
        Poly3DCollection(faces, facecolor=colour, alpha=alpha, edgecolor=colour, linewidth=0.6)
    )


def draw_triangles(ax: Any, triangles: np.ndarray, colour=(0.62, 0.70, 0.82)) -> None:
    """Draw (m, 3, 3) triangles with two-sided Lambert shading from a fixed key light."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    key = np.array([-0.4, -0.6, 0.7]) / np.linalg.norm([-0.4, -0.6, 0.7])
    shade = 0.4 + 0.6 * np.abs(normals @ key)
    colours = np.clip(shade[:, None] * np.asarray(colour), 0, 1)
    ax.add_collection3d(Poly3DCollection(triangles, facecolors=colours, edgecolor="none"))


def grid_triangles(points: np.ndarray) -> np.ndarray:
    """Two triangles per cell of a (ku, kv, 3) grid of points: (2 (ku-1)(kv-1), 3, 3)."""
    a, b = points[:-1, :-1], points[1:, :-1]
    c, d = points[1:, 1:], points[:-1, 1:]
    first = np.stack([a, b, c], axis=-2).reshape(-1, 3, 3)
    second = np.stack([a, c, d], axis=-2).reshape(-1, 3, 3)
    return np.concatenate([first, second])


def bernstein_bezier(points: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The ordinary Bézier curve of positions ``(n, 3)`` at ``t`` ``(k,)`` by Bernstein sums."""
    from math import comb

    n = len(points) - 1
    basis = np.stack([comb(n, i) * t**i * (1 - t) ** (n - i) for i in range(n + 1)], axis=1)
    return basis @ points


def curve_points(control: DualQuaternion, t: np.ndarray, method: str) -> np.ndarray:
    """Origins ``(k, 3)`` of the Bézier frame curve of ``control`` at ``t``."""
    return np.asarray(bezier_curve(control, t, method=method).as_matrix())[:, :3, 3]


def set_equal(ax: Any, points: np.ndarray, margin: float = 0.08, floor: float = 0.25) -> None:
    """Equal-scale 3D limits around ``points`` ``(k, 3)``, the box shaped like the data.

    Each axis spans at least ``floor`` times the largest extent, so flat data keeps some depth.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (lo + hi) / 2
    extent = hi - lo
    biggest = max(float(extent.max()), 1e-9)
    half = (1 + margin) * np.maximum(extent, floor * biggest) / 2
    ax.set_xlim(centre[0] - half[0], centre[0] + half[0])
    ax.set_ylim(centre[1] - half[1], centre[1] + half[1])
    ax.set_zlim(centre[2] - half[2], centre[2] + half[2])
    ax.set_box_aspect(tuple(half))


def clean_axes(ax: Any) -> None:
    """No axes, ticks or panes: the geometry is the message."""
    ax.set_axis_off()


def save(fig: Any, path: Any) -> None:
    """Save a figure as a palette PNG (256 colours keeps plots small) and close it."""
    import io

    import matplotlib.pyplot as plt
    from PIL import Image

    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=fig.dpi, format="png", bbox_inches="tight", pad_inches=0.1)
    plt.close(fig)
    buffer.seek(0)
    with Image.open(buffer) as image:
        image.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(
            path, format="PNG", optimize=True
        )
