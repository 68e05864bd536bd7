"""Render the user guide's figures into docs/_static (run: python scripts/render_docs_figures.py).

The figures are computed with dqcad itself: the profile's points are placed by the frame's own
``transform_points``, and the interpolated curves come from ``dqcad.FrameCurve``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import dqcad  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "docs" / "_static"
AXES = (("x", "tab:red"), ("y", "tab:green"), ("z", "tab:blue"))


def l_profile() -> np.ndarray:
    """An L-shaped section (mm): its long leg along +x, its short leg along +y."""
    return np.array([[0, 0], [16, 0], [16, 4], [4, 4], [4, 10], [0, 10]], float)


def draw_frame(ax, f: dqcad.DualQuaternion, length: float, label: str) -> None:
    """The frame's X, Y and Z axes as arrows from its origin."""
    o = f.translation
    for k, (name, colour) in enumerate(AXES):
        tip = f.transform_points(np.eye(3)[k] * length)
        ax.plot(*np.stack([o, tip]).T, color=colour, lw=2.2)
        ax.text(*tip, name, color=colour, fontsize=11, fontweight="bold")
    ax.text(*(o - 2.5), label, fontsize=10)


def frames_figure() -> Path:
    """Left: the profile in its own plane. Right: the same points placed in two frames."""
    fig = plt.figure(figsize=(12, 6), dpi=110)
    flat = fig.add_subplot(1, 2, 1)
    pts = l_profile()
    flat.fill(pts[:, 0], pts[:, 1], color="0.8", ec="k")
    flat.annotate("", (20, 0), (0, 0), arrowprops={"color": "tab:red", "lw": 2})
    flat.annotate("", (0, 14), (0, 0), arrowprops={"color": "tab:green", "lw": 2})
    flat.text(20.5, -0.5, "x", color="tab:red", fontsize=12, fontweight="bold")
    flat.text(-0.5, 14.5, "y", color="tab:green", fontsize=12, fontweight="bold")
    flat.plot(16, 0, "o", color="k")
    flat.text(16.5, -1.8, "(16, 0)", fontsize=9)
    flat.set_title("the profile: 2-D points (x, y) in mm")
    flat.set_aspect("equal")
    flat.set_xlim(-4, 24)
    flat.set_ylim(-4, 17)
    flat.grid(alpha=0.3)

    ax = fig.add_subplot(1, 2, 2, projection="3d")
    start = dqcad.frame((0, 0, 0))
    end = dqcad.look_at((40, 0, 30), (1, 0, 0), up=(0, 0, 1))
    path = dqcad.FrameCurve([start, dqcad.frame((0, 0, 30), rotate=(0, 45, 0)), end])
    centre = path.evaluate(np.linspace(0, 1, 40)).translation
    ax.plot(*centre.T, color="0.4", ls="--", lw=1)
    for f, label in ((start, "start"), (end, "end")):
        placed = f.transform_points(np.column_stack([pts, np.zeros(len(pts))]))
        loop = np.vstack([placed, placed[:1]])
        ax.plot(*loop.T, color="k")
        ax.scatter(*f.transform_points([16.0, 0.0, 0.0]), color="k")
        draw_frame(ax, f, 18, label)
    ax.set_title(
        "the same points in two frames of a path:\n"
        "profile x -> frame X, y -> frame Y; the path runs along Z"
    )
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlim(-10, 50)
    ax.set_ylim(-30, 30)
    ax.set_zlim(-10, 50)
    ax.view_init(elev=22, azim=-60)
    fig.text(0.5, 0.015, "start = frame();  end = look_at((40, 0, 30), (1, 0, 0), up=(0, 0, 1))")
    fig.tight_layout()
    out = OUT / "frames_profile.png"
    fig.savefig(out)
    plt.close(fig)
    return out


def interpolation_figure() -> Path:
    """Two frames 160 degrees apart: where LERP, DLB and ScLERP put t = 0, 0.05, ..., 1."""
    a = dqcad.frame((0, 0, 0))
    b = dqcad.frame((40, 20, 0), rotate=(0, 0, 160))
    t = np.linspace(0, 1, 21)
    styles = (("lerp", "tab:orange", 10), ("dlb", "tab:purple", 6), ("sclerp", "tab:blue", 3))
    fig, (path_ax, speed_ax) = plt.subplots(1, 2, figsize=(11, 4.5), dpi=110)
    for method, colour, size in styles:
        xyz = getattr(dqcad, method)(a, b, t).translation
        path_ax.plot(xyz[:, 0], xyz[:, 1], "o-", color=colour, ms=size, lw=1, label=method)
        step = np.linalg.norm(np.diff(xyz, axis=0), axis=1)
        width = 6 if method == "lerp" else 1.5  # LERP's speed is DLB's: draw it wider, below
        speed_ax.plot(
            (t[1:] + t[:-1]) / 2, step / np.diff(t), "o-", color=colour, lw=width, label=method
        )
    path_ax.set_title("the same path, points at t = 0, 0.05, ..., 1")
    path_ax.set_aspect("equal")
    path_ax.legend()
    path_ax.grid(alpha=0.3)
    speed_ax.set_title("speed along the path (mm per unit t)")
    speed_ax.set_xlabel("t")
    speed_ax.legend()
    speed_ax.grid(alpha=0.3)
    fig.suptitle(
        "dqcad.lerp / dlb / sclerp between frame() and frame((40, 20, 0), rotate=(0, 0, 160))"
    )
    fig.tight_layout()
    out = OUT / "interpolations.png"
    fig.savefig(out)
    plt.close(fig)
    return out


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    for path in (frames_figure(), interpolation_figure()):
        print(path)
