"""A Möbius band: a loop of frames whose section comes back turned half a turn onto itself."""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np

import dqcad
from dqcad.models import Param

#: The turn (degrees) that maps each section onto itself: a rect's half turn, a triangle's third.
SYMMETRY = {"rect": 180.0, "triangle": 120.0}


def section(kind: str, width: float, thickness: float) -> dqcad.Profile:
    """The band's section: a ``width`` x ``thickness`` rect, or an equilateral triangle of side
    ``width`` (``thickness`` unused); both centred on the frame origin."""
    if kind == "triangle":
        return dqcad.regular_polygon(3, width / math.sqrt(3.0))
    return dqcad.rect(width, thickness)


def frames(radius: float, turn: float, count: int) -> dqcad.DualQuaternion:
    """``count + 1`` frames once round a circle in the XY plane, the section rolling ``turn``.

    Frame ``i`` sits at angle ``360 i / count`` with X pointing outwards and Z along the circle,
    rolled ``turn * i / count`` degrees about its own Z: the last frame is the first turned by
    ``turn`` about its Z axis, which the closed sweep joins with the matching shift of points.
    """
    s = np.arange(count + 1) / count
    return dqcad.frames(
        [
            dqcad.rotate_z(360.0 * si)
            * dqcad.frame((radius, 0.0, 0.0), rotate=(-90.0, 0.0, 0.0))
            * dqcad.rotate_z(turn * si)
            for si in s
        ]
    )


def frame_count(radius: float, reach: float, turn: float) -> int:
    """Frames round the loop so that straight joins stay within the tolerance in force.

    A point ``r`` from an axis turning by ``a`` between frames leaves its circle by about
    ``r a^2 / 8`` at mid-chord; the loop turns about the circle's axis (points up to
    ``radius + reach`` from it) and the section about the frame's Z (points up to ``reach``).
    """
    tol = dqcad.get_tolerance()
    spread = (radius + reach) * (2.0 * math.pi) ** 2 + reach * math.radians(turn) ** 2
    by_chord = math.sqrt(spread / (8.0 * 0.85 * tol.chordal))
    by_angle = 360.0 / tol.angular
    return max(8, math.ceil(max(by_chord, by_angle)))


def build(
    radius: Annotated[float, Param("radius of the band's centre line", gt=5, unit="mm")] = 30.0,
    width: Annotated[float, Param("band width (triangle: side)", gt=0, unit="mm")] = 10.0,
    thickness: Annotated[float, Param("band thickness (rect only)", gt=0, unit="mm")] = 2.0,
    twists: Annotated[
        int, Param("turns of the section round the loop, in units of its symmetry", min=1, max=9)
    ] = 1,
    shape: Annotated[str, Param("section", choices=("rect", "triangle"))] = "rect",
) -> dqcad.Body:
    """A band round a circle whose section turns ``twists`` times its symmetry (180 degrees for
    a rect: one twist is a Möbius band; 120 degrees for a triangle) on the way."""
    profile = section(shape, width, thickness)
    reach = profile.extent
    if reach >= radius:
        raise dqcad.InputError(
            f"expected a section reaching less than the radius {radius} mm from the centre "
            f"line, got one reaching {reach:.4g} mm (width={width}, thickness={thickness})"
        )
    turn = SYMMETRY[shape] * twists
    return dqcad.sweep(profile, frames(radius, turn, frame_count(radius, reach, turn)), closed=True)
