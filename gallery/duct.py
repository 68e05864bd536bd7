"""A duct from a rectangular fan outlet to a round hose: a loft of profiles with holes, bent."""

from __future__ import annotations

from typing import Annotated

import dqcad
from dqcad.models import Param


def build(
    width: Annotated[float, Param("rectangle width", gt=10, unit="mm")] = 60.0,
    depth: Annotated[float, Param("rectangle depth", gt=10, unit="mm")] = 40.0,
    hose: Annotated[float, Param("hose outer diameter", gt=10, unit="mm")] = 40.0,
    wall: Annotated[float, Param("wall thickness", gt=0.5, unit="mm")] = 2.0,
    bend: Annotated[float, Param("bend angle", gt=0, max=90, unit="deg")] = 45.0,
) -> dqcad.Body:
    """From a rounded rectangle at z = 0 to a circle, bending ``bend`` degrees about Y."""
    rect = dqcad.rect(width, depth, radius=5)
    start = rect - rect.offset(-wall)
    end = dqcad.annulus(hose / 2, hose / 2 - wall)
    poses = [
        dqcad.frame((0, 0, 0)),
        dqcad.frame((0, 0, 40)),
        dqcad.rotate_about((0, 1, 0), bend, (80, 0, 40)) * dqcad.frame((0, 0, 40)),
        dqcad.rotate_about((0, 1, 0), bend, (80, 0, 40)) * dqcad.frame((0, 0, 70)),
    ]
    path = dqcad.FrameCurve.through(poses)
    return dqcad.loft([start, start, end, end], path)
