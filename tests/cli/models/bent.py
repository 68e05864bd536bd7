"""A square section swept along a quarter turn: control frames rotate about Y."""

from typing import Annotated, Literal

import dqcad
from dqcad.models import Param


def build(
    size: Annotated[float, Param("section side", gt=0, max=20)] = 2.0,
    reach: Annotated[float, Param("distance of the end frame", gt=0)] = 20.0,
    shape: Literal["square", "round"] = "square",
    twist: Annotated[float, Param("turn of the end frame about Z", unit="deg")] = 0.0,
):
    """Quarter bend.

    Parameters
    ----------
    shape : str
        section of the bar
    """
    control = [
        dqcad.frame((0, 0, 0)),
        dqcad.frame((0, 0, reach / 2), rotate=(0, 45, 0)),
        dqcad.frame((reach / 2, 0, reach), rotate=(0, 90, twist)),
    ]
    profile = dqcad.rect(size, size) if shape == "square" else dqcad.circle(size / 2)
    return dqcad.sweep(profile, dqcad.FrameCurve(control))
