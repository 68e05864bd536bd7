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

    Parameters
    ----------
    exc : BaseException
        What the model script raised (a ``SyntaxError`` points at its own line).
    path : pathlib.Path or str
        The model file.

    Returns
    -------
    ModelError
        To be raised ``from exc``; an exception that left dqcad's own code as a non-dqcad
        error also says that it is a bug in dqcad.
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
    lines += _called_from(frames[:-1])
    text = exc.msg if isinstance(exc, SyntaxError) else str(exc)
    lines.append(f"{type(exc).__name__}: {text}" if text else type(exc).__name__)
    if isinstance(exc, RecursionError):
        lines.append(
            "(a function calls itself without end: check the recursion's stopping condition)"
        )
    inner = None if isinstance(exc, RecursionError) and frames else _internal_frame(exc)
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


#: At most this many "called from" lines; deeper call chains keep their ends.
_CALLERS_SHOWN = 12


def _called_from(frames: list[traceback.FrameSummary]) -> list[str]:
    """The "called from" lines, innermost first: repeats folded, long chains cut in the middle."""
    runs: list[list] = []  # [line, name, count]
    for outer in reversed(frames):
        if runs and runs[-1][:2] == [outer.lineno, outer.name]:
            runs[-1][2] += 1
        else:
            runs.append([outer.lineno, outer.name, 1])
    lines = [
        f"  called from line {lineno} in {name}()" + (f" ({count} times)" if count > 1 else "")
        for lineno, name, count in runs
    ]
    if len(lines) > _CALLERS_SHOWN:
        half = _CALLERS_SHOWN // 2
        hidden = len(lines) - 2 * half
        lines = [*lines[:half], f"  ... {hidden} more callers ...", *lines[-half:]]
    return lines


def exit_error(exc: SystemExit, path: Path | str, where: str) -> ModelError:
    """The ModelError for a model that called ``sys.exit()`` (or raised SystemExit) in ``where``.

    Leaving the process is never a model's result: a build that exits would otherwise report
    success (status 0) without writing anything.

    Parameters
    ----------
    exc : SystemExit
        What the model raised.
    path : pathlib.Path or str
        The model script, shown with the line that exited when the traceback has it.
    where : str
        What was running (``"build()"``, ``"loading the module"``).

    Returns
    -------
    ModelError
        To raise in place of the SystemExit.
    """
    shown = _display_path(Path(path))
    resolved = Path(path).resolve()
    frames = [
        f for f in traceback.extract_tb(exc.__traceback__) if _same_file(f.filename, resolved)
    ]
    if frames:
        shown += f":{frames[-1].lineno}"
    code = exc.code
    detail = "" if code is None else f" with {code!r}"
    return ModelError(
        f"{shown}: the model called sys.exit(){detail} (SystemExit) in {where}; a model must "
        "not exit: return a dqcad Body from build(), or raise an exception to report a failure"
    )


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
