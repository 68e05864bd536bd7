"""The content-addressed build cache: a set that was built before is read, not rebuilt.

A set's key is the SHA-256 of everything that decides its output files: the model's source and
the local modules it imports (:class:`~dqcad.batch.sources.ModelSources`), the resolved
parameter values, the chordal and angular tolerances, the parts asked for, the output file names
(their suffix picks the format; STEP files carry their name inside) and dqcad's version. An
entry is a folder ``v1/KE/KEY/`` holding ``record.json`` (the build record with the measures
and each file's SHA-256) and one file per output, all written at once (:mod:`dqcad.files`).
``record.json`` carries a ``seal``, the SHA-256 of the rest of the record (measures, files and
their hashes) with the entry's key: an output or a record changed after it was stored (a volume
edited by hand, a truncated file) does not match, and the entry is a miss with a
:class:`CacheWarning` (the set is rebuilt and the entry rewritten). Only successful builds are
stored.

The folder is ``$DQCAD_CACHE_DIR``, else ``$XDG_CACHE_HOME/dqcad``, else ``~/.cache/dqcad``.
The key covers Python sources only: a model whose build() reads other files (a DXF, an image)
should be built with ``--no-cache`` when those change.
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from dqcad.batch.sources import ModelSources
from dqcad.errors import ExportError
from dqcad.files import atomic_paths
from dqcad.pipeline import BuildRecord, OutputRecord

__all__ = ["BuildCache", "CacheWarning", "default_cache_dir"]


class CacheWarning(UserWarning):
    """A build cache entry did not match its seal or its files: it was ignored and rebuilt."""


_LAYOUT = "v1"


def default_cache_dir() -> Path:
    """Return the cache folder: ``$DQCAD_CACHE_DIR``, ``$XDG_CACHE_HOME/dqcad`` or ``~/.cache``.

    Returns
    -------
    pathlib.Path
    """
    if os.environ.get("DQCAD_CACHE_DIR"):
        return Path(os.environ["DQCAD_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "dqcad"


class BuildCache:
    """Build records and output bytes stored by content key in a folder.

    Parameters
    ----------
    folder : str or os.PathLike, optional
        Where entries live (created on the first store); :func:`default_cache_dir` by default.
    """

    def __init__(self, folder: str | os.PathLike[str] | None = None):
        self.folder = Path(folder) if folder is not None else default_cache_dir()

    def __repr__(self) -> str:
        return f"BuildCache({str(self.folder)!r})"

    @staticmethod
    def key(
        sources: ModelSources,
        parameters: Mapping[str, Any],
        outputs: Sequence[str],
        *,
        tolerance: tuple[float, float],
        parts: Sequence[str] | None = None,
    ) -> str:
        """Return the key of one set's build.

        Parameters
        ----------
        sources : ModelSources
            The model and its local modules.
        parameters : mapping
            The resolved parameter values in JSON form (``BuildRecord.parameters``).
        outputs : sequence of str
            The set's output names with ``{set}`` expanded (only the file names count, not
            their folders).
        tolerance : (float, float)
            The chordal (mm) and angular (degrees) tolerances in force.
        parts : sequence of str, optional
            The parts asked for (None: all).

        Returns
        -------
        str
            64 hex digits.
        """
        text = json.dumps(
            {
                "layout": _LAYOUT,
                "dqcad": _version(),
                "sources": sources.digest,
                "parameters": parameters,
                "outputs": [Path(name).name for name in outputs],
                "tolerance": list(tolerance),
                "parts": None if parts is None else list(parts),
            },
            sort_keys=True,
            separators=(",", ":"),
        )
        return hashlib.sha256(text.encode("utf-8")).hexdigest()

    def _entry(self, key: str) -> Path:
        return self.folder / _LAYOUT / key[:2] / key

    def get(self, key: str, paths: Sequence[str]) -> BuildRecord | None:
        """Return the stored record of ``key`` with each output's data, or None (a miss).

        Parameters
        ----------
        key : str
            From :meth:`key`.
        paths : sequence of str
            This run's output templates (``{set}`` expanded); each stored output is renamed
            to its template with ``{part}`` expanded.

        Returns
        -------
        BuildRecord or None
            ``ok`` with every output's ``data``; None when absent or damaged.
        """
        entry = self._entry(key)
        try:
            stored = json.loads((entry / "record.json").read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            return _damaged(entry, f"its record.json cannot be read ({exc})")
        try:
            if stored.get("seal") != _seal(key, stored):
                return _damaged(entry, "its record.json was changed after it was stored")
            outputs = []
            for item in stored["outputs"]:
                data = (entry / item["file"]).read_bytes()
                if hashlib.sha256(data).hexdigest() != item["sha256"]:
                    return _damaged(entry, f"its file {item['file']} was changed")
                template = paths[item["template"]]
                fields = {k: item.get(k) for k in _MEASURES}
                outputs.append(
                    OutputRecord(
                        template.replace("{part}", item["part"]),
                        item["part"],
                        item["format"],
                        item["time"],
                        **fields,
                        data=data,
                    )  # fmt: skip
                )
        except (OSError, ValueError, KeyError, IndexError, TypeError, AttributeError) as exc:
            return _damaged(entry, f"it is incomplete ({type(exc).__name__}: {exc})")
        return BuildRecord(
            set=stored["set"],
            parameters=stored["parameters"],
            ok=True,
            outputs=tuple(outputs),
            build_time=stored["build_time"],
            time=stored["time"],
        )

    def put(self, key: str, record: BuildRecord, paths: Sequence[str]) -> None:
        """Store a successful record whose outputs carry ``data``, all files at once.

        Parameters
        ----------
        key : str
            From :meth:`key`.
        record : BuildRecord
            ``ok``, every output with ``data``.
        paths : sequence of str
            The output templates (``{set}`` expanded) the record was built with, to note which
            template each output came from.

        Raises
        ------
        ExportError
            When the entry cannot be written; nothing of it is left.
        """
        if not record.ok or any(o.data is None for o in record.outputs):
            return
        entry = self._entry(key)
        try:
            entry.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ExportError(
                f"cannot write the build cache in {self.folder}: {exc.strerror or exc}; "
                "set DQCAD_CACHE_DIR to a writable folder or pass --no-cache"
            ) from None
        items = []
        for index, out in enumerate(record.outputs):
            template = _template_of(out, paths)
            item = {
                "file": f"{index}.{out.format}",
                "template": template,
                "part": out.part,
                "format": out.format,
                "time": out.time,
                "sha256": hashlib.sha256(out.data or b"").hexdigest(),
            }
            item.update({k: getattr(out, k) for k in _MEASURES})
            items.append(item)
        summary = replace(record, outputs=()).to_json()
        summary["outputs"] = items
        summary = json.loads(json.dumps(summary))  # as get() will read it back
        summary["seal"] = _seal(key, summary)
        text = json.dumps(summary, indent=1).encode("utf-8")
        files = [entry / item["file"] for item in items] + [entry / "record.json"]
        with atomic_paths(files) as temporaries:
            for temporary, out in zip(temporaries, record.outputs, strict=False):
                temporary.write_bytes(out.data or b"")
            temporaries[-1].write_bytes(text)


def _seal(key: str, stored: Mapping[str, Any]) -> str:
    """SHA-256 of a stored record (all but its seal) with its key, in canonical JSON."""
    body = {k: v for k, v in stored.items() if k != "seal"}
    text = json.dumps([key, body], sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _damaged(entry: Path, why: str) -> None:
    """Warn that a cache entry is ignored (a miss: the set is rebuilt and the entry rewritten)."""
    warnings.warn(
        f"ignoring the build cache entry {entry}: {why}; the set is rebuilt and the entry "
        "rewritten",
        CacheWarning,
        stacklevel=3,
    )
    return None


def _version() -> str:
    """dqcad's installed version (the package's metadata; this layer sits below ``dqcad``)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("dqcad")
    except PackageNotFoundError:
        return "unknown"


_MEASURES = ("volume", "area", "bounding_box", "triangles", "valid", "watertight")


def _template_of(out: OutputRecord, paths: Sequence[str]) -> int:
    """The index of the template that expands to ``out.path`` for its part."""
    for index, template in enumerate(paths):
        if template.replace("{part}", out.part) == out.path:
            return index
    raise ValueError(f"output {out.path} matches none of the templates {list(paths)}")
