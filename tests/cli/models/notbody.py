"""A model returning something that is not a Body."""


def build(size: float = 1.0):
    return [size, size]
