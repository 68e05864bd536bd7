"""Design-space sampling: parameter sets from a model's ``Param`` bounds (``dqcad sample``).

Three ways to pick values, which combine as a product (every grid point with every sample):

* a grid, ``name=LO:HI:N`` (N evenly spaced values, both ends included) or ``name=A,B,C``;
* ``random`` N: each varied parameter drawn uniformly within its bounds;
* ``lhs`` N: a Latin hypercube of N samples (each parameter's range cut into N equal strata,
  one sample in each, the strata paired at random), which covers every range evenly with few
  samples.

Random and Latin hypercube sampling vary every ``int`` and ``float`` parameter (and pick among
the choices of a ``bool``, ``Literal`` or ``Enum`` one) that is neither on the grid nor fixed;
a varied number needs both bounds (``Param(min=..., max=...)``, ``gt``/``lt``, or a ``range``
given here). Sets are written in the OpenSCAD customizer format that ``dqcad build --params``
reads, values as strings as OpenSCAD writes them.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from dqcad.errors import InputError
from dqcad.files import write_atomic
from dqcad.limits import count as limit_count
from dqcad.models import Model
from dqcad.models.values import jsonable, parse_assignment

__all__ = ["format_sets", "sample_sets", "write_sets"]


def sample_sets(
    model: Model,
    *,
    grid: Sequence[str] = (),
    random: int = 0,
    lhs: int = 0,
    seed: int = 0,
    ranges: Sequence[str] = (),
    fixed: Sequence[str] = (),
    prefix: str = "set",
) -> dict[str, dict[str, Any]]:
    """Return parameter sets over a model's design space.

    Parameters
    ----------
    model : Model
        The loaded model.
    grid : sequence of str
        ``"name=LO:HI:N"`` or ``"name=A,B,C"`` per gridded parameter.
    random : int, optional
        Random samples (uniform within the bounds).
    lhs : int, optional
        Latin hypercube samples (not together with ``random``).
    seed : int, optional
        Seed of the random generator (the same seed gives the same sets).
    ranges : sequence of str
        ``"name=LO:HI"``: the range to sample a parameter in (inside its own bounds).
    fixed : sequence of str
        ``"name=VALUE"``: values every set takes (not varied).
    prefix : str, optional
        Set names are ``PREFIX0001``, ``PREFIX0002``, ...

    Returns
    -------
    dict of str to dict
        Set name to its parameter values (native values, checked against the model).

    Raises
    ------
    InputError
        A malformed or unknown specification, ``random`` with ``lhs``, a varied parameter
        without a bound (the message says which bound to add and where), a value out of its
        bounds, or nothing to sample.
    """
    if random < 0 or lhs < 0:
        raise InputError(f"expected sample counts >= 0, got random={random}, lhs={lhs}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"expected a whole number >= 0 as the --seed, got {seed!r}")
    if random and lhs:
        raise InputError("expected --random or --lhs, not both; pick one sampling mode")
    values_fixed = model.resolve({}, list(fixed))
    fixed_names = [parse_assignment(text)[0] for text in fixed]
    points = _grid_points(model, grid)
    gridded = {name for name, _ in _split_all(grid)}
    count = random or lhs
    fix = "ask for fewer sets (split the design space over several runs)"
    what = f"--{'random' if random else 'lhs'} {count} over {len(points):,} grid points"
    limit_count("count", len(points) * count, what, fix)
    samples: list[dict[str, Any]] = [{}]
    if count:
        varied = [
            p for p in model.parameters
            if p.name not in gridded and p.name not in fixed_names and _sampleable(p)
        ]  # fmt: skip
        if not varied:
            raise InputError(
                f"nothing to sample: every parameter of {model.path.name} is fixed, on the grid "
                "or not a number or choice"
            )
        bounds = _ranges(model, ranges)
        rng = np.random.default_rng(seed)
        columns = {}
        for p in varied:
            u = (rng.permutation(count) + rng.random(count)) / count if lhs else rng.random(count)
            columns[p.name] = [_value_at(p, t, bounds.get(p.name), model) for t in u]
        samples = [{name: column[i] for name, column in columns.items()} for i in range(count)]
    elif ranges:
        raise InputError("--range sets where --random or --lhs samples; add one of them")
    if not grid and not count:
        raise InputError("expected --grid, --random or --lhs: nothing says which sets to make")
    chosen = {name: values_fixed[name] for name in fixed_names}
    sets: dict[str, dict[str, Any]] = {}
    total = len(points) * len(samples)
    width = max(4, len(str(total)))
    for point in points:
        for sample in samples:
            name = f"{prefix}{len(sets) + 1:0{width}d}"
            values = {**chosen, **point, **sample}
            try:
                model.resolve(values)
            except InputError as exc:
                raise InputError(f"parameter set {name} ({_show(values)}): {exc}") from None
            sets[name] = values
    return sets


def format_sets(sets: Mapping[str, Mapping[str, Any]]) -> str:
    """Return sets as an OpenSCAD customizer file (values as strings, as OpenSCAD writes them).

    Parameters
    ----------
    sets : mapping of str to mapping

    Returns
    -------
    str
        ``{"parameterSets": {...}, "fileFormatVersion": "1"}`` as indented JSON text.
    """
    data = {
        "parameterSets": {
            name: {key: _as_text(value) for key, value in values.items()}
            for name, values in sets.items()
        },
        "fileFormatVersion": "1",
    }
    return json.dumps(data, indent=2) + "\n"


def write_sets(sets: Mapping[str, Mapping[str, Any]], path: str | os.PathLike[str]) -> None:
    """Write sets to a parameter-set file atomically (see :func:`format_sets`).

    Parameters
    ----------
    sets : mapping of str to mapping
    path : str or os.PathLike
        The ``.json`` file; its folder must exist.

    Raises
    ------
    ExportError
        When the file cannot be written.
    """
    write_atomic(path, format_sets(sets).encode("utf-8"))


def _as_text(value: Any) -> str:
    value = jsonable(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.12g}"
    if isinstance(value, list):
        return json.dumps(value)
    return str(value)


def _show(values: Mapping[str, Any]) -> str:
    return ", ".join(f"{k}={_as_text(v)}" for k, v in values.items())


def _split(text: str, what: str) -> tuple[str, str]:
    name, sep, spec = text.partition("=")
    if not sep or not name.strip().isidentifier() or not spec.strip():
        raise InputError(f"expected {what}, got {text!r}")
    return name.strip(), spec.strip()


def _split_all(grid: Sequence[str]) -> list[tuple[str, str]]:
    return [_split(text, "--grid NAME=LO:HI:N or NAME=A,B,C") for text in grid]


def _grid_points(model: Model, grid: Sequence[str]) -> list[dict[str, Any]]:
    """The product of every gridded parameter's values, the first one varying slowest."""
    points: list[dict[str, Any]] = [{}]
    seen: set[str] = set()
    for name, spec in _split_all(grid):
        param = model.parameter(name)
        if name in seen:
            raise InputError(f"--grid gives {name} twice; give each parameter one grid")
        seen.add(name)
        pieces = spec.split(":")
        if len(pieces) == 3 and param.kind in ("int", "float"):
            try:
                lo, hi, n = float(pieces[0]), float(pieces[1]), int(pieces[2])
            except ValueError:
                raise InputError(
                    f"expected --grid {name}=LO:HI:N with numbers and a whole N, got {spec!r}"
                ) from None
            if n < 1 or (n == 1 and lo != hi):
                raise InputError(f"expected N >= 2 in --grid {name}={spec} (or LO equal to HI)")
            limit_count("count", len(points) * n, f"--grid {name}={spec}", "give a smaller N")
            raw = np.linspace(lo, hi, n)
            values = (
                [int(round(v)) for v in raw]
                if param.kind == "int"
                else [float(f"{v:.12g}") for v in raw]
            )
            values = list(dict.fromkeys(values))
        else:
            try:
                values = [param.parse(piece) for piece in spec.split(",")]
            except InputError as exc:
                raise InputError(
                    f"expected --grid {name}=LO:HI:N or {name}=A,B,C, got {spec!r} ({exc})"
                ) from None
        limit_count("count", len(points) * len(values), f"--grid {name}={spec}", "give fewer")
        points = [{**p, name: v} for p in points for v in values]
    return points


