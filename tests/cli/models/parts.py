"""Two named parts: a box and a cylinder."""

import dqcad


def build(size: float = 4.0):
    return {
        "block": dqcad.box((size, size, size)),
        "peg": dqcad.cylinder(size / 4, size, segments=48),
    }
