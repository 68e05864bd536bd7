"""A spiral staircase: one step patterned along a screw (ScLERP of two frames) round a column."""

from __future__ import annotations

from typing import Annotated

import numpy as np

import dqcad
from dqcad.models import Param


def step_frames(steps: int, turn: float, rise: float) -> dqcad.DualQuaternion:
    """``steps`` frames, each turned ``turn`` degrees about z and ``rise`` mm above the last:
    ScLERP from the floor frame to the next step's frame, extrapolated to ``t = 0 .. steps-1``."""
    floor = dqcad.frame()
    return dqcad.sclerp(floor, dqcad.screw(turn, rise), np.arange(float(steps)))


def build(
    steps: Annotated[int, Param("number of steps", min=2, max=60)] = 12,
    turn: Annotated[float, Param("turn per step", gt=0, max=90, unit="deg")] = 30.0,
    rise: Annotated[float, Param("rise per step", gt=0, unit="mm")] = 6.0,
    tread: Annotated[float, Param("step length from the axis", gt=0, unit="mm")] = 30.0,
    width: Annotated[float, Param("step width", gt=0, unit="mm")] = 9.0,
    thickness: Annotated[float, Param("step thickness", gt=0, unit="mm")] = 3.0,
    column: Annotated[float, Param("column radius", gt=0, unit="mm")] = 6.0,
) -> dqcad.Body:
    """Steps from the column axis out to ``tread``, on a column as tall as the stair."""
    if thickness >= rise:
        raise dqcad.InputError(
            f"expected a step thickness below the rise so steps do not touch, got "
            f"thickness={thickness} and rise={rise}"
        )
    if width >= 2 * column or tread <= column:
        raise dqcad.InputError(
            f"expected steps narrower than the column ({2 * column} mm) and longer than its "
            f"radius, got width={width} and tread={tread}"
        )
    step = dqcad.box((tread, width, thickness)).moved(dqcad.translate(0.0, -width / 2, 0.0))
    height = steps * rise + thickness  # a post above the top step, no coplanar tops
    return dqcad.cylinder(column, height, segments=64) + dqcad.pattern(
        step, step_frames(steps, turn, rise)
    )
