"""Parameter-set files in the OpenSCAD customizer format."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

from dqcad.errors import InputError

#: The deepest nesting of brackets a parameter-set file may have (it needs four or five).
MAX_NESTING = 64


def _nesting(text: str) -> int:
    """The deepest nesting of JSON brackets outside strings (counted without recursion)."""
    depth = deepest = 0
    quoted = escaped = False
    for char in text:
        if quoted:
            if escaped:
                escaped = False
            elif char == "\\":
                escaped = True
            elif char == '"':
                quoted = False
        elif char == '"':
            quoted = True
        elif char in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif char in "]}":
            depth -= 1
    return deepest


def load_parameter_sets(path: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """Read an OpenSCAD-customizer style parameter-set file.

    The file is JSON: ``{"parameterSets": {"set name": {"param": value, ...}, ...},
    "fileFormatVersion": "1"}``. Values may be strings (as OpenSCAD writes them) or JSON values;
    they are checked against a model by :meth:`Model.resolve`.

    Returns
    -------
    dict
        Set name to its parameter values, in file order.

    Raises
    ------
    InputError
        When the file is missing, is not JSON or does not have that layout.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read parameter file {path}: {exc.strerror or exc}") from None

    def unique(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        keys = [key for key, _ in pairs]
        for key in keys:
            if keys.count(key) > 1:  # json.loads would keep the last one silently
                raise InputError(
                    f"{path}: key {key!r} appears {keys.count(key)} times in one object; "
                    "expected each parameter set and each parameter once"
                )
        return dict(pairs)

    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise InputError(
            f"{path}:{line}: expected UTF-8 text, got the byte {raw[exc.start]:#04x} at offset "
            f"{exc.start}; save the file as UTF-8"
        ) from None
    depth = _nesting(text)
    if depth > MAX_NESTING:
        raise InputError(
            f"{path}: JSON nests {depth} levels deep; a parameter-set file needs at most "
            f"{MAX_NESTING} (sets, values, lists)"
        )
    try:
        data = json.loads(text, object_pairs_hook=unique)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}:{exc.lineno}: not valid JSON: {exc.msg}") from None
    except RecursionError:  # pragma: no cover - _nesting bounds the depth first
        raise InputError(f"{path}: JSON nests too deep") from None
    expected = '{"parameterSets": {"name": {...}}, "fileFormatVersion": "1"}'
    if not isinstance(data, dict) or not isinstance(data.get("parameterSets"), dict):
        raise InputError(f"{path}: expected a JSON object like {expected}")
    version = data.get("fileFormatVersion", "1")
    if str(version) != "1":
        raise InputError(f'{path}: expected fileFormatVersion "1", got {version!r}')
    sets = data["parameterSets"]
    if not sets:
        raise InputError(f"{path}: parameterSets is empty; expected at least one set")
    for name, values in sets.items():
        if not isinstance(values, dict):
            raise InputError(
                f"{path}: parameter set {name!r} must be an object of values, "
                f"got {type(values).__name__}"
            )
        # '.' and '..' are refused where a name becomes a file name (sets and parts alike)
        unsafe = len(name.encode("utf-8")) > 200
        if not name or unsafe or not re.fullmatch(r"[^/\\\x00-\x1f]+", name):
            raise InputError(
                f"{path}: parameter set name {name!r} cannot be used in a file name; expected "
                "1 to 200 bytes without '/', '\\' or control characters"
            )
    return {str(k): dict(v) for k, v in sets.items()}
