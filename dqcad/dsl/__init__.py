"""The frame DSL: frame helpers, FrameCurve, FrameNet, adaptive sampling and 2D profiles.

The public names load from their modules on first use (module ``__getattr__``), so code that
needs a few of them (a sweep needs ``FrameCurve``, ``frame`` and a profile) does not import
the others. ``frames`` is bound eagerly: it shares its name with its module, and a lazy load
after any ``import dqcad.dsl.frames`` would find the module bound in its place.
"""

from typing import TYPE_CHECKING, Any

from dqcad.dsl.frames import frames

if TYPE_CHECKING:
    from dqcad.dsl.edges import ArcEdge, Edge, LineEdge, Loop  # noqa: F401
    from dqcad.dsl.frameblend import CurveSamples, NetSamples  # noqa: F401
    from dqcad.dsl.framecurve import FrameCurve  # noqa: F401
    from dqcad.dsl.framenet import FrameNet  # noqa: F401
    from dqcad.dsl.frames import (  # noqa: F401
        frame,
        look_at,
        rotate_about,
        rotate_x,
        rotate_y,
        rotate_z,
        screw,
        translate,
    )
    from dqcad.dsl.interpolate import InterpolationWarning, PoseCurve, PoseError  # noqa: F401
    from dqcad.dsl.moving_frames import frames_along  # noqa: F401
    from dqcad.dsl.profiles import (  # noqa: F401
        Profile,
        ProfilePolygons,
        annulus,
        circle,
        ellipse,
        polygon,
        rect,
        regular_polygon,
    )
    from dqcad.dsl.sampling import SamplingWarning  # noqa: F401

#: The module of ``dqcad.dsl`` defining each lazily loaded public name.
_HOMES: dict[str, str] = {
    **dict.fromkeys(["ArcEdge", "Edge", "LineEdge", "Loop"], "edges"),
    **dict.fromkeys(["CurveSamples", "NetSamples"], "frameblend"),
    "FrameCurve": "framecurve",
    "FrameNet": "framenet",
    **dict.fromkeys(
        ["frame", "look_at", "rotate_about", "rotate_x", "rotate_y", "rotate_z", "screw",
         "translate"],
        "frames",
    ),
    **dict.fromkeys(["InterpolationWarning", "PoseCurve", "PoseError"], "interpolate"),
    "frames_along": "moving_frames",
    **dict.fromkeys(
        ["Profile", "ProfilePolygons", "annulus", "circle", "ellipse", "polygon", "rect",
         "regular_polygon"],
        "profiles",
    ),
    "SamplingWarning": "sampling",
}  # fmt: skip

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


def __getattr__(name: str) -> Any:
    import importlib

    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'dqcad.dsl' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"dqcad.dsl.{home}"), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOMES))
