"""An Archimedean spiral edge: the section of a screw-swept straight flank (threads)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dqcad.dsl.edges import (
    TAU,
    Edge,
    _arc_step,
    check_finite_point,
    dense_points,
    mapped_frame,
)
from dqcad.dsl.planar import _cross
from dqcad.errors import InputError
from dqcad.limits import count


@dataclass(frozen=True)
class SpiralEdge(Edge):
    """``center + axes @ (r cos a, r sin a)`` with r and a both linear in s.

    r runs from ``r0`` to ``r1`` (mm, >= 0) while a runs from ``start_angle`` by ``sweep``
    (radians, ``0 < |sweep| <= 2 pi``). A thread's flank, cut perpendicular to the axis, is
    such a spiral: its radius changes linearly with the angle.

    Parameters
    ----------
    center : (2,) mm
    axes : (2, 2) matrix (identity for a true spiral); mapped like :class:`ArcEdge`'s axes.
    r0, r1, start_angle, sweep : float

    Examples
    --------
    >>> from dqcad.dsl.spiral import SpiralEdge
    >>> e = SpiralEdge((0, 0), ((1, 0), (0, 1)), 3.0, 4.0, 0.0, 1.0)
    >>> e.end.round(6).tolist()
    [2.161209, 3.365884]
    """

    center: tuple[float, float]
    axes: tuple[tuple[float, float], tuple[float, float]]
    r0: float
    r1: float
    start_angle: float
    sweep: float

    kind = "smooth"

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", check_finite_point(self.center, "spiral centre"))
        a = np.asarray(self.axes, dtype=float)
        if a.shape != (2, 2) or not np.isfinite(a).all() or not abs(np.linalg.det(a)) > 1e-300:
            raise InputError(f"expected finite invertible (2, 2) spiral axes, got {self.axes!r}")
        vals = [float(self.r0), float(self.r1), float(self.start_angle), float(self.sweep)]
        if not all(math.isfinite(v) for v in vals) or min(vals[:2]) < 0:
            raise InputError(f"expected finite radii >= 0 and angles for a spiral, got {vals}")
        if vals[3] == 0.0 or abs(vals[3]) > TAU * (1 + 1e-12):
            raise InputError(f"expected a spiral sweep in (0, 2 pi] in magnitude, got {vals[3]}")
        object.__setattr__(self, "axes", tuple(map(tuple, a.tolist())))
        for name, v in zip(("r0", "r1", "start_angle", "sweep"), vals, strict=True):
            object.__setattr__(self, name, v)

    def _local(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r = self.r0 + s * (self.r1 - self.r0)
        a = self.start_angle + s * self.sweep
        return r, a

    def _points(self, s: np.ndarray) -> np.ndarray:
        r, a = self._local(s)
        u = np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)
        return np.array(self.center) + u @ np.array(self.axes).T

    def _derivative(self, s: np.ndarray) -> np.ndarray:
        r, a = self._local(s)
        dr, da = self.r1 - self.r0, self.sweep
        du = np.stack(
            [dr * np.cos(a) - r * da * np.sin(a), dr * np.sin(a) + r * da * np.cos(a)], axis=-1
        )
        return du @ np.array(self.axes).T

    @property
    def length(self) -> float:
        """Length in mm (Simpson's rule on 2048 intervals)."""
        s = np.linspace(0.0, 1.0, 2049)
        speed = np.linalg.norm(self._derivative(s), axis=-1)
        return float(speed[0] + speed[-1] + 4 * speed[1:-1:2].sum() + 2 * speed[2:-1:2].sum()) / (
            3 * 2048
        )

    def reversed(self) -> SpiralEdge:
        """The same spiral traversed the other way.

        Returns
        -------
        SpiralEdge
        """
        return SpiralEdge(
            self.center, self.axes, self.r1, self.r0, self.start_angle + self.sweep, -self.sweep
        )

    def transformed(self, matrix: np.ndarray, offset: np.ndarray) -> SpiralEdge:
        """The spiral mapped by ``p -> matrix @ p + offset``.

        Parameters
        ----------
        matrix : ndarray, shape (2, 2)
        offset : ndarray, shape (2,), mm

        Returns
        -------
        SpiralEdge
        """
        center, axes = mapped_frame(self, matrix, offset)
        return SpiralEdge(center, axes, self.r0, self.r1, self.start_angle, self.sweep)

    def signed_area_term(self) -> float:
        """Exact share of the loop's signed area: (1/2) integral of x dy - y dx.

        Returns
        -------
        float, mm^2
        """
        a = np.array(self.axes)
        c = np.array(self.center)
        u0 = self._points(np.asarray(0.0)) - c
        u1 = self._points(np.asarray(1.0)) - c
        r0, r1 = self.r0, self.r1
        # (1/2) integral of r^2 da in the local frame, times det(axes), plus the centre's term.
        local = self.sweep * (r0 * r0 + r0 * r1 + r1 * r1) / 6.0
        return 0.5 * float(_cross(c, u1 - u0)) + float(np.linalg.det(a)) * local

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounding box from 4097 points (the spiral has no closed-form extremes).

        Returns
        -------
        min, max : ndarray, shape (2,), mm
        """
        pts = dense_points(self)
        return pts.min(axis=0), pts.max(axis=0)

    def extent(self) -> float:
        """Largest distance of the spiral from the origin (4097 points).

        Returns
        -------
        float, mm
        """
        return float(np.linalg.norm(dense_points(self), axis=1).max())

    def sample_parameters(
        self, chordal: float, angular_rad: float, segments: int | None
    ) -> np.ndarray:
        """Parameters in [0, 1): uniform in angle, by the arc step at the larger radius.

        The tangent of an Archimedean spiral turns ``1 + r'^2 / (r^2 + r'^2)`` times as fast
        as its angle (``r' = dr/da``); the step is shortened by that factor at the smaller
        radius, where it is largest.

        Parameters
        ----------
        chordal : float, mm
            Largest distance between the spiral and its chords.
        angular_rad : float, radians
            Largest tangent turn per segment.
        segments : int or None
            Segments per full turn (overrides the tolerances).

        Returns
        -------
        ndarray, shape (n,)
            Increasing, starting at 0.
        """
        turns = abs(self.sweep) / TAU
        if segments is not None:
            n = max(1, math.ceil(segments * turns - 1e-9))
        else:
            scale = math.sqrt(abs(float(np.linalg.det(np.array(self.axes)))))
            r = max(self.r0, self.r1) * scale
            rate = (self.r1 - self.r0) / self.sweep
            small = min(self.r0, self.r1)
            turning = 1.0 + rate * rate / max(small * small + rate * rate, 1e-300)
            step = _arc_step(max(r, 1e-12), chordal, angular_rad) / turning
            n = max(
                2,
                count(
                    "segments",
                    abs(self.sweep) / step,
                    f"a spiral of {turns:.4g} turns at chordal tolerance {chordal:g} mm",
                    "give segments= or a coarser tolerance (dqcad.tolerance(chordal=...))",
                ),
            )
        return np.arange(n) / n
