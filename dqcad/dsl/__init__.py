"""The frame DSL: frame helpers, FrameCurve, FrameNet, adaptive sampling and 2D profiles."""

from dqcad.dsl.edges import ArcEdge, Edge, LineEdge, Loop
from dqcad.dsl.framecurve import CurveSamples, FrameCurve, FrameNet, NetSamples
from dqcad.dsl.frames import (
    frame,
    frames,
    look_at,
    rotate_about,
    rotate_x,
    rotate_y,
    rotate_z,
    screw,
    translate,
)
from dqcad.dsl.profiles import (
    Profile,
    ProfilePolygons,
    annulus,
    circle,
    ellipse,
    polygon,
    rect,
    regular_polygon,
)
from dqcad.dsl.sampling import SamplingWarning

__all__ = [
    "ArcEdge",
    "CurveSamples",
    "Edge",
    "FrameCurve",
    "FrameNet",
    "LineEdge",
    "Loop",
    "NetSamples",
    "Profile",
    "ProfilePolygons",
    "SamplingWarning",
    "annulus",
    "circle",
    "ellipse",
    "frame",
    "frames",
    "look_at",
    "polygon",
    "rect",
    "regular_polygon",
    "rotate_about",
    "rotate_x",
    "rotate_y",
    "rotate_z",
    "screw",
    "translate",
]
