"""Plane polygon helpers shared by profiles, sections and the kernels."""

from __future__ import annotations

import numpy as np

__all__ = ["signed_area"]


def signed_area(points: np.ndarray) -> float:
    """Shoelace signed area of a closed polygon: positive when counter-clockwise.

    Parameters
    ----------
    points : (n, 2) float
        The corners in order, in mm; the last joins the first (not repeated).

    Returns
    -------
    float
        The area in mm^2, negative for a clockwise polygon.

    Examples
    --------
    >>> signed_area(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]))
    2.0
    """
    p = np.asarray(points, dtype=np.float64)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
