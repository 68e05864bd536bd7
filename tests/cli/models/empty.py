"""A model whose CSG result is empty: the failure shows when the body is meshed."""

import dqcad


def build(size: float = 2.0):
    return dqcad.box(size) - dqcad.box(size)
