"""One home for dqcad's size limits: every allocation that grows with its input consults them.

A limit turns an input that would exhaust memory (a sphere of radius 1e12 asking for 15 M
segments, ``samples=10**7``, a 1 GB zip bomb in a 3MF) into an :class:`~dqcad.errors.InputError`
raised *before* anything is allocated, naming what was asked for, the limit, and how to raise
it. The defaults are generous (a part with tens of millions of triangles passes); change them
for a block with :func:`limits`, for the process with :func:`set_limits`, or for a command
with the environment variable ``DQCAD_LIMITS="triangles=2e8,zip_ratio=500"``::

    with dqcad.limits(triangles=200_000_000):
        big.export("big.stl")
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
from collections.abc import Iterator
from dataclasses import dataclass

from dqcad.errors import InputError

__all__ = ["Limits", "check_limit", "get_limits", "limits", "set_limits"]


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
        Samples of one curve or surface (per direction).
    count : int
        Copies in one pattern, items in one batch.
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
    return Limits(**changes)  # type: ignore[arg-type]


_current = _from_environment()


def get_limits() -> Limits:
    """Return the limits in force.

    Returns
    -------
    Limits
    """
    return _current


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
    limit = getattr(_current, name)
    if not value <= limit:  # also NaN
        hint = f"{fix}; or, if the size is intended, " if fix else "if the size is intended, "
        raise InputError(
            f"{what} needs {_show(value)} {name.replace('_', ' ')}, more than the limit of "
            f"{_show(limit)}: {hint}raise it with dqcad.limits({name}=...) or the environment "
            f"variable DQCAD_LIMITS={name}=..."
        )


def _show(value: float) -> str:
    if isinstance(value, float) and not value.is_integer():
        return f"{value:.4g}"
    if value != value or value in (float("inf"), float("-inf")):
        return str(value)
    return f"{int(value):,}"
