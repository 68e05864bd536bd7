"""The `dqcad` command line: build, params, info, render, sample and view."""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import sys
from collections.abc import Sequence

from dqcad.cli.common import (
    EXIT_USAGE,
    PROG,
    HelpFormatter,
    UsageError,
    add_common_options,
    command_parser,
    report_error,
)
from dqcad.errors import InputError
from dqcad.files import Terminated

__all__ = ["COMMANDS", "main", "make_parser"]

#: The sub-commands, each a module ``dqcad.cli.NAME`` with ``COMMAND``, ``add_arguments`` and
#: ``run``, in the order ``dqcad --help`` lists them.
COMMANDS = ("build", "params", "info", "render", "sample", "view")

EXAMPLES = """\
examples:
  dqcad params spring.py                          # the model's parameters as JSON
  dqcad build spring.py -P turns=8 -o spring.stl  # build and export by suffix
  dqcad build spring.py --params sets.json -o 'out/{set}.3mf' -j 4
  dqcad info spring.stl                           # volume, bounds, watertight (exit 1 if not)
  dqcad render spring.py --frames -o spring.png   # shaded preview with the control frames
  dqcad sample spring.py --grid turns=2:8:4 -o sets.json   # parameter sets over the bounds
  dqcad view spring.py                            # live view in the browser

Run 'dqcad COMMAND --help' for the options of each command.
Exit status: 0 success, 1 model, geometry or file error, 2 usage error.
"""


def make_parser(only: str | None = None) -> argparse.ArgumentParser:
    """Return the argument parser of the ``dqcad`` command.

    Parameters
    ----------
    only : str, optional
        A name of :data:`COMMANDS`: give the parser that one sub-command only, loading that
        command's module alone (what :func:`main` does when the command line names it: a
        ``dqcad build`` does not pay for the viewer's or the renderer's options).

    Returns
    -------
    argparse.ArgumentParser
        With ``--version`` and one sub-parser per command (build, params, info, render, sample,
        view), or for ``only``; each sets ``args.run`` to its command's ``run``.
    """
    from dqcad import __version__

    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Parametric CAD scripting with dual-quaternion frames.",
        epilog=EXAMPLES,
        formatter_class=HelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS if only is None else (only,):
        command = importlib.import_module(f"dqcad.cli.{name}")
        sub_parser = command_parser(sub, **command.COMMAND)
        command.add_arguments(sub_parser)
        add_common_options(sub_parser)
        sub_parser.set_defaults(run=command.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after the program name.

    Returns
    -------
    int
        0 on success, 1 for a model, geometry or file error, 2 for a usage error (no command
        included), 130 after Ctrl-C, 143 after SIGTERM; errors are reported on stderr, not raised.
    """
    words = sys.argv[1:] if argv is None else list(argv)
    parser = make_parser(words[0] if words and words[0] in COMMANDS else None)
    args = parser.parse_args(words)
    if not getattr(args, "command", None):
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    from dqcad.limits import check_environment
    from dqcad.workers import hard_deadlines

    try:
        check_environment()  # a malformed DQCAD_LIMITS is a usage error, before any work
    except InputError as exc:
        return report_error(args.command, UsageError(str(exc)), args.debug)
    hard_deadlines()  # a --timeout also stops a build stuck inside a kernel
    try:
        return args.run(args)
    except BrokenPipeError:
        # the reader of our stdout went away (e.g. `| head`): not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except (Exception, KeyboardInterrupt, Terminated) as exc:
        return report_error(args.command, exc, args.debug)
    finally:
        if argv is None:  # the whole process (console script, python -m dqcad), ending now:
            gc.freeze()  # spare its exit the collector's passes over every object (~20 ms)
