"""A snap-in cable clip with a countersunk screw tab: profile Booleans, extrude, hole."""

from __future__ import annotations

from typing import Annotated

import dqcad
from dqcad.models import Param


def build(
    cable: Annotated[float, Param("cable diameter", gt=1, unit="mm")] = 8.0,
    wall: Annotated[float, Param("wall thickness", gt=0.5, unit="mm")] = 2.0,
    width: Annotated[float, Param("clip width along the cable", gt=2, unit="mm")] = 10.0,
    opening: Annotated[float, Param("snap opening", gt=0, unit="mm")] = 6.0,
    tab: Annotated[float, Param("tab length beyond the ring", gt=6, unit="mm")] = 12.0,
) -> dqcad.Body:
    """A ring round the cable, open at the top, on a tab with a hole for a 3 mm countersunk screw
    (ISO 10642 M3: head 6.72 mm)."""
    r = cable / 2 + wall
    ring = dqcad.circle(r) - dqcad.circle(cable / 2)
    ring = ring - dqcad.rect(opening, r).transformed([[1, 0], [0, 1]], (0, r))
    plate = dqcad.rect(r + tab, wall).transformed([[1, 0], [0, 1]], ((r + tab) / 2, -r + wall / 2))
    clip = dqcad.extrude(ring + plate, width, chamfer=0.5)
    screw = dqcad.hole(3.4, wall, countersink=6.72)
    at = dqcad.frame((r + tab / 2, -r + wall, width / 2), rotate=(-90, 0, 0))
    return clip - screw.moved(at)
