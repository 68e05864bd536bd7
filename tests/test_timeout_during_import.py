"""A --timeout that expires while a compiled kernel is being imported is reported as a timeout.

An extension module whose initialisation is interrupted reports a bare ImportError; the
deadline's alarm is held back during the import and delivered after it, so the build ends with
the timeout's ModelError, and the kernel, imported whole, is not called broken.
"""

import sys

import pytest

from dqcad.errors import KernelError, ModelError
from dqcad.optional import require
from dqcad.workers import deadline

SLOW_INIT = """
import time
try:
    time.sleep(0.6)  # as a compiled kernel's initialisation, which an exception aborts
except BaseException as error:
    raise ImportError("initialization failed") from error
"""


def test_an_alarm_during_an_import_is_the_timeout_not_a_broken_install(tmp_path, monkeypatch):
    (tmp_path / "slow_kernel_for_dqcad_test.py").write_text(SLOW_INIT)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "slow_kernel_for_dqcad_test", raising=False)
    with pytest.raises(ModelError, match=r"did not finish within 0\.2 s \(--timeout\)"):
        with deadline(0.2, "model.py"):
            require("slow_kernel_for_dqcad_test", "pip install it", "the test")
    assert "slow_kernel_for_dqcad_test" in sys.modules  # imported whole, not half


def test_a_failing_import_outside_a_deadline_is_still_a_broken_install(tmp_path, monkeypatch):
    (tmp_path / "broken_kernel_for_dqcad_test.py").write_text("raise ImportError('bad')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(KernelError, match="installed but failed to import"):
        require("broken_kernel_for_dqcad_test", "pip install it", "the test")
