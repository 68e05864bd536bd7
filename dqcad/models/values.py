"""Parsing parameter values: command-line texts, JSON values, and showing them back."""

from __future__ import annotations

import contextlib
import enum
import json
import math
from collections.abc import Mapping
from typing import Any

from dqcad.errors import InputError

_TRUE = {"true", "yes", "on", "1"}
_FALSE = {"false", "no", "off", "0"}


def parse_scalar(kind: str, text: str, name: str) -> Any:
    """Parse one scalar of ``kind`` from text, raising InputError naming the parameter."""
    stripped = text.strip()
    if kind == "str":
        return _unquoted(text)
    if kind == "bool":
        low = stripped.lower()
        if low in _TRUE:
            return True
        if low in _FALSE:
            return False
        raise InputError(f"parameter '{name}': expected true or false, got {text!r}")
    if kind == "int":
        with contextlib.suppress(ValueError):
            return int(stripped)  # exact: 9007199254740993 does not pass through a float
    try:
        number = float(stripped)
    except ValueError:
        raise InputError(
            f"parameter '{name}': expected {article(kind)} {kind}, got {text!r}"
        ) from None
    if not math.isfinite(number):
        raise InputError(f"parameter '{name}': expected a finite {kind}, got {text!r}")
    if kind == "int":
        if not number.is_integer():
            raise InputError(f"parameter '{name}': expected an int, got {text!r}")
        return int(number)
    return number


def _unquoted(text: str) -> str:
    """A string given in double quotes as OpenSCAD's ``-D`` wants it, without them."""
    stripped = text.strip()
    if len(stripped) >= 2 and stripped[0] == stripped[-1] == '"':
        with contextlib.suppress(ValueError):
            value = json.loads(stripped)
            if isinstance(value, str):
                return value
    return text


def article(kind: str | None) -> str:
    """The indefinite article of a type name: ``an int``, ``a float``."""
    return "an" if kind == "int" else "a"


def show_value(value: Any) -> str:
    """A value as users write it: enums by name, ``true``/``false``, lists in brackets."""
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple | list):
        return "[" + ", ".join(show_value(v) for v in value) + "]"
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return f"{value:.1f}"
    if isinstance(value, str):
        return repr(value)
    return str(value)


def jsonable(value: Any) -> Any:
    """A parameter value in JSON form: enums by name, tuples as lists."""
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, tuple | list):
        return [jsonable(v) for v in value]
    return value


def parse_assignment(text: str) -> tuple[str, str]:
    """Split ``name=value`` into its parts, or raise InputError."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name.isidentifier():
        raise InputError(f"expected -P name=value, got {text!r}")
    return name, value


def parameters_to_json(values: Mapping[str, Any]) -> dict[str, Any]:
    """Return resolved parameter values in JSON form (enums by name, tuples as lists)."""
    return {name: jsonable(value) for name, value in values.items()}
