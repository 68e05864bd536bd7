"""One home for dqcad's size limits: every allocation that grows with its input consults them.

A limit turns an input that would exhaust memory (a sphere of radius 1e12 asking for 15 M
segments, ``samples=10**7``, a 1 GB zip bomb in a 3MF) into an :class:`~dqcad.errors.InputError`
raised *before* anything is allocated, naming what was asked for, the limit, and how to raise
it. The defaults are generous (a part with tens of millions of triangles passes); change them
for a block with :func:`limits`, for the process with :func:`set_limits`, or for a command
with the environment variable ``DQCAD_LIMITS="triangles=2e8,zip_ratio=500"``::

    with dqcad.limits(triangles=200_000_000):
        big.export("big.stl")

Every producer of a count (frames along a twist or a helix, segments around a circle, samples of
a curve, copies of a pattern, parameter sets of a batch) asks :func:`count` for it: the count is
estimated from the inputs, refused past its limit, and only then allocated. Adaptive sampling,
whose count is known only as it refines, asks :func:`sample_budget` before each refinement pass;
a caller whose every sample costs more than one unit of another limit (a sweep's ring of section
points costs triangles) declares that cost with :func:`per_sample` around the sampling.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from dqcad.errors import InputError

__all__ = [
    "Limits",
    "check_environment",
    "check_limit",
    "count",
    "get_limits",
    "limits",
    "per_sample",
    "sample_budget",
    "set_limits",
]


@dataclass(frozen=True)
class Limits:
    """Upper bounds on sizes that cost memory in proportion.

    Attributes
    ----------
    triangles : int
        Triangles of one mesh (read from a file, or estimated before meshing).
    vertices : int
        Vertices of one mesh.
    segments : int
        Segments around one circle or along one curve.
    samples : int
        Samples of one curve or surface (per direction), points of one net of frames.
    count : int
        Copies in one pattern, items in one batch.
    matrix : int
        Entries of one dense matrix (interpolating or fitting ``n`` poses solves an ``n x n``
        system).
    file_bytes : int
        Bytes of one input file read by ``dqcad info`` (and its readers).
    zip_member_bytes : int
        Uncompressed bytes of one member of a zip archive (3MF).
    zip_ratio : float
        Largest uncompressed-to-compressed ratio of a zip member (a deflate bomb has ~1000).
    zip_members : int
        Members of one zip archive.
    """

    triangles: int = 50_000_000
    vertices: int = 50_000_000
    segments: int = 1_000_000
    samples: int = 1_000_000
    count: int = 100_000
    matrix: int = 25_000_000
    file_bytes: int = 4 * 2**30
    zip_member_bytes: int = 2 * 2**30
    zip_ratio: float = 200.0
    zip_members: int = 10_000

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
                raise InputError(
                    f"expected a positive number for limit {field.name}, got {value!r}"
                )


def _from_environment() -> Limits:
    """The defaults, changed by ``DQCAD_LIMITS="triangles=1e8,zip_ratio=500"`` if set."""
    text = os.environ.get("DQCAD_LIMITS", "").strip()
    if not text:
        return Limits()
    changes: dict[str, float] = {}
    names = {f.name: f.type for f in dataclasses.fields(Limits)}
    for item in text.split(","):
        name, _, value = item.partition("=")
        name = name.strip()
        if name not in names:
            raise InputError(f"DQCAD_LIMITS: no limit {name!r}; limits: {', '.join(sorted(names))}")
        try:
            number = float(value)
        except ValueError:
            raise InputError(f"DQCAD_LIMITS: expected {name}=NUMBER, got {item!r}") from None
        changes[name] = int(number) if names[name] == "int" else number
    try:
        return Limits(**changes)  # type: ignore[arg-type]
    except InputError as exc:
        raise InputError(f"DQCAD_LIMITS: {exc}") from None


try:
    _current = _from_environment()
    _environment_error: InputError | None = None
except InputError as _exc:  # reported where a limit is first consulted, not as an import crash
    _current, _environment_error = Limits(), _exc


def check_environment() -> None:
    """Raise the error of a malformed ``DQCAD_LIMITS``, if it was; the CLI calls it first.

    Raises
    ------
    InputError
        Naming the bad item and the limits there are.
    """
    if _environment_error is not None:
        raise InputError(str(_environment_error))


def _in_force() -> Limits:
    check_environment()
    return _current


def get_limits() -> Limits:
    """Return the limits in force.

    Returns
    -------
    Limits
    """
    return _in_force()


def set_limits(**changes: float) -> Limits:
    """Change the limits for the rest of the process; return the previous ones.

    Parameters
    ----------
    **changes
        New values by :class:`Limits` attribute name (``triangles=10**8``).

    Returns
    -------
    Limits
        The limits before the change.

    Raises
    ------
    InputError
        An unknown name or a value that is not positive.
    """
    global _current
    names = {f.name for f in dataclasses.fields(Limits)}
    unknown = sorted(set(changes) - names)
    if unknown:
        raise InputError(f"no limit {unknown[0]!r}; limits: {', '.join(sorted(names))}")
    previous = _current
    _current = dataclasses.replace(_current, **changes)  # type: ignore[arg-type]
    return previous


@contextlib.contextmanager
def limits(**changes: float) -> Iterator[Limits]:
    """Change the limits inside a ``with`` block.

    Parameters
    ----------
    **changes
        As :func:`set_limits`.

    Yields
    ------
    Limits
        The limits in force inside the block.
    """
    global _current
    previous = set_limits(**changes)
    try:
        yield _current
    finally:
        _current = previous


def check_limit(name: str, value: float, what: str, fix: str = "") -> None:
    """Raise InputError when ``value`` passes the limit ``name``; say what and how to fix it.

    Parameters
    ----------
    name : str
        A :class:`Limits` attribute (``"triangles"``).
    value : float
        The size asked for (estimated before allocating).
    what : str
        What asked for it (``"sphere(radius=1e12)"``, ``"part.3mf member 3D/3dmodel.model"``).
    fix : str, optional
        How to stay under the limit (``"use a coarser tolerance"``); a hint to raise the limit
        is always added.

    Raises
    ------
    InputError
        When ``value`` is not finite or exceeds the limit.
    """
    limit = getattr(_in_force(), name)
    if not value <= limit:  # also NaN
        hint = f"{fix}; or, if the size is intended, " if fix else "if the size is intended, "
        raise InputError(
            f"{what} needs {_show(value)} {_NOUNS.get(name, name.replace('_', ' '))}, more than "
            "the limit of "
            f"{_show(limit)}: {hint}raise it with dqcad.limits({name}=...) or the environment "
            f"variable DQCAD_LIMITS={name}=..."
        )


def count(name: str, value: float, what: str, fix: str = "") -> int:
    """Check an estimated count against the limit ``name`` and return it as a whole number.

    The one gate for every count derived from user input (frames of a twist, segments of a
    circle, samples, pattern copies, parameter sets): call it before allocating anything of that
    size.

    Parameters
    ----------
    name : str
        A :class:`Limits` attribute (``"samples"``, ``"segments"``, ``"count"``).
    value : float
        The estimated count; a fraction is rounded up, NaN and infinity are refused.
    what : str
        What asks for it, with the inputs that drive it (``"extrude(twist=1e+09 deg)"``).
    fix : str, optional
        How to stay under the limit.

    Returns
    -------
    int
        ``ceil(value)``, at least 0.

    Raises
    ------
    InputError
        When ``value`` is not finite or exceeds the limit (for ``"samples"``, also when the
        samples' cost declared by :func:`per_sample` exceeds its limit).

    Examples
    --------
    >>> from dqcad.limits import count
    >>> count("samples", 12.2, "a helix of 12.2 turns")
    13
    """
    if name == "samples":  # a sample may cost more than itself (see per_sample)
        sample_budget(what, fix)[1](value)
    check_limit(name, value, what, fix)
    return max(0, math.ceil(value))


@dataclass(frozen=True)
class _Cost:
    name: str
    each: float
    what: str


_cost: contextvars.ContextVar[_Cost | None] = contextvars.ContextVar("dqcad_cost", default=None)


@contextlib.contextmanager
def per_sample(name: str, each: float, what: str) -> Iterator[None]:
    """Declare that every adaptive sample taken inside the block costs ``each`` of limit ``name``.

    A sweep samples its path adaptively; each sample becomes a ring of section points, so the
    sampler must stop at ``triangles / (2 * points)`` samples, not at the ``samples`` limit.

    Parameters
    ----------
    name : str
        A :class:`Limits` attribute (``"triangles"``).
    each : float
        What one sample costs of it (a ring of ``p`` points costs ``2 p`` triangles).
    what : str
        What the cost comes from, for the message (``"the sweep (a section of 720 points)"``).

    Yields
    ------
    None
    """
    getattr(_in_force(), name)  # an unknown name fails here, not later
    token = _cost.set(_Cost(name, max(float(each), 1e-300), what))
    try:
        yield
    finally:
        _cost.reset(token)


def sample_budget(what: str, fix: str) -> tuple[int, Callable[[float], None]]:
    """The most samples one adaptive sampling may take, and the check that refuses more.

    Parameters
    ----------
    what : str
        What is sampled (``"adaptive sampling of the curve at chordal tolerance 1e-09 mm"``).
    fix : str
        How to need fewer samples.

    Returns
    -------
    budget : int
        The ``samples`` limit, or less when a :func:`per_sample` cost is in force.
    refuse : callable (estimate) -> None
        Raises the :class:`~dqcad.errors.InputError` for an estimated count over the budget,
        naming the estimate, the limit that binds and how to raise it; a no-op under it.
    """
    budget = float(_in_force().samples)
    cost = _cost.get()
    if cost is not None:
        budget = min(budget, getattr(_current, cost.name) / cost.each)

    def refuse(estimate: float) -> None:
        if estimate <= budget:
            return
        if estimate != estimate:  # NaN: the errors themselves could not be measured
            raise InputError(
                f"{what}: the sampling errors are not finite numbers (coordinates or the "
                "section's extent overflow float64); check the frames, scales and extent"
            )
        if cost is not None and getattr(_current, cost.name) / cost.each < _current.samples:
            check_limit(
                cost.name,
                estimate * cost.each,
                f"{what}, {_show(math.ceil(estimate))} samples for {cost.what},",
                fix,
            )
        check_limit("samples", math.ceil(estimate), what, fix)

    return max(2, int(budget)), refuse


#: How a size of each limit reads in a message ("needs 1,000 items").
_NOUNS = {"count": "items (copies or sets)", "matrix": "matrix entries"}


def _show(value: float) -> str:
    if isinstance(value, float) and (not value.is_integer() or abs(value) >= 1e15):
        return f"{value:.4g}"
    if value != value or value in (float("inf"), float("-inf")):
        return str(value)
    return f"{int(value):,}"
