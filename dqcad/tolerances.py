"""One home for dqcad's sampling tolerances, changeable with a context manager."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator
from dataclasses import dataclass

from dqcad.errors import InputError

#: Default chordal tolerance in millimetres: the largest distance allowed between the exact
#: surface or curve and its sampled (faceted) approximation.  0.02 mm is well below the
#: resolution of FDM and resin printers and keeps STL files small.
CHORDAL_TOLERANCE: float = 0.02

#: Default angular tolerance in degrees: the largest turn of a frame, or of a tangent, between
#: two consecutive samples.
ANGULAR_TOLERANCE: float = 5.0

#: Default B-rep tolerance in millimetres: the largest distance allowed between a STEP/BREP face
#: and the exact surface where the face is an approximation (faces of LERP motions are exact and
#: need none).  0.01 mm is a tenth of the fine general tolerance of machined parts (ISO 2768-f,
#: +-0.05 mm and up), a thousand times OCCT's and FreeCAD's modelling precision (1e-7 mm) so
#: neighbouring faces still sew, and half the mesh default: independent of the mesh, fine
#: enough for CAD interchange, coarse enough to keep pole counts small.
BREP_TOLERANCE: float = 0.01


@dataclass(frozen=True)
class Tolerance:
    """A pair of sampling tolerances: ``chordal`` in mm and ``angular`` in degrees."""

    chordal: float = CHORDAL_TOLERANCE
    angular: float = ANGULAR_TOLERANCE

    def __post_init__(self) -> None:
        check_positive("chordal tolerance", self.chordal)
        check_positive("angular tolerance", self.angular)


def check_positive(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise when it is not a finite positive number."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"expected a positive number for {name}, got {value!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise InputError(f"expected a positive finite number for {name}, got {value!r}")
    return value


_current = Tolerance()
_brep_current = BREP_TOLERANCE


def get_tolerance() -> Tolerance:
    """Return the tolerance in force (the defaults unless inside :func:`tolerance`)."""
    return _current


def get_brep_tolerance() -> float:
    """Return the B-rep tolerance in force, mm (:data:`BREP_TOLERANCE` unless changed)."""
    return _brep_current


def resolve(chordal: float | None = None, angular: float | None = None) -> Tolerance:
    """Return the tolerance in force with the given per-operation overrides applied."""
    base = _current
    return Tolerance(
        base.chordal if chordal is None else chordal,
        base.angular if angular is None else angular,
    )


@contextlib.contextmanager
def tolerance(
    chordal: float | None = None, angular: float | None = None, brep: float | None = None
) -> Iterator[Tolerance]:
    """Temporarily change the tolerance in force; restored on exit even after an error.

    ``chordal`` (mm) and ``angular`` (degrees) govern the sampling and the meshes; ``brep``
    (mm) is the largest deviation of approximated STEP/BREP faces from the exact surfaces
    (see :func:`get_brep_tolerance`), independent of the mesh's.

    Examples
    --------
    >>> import dqcad
    >>> with dqcad.tolerance(chordal=0.1):
    ...     dqcad.get_tolerance().chordal
    0.1
    """
    global _current, _brep_current
    previous, previous_brep = _current, _brep_current
    _current = resolve(chordal, angular)
    if brep is not None:
        _brep_current = check_positive("B-rep tolerance", brep)
    try:
        yield _current
    finally:
        _current, _brep_current = previous, previous_brep
