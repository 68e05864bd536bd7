"""Paper figure 4: the unified dual-quaternion curve against a position Bézier + SLERP spline."""

from __future__ import annotations

from math import comb

import numpy as np

from dqcad import DualQuaternion, bezier_curve

#: Cubic control frames: positions (mm) and xyz extrinsic Euler angles (degrees).
POSITIONS = np.array([[0.0, 0.0, 0.0], [2.0, 2.5, 0.0], [5.0, 2.5, 0.0], [7.0, 0.0, 0.0]])
EULER = np.array([[0.0, 0.0, 0.0], [0.0, 70.0, 0.0], [0.0, 140.0, 0.0], [0.0, 210.0, 0.0]])


#: Two control frames 6 mm apart, the second turned 170 degrees about y.
TWO_POSITIONS = np.array([[0.0, 0.0, 0.0], [6.0, 0.0, 0.0]])
TWO_EULER = np.array([[0.0, 0.0, 0.0], [0.0, 170.0, 0.0]])


def control_frames() -> DualQuaternion:
    """The 4 control frames of the cubic shared by both constructions."""
    return DualQuaternion.from_translation(POSITIONS) * DualQuaternion.from_euler(
        "xyz", EULER, degrees=True
    )


def two_frames() -> DualQuaternion:
    """The 2 control frames of the screw example (a line for the position spline)."""
    return DualQuaternion.from_translation(TWO_POSITIONS) * DualQuaternion.from_euler(
        "xyz", TWO_EULER, degrees=True
    )


def _slerp(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Shortest-arc SLERP of unit quaternions ``(..., 4)`` at ``t`` broadcast to ``(..., 1)``."""
    dot = np.sum(a * b, axis=-1, keepdims=True)
    b = np.where(dot < 0, -b, b)
    angle = np.arccos(np.clip(np.abs(dot), -1.0, 1.0))
    small = angle < 1e-9
    s = np.where(small, 1.0, np.sin(angle))
    wa = np.where(small, 1 - t, np.sin((1 - t) * angle) / s)
    wb = np.where(small, t, np.sin(t * angle) / s)
    out = wa * a + wb * b
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def separate_curve(control: DualQuaternion, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two-spline construction: Bézier of positions and SLERP-De Casteljau of rotations.

    Returns positions ``(k, 3)`` and unit quaternions ``(k, 4)`` (w, x, y, z).
    """
    positions = control.translation
    n = len(positions) - 1
    basis = np.stack([comb(n, i) * t**i * (1 - t) ** (n - i) for i in range(n + 1)], axis=1)
    level = np.broadcast_to(control.rotation[:, None, :], (n + 1, len(t), 4))
    for _ in range(n):
        level = _slerp(level[:-1], level[1:], t[None, :, None])
    return basis @ positions, level[0]


def bezier_fit_error(path: np.ndarray, t: np.ndarray, degree: int) -> float:
    """Largest distance between ``path`` (k, 3) at ``t`` and its least-squares position Bézier."""
    basis = np.stack(
        [comb(degree, i) * t**i * (1 - t) ** (degree - i) for i in range(degree + 1)], axis=1
    )
    points, *_ = np.linalg.lstsq(basis, path, rcond=None)
    return float(np.linalg.norm(basis @ points - path, axis=1).max())


def _compare(ax, control, t, title):
    """One 3D panel: both constructions from the same control frames."""
    from _paperplot import METHOD_COLOURS, clean_axes, draw_hull, draw_triads, set_equal

    unified = bezier_curve(control, t, method="sclerp")
    positions, rotations = separate_curve(control, t)
    controls = control.translation
    if len(controls) > 2:
        draw_hull(ax, controls)
    ax.plot(*controls.T, color="#555555", linestyle="--", linewidth=0.9)
    ax.plot(
        *unified.translation.T,
        color=METHOD_COLOURS["sclerp"],
        linewidth=2.4,
        label="unified dual-quaternion curve (ScLERP)",
    )
    ax.plot(
        *positions.T,
        color="#b03a2e",
        linestyle=":",
        linewidth=2.4,
        label="position Bézier + orientation SLERP",
    )
    draw_triads(ax, control, 1.0, width=2.4)
    k = np.linspace(0, len(t) - 1, 9).astype(int)[1:-1]
    draw_triads(ax, unified[k], 0.5, width=1.0)
    draw_triads(ax, DualQuaternion.from_quaternion(rotations[k], positions[k]), 0.5, width=1.0)
    set_equal(ax, np.concatenate([controls, unified.translation, positions]), floor=0.45)
    clean_axes(ax)
    ax.view_init(elev=20, azim=-72)
    ax.set_title(title, fontsize=10)
    return unified, positions, rotations


def plot(path) -> None:
    """Both constructions for a cubic and a 2-frame screw, their gap, and the fit degree needed."""
    from _paperplot import METHOD_COLOURS, new_figure, save

    t = np.linspace(0.0, 1.0, 101)
    fig = new_figure(11, 8.4)
    grid = fig.add_gridspec(2, 2, height_ratios=(1.5, 1.0))
    ax = fig.add_subplot(grid[0, 0], projection="3d")
    unified, positions, rotations = _compare(ax, control_frames(), t, "cubic, 4 control frames")
    ax.legend(loc="upper left", fontsize=8, frameon=False, bbox_to_anchor=(0.0, 1.02))
    ax_two = fig.add_subplot(grid[0, 1], projection="3d")
    screw, line, _ = _compare(ax_two, two_frames(), t, "2 control frames, 170 degrees apart")

    ax2 = fig.add_subplot(grid[1, 0])
    gap = np.linalg.norm(unified.translation - positions, axis=1)
    dots = np.abs(np.sum(unified.rotation * rotations, axis=1))
    angle = np.degrees(2 * np.arccos(np.clip(dots, -1, 1)))
    ax2.plot(t, gap, color=METHOD_COLOURS["sclerp"], label="cubic: position gap (mm)")
    ax2.plot(
        t,
        np.linalg.norm(screw.translation - line, axis=1),
        color="#444444",
        label="2 frames: position gap (mm)",
    )
    ax2.plot(t, angle, color="#b03a2e", linestyle="--", label="orientation gap (deg), both")
    ax2.set_xlabel("curve parameter t")
    ax2.set_title("same orientations, different positions", fontsize=10)
    ax2.legend(fontsize=8, frameon=False, loc="upper left")
    ax2.grid(alpha=0.3)

    ax3 = fig.add_subplot(grid[1, 1])
    degrees = np.arange(1, 11)
    for curve, colour, label in (
        (unified, METHOD_COLOURS["sclerp"], "cubic (4 frames)"),
        (screw, "#444444", "screw (2 frames)"),
    ):
        errors = [bezier_fit_error(curve.translation, t, int(d)) for d in degrees]
        ax3.semilogy(degrees, errors, "o-", color=colour, label=label)
    ax3.axhline(0.01, color="#999999", linewidth=0.8, linestyle="--")
    ax3.text(10, 0.012, "0.01 mm", ha="right", va="bottom", fontsize=8, color="#666666")
    ax3.set_xlabel("degree of a position-only Bézier fitted to the unified path")
    ax3.set_ylabel("largest error (mm)")
    ax3.set_title("position control points needed to follow the unified path", fontsize=10)
    ax3.legend(fontsize=8, frameon=False)
    ax3.grid(alpha=0.3, which="both")
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.07, top=0.97, hspace=0.12, wspace=0.22)
    save(fig, path)


if __name__ == "__main__":
    from pathlib import Path

    plot(Path(__file__).with_suffix(".png"))