def _sampleable(param: Any) -> bool:
    return param.kind in ("int", "float", "bool") or param.choices is not None


def _ranges(model: Model, ranges: Sequence[str]) -> dict[str, tuple[float, float]]:
    out = {}
    for text in ranges:
        name, spec = _split(text, "--range NAME=LO:HI")
        model.parameter(name)
        try:
            lo, hi = (float(v) for v in spec.split(":"))
        except ValueError:
            raise InputError(
                f"expected --range {name}=LO:HI with two numbers, got {spec!r}"
            ) from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise InputError(f"expected finite LO <= HI in --range {name}={spec}")
        out[name] = (lo, hi)
    return out


def _value_at(param: Any, t: float, given: tuple[float, float] | None, model: Model) -> Any:
    """The value at fraction ``t`` in [0, 1) of a parameter's range (or of its choices)."""
    if param.choices is not None or param.kind == "bool":
        choices = param.choices if param.choices is not None else (False, True)
        return choices[min(int(t * len(choices)), len(choices) - 1)]
    low = param.gt if param.gt is not None else param.min
    high = param.lt if param.lt is not None else param.max
    if given is not None:
        low, high = given
    for bound, word, key in ((low, "lower", "min"), (high, "upper", "max")):
        if bound is None:
            raise InputError(
                f"random and Latin hypercube sampling vary {param.name}, which has no {word} "
                f"bound: add {key}=... to its Param(...) in {model.path.name}, or pass "
                f"--range {param.name}=LO:HI, or fix it with -P {param.name}=VALUE"
            )
    assert low is not None and high is not None
    if param.kind == "int":
        first = math.ceil(low) + (1 if param.gt is not None and float(low).is_integer() else 0)
        last = math.floor(high) - (1 if param.lt is not None and float(high).is_integer() else 0)
        if first > last:
            raise InputError(f"{param.name}: no whole number lies in its range [{low}, {high}]")
        return first + min(int(t * (last - first + 1)), last - first)
    value = float(f"{low + t * (high - low):.12g}")
    if param.gt is not None and value <= param.gt:
        value = float(np.nextafter(param.gt, math.inf))
    if param.lt is not None and value >= param.lt:
        value = float(np.nextafter(param.lt, -math.inf))
    return value
