"""The Body node classes and the data they hand to kernels, for code that dispatches on them.

Users build bodies with the factories (:func:`dqcad.box`, :func:`dqcad.sweep`, ...); kernels,
the renderer and tests that need the node types import them from here::

    from dqcad.bodies.nodes import Sweep, Moved

Every node checks and freezes its fields at construction and offers the node protocol of
:class:`~dqcad.bodies.tree.Body` (``children``, ``walk``, ``placements``, ``cached``,
``node_frames``); the sweep-like nodes also offer ``section_grid(tolerance, samples)``.
"""

from dqcad.bodies.primitives import Box, Cylinder, Sphere
from dqcad.bodies.sections import Section
from dqcad.bodies.sweep import Loft, SectionGrid, Sweep
from dqcad.bodies.thicken import Thicken, ThickenGrid
from dqcad.bodies.tree import (
    Body,
    Boolean,
    Difference,
    Intersection,
    MeshLeaf,
    Moved,
    NodeFrames,
    ShapeLeaf,
    Union,
)

__all__ = [
    "Body",
    "Boolean",
    "Box",
    "Cylinder",
    "Difference",
    "Intersection",
    "Loft",
    "MeshLeaf",
    "Moved",
    "NodeFrames",
    "Section",
    "SectionGrid",
    "ShapeLeaf",
    "Sphere",
    "Sweep",
    "Thicken",
    "ThickenGrid",
    "Union",
]
