"""Shared pieces of the command line: exit codes, error reports, progress, output names."""

from __future__ import annotations

import argparse
import os
import sys
import threading
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO

from dqcad.errors import DqcadError, ModelError
from dqcad.files import Terminated
from dqcad.tolerances import CHORDAL_TOLERANCE

EXIT_OK = 0
EXIT_FAILURE = 1  # the model, the geometry or a file write failed
EXIT_USAGE = 2  # the command line is wrong (argparse uses 2 as well)

PROG = "dqcad"


class UsageError(Exception):
    """The command line asks for something impossible; reported with exit status 2."""


class CommandFailed(Exception):
    """A failure already reported in full (e.g. by a worker); carries the exit status.

    Parameters
    ----------
    message : str
        What failed (already shown in full; this is the summary).
    status : int
        The exit status to return (default 1).
    """

    def __init__(self, message: str, status: int = EXIT_FAILURE):
        super().__init__(message)
        self.status = status


def terminal_columns() -> int:
    """The width for help texts: ``COLUMNS``, else the terminal's, else 80 (as argparse's).

    argparse would ask :func:`shutil.get_terminal_size`, importing :mod:`shutil` and the
    compression modules it loads (about 2 ms) in every command, for a width that only
    ``--help`` uses; this reads the same sources directly.

    Returns
    -------
    int
        Columns, at least 1.
    """
    try:
        columns = int(os.environ["COLUMNS"])
    except (KeyError, ValueError):
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns  # type: ignore[union-attr]
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns if columns > 0 else 80


class HelpFormatter(argparse.HelpFormatter):
    """Wraps one-paragraph descriptions; keeps multi-line example blocks as written.

    Parameters
    ----------
    prog : str
        The program name argparse shows in the usage line.
    """

    def __init__(self, prog: str) -> None:
        super().__init__(prog, max_help_position=30, width=terminal_columns() - 2)

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        if "\n" in text:
            return "".join(indent + line for line in text.splitlines(keepends=True))
        return super()._fill_text(text, width, indent)


def command_parser(
    sub: Any, name: str, *, help: str, description: str, epilog: str, model: bool = True
) -> argparse.ArgumentParser:
    """Register the sub-command ``name`` with dqcad's help layout.

    Parameters
    ----------
    sub : argparse subparsers action
        What ``ArgumentParser.add_subparsers`` returned.
    name : str
        The sub-command.
    help, description, epilog : str
        Its one-line help, the description and the examples block of its ``--help``.
    model : bool
        Add the positional ``MODEL.py`` argument (``args.model``).

    Returns
    -------
    argparse.ArgumentParser
        The sub-command's parser, for its own options.
    """
    parser = sub.add_parser(
        name, help=help, description=description, epilog=epilog, formatter_class=HelpFormatter
    )
    if model:
        parser.add_argument("model", metavar="MODEL.py", help="model script defining build(...)")
    return parser


def add_assignments(parser: argparse.ArgumentParser, help: str) -> None:
    """Add ``-P``/``-D NAME=VALUE`` (repeatable, into ``args.assignments``).

    Parameters
    ----------
    parser : argparse.ArgumentParser
    help : str
        What an assignment does in this sub-command.
    """
    parser.add_argument(
        "-P",
        "-D",
        dest="assignments",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        help=help,
    )


def add_common_options(parser: argparse.ArgumentParser) -> None:
    """Add ``-q`` and ``--debug`` to a sub-command.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        A sub-command's parser; adds ``args.quiet`` and ``args.debug``.
    """
    parser.add_argument(
        "-q", "--quiet", action="store_true", help="no progress or result lines on stderr"
    )
    parser.add_argument(
        "--debug", action="store_true", help="show the full Python traceback of an error"
    )


def add_parameter_options(parser: argparse.ArgumentParser) -> None:
    """Add ``-P``, ``--params``, ``--set``, ``--part`` and ``--tolerance``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        A sub-command's parser; adds ``args.assignments``, ``args.params``, ``args.sets``,
        ``args.parts`` and ``args.tolerance`` (mm).
    """
    add_assignments(
        parser,
        "set a model parameter (repeatable; -D as in OpenSCAD); the value is parsed by "
        "the parameter's type",
    )
    parser.add_argument(
        "--params",
        metavar="FILE.json",
        help="parameter-set file (OpenSCAD customizer format: "
        '{"parameterSets": {"name": {...}}, "fileFormatVersion": "1"})',
    )
    parser.add_argument(
        "--set",
        dest="sets",
        metavar="NAME",
        action="append",
        default=[],
        help="use this set of the --params file (repeatable; default: every set)",
    )
    parser.add_argument(
        "--part",
        dest="parts",
        metavar="NAME",
        action="append",
        default=[],
        help="when build() returns a dict of bodies, use only this part (repeatable)",
    )
    parser.add_argument(
        "--tolerance",
        metavar="MM",
        type=positive_float,
        help="chordal tolerance in mm for sampling curves and surfaces "
        f"(default {CHORDAL_TOLERANCE})",
    )


