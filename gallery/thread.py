"""A threaded rod: a 60-degree thread ridge screwed around a core by ScLERP, exact pitch."""

from __future__ import annotations

from typing import Annotated

import numpy as np

import dqcad
from dqcad.models import Param

#: Depth of an ISO metric thread (major radius minus minor radius) per unit pitch.
DEPTH_PER_PITCH = 0.6134
#: How far the ridge reaches into the core so the union is one solid (mm).
OVERLAP = 0.3


def ridge_profile(major_radius: float, pitch: float) -> np.ndarray:
    """The ridge section (4, 2) in the frame's XY plane: x radial, y along minus the rod axis.

    Flanks at 60 degrees, a crest flat of ``pitch / 8`` and a root of about ``0.83 pitch``; the
    root is extended straight inwards by :data:`OVERLAP` to bite into the core.
    """
    depth = DEPTH_PER_PITCH * pitch
    crest = pitch / 16
    root = crest + depth * np.tan(np.radians(30.0))
    minor = major_radius - depth
    return np.array(
        [
            [minor - OVERLAP, -root],
            [minor, -root],
            [major_radius, -crest],
            [major_radius, crest],
            [minor, root],
            [minor - OVERLAP, root],
        ]
    )


def build(
    diameter: Annotated[float, Param("major (outside) diameter", gt=2, unit="mm")] = 12.0,
    pitch: Annotated[float, Param("thread pitch", gt=0.2, unit="mm")] = 1.75,
    length: Annotated[float, Param("rod length", gt=0, unit="mm")] = 24.0,
    per_turn: Annotated[int, Param("path samples per turn", min=8, max=360)] = 36,
) -> dqcad.Body:
    """An M12-like threaded rod: the thread runs from one pitch above the bottom to one below the
    top (whole turns only)."""
    major = diameter / 2
    minor = major - DEPTH_PER_PITCH * pitch
    if minor - OVERLAP <= 0.5:
        raise dqcad.InputError(
            f"expected a diameter well above the thread depth, got diameter={diameter} for "
            f"pitch={pitch}"
        )
    turns = int(np.floor(length / pitch)) - 2
    if turns < 1:
        raise dqcad.InputError(
            f"expected a length of at least 3 pitches ({3 * pitch} mm), got {length}"
        )
    # Frame on the rod axis: X radial, Z along the direction the section travels (+y at angle
    # 0), so Y points down the axis.
    start = dqcad.DualQuaternion.from_matrix(
        np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, -1.0, 0, 1.5 * pitch], [0, 0, 0, 1]])
    )
    quarter = dqcad.screw(90.0, pitch / 4) * start
    t = np.linspace(0.0, 4.0 * turns, per_turn * turns + 1)
    ridge = dqcad.sweep(ridge_profile(major, pitch), dqcad.sclerp(start, quarter, t))
    return dqcad.cylinder(minor, length) + ridge
