"""An ISO hexagon bolt and the nut that fits it, from the parts library."""

from __future__ import annotations

from typing import Annotated, Literal

import dqcad
from dqcad.models import Param


def build(
    size: Annotated[str, Param("ISO metric thread, e.g. M8 or M8x1")] = "M8x1.25",
    length: Annotated[float, Param("bolt length under the head", gt=0, unit="mm")] = 20.0,
    clearance: Annotated[float, Param("radial printing clearance", min=0, unit="mm")] = 0.1,
    part: Annotated[Literal["bolt", "nut", "both"], Param("what to build")] = "bolt",
) -> dqcad.Body:
    """The bolt (head up, thread down to z = -length), the nut, or both side by side."""
    bolt = dqcad.parts.bolt(size, length=length, clearance=clearance)
    nut = dqcad.parts.nut(size, clearance=clearance)
    if part == "bolt":
        return bolt
    if part == "nut":
        return nut
    return bolt + nut.moved(dqcad.translate(2.2 * dqcad.parts.thread_spec(size).d + 8, 0, -length))
