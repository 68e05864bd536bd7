"""Helpers to run the real `dqcad` command line in a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

MODELS = Path(__file__).parent / "models"


def run_cli(*args, cwd=None, timeout=120) -> subprocess.CompletedProcess:
    """Run ``python -m dqcad ARGS`` with stdout/stderr captured (not a terminal)."""
    return subprocess.run(
        [sys.executable, "-m", "dqcad", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
    )


def run_on_terminal(*args, cwd=None, timeout=120) -> tuple[int, str]:
    """Run ``python -m dqcad ARGS`` with stderr on a pseudo-terminal; return (status, stderr)."""
    pty = pytest.importorskip("pty")  # POSIX only
    leader, follower = pty.openpty()
    process = subprocess.Popen(
        [sys.executable, "-m", "dqcad", *map(str, args)],
        stdout=subprocess.DEVNULL,
        stderr=follower,
        cwd=cwd,
    )
    os.close(follower)
    chunks = []
    while True:
        try:
            data = os.read(leader, 4096)
        except OSError:  # EIO once the child closed its end
            break
        if not data:
            break
        chunks.append(data)
    status = process.wait(timeout=timeout)
    os.close(leader)
    return status, b"".join(chunks).decode("utf-8", "replace")


@pytest.fixture
def syntax_error_model(tmp_path) -> Path:
    """A model that does not parse (written here: a static one would break ruff on tests/)."""
    path = tmp_path / "syntax_error.py"
    path.write_text('"""Does not parse."""\n\n\ndef build(size: float = 1.0)\n    return size\n')
    return path
