"""Writing a record's output bytes: to local files, or to fsspec URLs (``s3://``, ``file://``).

An output template with a protocol (``PROTOCOL://...``) is an fsspec URL: a worker of a cluster
writes it directly, so the client never holds the bytes. A local ``file://`` URL is written
atomically like any file (:mod:`dqcad.files`); on an object store each output is one ``PUT``,
which stores the whole object or nothing. Outputs are written only after every output of the
set was built, so a failing set writes none.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from dqcad.errors import ExportError, InputError
from dqcad.pipeline import BuildRecord, save_outputs

__all__ = ["check_templates", "is_url", "save_record", "strip_data"]

_URL = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]*://")


def is_url(name: str) -> bool:
    """Return whether an output name is an fsspec URL (``PROTOCOL://...``).

    Parameters
    ----------
    name : str

    Returns
    -------
    bool
    """
    return bool(_URL.match(name))


def check_templates(outputs: Sequence[str]) -> bool:
    """Return whether the output templates are URLs; all or none of them must be.

    Parameters
    ----------
    outputs : sequence of str

    Returns
    -------
    bool

    Raises
    ------
    InputError
        When some outputs are URLs and others are local files.
    """
    kinds = {is_url(name) for name in outputs}
    if len(kinds) > 1:
        raise InputError(
            f"expected all outputs to be local files or all to be URLs, got {list(outputs)}"
        )
    return kinds == {True}


def save_record(record: BuildRecord) -> BuildRecord:
    """Write every output's ``data`` (files or URLs) and return the record without the data.

    Parameters
    ----------
    record : BuildRecord
        ``ok``, every output with ``data``.

    Returns
    -------
    BuildRecord

    Raises
    ------
    ExportError
        When an output cannot be written (for files: then none is).
    InputError
        When the dqcad[dask] extra (fsspec) is missing for a URL.
    """
    if record.outputs and is_url(record.outputs[0].path):
        _save_urls(record)
    else:
        save_outputs(record)
    return strip_data(record)


def strip_data(record: BuildRecord) -> BuildRecord:
    """Return the record with its outputs' ``data`` and ``bodies`` dropped (plain and small).

    Parameters
    ----------
    record : BuildRecord

    Returns
    -------
    BuildRecord
    """
    outputs = tuple(replace(o, data=None) for o in record.outputs)
    return replace(record, outputs=outputs, bodies={})


def _save_urls(record: BuildRecord) -> None:
    try:
        import fsspec
    except ImportError:
        raise InputError("an output URL needs fsspec: pip install 'dqcad[dask]'") from None
    local: list[tuple[Path, bytes]] = []
    remote = []
    for out in record.outputs:
        fs, path = fsspec.core.url_to_fs(out.path)
        protocols = (fs.protocol,) if isinstance(fs.protocol, str) else tuple(fs.protocol)
        if "file" in protocols or "local" in protocols:
            local.append((Path(path), out.data or b""))
        else:
            remote.append((fs, path, out.data or b"", out.path))
    if local:
        from dqcad.files import atomic_paths

        with atomic_paths([p for p, _ in local]) as temporaries:
            for temporary, (_, data) in zip(temporaries, local, strict=True):
                temporary.write_bytes(data)
    for fs, path, data, url in remote:
        try:
            parent = os.path.dirname(path)
            if parent:
                fs.makedirs(parent, exist_ok=True)
            fs.pipe_file(path, data)
        except Exception as exc:
            raise ExportError(f"cannot write {url}: {type(exc).__name__}: {exc}") from None
