"""Bodies: the immutable CSG tree and the sweep, loft and thicken operations that build it.

Only :class:`Body` and the factories are public here (and in ``dqcad``); the node classes live
in :mod:`dqcad.bodies.nodes` (they stay importable from this package too). The solids of
:mod:`dqcad.bodies.solids` (cone, extrude, hole, polyhedron, revolve, torus) load on first use
(module ``__getattr__``): a sweep written to STL does not import them.
"""

from typing import TYPE_CHECKING, Any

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
from dqcad.bodies.sweep import loft, sweep
from dqcad.bodies.thicken import thicken
from dqcad.bodies.tree import Body

if TYPE_CHECKING:
    from dqcad.bodies.solids import cone, extrude, hole, polyhedron, revolve, torus  # noqa: F401

#: The public names loaded from :mod:`dqcad.bodies.solids` on first use.
_SOLIDS = ("cone", "extrude", "hole", "polyhedron", "revolve", "torus")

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


def __getattr__(name: str) -> Any:
    if name not in _SOLIDS:
        raise AttributeError(f"module 'dqcad.bodies' has no attribute {name!r}")
    from dqcad.bodies import solids

    value = getattr(solids, name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SOLIDS))
