"""A straight round tube swept along two frames: a cylinder of known volume."""

from typing import Annotated

import dqcad
from dqcad.models import Param


def build(
    radius: Annotated[float, Param("tube radius", gt=0, max=50, unit="mm")] = 2.0,
    length: Annotated[float, Param("tube length", gt=0, unit="mm")] = 10.0,
    segments: Annotated[int, Param("sides of the section", min=3, max=512)] = 64,
    label: str = "tube",
):
    path = dqcad.FrameCurve([dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, length))])
    return dqcad.sweep(dqcad.circle(radius), path, segments=segments)
