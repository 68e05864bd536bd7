"""A twisted bracelet: a closed B-spline of frames, so the band closes exactly on itself."""

from __future__ import annotations

from typing import Annotated

import dqcad
from dqcad.models import Param


def path(radius: float, twists: int, frames: int = 12) -> dqcad.FrameCurve:
    """A closed FrameCurve of ``frames`` frames around a circle in the XY plane.

    Frame ``i`` sits at angle ``360 i / frames`` with X pointing outwards and Z along the circle;
    its section is rolled ``360 twists i / frames`` degrees about Z, so whole twists close up.
    """
    control = []
    for i in range(frames):
        angle = 360.0 * i / frames
        on_circle = dqcad.rotate_z(angle) * dqcad.frame((radius, 0.0, 0.0), rotate=(-90.0, 0, 0))
        control.append(on_circle * dqcad.rotate_z(360.0 * twists * i / frames))
    return dqcad.FrameCurve(control, kind="bspline", closed=True)


def build(
    radius: Annotated[float, Param("radius of the band's centre line", gt=5, unit="mm")] = 32.0,
    width: Annotated[float, Param("band width", gt=0, unit="mm")] = 10.0,
    thickness: Annotated[float, Param("band thickness", gt=0, unit="mm")] = 2.4,
    twists: Annotated[int, Param("whole twists around the loop", min=0, max=6)] = 1,
) -> dqcad.Body:
    """A band ``width`` x ``thickness`` with rounded edges, ``twists`` full twists."""
    if width >= radius:
        raise dqcad.InputError(f"expected a band width below the radius {radius}, got {width}")
    section = dqcad.rect(thickness, width, 0.45 * min(thickness, width))
    return dqcad.sweep(section, path(radius, twists))