#: Longest --timeout accepted (about 115 days; the clocks behind it overflow far beyond).
MAX_TIMEOUT = 1e7


def timeout_seconds(text: str) -> float:
    """argparse type: a time limit in seconds, > 0 and at most :data:`MAX_TIMEOUT`.

    Parameters
    ----------
    text : str
        The option's value.

    Returns
    -------
    float
        Seconds.

    Raises
    ------
    argparse.ArgumentTypeError
        Not a positive finite number, or above :data:`MAX_TIMEOUT`.
    """
    value = positive_float(text)
    if value > MAX_TIMEOUT:
        raise argparse.ArgumentTypeError(
            f"expected at most {MAX_TIMEOUT:g} seconds, got {text!r}; leave --timeout out for no "
            "limit"
        )
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0.

    Parameters
    ----------
    text : str
        The option's value as typed.

    Returns
    -------
    float

    Raises
    ------
    argparse.ArgumentTypeError
        For text that is not a number, or a number that is not finite and > 0.
    """
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a positive finite number, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1.

    Parameters
    ----------
    text : str
        The option's value as typed.

    Returns
    -------
    int

    Raises
    ------
    argparse.ArgumentTypeError
        For text that is not a whole number, or one below 1.
    """
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return value


def report_error(
    command: str, exc: BaseException, debug: bool, stream: TextIO | None = None
) -> int:
    """Print an error the way users of a CLI expect and return the exit status.

    Model errors show the model's own file, line and message; ``--debug`` adds the full
    traceback. Unexpected exceptions are reported as internal errors.

    Parameters
    ----------
    command : str
        The sub-command, for the ``dqcad COMMAND: error:`` prefix.
    exc : BaseException
        What ended the command.
    debug : bool
        Print the full traceback first.
    stream : text stream
        Where the report goes (default: ``sys.stderr`` as it is at the call, so
        ``contextlib.redirect_stderr`` captures it).

    Returns
    -------
    int
        2 for a usage error, the carried status of a :class:`CommandFailed`, 130 for Ctrl-C,
        143 for SIGTERM, else 1.
    """
    stream = sys.stderr if stream is None else stream
    prefix = f"{PROG} {command}: error:"
    if isinstance(exc, UsageError):
        stream.write(f"{prefix} {exc}\n")
        stream.write(f"(see '{PROG} {command} --help')\n")
        return EXIT_USAGE
    if isinstance(exc, CommandFailed):
        stream.write(f"{prefix} {exc}\n")
        return exc.status
    if debug:
        traceback.print_exception(exc, file=stream)
    if isinstance(exc, ModelError):
        stream.write(f"{prefix} {exc}\n")
    elif isinstance(exc, DqcadError):
        stream.write(f"{prefix} {type(exc).__name__}: {exc}\n")
    elif isinstance(exc, KeyboardInterrupt):
        stream.write(f"{prefix} interrupted (Ctrl-C); no partial file was left\n")
        return 130
    elif isinstance(exc, Terminated):
        stream.write(f"{prefix} terminated (SIGTERM); no partial file was left\n")
        return Terminated.status
    else:
        stream.write(f"{prefix} internal error {type(exc).__name__}: {exc}\n")
        if not debug:
            stream.write("(run again with --debug for the traceback, and please report it)\n")
    return EXIT_FAILURE


def check_model_path(path: str) -> Path:
    """Return the model path or raise UsageError when it is missing or not a .py file.

    Parameters
    ----------
    path : str
        The ``MODEL.py`` argument.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    UsageError
        A missing file, a directory, or a suffix other than ``.py``.
    """
    model = Path(path)
    if not model.exists():
        raise UsageError(f"model file not found: {path}")
    if model.is_dir():
        raise UsageError(f"expected a model file, got the directory {path}")
    if model.suffix != ".py":
        raise UsageError(f"expected a Python model script (.py), got {path}")
    return model


