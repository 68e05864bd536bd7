"""dqcad.kernels package."""

__all__: list[str] = []
