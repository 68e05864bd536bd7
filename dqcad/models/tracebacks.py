"""Mapping an exception raised by a model script to a ModelError at the model's own line."""

from __future__ import annotations

import os
import traceback
from pathlib import Path

from dqcad.errors import DqcadError, ModelError


def model_error(exc: BaseException, path: Path | str) -> ModelError:
    """Turn an exception raised by a model script into a ModelError naming its file and line.

    The location is the innermost traceback frame inside the model file, so an error raised deep
    in dqcad is reported at the model line that called it; outer model frames are listed as
    "called from". The original exception is kept as ``__cause__`` and in ``original``;
    ``filename`` and ``lineno`` hold the location.
    """
    shown = _display_path(Path(path))
    resolved = Path(path).resolve()
    lineno, source = None, None
    frames: list[traceback.FrameSummary] = []
    if isinstance(exc, SyntaxError) and exc.filename and _same_file(exc.filename, resolved):
        lineno, source = exc.lineno, (exc.text or "").strip() or None
    else:
        frames = [
            f for f in traceback.extract_tb(exc.__traceback__) if _same_file(f.filename, resolved)
        ]
        if frames:
            lineno, source = frames[-1].lineno, frames[-1].line
    where = shown + (f":{lineno}" if lineno else "")
    if frames and frames[-1].name != "<module>":
        where += f" in {frames[-1].name}()"
    lines = [where]
    if source:
        lines.append(f"    {source.strip()}")
    for outer in reversed(frames[:-1]):
        lines.append(f"  called from line {outer.lineno} in {outer.name}()")
    text = exc.msg if isinstance(exc, SyntaxError) else str(exc)
    lines.append(f"{type(exc).__name__}: {text}" if text else type(exc).__name__)
    inner = _internal_frame(exc)
    if inner is not None:
        lines.append(
            f"(raised inside dqcad at {inner}: this is a bug in dqcad, not in the model; "
            "please report it with the output of --debug)"
        )
    error = ModelError("\n".join(lines))
    error.filename = str(resolved)  # type: ignore[attr-defined]
    error.lineno = lineno  # type: ignore[attr-defined]
    error.original = exc  # type: ignore[attr-defined]
    return error


def _internal_frame(exc: BaseException) -> str | None:
    """Where a non-dqcad exception left dqcad's own code, or None when it did not."""
    if isinstance(exc, DqcadError | SyntaxError) or exc.__traceback__ is None:
        return None
    package = Path(__file__).resolve().parents[1]  # the dqcad package
    last = traceback.extract_tb(exc.__traceback__)[-1]
    try:
        where = Path(last.filename).resolve().relative_to(package)
    except (OSError, ValueError):
        return None
    return f"dqcad/{where.as_posix()}:{last.lineno} in {last.name}()"


def _same_file(a: str | None, b: Path) -> bool:
    if not a:
        return False
    try:
        return Path(a).resolve() == b
    except OSError:
        return False


def _display_path(path: Path) -> str:
    """The path as the user gave it when relative and inside the working directory."""
    if not path.is_absolute():
        text = os.path.normpath(str(path))
        if not text.startswith(".."):
            return text
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return str(path)
    return rel if not rel.startswith("..") else str(path.resolve())
