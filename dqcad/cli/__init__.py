"""The `dqcad` command line: build, params, info, render, sample and view."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from dqcad.cli import build, info, params, render, sample, view
from dqcad.cli.common import (
    EXIT_USAGE,
    PROG,
    HelpFormatter,
    add_common_options,
    command_parser,
    report_error,
)
from dqcad.files import Terminated

__all__ = ["main", "make_parser"]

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


def make_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the ``dqcad`` command.

    Returns
    -------
    argparse.ArgumentParser
        With ``--version`` and one sub-parser per command (build, params, info, render, sample,
        view); each sets ``args.run`` to its command's ``run``.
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
    for command in (build, params, info, render, sample, view):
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
    parser = make_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    from dqcad.workers import hard_deadlines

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
