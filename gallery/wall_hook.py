"""A wall hook: a swept J of round bar on a screw plate (a sweep and primitives by CSG)."""

from __future__ import annotations

from typing import Annotated

import numpy as np

import dqcad
from dqcad.models import Param


def curl(reach: float, rise: float) -> dqcad.FrameCurve:
    """The J: a Bézier FrameCurve from straight up at height ``rise`` to pointing back down."""
    return dqcad.FrameCurve(
        [
            dqcad.look_at((0.0, 0.0, rise), (0, 0, 1)),
            dqcad.look_at((0.0, 0.0, rise + 0.6 * reach), (0, 0, 1)),
            dqcad.look_at((0.0, 0.6 * reach, rise + 1.2 * reach), (0, 1, 0)),
            dqcad.look_at((0.0, 1.0 * reach, rise + 0.7 * reach), (0, 0, -1)),
        ]
    )


def hook_frames(reach: float, rise: float, sink: float, samples: int) -> dqcad.DualQuaternion:
    """The bar's frames: a straight stem from ``sink`` mm inside the plate up to ``rise`` (the
    curl's first frame slid down, so the bar is exactly straight there), then the sampled curl."""
    first = curl(reach, rise).evaluate(0.0)
    heights = np.linspace(-sink, rise, 6)[:-1]
    stem = [dqcad.translate(0.0, 0.0, z - rise) * first for z in heights]
    bend = curl(reach, rise).sample(samples=samples).frames
    return dqcad.DualQuaternion.concatenate([dqcad.frames(stem), bend])


def build(
    bar: Annotated[float, Param("bar diameter", gt=1, unit="mm")] = 8.0,
    reach: Annotated[float, Param("size of the J", gt=5, unit="mm")] = 30.0,
    rise: Annotated[float, Param("straight stem above the plate", gt=0, unit="mm")] = 12.0,
    plate: Annotated[float, Param("plate thickness", gt=1, unit="mm")] = 4.0,
    hole: Annotated[float, Param("screw hole diameter", gt=0, max=10, unit="mm")] = 4.5,
) -> dqcad.Body:
    """A 24 x 60 mm plate with two screw holes and the J rising from its middle."""
    if reach < 2 * bar:
        raise dqcad.InputError(
            f"expected a J at least twice the bar diameter ({2 * bar} mm) so it can curl, got "
            f"reach={reach}"
        )
    width, length = 24.0, 60.0
    base = dqcad.box((width, length, plate)).moved(dqcad.translate(-width / 2, -length / 2, -plate))
    for y in (-0.35 * length, 0.35 * length):
        base = base - dqcad.cylinder(hole / 2, 3 * plate, center=True, segments=48).moved(
            dqcad.translate(0.0, y, 0.0)
        )
    sink = 0.5 * plate
    j = dqcad.sweep(dqcad.circle(bar / 2), hook_frames(reach, rise, sink, 97))
    return base + j
