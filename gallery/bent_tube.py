"""A bent tube through several frames: an annulus swept along a B-spline, constant wall."""

from __future__ import annotations

from typing import Annotated

import dqcad
from dqcad.models import Param


def path(size: float) -> dqcad.FrameCurve:
    """A cubic B-spline FrameCurve: up from the floor, over a bend, across, and down again.

    Control frames are placed with ``look_at`` so each one's Z already follows the intended
    direction; the sweep keeps the section perpendicular to the actual tangent.
    """
    s = size
    control = [
        dqcad.look_at((0.0, 0.0, 0.0), (0, 0, 1)),
        dqcad.look_at((0.0, 0.0, 0.6 * s), (0, 0, 1)),
        dqcad.look_at((0.2 * s, 0.3 * s, 1.0 * s), (1, 1, 0)),
        dqcad.look_at((0.8 * s, 0.5 * s, 0.9 * s), (1, 0, -0.3)),
        dqcad.look_at((1.2 * s, 0.2 * s, 0.5 * s), (0, -1, -1)),
        dqcad.look_at((1.2 * s, 0.0, 0.0), (0, 0, -1)),
    ]
    return dqcad.FrameCurve(control, kind="bspline", degree=3)


def build(
    size: Annotated[float, Param("overall size", gt=10, unit="mm")] = 60.0,
    outer: Annotated[float, Param("outer diameter", gt=0, unit="mm")] = 10.0,
    wall: Annotated[float, Param("wall thickness", gt=0, unit="mm")] = 1.5,
) -> dqcad.Body:
    """A tube of outer diameter ``outer`` and wall ``wall`` along :func:`path`."""
    if 2 * wall >= outer:
        raise dqcad.InputError(
            f"expected a wall thinner than half the outer diameter ({outer / 2}), got {wall}"
        )
    if size < 1.5 * outer:
        raise dqcad.InputError(
            f"expected size >= 1.5 x the outer diameter ({1.5 * outer} mm) so the bends are "
            f"wider than the tube, got size={size}"
        )
    section = dqcad.annulus(outer / 2, outer / 2 - wall)
    return dqcad.sweep(section, path(size), align="tangent")
