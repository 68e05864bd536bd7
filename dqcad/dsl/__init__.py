"""dqcad.dsl package."""

__all__: list[str] = []
