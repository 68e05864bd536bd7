"""A lobed, spiralling vase: a frame net closed around, open upwards, thickened with a bottom."""

from __future__ import annotations

from typing import Annotated

import numpy as np

import dqcad
from dqcad.models import Param

#: Heights (fractions of the vase height) and radii (fractions of the belly radius) of the rows.
ROW_HEIGHTS = (0.0, 0.25, 0.5, 0.75, 1.0)
ROW_RADII = (0.62, 1.0, 0.82, 0.55, 0.72)


def net(
    height: float, radius: float, lobes: int, lobe_depth: float, spiral: float, columns: int = 16
) -> dqcad.FrameNet:
    """A B-spline FrameNet: rows up the vase (u), ``columns`` frames around each row (v, closed).

    Each frame's Z points outwards (the wall's outside) and the rows turn by ``spiral`` degrees
    in total from bottom to top, which makes the lobes spiral.
    """
    grid = []
    for h, r in zip(ROW_HEIGHTS, ROW_RADII, strict=True):
        row = []
        for j in range(columns):
            theta = 360.0 * j / columns
            rho = radius * r * (1.0 + lobe_depth * np.cos(np.radians(lobes * theta)))
            base = dqcad.frame((rho, 0.0, height * h), rotate=(90.0, 0.0, 90.0))
            row.append(dqcad.rotate_z(theta + spiral * h) * base)
        grid.append(row)
    return dqcad.FrameNet(grid, kind="bspline", closed=(False, True))


def build(
    height: Annotated[float, Param("vase height", gt=0, unit="mm")] = 120.0,
    radius: Annotated[float, Param("belly radius", gt=5, unit="mm")] = 40.0,
    wall: Annotated[float, Param("wall and bottom thickness", gt=0.4, max=6, unit="mm")] = 1.6,
    lobes: Annotated[int, Param("number of lobes", min=0, max=8)] = 4,
    lobe_depth: Annotated[
        float, Param("lobe depth, fraction of the radius", min=0, max=0.3)
    ] = 0.15,
    spiral: Annotated[float, Param("turn of the lobes bottom to top", unit="deg")] = 90.0,
) -> dqcad.Body:
    """A vase ``height`` tall whose wall of thickness ``wall`` lies inside the net's surface."""
    return dqcad.thicken(
        net(height, radius, lobes, lobe_depth, spiral), wall, side="in", bottom=True
    )
