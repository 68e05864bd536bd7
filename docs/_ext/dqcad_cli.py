"""The ``dqcad-cli`` directive: the help text of ``dqcad`` and of each of its sub-commands.

The text comes from :func:`dqcad.cli.make_parser` at build time, so a new sub-command or option
appears in the docs without editing them.
"""

from __future__ import annotations

import argparse
import os
from typing import Any

from docutils import nodes
from sphinx.util.docutils import SphinxDirective


def subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """The sub-parsers of ``parser`` by command name, in the order they were added."""
    for action in parser._actions:  # argparse offers no public accessor for sub-parsers
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


class CliDirective(SphinxDirective):
    """Insert one section per sub-command with its ``--help`` text as a literal block."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        from dqcad.cli import make_parser

        previous = os.environ.get("COLUMNS")
        os.environ["COLUMNS"] = "100"  # argparse wraps to $COLUMNS: one width for every build
        try:
            parser = make_parser()
            result: list[nodes.Node] = [nodes.literal_block(text=parser.format_help())]
            for name, sub in subcommands(parser).items():
                section = nodes.section(ids=[f"dqcad-{name}"])
                section += nodes.title(text=f"dqcad {name}")
                section += nodes.literal_block(text=sub.format_help())
                result.append(section)
        finally:
            if previous is None:
                os.environ.pop("COLUMNS", None)
            else:
                os.environ["COLUMNS"] = previous
        return result


def setup(app: Any) -> dict[str, Any]:
    app.add_directive("dqcad-cli", CliDirective)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
