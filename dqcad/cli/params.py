"""`dqcad params`: print a model's parameter schema (JSON, text or a parameter-set template)."""

from __future__ import annotations

import argparse
import json
import sys

from dqcad.cli.common import EXIT_OK, check_model_path

EXAMPLES = """\
examples:
  dqcad params spring.py                 # JSON: name, type, default, bounds, choices, help
  dqcad params spring.py --text          # one line per parameter
  dqcad params spring.py --template > sets.json   # a parameter-set file to edit
"""


#: The sub-command's name and help texts (the keywords of ``command_parser``).
COMMAND = dict(
    name="params",
    help="print a model's parameters (name, type, default, bounds, help) as JSON",
    description="Load MODEL.py (without building it) and print its parameter schema.",
    epilog=EXAMPLES,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``dqcad params``:``--text`` or ``--template``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser :func:`~dqcad.cli.common.command_parser` made from :data:`COMMAND`.
    """
    form = parser.add_mutually_exclusive_group()
    form.add_argument("--text", action="store_true", help="human-readable list instead of JSON")
    form.add_argument(
        "--template",
        action="store_true",
        help="print a parameter-set file with the defaults as set 'default'",
    )


def run(args: argparse.Namespace) -> int:
    """Run ``dqcad params``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options: ``model``, ``text``, ``template``.

    Returns
    -------
    int
        0; the schema, list or template goes to stdout.

    Raises
    ------
    UsageError
        A missing or non-.py model.
    ModelError
        A model that fails to load.
    """
    from dqcad.models import load_model, parameters_to_json

    model = load_model(check_model_path(args.model))
    if args.text:
        text = model.describe() + "\n"
    elif args.template:
        sets = {"parameterSets": {"default": parameters_to_json(model.defaults())}}
        text = json.dumps({**sets, "fileFormatVersion": "1"}, indent=2) + "\n"
    else:
        text = json.dumps(model.schema(), indent=2) + "\n"
    sys.stdout.write(text)
    return EXIT_OK
