"""One home for dqcad's sampling tolerances, changeable with a context manager."""

from __future__ import annotations

import contextlib
import math
import numbers
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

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


#: Largest chordal or B-rep tolerance, mm. Facets 5 mm off the exact surface are no longer the
#: part but a different, cruder shape (printers resolve a tenth of a millimetre); a larger
#: value is almost always a typo or a unit slip (metres for millimetres).
LARGEST_TOLERANCE: float = 5.0


def check_tolerance(value: object, name: str) -> float:
    """Return ``value`` as a float, or raise unless it is a tolerance in (0, 5] mm.

    Parameters
    ----------
    value : object
        A chordal or B-rep tolerance, mm.
    name : str
        What it is, for the message.

    Returns
    -------
    float, mm

    Raises
    ------
    InputError
        For anything that is not a finite number in (0, :data:`LARGEST_TOLERANCE`].
    """
    value = check_positive(value, name)
    if value > LARGEST_TOLERANCE:
        raise InputError(
            f"expected {name} at most {LARGEST_TOLERANCE:g} mm (facets further off the exact "
            f"surface make a different shape), got {value!r} mm; tolerances are in mm"
        )
    return value


@dataclass(frozen=True)
class Tolerance:
    """A pair of sampling tolerances: ``chordal`` in mm and ``angular`` in degrees.

    Parameters
    ----------
    chordal : float, mm
        Largest distance between an exact curve or surface and its facets (default
        :data:`CHORDAL_TOLERANCE`).
    angular : float, degrees
        Largest turn of a frame or tangent between consecutive samples (default
        :data:`ANGULAR_TOLERANCE`).

    Raises
    ------
    InputError
        When either is not a finite positive number.

    Examples
    --------
    >>> import dqcad
    >>> dqcad.Tolerance(chordal=0.05)
    Tolerance(chordal=0.05, angular=5.0)
    """

    chordal: float = CHORDAL_TOLERANCE
    angular: float = ANGULAR_TOLERANCE

    def __post_init__(self) -> None:
        check_tolerance(self.chordal, "chordal tolerance")
        check_positive(self.angular, "angular tolerance")


def check_positive(value: object, name: str) -> float:
    """Return ``value`` as a float, or raise when it is not a finite positive number.

    The one positive-number checker; like every dqcad checker it takes the value first and
    then the name used in the error message.

    Raises
    ------
    InputError
        For anything that is not a finite number > 0 (the message names ``name``).
    """
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"expected a positive number for {name}, got {value!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise InputError(f"expected a positive finite number for {name}, got {value!r}")
    return value


#: Smallest size (edge, radius, height, thickness) a solid may have, mm: 1 nm, far below any
#: printer or machine, and the floor below which the mesh kernel's own precision (relative to
#: the part) would merge the solid away in a Boolean with a part of ordinary size.
SMALLEST_LENGTH: float = 1e-6

#: Largest size and largest coordinate, mm (1000 km): float32, which every mesh format stores,
#: still represents it, and areas and volumes computed from it stay far from float64 overflow.
#: How finely float32 resolves the part where it sits is judged when a mesh is written.
LARGEST_LENGTH: float = 1e9


def check_length(value: object, name: str) -> float:
    """Return ``value`` as a float, or raise unless it is a size dqcad can build.

    Parameters
    ----------
    value : object
        A length in mm.
    name : str
        What it is, for the message.

    Returns
    -------
    float, mm

    Raises
    ------
    InputError
        For anything that is not a finite number in [:data:`SMALLEST_LENGTH`,
        :data:`LARGEST_LENGTH`] (the message names ``name`` and the range).
    """
    value = check_positive(value, name)
    if not SMALLEST_LENGTH <= value <= LARGEST_LENGTH:
        raise InputError(
            f"expected {name} between {SMALLEST_LENGTH:g} mm and {LARGEST_LENGTH:g} mm (the "
            f"sizes dqcad's kernels and mesh formats represent), got {value!r}"
        )
    return value


def check_reach(point: np.ndarray, name: str) -> np.ndarray:
    """Return ``point`` unchanged, or raise when a coordinate lies beyond :data:`LARGEST_LENGTH`.

    Parameters
    ----------
    point : ndarray, shape (3,), mm
        Finite coordinates.
    name : str
        What it is, for the message.

    Returns
    -------
    ndarray, shape (3,)

    Raises
    ------
    InputError
        When ``|x|``, ``|y|`` or ``|z|`` exceeds :data:`LARGEST_LENGTH`.
    """
    if float(np.abs(point).max(initial=0.0)) > LARGEST_LENGTH:
        raise InputError(
            f"expected coordinates within +-{LARGEST_LENGTH:g} mm for {name} (what dqcad's "
            f"kernels and mesh formats represent), got {np.asarray(point).tolist()}"
        )
    return point


