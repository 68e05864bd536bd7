"""Paper figure 3: rotated control frames pull the curve out of the convex hull of the positions."""

from __future__ import annotations

import numpy as np

from dqcad import DualQuaternion

#: The control positions of figure 2, reused so that only the orientations differ.
QUADRATIC_POSITIONS = np.array([[0.0, 0.0, 0.0], [2.0, 3.5, 0.0], [5.0, 0.5, 0.0]])
CUBIC_POSITIONS = np.array([[0.0, 0.0, 0.0], [1.0, 3.5, 1.5], [4.0, 3.0, -1.0], [5.0, 0.0, 0.5]])
#: Per-frame orientations (xyz extrinsic Euler angles, degrees).
QUADRATIC_EULER = np.array([[0.0, 0.0, 0.0], [-30.0, 80.0, 0.0], [0.0, 150.0, 0.0]])
CUBIC_EULER = np.array([[0.0, 0.0, 0.0], [80.0, 0.0, 0.0], [0.0, -90.0, 40.0], [0.0, 0.0, 150.0]])
METHODS = ("lerp", "dlb", "sclerp")


def control_frames(positions: np.ndarray, euler: np.ndarray) -> DualQuaternion:
    """Frames at ``positions`` (n, 3) with per-frame Euler angles ``euler`` (n, 3): (n,)."""
    return DualQuaternion.from_translation(positions) * DualQuaternion.from_euler(
        "xyz", euler, degrees=True
    )


def quadratic() -> DualQuaternion:
    """The 3 rotated control frames of the quadratic."""
    return control_frames(QUADRATIC_POSITIONS, QUADRATIC_EULER)


def cubic() -> DualQuaternion:
    """The 4 rotated control frames of the cubic."""
    return control_frames(CUBIC_POSITIONS, CUBIC_EULER)


def plot(path) -> None:
    """Quadratic (top) and cubic (bottom), LERP / DLB / ScLERP side by side, with the hull."""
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

    fig = new_figure(11, 7.6)
    t = np.linspace(0.0, 1.0, 81)
    rows = [("quadratic", QUADRATIC_POSITIONS, quadratic()), ("cubic", CUBIC_POSITIONS, cubic())]
    for row, (name, positions, control) in enumerate(rows):
        reference = bernstein_bezier(positions, t)
        paths = {m: curve_points(control, t, m) for m in METHODS}
        everything = np.concatenate([positions, reference, *paths.values()])
        for column, method in enumerate(METHODS):
            ax = fig.add_subplot(2, 3, 3 * row + column + 1, projection="3d")
            draw_hull(ax, positions)
            ax.plot(*positions.T, color="#555555", linestyle="--", linewidth=0.9)
            ax.plot(*reference.T, color="black", linewidth=4.0, alpha=0.15)
            ax.plot(*paths[method].T, color=METHOD_COLOURS[method], linestyle=":", linewidth=2.4)
            if name == "quadratic":
                # the hull is the triangle in z = 0: drop stems show how far the curve lifts off
                shadow = paths[method] * np.array([1.0, 1.0, 0.0])
                ax.plot(*shadow.T, color=METHOD_COLOURS[method], linewidth=0.8, alpha=0.6)
                for a, b in zip(paths[method][::8], shadow[::8], strict=True):
                    ax.plot(*np.stack([a, b]).T, color="#777777", linewidth=0.6)
            draw_triads(ax, control, 0.9, width=2.4)
            inner = bezier_curve(control, np.linspace(0.1, 0.9, 9), method=method)
            draw_triads(ax, inner, 0.45, width=1.0)
            set_equal(ax, everything)
            clean_axes(ax)
            ax.view_init(elev=18 if name == "quadratic" else 30, azim=-62)
            ax.set_title(f"{name}, {METHOD_LABELS[method]}", fontsize=11)
    fig.suptitle(
        "Rotated control frames: the curve (dotted) leaves the convex hull (grey) of the control "
        "positions;\nthe faint line is the Bézier curve of the same positions",
        fontsize=11,
    )
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.9, wspace=0.0, hspace=0.05)
    save(fig, path)


if __name__ == "__main__":
    from pathlib import Path

    plot(Path(__file__).with_suffix(".png"))