def check_output_dir(path: str) -> None:
    """Raise UsageError when the directory an output goes to is missing or not writable.

    Parameters
    ----------
    path : str
        An output file name (the file need not exist).

    Raises
    ------
    UsageError
        A name over 255 bytes, a missing or unwritable folder, or a path that is a directory.
    """
    if len(os.fsencode(Path(path).name)) > 255:
        raise UsageError(f"output file name longer than 255 bytes: {path}; shorten it")
    folder = Path(path).parent
    if not folder.is_dir():
        raise UsageError(f"output directory does not exist: {folder} (for {path}); create it first")
    if Path(path).is_dir():
        raise UsageError(f"expected an output file name, got the directory {path}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UsageError(
            f"output directory is not writable: {folder} (for {path}); choose another folder"
        )


class Progress:
    """Status lines on a terminal: a live stage with elapsed time, then permanent result lines.

    Silent unless ``enabled`` (stderr is a terminal and ``-q`` was not given); result lines are
    shown whenever the stream is a terminal and not quiet.

    Parameters
    ----------
    enabled : bool
        Draw the live status line (and the result lines).
    stream : text stream
        Where the lines go (default ``sys.stderr``).
    """

    def __init__(self, enabled: bool, stream: TextIO = sys.stderr):
        self.enabled = enabled
        self.stream = stream
        self._stage: str | None = None
        self._started = time.perf_counter()
        self._stage_started = self._started
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @classmethod
    def for_args(cls, args: argparse.Namespace) -> Progress:
        """A Progress that is on when stderr is a terminal and ``-q`` is not given.

        Parameters
        ----------
        args : argparse.Namespace
            Parsed options with ``quiet``.

        Returns
        -------
        Progress
        """
        return cls(enabled=(not args.quiet) and _is_terminal(sys.stderr))

    @contextmanager
    def stage(self, text: str) -> Iterator[None]:
        """Show ``text`` with a running clock while the block runs.

        Parameters
        ----------
        text : str
            The stage's description (e.g. ``loading spring.py``).

        Yields
        ------
        None
            While the block runs the line shows ``text ... 1.2s``; it is cleared afterwards.
        """
        if not self.enabled:
            yield
            return
        with self._lock:
            self._stage = text
            self._stage_started = time.perf_counter()
            self._draw()
        if self._thread is None:
            self._thread = threading.Thread(target=self._tick, daemon=True)
            self._thread.start()
        try:
            yield
        finally:
            with self._lock:
                self._stage = None
                self._clear()

    def update(self, text: str) -> None:
        """Change the text of the running stage (e.g. a count of finished jobs).

        Parameters
        ----------
        text : str
            The new description; ignored when no stage is running.
        """
        if not self.enabled:
            return
        with self._lock:
            if self._stage is not None:
                self._stage = text
                self._draw()

    def error(self, text: str) -> None:
        """Print an error line on stderr, terminal or not, without tearing the status line.

        Parameters
        ----------
        text : str
            The error line (a newline is added when missing).
        """
        with self._lock:
            if self.enabled:
                self._clear()
            self.stream.write(text if text.endswith("\n") else text + "\n")
            if self.enabled and self._stage:
                self._draw()
            self.stream.flush()

    def line(self, text: str) -> None:
        """Print a permanent line (e.g. ``wrote out.stl ...``).

        Parameters
        ----------
        text : str
            The line, without its newline; not shown when the progress is off.
        """
        if not self.enabled:
            return
        with self._lock:
            self._clear()
            self.stream.write(text + "\n")
            if self._stage:
                self._draw()
            self.stream.flush()

    def close(self) -> None:
        """Stop the clock thread and clear the status line (a later stage restarts it)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1)
            self._thread = None
        self._stop = threading.Event()
        if self.enabled:
            with self._lock:
                self._clear()

    def _tick(self) -> None:
        while not self._stop.wait(0.2):
            with self._lock:
                if self._stage:
                    self._draw()

    def _draw(self) -> None:
        elapsed = time.perf_counter() - self._stage_started
        self.stream.write(f"\r\x1b[K{self._stage} ... {elapsed:.1f}s")
        self.stream.flush()

    def _clear(self) -> None:
        self.stream.write("\r\x1b[K")
        self.stream.flush()


def _is_terminal(stream: Any) -> bool:
    try:
        return bool(stream.isatty()) and os.environ.get("TERM") != "dumb"
    except (AttributeError, ValueError):
        return False


def format_number(value: float) -> str:
    """Format a measure compactly: 6 significant digits, an exponent only when far from 1.

    Parameters
    ----------
    value : float
        A volume (mm^3), area (mm^2), length (mm) or time (s).

    Returns
    -------
    str
        ``"0"``, ``f"{value:.6g}"`` for 1e-3 <= abs(value) < 1e7, else ``f"{value:.4e}"``.
    """
    if value == 0:
        return "0"
    if 1e-3 <= abs(value) < 1e7:
        return f"{value:.6g}"
    return f"{value:.4e}"