_current = Tolerance()
_brep_current = BREP_TOLERANCE


def get_tolerance() -> Tolerance:
    """Return the tolerance in force (the defaults unless inside :func:`tolerance`).

    Returns
    -------
    Tolerance

    Examples
    --------
    >>> import dqcad
    >>> dqcad.get_tolerance()
    Tolerance(chordal=0.02, angular=5.0)
    """
    return _current


def get_brep_tolerance() -> float:
    """Return the B-rep tolerance in force, mm (:data:`BREP_TOLERANCE` unless changed).

    Returns
    -------
    float, mm
        Largest deviation of approximated STEP/BREP faces from the exact surfaces.

    Examples
    --------
    >>> from dqcad.tolerances import get_brep_tolerance
    >>> get_brep_tolerance()
    0.01
    """
    return _brep_current


def resolve(chordal: float | None = None, angular: float | None = None) -> Tolerance:
    """Return the tolerance in force with the given per-operation overrides applied.

    Parameters
    ----------
    chordal : float, mm, optional
        Replaces the chordal tolerance in force.
    angular : float, degrees, optional
        Replaces the angular tolerance in force.

    Returns
    -------
    Tolerance

    Raises
    ------
    InputError
        When an override is not a finite positive number.
    """
    base = _current
    return Tolerance(
        base.chordal if chordal is None else chordal,
        base.angular if angular is None else angular,
    )


def as_tolerance(value: Tolerance | float | None, name: str = "chordal tolerance") -> Tolerance:
    """Return the tolerance an operation uses: the one home of tolerance coercion.

    Parameters
    ----------
    value : Tolerance, float or None
        A :class:`Tolerance` is used as it is; a number is a chordal tolerance in mm (the
        angular one stays the one in force); None means the tolerance in force.
    name : str
        What the value is, for the error message.

    Returns
    -------
    Tolerance

    Raises
    ------
    InputError
        When a number is not finite and positive.
    """
    if isinstance(value, Tolerance):
        return value
    if value is None:
        return _current
    return resolve(chordal=check_positive(value, name))


def check_segments(segments: object, where: str, minimum: int = 3) -> int | None:
    """Return a segment-count override as an int (None stays None), or raise.

    The one home of segment-count checks: every ``segments=`` argument goes through here.

    Parameters
    ----------
    segments : int or None
        Segments per full turn (or sides of a primitive); None lets the tolerance decide.
    where : str
        The operation, for the error message.
    minimum : int
        The smallest count accepted.

    Raises
    ------
    InputError
        For a non-integer (a bool counts as one), a count below ``minimum``, or above the
        ``segments`` limit of :mod:`dqcad.limits`.
    """
    if segments is None:
        return None
    if isinstance(segments, bool) or not isinstance(segments, int | numbers.Integral):
        raise InputError(f"expected an integer segments >= {minimum} for {where}, got {segments!r}")
    if segments < minimum:
        raise InputError(f"expected an integer segments >= {minimum} for {where}, got {segments!r}")
    from dqcad.limits import check_limit

    check_limit("segments", int(segments), f"{where} (segments={segments})", "give fewer segments")
    return int(segments)


@contextlib.contextmanager
def tolerance(
    chordal: float | None = None, angular: float | None = None, brep: float | None = None
) -> Iterator[Tolerance]:
    """Temporarily change the tolerance in force; restored on exit even after an error.

    ``chordal`` (mm) and ``angular`` (degrees) govern the sampling and the meshes; ``brep``
    (mm) is the largest deviation of approximated STEP/BREP faces from the exact surfaces
    (see :func:`get_brep_tolerance`), independent of the mesh's.

    Parameters
    ----------
    chordal : float, mm, optional
        The chordal tolerance inside the block (default: unchanged).
    angular : float, degrees, optional
        The angular tolerance inside the block (default: unchanged).
    brep : float, mm, optional
        The B-rep tolerance inside the block (default: unchanged).

    Yields
    ------
    Tolerance
        The tolerance in force inside the block.

    Raises
    ------
    InputError
        When a value is not a finite positive number.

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
        _brep_current = check_tolerance(brep, "B-rep tolerance")
    try:
        yield _current
    finally:
        _current, _brep_current = previous, previous_brep
