"""The benchmark sweep as a model: a 64-gon swept through ``frames`` frames of a ScLERP cubic.

Used by ``scripts/bench_sweep.py`` (``dqcad build scripts/sweep_model.py -P frames=2048``); the
same four control frames and circle as the OpenSCAD baseline it writes.
"""

from typing import Annotated

import dqcad
from dqcad.models import Param

CONTROL = [
    ((0, 0, 0), (0, 0, 0)),
    ((0, 10, 30), (-20, 0, 0)),
    ((30, 10, 50), (-20, 40, 30)),
    ((40, 40, 70), (-40, 30, 90)),
]


def build(frames: Annotated[int, Param("frames along the path", min=2)] = 128):
    """A circle of radius 3 mm as a 64-gon, swept through ``frames`` ScLERP frames."""
    curve = dqcad.FrameCurve([dqcad.frame(p, rotate=r) for p, r in CONTROL], method="sclerp")
    return dqcad.sweep(dqcad.circle(3), curve, samples=frames, segments=64)
