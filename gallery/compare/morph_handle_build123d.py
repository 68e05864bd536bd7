"""The morphing drawer handle gallery model in plain build123d."""

from build123d import (
    BuildLine,
    BuildPart,
    BuildSketch,
    Circle,
    Plane,
    RectangleRounded,
    Spline,
    loft,
)

SPAN, HEIGHT, GRIP = 96.0, 30.0, 20.0

with BuildLine() as centre:
    Spline(
        (0, 0, 0),
        (0, 0, 10),
        (0.3 * SPAN, 0, HEIGHT),
        (0.5 * SPAN, 0, HEIGHT),
        (0.7 * SPAN, 0, HEIGHT),
        (SPAN, 0, 10),
        (SPAN, 0, 0),
    )
path = centre.wire()

with BuildPart() as handle:
    sections = []
    for u, shape in [
        (0, "foot"),
        (0.12, "foot"),
        (0.35, "grip"),
        (0.5, "grip"),
        (0.65, "grip"),
        (0.88, "foot"),
        (1, "foot"),
    ]:
        plane = Plane(origin=path @ u, z_dir=path % u)
        with BuildSketch(plane) as s:
            if shape == "foot":
                Circle(6)
            else:
                RectangleRounded(8, GRIP, 3.5)
        sections.append(s.sketch)
    loft(sections)
    # (the tapped M4 holes of the dqcad model are left out: build123d has no thread; its
    # bd_warehouse add-on would add them)
