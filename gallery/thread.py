"""A threaded rod from the parts library: one ISO 68-1 section carried by the screw motion."""

from __future__ import annotations

from typing import Annotated

import dqcad
from dqcad.models import Param


def build(
    size: Annotated[str, Param("ISO metric thread, e.g. M12 or M12x1.5")] = "M12",
    length: Annotated[float, Param("rod length", gt=0, unit="mm")] = 24.0,
    clearance: Annotated[float, Param("radial printing clearance", min=0, unit="mm")] = 0.0,
) -> dqcad.Body:
    """An M12 threaded rod: the basic profile's crest and root flats, flank spirals, and a run-out
    of one pitch at both ends where the ridge fades into the minor diameter. Ridge and core are
    one surface (no union); the STEP has one face per section edge and turn."""
    return dqcad.parts.thread(size, length=length, clearance=clearance)
