"""What a `dqcad` process does for its speed: reuse freed memory, freeze the collector at exit.

Both are observed in real subprocesses: page faults of a second large array with and without
the allocator setting, and the collector's freeze count after ``main()`` as the process entry
(no ``argv``) and as a library call (with ``argv``).
"""

from __future__ import annotations

import subprocess
import sys

from tests.cli.conftest import MODELS

FAULTS = """
import resource, sys
import numpy as np
if sys.argv[1] == "keep":
    from dqcad.cli.build import _keep_freed_memory
    _keep_freed_memory()
first = np.ones(8 << 20)  # 64 MiB, touched
del first
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
second = np.ones(8 << 20)
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


def faults(mode: str) -> int:
    done = subprocess.run(
        [sys.executable, "-c", FAULTS, mode], capture_output=True, text=True, check=True
    )
    return int(done.stdout)


def test_build_process_reuses_freed_memory():
    # Without the setting glibc unmaps the first array and faults in fresh pages for the second
    # (4 KiB each, or 2 MiB where numpy asks for huge pages: at least 32); with it, the second
    # array reuses the first one's pages.
    assert faults("default") >= 32
    assert faults("keep") < 16


FREEZE = """
import gc, sys
from dqcad.cli import main
args = ["params", sys.argv[1]]
if sys.argv[2] == "entry":
    sys.argv = ["dqcad", *args]
    status = main()
else:
    status = main(args)
print(status, gc.get_freeze_count() > 0)
"""


def test_collector_frozen_only_when_main_is_the_process():
    def run(mode: str) -> str:
        return subprocess.run(
            [sys.executable, "-c", FREEZE, str(MODELS / "tube.py"), mode],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.splitlines()[-1]

    assert run("entry") == "0 True"
    assert run("library") == "0 False"
