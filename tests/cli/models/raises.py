"""A model whose build() fails inside the model's own code."""

import dqcad


def helper(r):
    return dqcad.circle(r)


def build(radius: float = -1.0):
    profile = helper(radius)
    return dqcad.sweep(profile, dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 5))]))
