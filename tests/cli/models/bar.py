"""A rectangular bar swept along a straight FrameCurve: volume width * height * length."""

from typing import Annotated

import dqcad
from dqcad.models import Param


def build(
    width: Annotated[float, Param(gt=0)] = 3.0,
    height: Annotated[float, Param(gt=0)] = 2.0,
    length: Annotated[float, Param(gt=0)] = 10.0,
):
    path = dqcad.FrameCurve([dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, length))])
    return dqcad.sweep(dqcad.rect(width, height), path)
