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
from dqcad.dsl.interpolate import InterpolationWarning, PoseCurve, PoseError
from dqcad.dsl.moving_frames import frames_along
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
    "InterpolationWarning",
    "LineEdge",
    "Loop",
    "NetSamples",
    "PoseCurve",
    "PoseError",
    "Profile",
    "ProfilePolygons",
    "SamplingWarning",
    "annulus",
    "circle",
    "ellipse",
    "frame",
    "frames",
    "frames_along",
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
