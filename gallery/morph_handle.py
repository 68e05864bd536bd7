"""A drawer handle whose section morphs from round feet to a flat grip, on a curve through poses,
with tapped M4 holes in its feet."""

from __future__ import annotations

from typing import Annotated

import dqcad
from dqcad.models import Param


def build(
    span: Annotated[float, Param("distance between the screw holes", gt=20, unit="mm")] = 96.0,
    height: Annotated[float, Param("height of the grip", gt=10, unit="mm")] = 30.0,
    grip: Annotated[float, Param("grip width", gt=6, unit="mm")] = 20.0,
) -> dqcad.Body:
    """Feet of diameter 12 standing on z = 0; in the middle the section is the flat
    ``grip`` x 8 mm rounded rectangle, centred at ``height``."""
    up, across, down = (0, 0, 0), (0, 90, 0), (0, 180, 0)
    poses = [
        dqcad.frame((0, 0, 0), rotate=up),
        dqcad.frame((0, 0, 10), rotate=up),
        dqcad.frame((span * 0.3, 0, height), rotate=across),
        dqcad.frame((span * 0.5, 0, height), rotate=across),
        dqcad.frame((span * 0.7, 0, height), rotate=across),
        dqcad.frame((span, 0, 10), rotate=down),
        dqcad.frame((span, 0, 0), rotate=down),
    ]
    path = dqcad.FrameCurve.through(poses)  # passes exactly through the feet and the grip
    foot, flat = dqcad.circle(6), dqcad.rect(8, grip, radius=3.5)
    handle = dqcad.loft([foot, foot, flat, flat, flat, foot, foot], path)
    tap = dqcad.parts.thread("M4", length=9, clearance=0.1, internal=True)
    holes = tap.moved(dqcad.translate(0, 0, -1)) + tap.moved(dqcad.translate(span, 0, -1))
    return handle - holes
