"""A twisted grip: a rounded bar whose twist is designed in its control frames, not guessed."""

from __future__ import annotations

from typing import Annotated

import numpy as np

import dqcad
from dqcad.models import Param


def path(length: float, twist: float, frames: int = 4) -> dqcad.FrameCurve:
    """A Bézier FrameCurve of ``frames`` frames up the z axis, each turned ``twist / (frames-1)``
    further about it: the section turns uniformly by ``twist`` degrees over ``length``."""
    z = np.linspace(0.0, length, frames)
    roll = np.linspace(0.0, twist, frames)
    return dqcad.FrameCurve(
        [dqcad.frame((0.0, 0.0, zi), rotate=(0.0, 0.0, ri)) for zi, ri in zip(z, roll, strict=True)]
    )


def build(
    length: Annotated[float, Param("grip length", gt=0, unit="mm")] = 90.0,
    width: Annotated[float, Param("section width", gt=0, unit="mm")] = 22.0,
    depth: Annotated[float, Param("section depth", gt=0, unit="mm")] = 9.0,
    corner: Annotated[float, Param("corner radius", min=0, unit="mm")] = 3.0,
    twist: Annotated[float, Param("total twist", min=-360, max=360, unit="deg")] = 180.0,
) -> dqcad.Body:
    """A rounded-rectangle bar ``width`` x ``depth`` twisted by ``twist`` degrees."""
    frames = max(3, int(np.ceil(abs(twist) / 60.0)) + 1)  # <= 60 degrees between frames
    # The sweep cuts the twisted flat sides itself, as finely as the chordal tolerance needs.
    return dqcad.sweep(dqcad.rect(width, depth, corner), path(length, twist, frames))
