"""A loft from a rounded square through a circle to a hexagon, carried by three frames."""

from __future__ import annotations

from typing import Annotated

import dqcad
from dqcad.models import Param


def frames(height: float, lean: float, twist: float) -> dqcad.FrameCurve:
    """A Bézier FrameCurve of 3 frames: the floor, a middle frame leaning ``lean`` degrees about
    x and turned ``twist / 2``, and a top frame leaning ``2 lean`` and turned ``twist``."""
    return dqcad.FrameCurve(
        [
            dqcad.frame((0.0, 0.0, 0.0)),
            dqcad.frame((0.0, 0.0, 0.5 * height), rotate=(lean, 0.0, 0.5 * twist)),
            dqcad.frame((0.0, -0.25 * height, 0.95 * height), rotate=(2 * lean, 0.0, twist)),
        ]
    )


def sections(size: float) -> list[dqcad.Profile]:
    """Rounded square, circle and hexagon of about the same width ``size``."""
    return [
        dqcad.rect(size, size, 0.15 * size),
        dqcad.circle(0.42 * size),
        dqcad.regular_polygon(6, 0.5 * size),
    ]


def build(
    size: Annotated[float, Param("section width", gt=2, unit="mm")] = 30.0,
    height: Annotated[float, Param("height", gt=0, unit="mm")] = 60.0,
    lean: Annotated[float, Param("lean per frame", min=-30, max=30, unit="deg")] = 20.0,
    twist: Annotated[float, Param("turn from bottom to top", min=-120, max=120, unit="deg")] = 60.0,
) -> dqcad.Body:
    """The three sections lofted along the frames: a solid transition piece."""
    return dqcad.loft(sections(size), frames(height, lean, twist))
