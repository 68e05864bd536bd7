"""The batch manifest: one JSON line per set (``--manifest out/manifest.jsonl``).

Each line holds the set's name, parameters, outputs (with their measures), the totals over its
parts (volume, area, the union of bounding boxes, validity), its times, whether it came from
the build cache, and its error. The layout is published as a JSON Schema in
``docs/manifest.schema.json``; ``"manifest": 1`` names its version.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from typing import Any

from dqcad.batch.runner import BatchResult
from dqcad.files import write_atomic

__all__ = ["MANIFEST_VERSION", "manifest_line", "write_manifest"]

#: The layout version written in every line.
MANIFEST_VERSION = 1


def manifest_line(result: BatchResult, model: str | os.PathLike[str]) -> dict[str, Any]:
    """Return one set's manifest entry as a JSON-ready dict.

    Parameters
    ----------
    result : BatchResult
        The set's record and cache flag.
    model : str or os.PathLike
        The model file (recorded as given).

    Returns
    -------
    dict
        Keys ``manifest``, ``model``, ``set``, ``ok``, ``cache_hit``, ``parameters``,
        ``outputs``, ``volume`` (mm^3), ``area`` (mm^2), ``bounding_box`` (``{"min": [x, y,
        z], "max": [...]}`` mm), ``valid``, ``time`` and ``build_time`` (s), ``error`` and
        ``error_type``; measures are null when the set failed.
    """
    record = result.record
    parts: dict[str, Any] = {}
    for out in record.outputs:  # one part may be written in several formats: count it once
        if out.measured:
            parts.setdefault(out.part, out)
    measured = list(parts.values())
    box = None
    if measured:
        box = {
            "min": [min(o.bounding_box["min"][k] for o in measured) for k in range(3)],
            "max": [max(o.bounding_box["max"][k] for o in measured) for k in range(3)],
        }
    return {
        "manifest": MANIFEST_VERSION,
        "model": os.fspath(model),
        "set": record.set,
        "ok": record.ok,
        "cache_hit": result.cache_hit,
        "parameters": record.parameters,
        "outputs": [o.to_json() for o in record.outputs],
        "volume": sum(o.volume for o in measured) if measured else None,
        "area": sum(o.area for o in measured) if measured else None,
        "bounding_box": box,
        "valid": all(o.valid for o in measured) if measured else None,
        "time": record.time,
        "build_time": record.build_time,
        "error": record.error,
        "error_type": record.error_type,
    }


def write_manifest(
    path: str | os.PathLike[str], results: Iterable[BatchResult], model: str | os.PathLike[str]
) -> None:
    """Write the manifest of a batch atomically: one JSON line per set, in the given order.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.jsonl`` file; its folder must exist.
    results : iterable of BatchResult
    model : str or os.PathLike
        The model file.

    Raises
    ------
    ExportError
        When the file cannot be written (an existing one is left as it was).
    """
    lines = [json.dumps(manifest_line(r, model), sort_keys=False) + "\n" for r in results]
    write_atomic(path, "".join(lines).encode("utf-8"))
