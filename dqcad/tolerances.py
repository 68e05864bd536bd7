"""One home for dqcad's sampling tolerances, changeable with a context manager."""

from __future__ import annotations

import contextlib
import math
import numbers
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


@dataclass(frozen=True)
class Tolerance:
    """A pair of sampling tolerances: ``chordal`` in mm and ``angular`` in degrees."""

    chordal: float = CHORDAL_TOLERANCE
    angular: float = ANGULAR_TOLERANCE

    def __post_init__(self) -> None:
        check_positive(self.chordal, "chordal tolerance")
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


_current = Tolerance()


def get_tolerance() -> Tolerance:
    """Return the tolerance in force (the defaults unless inside :func:`tolerance`)."""
    return _current


def resolve(chordal: float | None = None, angular: float | None = None) -> Tolerance:
    """Return the tolerance in force with the given per-operation overrides applied."""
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
def tolerance(chordal: float | None = None, angular: float | None = None) -> Iterator[Tolerance]:
    """Temporarily change the tolerance in force; restored on exit even after an error.

    Examples
    --------
    >>> import dqcad
    >>> with dqcad.tolerance(chordal=0.1):
    ...     dqcad.get_tolerance().chordal
    0.1
    """
    global _current
    previous = _current
    _current = resolve(chordal, angular)
    try:
        yield _current
    finally:
        _current = previous
