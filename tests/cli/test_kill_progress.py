"""The CLI's progress line: when it is on, and that its clock keeps ticking during a stage.

Written for the survivors of the seeded mutation sample of ``cli/common.py`` (docs/testing.md).
"""

from __future__ import annotations

import argparse
import io
import sys
import time

import pytest

from dqcad.cli.common import Progress


class Terminal(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize(
    ("term", "quiet", "on"),
    [("xterm-256color", False, True), ("dumb", False, False), ("xterm", True, False)],
)
def test_progress_is_on_for_a_terminal_unless_dumb_or_quiet(monkeypatch, term, quiet, on):
    monkeypatch.setattr(sys, "stderr", Terminal())
    monkeypatch.setenv("TERM", term)
    assert Progress.for_args(argparse.Namespace(quiet=quiet)).enabled is on
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # not a terminal: off
    assert Progress.for_args(argparse.Namespace(quiet=False)).enabled is False


def test_the_stage_clock_is_redrawn_while_the_stage_runs():
    # The line is drawn when the stage starts and then every 0.2 s by a ticking thread: wait
    # (up to 30 s, for a loaded machine) until it has been redrawn twice.
    stream = io.StringIO()
    progress = Progress(True, stream)
    with progress.stage("loading m.py"):
        deadline = time.monotonic() + 30.0
        while stream.getvalue().count("loading m.py ... ") < 3 and time.monotonic() < deadline:
            time.sleep(0.05)
    progress.close()
    assert stream.getvalue().count("\r\x1b[Kloading m.py ... ") >= 3
