"""Bodies: the immutable CSG tree and the sweep, loft and thicken operations that build it."""

from dqcad.bodies.sections import Section
from dqcad.bodies.solids import cone, extrude, hole, polyhedron, revolve, torus
from dqcad.bodies.sweep import Loft, SectionGrid, Sweep, loft, sweep
from dqcad.bodies.thicken import Thicken, ThickenGrid, thicken
from dqcad.bodies.tree import (
    Body,
    Box,
    Cylinder,
    Difference,
    Intersection,
    MeshLeaf,
    Moved,
    ShapeLeaf,
    Sphere,
    Union,
    box,
    cylinder,
    pattern,
    sphere,
)

__all__ = [
    "cone",
    "extrude",
    "hole",
    "polyhedron",
    "revolve",
    "torus",
    "Body",
    "Box",
    "Cylinder",
    "Difference",
    "Intersection",
    "Loft",
    "MeshLeaf",
    "Moved",
    "Section",
    "SectionGrid",
    "ShapeLeaf",
    "Sphere",
    "Sweep",
    "Thicken",
    "ThickenGrid",
    "Union",
    "box",
    "cylinder",
    "loft",
    "pattern",
    "sphere",
    "sweep",
    "thicken",
]
