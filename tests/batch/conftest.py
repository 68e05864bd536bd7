"""Fixtures of the batch tests: a real two-process Dask cluster and small models."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

import tests.cli.conftest as cli_helpers

REPO = Path(__file__).resolve().parents[2]
SPRING = REPO / "gallery" / "spring.py"
SCHEMA = REPO / "docs" / "manifest.schema.json"


@pytest.fixture(scope="module")
def client():
    """A ``distributed.LocalCluster`` of 2 worker processes on 127.0.0.1, always closed."""
    from dqcad.batch.dask import open_client

    with open_client("local", workers=2, dashboard=False) as connected:
        connected.wait_for_workers(2, timeout=60)
        yield connected


def spring_sets(count: int, seed: int = 0) -> dict[str, dict[str, float]]:
    """``count`` small, fast spring variants (a few ms each)."""
    import numpy as np

    rng = np.random.default_rng(seed)
    return {
        f"s{i:04d}": {
            "radius": float(rng.uniform(4, 8)),
            "wire": float(rng.uniform(0.5, 1.0)),
            "pitch": float(rng.uniform(2.0, 4.0)),
            "turns": float(rng.uniform(1.0, 2.0)),
            "per_turn": 8,
        }
        for i in range(count)
    }


def write_sets(path: Path, sets: dict) -> Path:
    path.write_text(json.dumps({"parameterSets": sets, "fileFormatVersion": "1"}))
    return path


def run_cli(*args, cwd=None, timeout=300) -> subprocess.CompletedProcess:
    """Run ``python -m dqcad ARGS`` with output captured (batches get a longer timeout)."""
    return cli_helpers.run_cli(*args, cwd=cwd, timeout=timeout)


SLOW_CUBE = '''"""A cube that takes a while to build (time to kill a worker or press Ctrl-C)."""

import time
from typing import Annotated

import dqcad
from dqcad.models import Param


def build(size: Annotated[float, Param("edge", gt=0, max=100, unit="mm")] = 2.0,
          delay: Annotated[float, Param("seconds to wait", min=0, max=10)] = 0.05):
    time.sleep(delay)
    return dqcad.box(size)
'''


@pytest.fixture
def slow_cube(tmp_path) -> Path:
    path = tmp_path / "slow_cube.py"
    path.write_text(SLOW_CUBE)
    return path
