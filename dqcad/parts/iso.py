"""ISO metric thread and hexagon fastener dimensions (nominal values, mm).

* ISO 261 / ISO 262: nominal diameter -> coarse pitch, and the fine pitches of the series.
* ISO 68-1: the basic profile, H = sqrt(3)/2 P; ISO 724: basic diameters
  d2 = d - 3/4 H (pitch), d1 = d - 5/4 H (minor).
* ISO 4017 (hexagon head screws): width across flats s and head height k.
* ISO 4032 (hexagon nuts, style 1): width across flats s and nut height m.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from dqcad.errors import InputError

#: d -> (coarse pitch, fine pitches), ISO 261 for M2 to M24.
PITCHES: dict[float, tuple[float, tuple[float, ...]]] = {
    2.0: (0.4, (0.25,)),
    2.5: (0.45, (0.35,)),
    3.0: (0.5, (0.35,)),
    3.5: (0.6, (0.35,)),
    4.0: (0.7, (0.5,)),
    5.0: (0.8, (0.5,)),
    6.0: (1.0, (0.75,)),
    7.0: (1.0, (0.75,)),
    8.0: (1.25, (1.0, 0.75)),
    10.0: (1.5, (1.25, 1.0, 0.75)),
    12.0: (1.75, (1.5, 1.25, 1.0)),
    14.0: (2.0, (1.5, 1.25, 1.0)),
    16.0: (2.0, (1.5, 1.0)),
    18.0: (2.5, (2.0, 1.5, 1.0)),
    20.0: (2.5, (2.0, 1.5, 1.0)),
    22.0: (2.5, (2.0, 1.5, 1.0)),
    24.0: (3.0, (2.0, 1.5, 1.0)),
}

#: d -> (s, k), ISO 4017 hexagon head screws.
HEX_HEAD: dict[float, tuple[float, float]] = {
    2.0: (4.0, 1.4),
    2.5: (5.0, 1.7),
    3.0: (5.5, 2.0),
    3.5: (6.0, 2.4),
    4.0: (7.0, 2.8),
    5.0: (8.0, 3.5),
    6.0: (10.0, 4.0),
    8.0: (13.0, 5.3),
    10.0: (16.0, 6.4),
    12.0: (18.0, 7.5),
    14.0: (21.0, 8.8),
    16.0: (24.0, 10.0),
    18.0: (27.0, 11.5),
    20.0: (30.0, 12.5),
    22.0: (34.0, 14.0),
    24.0: (36.0, 15.0),
}

#: d -> (s, m), ISO 4032 hexagon nuts.
HEX_NUT: dict[float, tuple[float, float]] = {
    2.0: (4.0, 1.6),
    2.5: (5.0, 2.0),
    3.0: (5.5, 2.4),
    3.5: (6.0, 2.8),
    4.0: (7.0, 3.2),
    5.0: (8.0, 4.7),
    6.0: (10.0, 5.2),
    8.0: (13.0, 6.8),
    10.0: (16.0, 8.4),
    12.0: (18.0, 10.8),
    14.0: (21.0, 12.8),
    16.0: (24.0, 14.8),
    18.0: (27.0, 15.8),
    20.0: (30.0, 18.0),
    22.0: (34.0, 19.4),
    24.0: (36.0, 21.5),
}

_SPEC = re.compile(r"^\s*M\s*(\d+(?:\.\d+)?)\s*(?:[X×]\s*(\d+(?:\.\d+)?))?\s*$", re.IGNORECASE)


@dataclass(frozen=True)
class ThreadSpec:
    """An ISO metric thread: nominal diameter ``d`` and pitch ``pitch`` (mm).

    Attributes
    ----------
    d, pitch : float
    H : float
        Height of the fundamental triangle, ``sqrt(3) / 2 * pitch``.
    d2, d1 : float
        Basic pitch and minor diameters (ISO 724): ``d - 3/4 H`` and ``d - 5/4 H``.
    """

    d: float
    pitch: float

    @property
    def H(self) -> float:  # noqa: N802 - the standard's name
        """Height in mm of the fundamental triangle, ``sqrt(3) / 2 * pitch`` (ISO 68-1)."""
        return math.sqrt(3.0) / 2.0 * self.pitch

    @property
    def d2(self) -> float:
        """Basic pitch diameter in mm, ``d - 3/4 H`` (ISO 724)."""
        return self.d - 0.75 * self.H

    @property
    def d1(self) -> float:
        """Basic minor diameter in mm, ``d - 5/4 H`` (ISO 724)."""
        return self.d - 1.25 * self.H

    @property
    def name(self) -> str:
        """The designation, e.g. ``"M8x1.25"``."""
        return f"M{self.d:g}x{self.pitch:g}"


def thread_spec(spec: str | ThreadSpec) -> ThreadSpec:
    """Parse ``"M8"`` (coarse pitch) or ``"M8x1"`` (a fine pitch of ISO 261), M2 to M24.

    Letters may be either case and spaces may surround the parts (``" m8 X 1.25 "``).

    Parameters
    ----------
    spec : str or ThreadSpec
        The designation; a ThreadSpec is returned as it is.

    Returns
    -------
    ThreadSpec

    Raises
    ------
    InputError
        Not a designation, an unknown size, or a pitch the series does not have.

    Examples
    --------
    >>> from dqcad.parts import thread_spec
    >>> round(thread_spec("M8x1.25").d1, 3)
    6.647
    """
    if isinstance(spec, ThreadSpec):
        return spec
    m = _SPEC.match(spec) if isinstance(spec, str) else None
    if m is None:
        raise InputError(f"expected a metric thread like 'M8' or 'M8x1.25', got {spec!r}")
    d = float(m.group(1))
    if d not in PITCHES:
        sizes = ", ".join(f"M{x:g}" for x in PITCHES)
        raise InputError(f"expected an ISO metric size among {sizes}, got M{d:g}")
    coarse, fine = PITCHES[d]
    if m.group(2) is None:
        return ThreadSpec(d, coarse)
    p = float(m.group(2))
    if p != coarse and p not in fine:
        allowed = ", ".join(f"{x:g}" for x in (coarse, *fine))
        raise InputError(f"expected a pitch of M{d:g} among {allowed} (ISO 261), got {p:g}")
    return ThreadSpec(d, p)
