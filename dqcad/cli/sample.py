"""`dqcad sample`: parameter sets over a model's design space (grid, random, Latin hypercube)."""

from __future__ import annotations

import argparse
import sys

from dqcad.cli.common import (
    EXIT_OK,
    UsageError,
    add_assignments,
    check_model_path,
    check_output_dir,
)
from dqcad.errors import InputError

EXAMPLES = """\
examples:
  dqcad sample spring.py --grid turns=2:8:4 --grid wire=1,1.5 -o sets.json   # 8 sets
  dqcad sample bracket.py --lhs 200 --seed 1 -o sets.json
  dqcad sample spring.py --random 50 --range radius=5:20 --range wire=0.5:1.5 \\
      --range pitch=3:6 -P per_turn=24 -o sets.json
  dqcad build spring.py --params sets.json -o 'out/{set}.stl' --manifest out/manifest.jsonl

Grid, random and Latin hypercube combine as a product: every grid point with every sample.
Random and --lhs vary every number (and choice) not on the grid or fixed with -P; each varied
number needs both bounds: Param(min=..., max=...) in the model, or --range NAME=LO:HI here.
"""


#: The sub-command's name and help texts (the keywords of ``command_parser``).
COMMAND = dict(
    name="sample",
    help="write parameter sets over a model's bounds (grid, random, Latin hypercube)",
    description="Make parameter sets for MODEL.py from its Param bounds and write them in "
    "the OpenSCAD customizer format that 'dqcad build --params' reads.",
    epilog=EXAMPLES,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``dqcad sample``:``--grid``, ``--random`` or ``--lhs``, ``--seed``,
    ``--range``, ``-P``, ``--prefix`` and ``-o``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser :func:`~dqcad.cli.common.command_parser` made from :data:`COMMAND`.
    """
    parser.add_argument(
        "--grid",
        metavar="NAME=LO:HI:N",
        action="append",
        default=[],
        help="N evenly spaced values from LO to HI, or NAME=A,B,C (repeatable: a product)",
    )
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--random", metavar="N", type=int, default=0, help="N uniform samples")
    mode.add_argument("--lhs", metavar="N", type=int, default=0, help="N Latin hypercube samples")
    parser.add_argument("--seed", metavar="S", type=int, default=0, help="random seed (default 0)")
    parser.add_argument(
        "--range",
        dest="ranges",
        metavar="NAME=LO:HI",
        action="append",
        default=[],
        help="sample NAME within LO..HI (for parameters without bounds, or to narrow them)",
    )
    add_assignments(parser, "fix a parameter in every set (not varied)")
    parser.add_argument(
        "--prefix", default="set", help="set names are PREFIX0001, PREFIX0002, ... (default set)"
    )
    parser.add_argument(
        "-o", "--output", required=True, metavar="SETS.json|-", help="the parameter-set file"
    )


def run(args: argparse.Namespace) -> int:
    """Run ``dqcad sample``; returns the exit status.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options: model, grid, random, lhs, seed, ranges, fixed assignments, prefix,
        output.

    Returns
    -------
    int
        0 once the sets are written (or printed for ``-o -``).

    Raises
    ------
    UsageError
        A bad model path or output folder, or a grid, range or count the model refuses.
    """
    from dqcad.batch.sample import format_sets, sample_sets, write_sets
    from dqcad.models import load_model

    model_path = check_model_path(args.model)
    if args.output != "-":
        check_output_dir(args.output)
    model = load_model(model_path)
    try:
        sets = sample_sets(
            model, grid=args.grid, random=args.random, lhs=args.lhs, seed=args.seed,
            ranges=args.ranges, fixed=args.assignments, prefix=args.prefix,
        )  # fmt: skip
    except InputError as exc:
        raise UsageError(str(exc)) from None
    if args.output == "-":
        sys.stdout.write(format_sets(sets))
    else:
        write_sets(sets, args.output)
        if not args.quiet:
            sys.stderr.write(f"wrote {len(sets)} parameter sets to {args.output}\n")
    return EXIT_OK
