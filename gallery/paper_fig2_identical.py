"""Paper figure 2: control frames with identical orientations give the ordinary Bézier curve."""

from __future__ import annotations

import numpy as np

from dqcad import DualQuaternion

#: Control positions of the quadratic (3 frames) and the cubic (4 frames), in mm.
QUADRATIC_POSITIONS = np.array([[0.0, 0.0, 0.0], [2.0, 3.5, 0.0], [5.0, 0.5, 0.0]])
CUBIC_POSITIONS = np.array([[0.0, 0.0, 0.0], [1.0, 3.5, 1.5], [4.0, 3.0, -1.0], [5.0, 0.0, 0.5]])
#: The one orientation every control frame shares (xyz extrinsic Euler angles, degrees).
SHARED_ORIENTATION = (20.0, -15.0, 35.0)


def control_frames(positions: np.ndarray, euler: tuple[float, float, float] = SHARED_ORIENTATION):
    """Frames at ``positions`` (n, 3), all with the same orientation: a DualQuaternion (n,)."""
    rotation = DualQuaternion.from_euler("xyz", euler, degrees=True)
    return DualQuaternion.from_translation(positions) * rotation


def plot(path) -> None:
    """Draw the quadratic and the cubic, every method, over the convex hull of the positions."""
    from _paperplot import (
        METHOD_COLOURS,
        METHOD_LABELS,
        bernstein_bezier,
        clean_axes,
        curve_points,
        draw_hull,
        draw_triads,
        new_figure,
        save,
        set_equal,
    )

    from dqcad import bezier_curve

    fig = new_figure(10, 5.2)
    t = np.linspace(0.0, 1.0, 61)
    for column, (title, positions) in enumerate(
        [("quadratic, 3 frames", QUADRATIC_POSITIONS), ("cubic, 4 frames", CUBIC_POSITIONS)]
    ):
        ax = fig.add_subplot(1, 2, column + 1, projection="3d")
        control = control_frames(positions)
        draw_hull(ax, positions)
        ax.plot(*positions.T, color="#555555", linestyle="--", linewidth=0.9)
        reference = bernstein_bezier(positions, t)
        ax.plot(*reference.T, color="black", linewidth=5.0, alpha=0.15, label="Bézier of positions")
        for method, dash in (("lerp", (0, (1, 3))), ("dlb", (1, (1, 3))), ("sclerp", (2, (1, 3)))):
            ax.plot(
                *curve_points(control, t, method).T,
                color=METHOD_COLOURS[method],
                linestyle=dash,
                linewidth=2.2,
                label=METHOD_LABELS[method],
            )
        draw_triads(ax, control, 0.9, width=2.4)
        draw_triads(ax, bezier_curve(control, np.linspace(0.1, 0.9, 7)), 0.45, width=1.0)
        set_equal(ax, np.concatenate([positions, reference]))
        clean_axes(ax)
        ax.view_init(elev=32, azim=-58)
        ax.set_title(title, fontsize=11)
        if column == 0:
            ax.legend(loc="upper left", fontsize=8, frameon=False)
    fig.suptitle(
        "Identical orientations: LERP, DLB and ScLERP all give the Bézier curve of the positions,\n"
        "inside the convex hull (grey) of the control positions",
        fontsize=11,
    )
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=0.86, wspace=0.02)
    save(fig, path)


if __name__ == "__main__":
    from pathlib import Path

    plot(Path(__file__).with_suffix(".png"))
