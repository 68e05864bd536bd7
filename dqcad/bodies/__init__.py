"""dqcad.bodies package."""

__all__: list[str] = []
