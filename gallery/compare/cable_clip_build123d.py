"""The cable clip gallery model in plain build123d."""

from build123d import (
    Axis,
    BuildPart,
    BuildSketch,
    Circle,
    CounterSinkHole,
    Locations,
    Mode,
    Plane,
    Rectangle,
    chamfer,
    extrude,
)

CABLE, WALL, WIDTH, OPENING, TAB = 8.0, 2.0, 10.0, 6.0, 12.0
R = CABLE / 2 + WALL

with BuildPart() as clip:
    with BuildSketch():
        Circle(R)
        Circle(CABLE / 2, mode=Mode.SUBTRACT)
        with Locations((0, R / 2)):
            Rectangle(OPENING, R, mode=Mode.SUBTRACT)
        with Locations(((R + TAB) / 2, -R + WALL / 2)):
            Rectangle(R + TAB, WALL)
    extrude(amount=WIDTH)
    chamfer(clip.edges().filter_by(Axis.Z, reverse=True), 0.5)
    with Locations(Plane(origin=(R + TAB / 2, -R + WALL, WIDTH / 2), z_dir=(0, 1, 0))):
        CounterSinkHole(radius=1.7, counter_sink_radius=3.36, depth=WALL)
