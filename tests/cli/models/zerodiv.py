"""A model with a plain Python bug."""


def build(n: int = 0):
    scale = 10 / n
    return scale
