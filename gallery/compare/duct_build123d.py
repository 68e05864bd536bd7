"""The rectangle-to-circle duct gallery model in plain build123d."""

import math

from build123d import (
    BuildLine,
    BuildPart,
    BuildSketch,
    Circle,
    Mode,
    Plane,
    RectangleRounded,
    Spline,
    loft,
)

W, D, HOSE, WALL, BEND = 60.0, 40.0, 40.0, 2.0, 45.0
a = math.radians(BEND)
end = (80 - 80 * math.cos(a) + 30 * math.sin(a), 0, 40 + 80 * math.sin(a) + 30 * math.cos(a))

with BuildLine() as centre:
    Spline(
        (0, 0, 0),
        (0, 0, 40),
        (80 - 80 * math.cos(a), 0, 40 + 80 * math.sin(a)),
        end,
        tangents=((0, 0, 1), (math.sin(a), 0, math.cos(a))),
    )
path = centre.wire()


def ring(u, outer):
    plane = Plane(origin=path @ u, z_dir=path % u)
    with BuildSketch(plane) as s:
        if outer == "rect":
            RectangleRounded(W, D, 5)
            RectangleRounded(W - 2 * WALL, D - 2 * WALL, 3, mode=Mode.SUBTRACT)
        else:
            Circle(HOSE / 2)
            Circle(HOSE / 2 - WALL, mode=Mode.SUBTRACT)
    return s.sketch


with BuildPart() as duct:
    loft([ring(0, "rect"), ring(0.3, "rect"), ring(0.7, "circle"), ring(1, "circle")])
