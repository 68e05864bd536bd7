"""Bodies: the immutable CSG tree and the sweep, loft and thicken operations that build it.

Only :class:`Body` and the factories are public here (and in ``dqcad``); the node classes live
in :mod:`dqcad.bodies.nodes` (they stay importable from this package too).
"""

from dqcad.bodies.nodes import (  # noqa: F401  (node classes, importable from here too)
    Box,
    Cylinder,
    Difference,
    Intersection,
    Loft,
    MeshLeaf,
    Moved,
    NodeFrames,
    Section,
    SectionGrid,
    ShapeLeaf,
    Sphere,
    Sweep,
    Thicken,
    ThickenGrid,
    Union,
)
from dqcad.bodies.primitives import box, cylinder, pattern, sphere
from dqcad.bodies.solids import cone, extrude, hole, polyhedron, revolve, torus
from dqcad.bodies.sweep import loft, sweep
from dqcad.bodies.thicken import thicken
from dqcad.bodies.tree import Body

__all__ = [
    "Body",
    "box",
    "cone",
    "cylinder",
    "extrude",
    "hole",
    "loft",
    "pattern",
    "polyhedron",
    "revolve",
    "sphere",
    "sweep",
    "thicken",
    "torus",
]
