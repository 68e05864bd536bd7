"""Paper figure 5: a 3x3 control net, flat, with moved positions, and with turned orientations."""

from __future__ import annotations

import numpy as np

from dqcad import DualQuaternion, bezier_surface

#: Spacing of the flat 3x3 grid of control positions, mm.
SPACING = 5.0
#: Wall thickness of the thickened solids, mm.
THICKNESS = 0.8
NAMES = ("flat", "positions moved", "orientations turned")


def flat_positions() -> np.ndarray:
    """The 3x3 grid of control positions in the plane z = 0: (3, 3, 3)."""
    i, j = np.meshgrid(np.arange(3.0), np.arange(3.0), indexing="ij")
    return np.stack([SPACING * i, SPACING * j, np.zeros_like(i)], axis=-1)


def nets() -> dict[str, DualQuaternion]:
    """The three (3, 3) control nets of the figure, keyed by name.

    * flat: positions in a plane, every frame the identity orientation;
    * positions moved: the centre raised 4 mm and two corners lowered 2 mm, orientations kept;
    * orientations turned: the flat positions, each frame tilted about its in-plane axes so that
      its Z axis leans away from the centre (rim frames by 35 degrees).
    """
    flat = flat_positions()
    moved = flat.copy()
    moved[1, 1, 2] += 4.0
    moved[0, 2, 2] -= 2.0
    moved[2, 0, 2] -= 2.0
    i, j = np.meshgrid(np.arange(3.0) - 1, np.arange(3.0) - 1, indexing="ij")
    tilt = np.stack([-35.0 * j, 35.0 * i, np.zeros_like(i)], axis=-1)  # xyz extrinsic, degrees
    turned = DualQuaternion.from_translation(flat) * DualQuaternion.from_euler(
        "xyz", tilt, degrees=True
    )
    return {
        "flat": DualQuaternion.from_translation(flat),
        "positions moved": DualQuaternion.from_translation(moved),
        "orientations turned": turned,
    }


def surface(net: DualQuaternion, samples: int = 21, method: str = "sclerp") -> DualQuaternion:
    """The Bézier surface of a net on a ``samples`` x ``samples`` grid: (samples, samples)."""
    u = np.linspace(0.0, 1.0, samples)
    return bezier_surface(net, u, u, method=method)


def solid(net: DualQuaternion, samples: int = 21):
    """The surface thickened by :data:`THICKNESS` into a plate: a dqcad Body."""
    from dqcad import thicken

    return thicken(surface(net, samples), THICKNESS)


def plot(path) -> None:
    """Shaded surfaces with their control frames (top) and the thickened solids (bottom)."""
    from _paperplot import (
        clean_axes,
        draw_triads,
        draw_triangles,
        grid_triangles,
        new_figure,
        save,
        set_equal,
    )

    fig = new_figure(11, 7.4)
    everything = []
    cases = nets()
    grids = {name: surface(net).translation for name, net in cases.items()}
    solids = {name: solid(net).triangles() for name, net in cases.items()}
    for name in NAMES:
        everything.extend([grids[name].reshape(-1, 3), cases[name].translation.reshape(-1, 3)])
    everything = np.concatenate(everything)
    for column, name in enumerate(NAMES):
        ax = fig.add_subplot(2, 3, column + 1, projection="3d")
        p = grids[name]
        draw_triangles(ax, grid_triangles(p), colour=(0.70, 0.78, 0.90))
        for k in range(0, len(p), 5):  # a sparse parameter grid shows the surface's shape
            ax.plot(*p[k].T, color="#5c6f8a", linewidth=0.5)
            ax.plot(*p[:, k].T, color="#5c6f8a", linewidth=0.5)
        control = cases[name].reshape(9)
        positions = control.translation.reshape(3, 3, 3)
        for k in range(3):
            ax.plot(*positions[k].T, color="#555555", linestyle="--", linewidth=0.8)
            ax.plot(*positions[:, k].T, color="#555555", linestyle="--", linewidth=0.8)
        draw_triads(ax, control, 1.8, width=2.0)
        set_equal(ax, everything, floor=0.4)
        clean_axes(ax)
        ax.view_init(elev=24, azim=-60)
        ax.set_title(name, fontsize=11)

        ax = fig.add_subplot(2, 3, column + 4, projection="3d")
        vertices, faces = solids[name]
        draw_triangles(ax, vertices[faces])
        set_equal(ax, everything, floor=0.4)
        clean_axes(ax)
        ax.view_init(elev=24, azim=-60)
        ax.set_title(f"thickened {THICKNESS} mm", fontsize=10)
    fig.suptitle(
        "A 3x3 net of frames: moving positions or only turning orientations both shape the surface",
        fontsize=11,
    )
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.92, wspace=0.0, hspace=0.02)
    save(fig, path)


if __name__ == "__main__":
    from pathlib import Path

    plot(Path(__file__).with_suffix(".png"))
