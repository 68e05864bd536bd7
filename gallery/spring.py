"""A compression spring: one round wire swept by the screw motion between two frames."""

from __future__ import annotations

from typing import Annotated

import numpy as np

import dqcad
from dqcad.models import Param


def helix_frames(radius: float, pitch: float, turns: float, per_turn: int) -> dqcad.DualQuaternion:
    """Frames along the helix: ScLERP between a start frame and the same frame a quarter turn on.

    ScLERP is ``A (A^-1 B)^t``: extrapolating ``t`` past 1 keeps screwing about the same axis,
    so ``t = 4 turns`` is exactly ``turns`` turns with exactly ``pitch`` per turn.
    """
    tangent = (0.0, 2 * np.pi * radius, pitch)
    start = dqcad.look_at((radius, 0.0, 0.0), tangent, up=(1.0, 0.0, 0.0))
    quarter = dqcad.screw(90.0, pitch / 4) * start
    t = np.linspace(0.0, 4.0 * turns, int(round(per_turn * turns)) + 1)
    return dqcad.sclerp(start, quarter, t)


def build(
    radius: Annotated[float, Param("coil radius (axis to wire centre)", gt=0, unit="mm")] = 10.0,
    wire: Annotated[float, Param("wire diameter", gt=0, unit="mm")] = 2.0,
    pitch: Annotated[float, Param("rise per turn", gt=0, unit="mm")] = 6.0,
    turns: Annotated[float, Param("number of turns", gt=0, max=50)] = 5.0,
    per_turn: Annotated[int, Param("path samples per turn", min=8, max=720)] = 48,
) -> dqcad.Body:
    """A spring of ``turns`` turns, ``pitch`` apart, of round wire ``wire`` thick."""
    if wire >= pitch:
        raise dqcad.InputError(
            f"expected a wire diameter below the pitch so turns do not touch, got wire={wire} "
            f"and pitch={pitch}"
        )
    if wire >= 2 * radius:
        raise dqcad.InputError(
            f"expected a wire diameter below the coil diameter {2 * radius}, got {wire}"
        )
    return dqcad.sweep(dqcad.circle(wire / 2), helix_frames(radius, pitch, turns, per_turn))
