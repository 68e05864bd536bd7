"""Importing optional dependencies: a missing package is named with its extra, nothing else is.

Loading a compiled kernel (OCP's shared libraries take a second or more) must not be mistaken
for a missing package when Ctrl-C arrives in the middle: an extension module whose
initialisation is interrupted reports a bare ``ImportError("initialization failed")``. So
:func:`require` holds SIGINT back while the import runs (in the main thread) and delivers it as
``KeyboardInterrupt`` right after; and an import that fails although the package is installed
is reported as a broken installation, not as a missing extra.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import signal
import threading
from collections.abc import Iterator
from types import ModuleType

from dqcad.errors import KernelError, MissingDependencyError

__all__ = ["require"]


@contextlib.contextmanager
def _interrupts_held() -> Iterator[list[int]]:
    """Hold SIGINT back while the block runs; yields the list of signals that arrived."""
    arrived: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield arrived
        return
    previous = signal.getsignal(signal.SIGINT)
    if previous is not signal.default_int_handler:
        yield arrived
        return
    signal.signal(signal.SIGINT, lambda signum, frame: arrived.append(signum))
    try:
        yield arrived
    finally:
        signal.signal(signal.SIGINT, previous)


def _installed(module: str) -> bool:
    try:
        return importlib.util.find_spec(module.split(".")[0]) is not None
    except (ImportError, ValueError):
        return False


def require(module: str, extra: str, what: str) -> ModuleType:
    """Import ``module``; when it is not installed, raise an error naming the extra.

    Parameters
    ----------
    module : str
        The module to import (``"OCP"``, ``"build123d"``).
    extra : str
        How to install it (``"pip install dqcad[step]"``).
    what : str
        What needs it, for the message (``"the B-rep kernel"``).

    Returns
    -------
    module

    Raises
    ------
    MissingDependencyError
        When the package is not installed.
    KernelError
        When it is installed but fails to import (a broken or mismatched installation).
    KeyboardInterrupt
        When Ctrl-C arrived during the import (delivered after it finished).
    """
    with _interrupts_held() as arrived:
        try:
            loaded = importlib.import_module(module)
        except ImportError as error:
            failure: ImportError | None = error
        else:
            failure = None
    if arrived:
        raise KeyboardInterrupt
    if failure is None:
        return loaded
    if not _installed(module):
        raise MissingDependencyError(f"{what} needs {module}: {extra} ({failure})") from failure
    raise KernelError(
        f"{what} needs {module}, which is installed but failed to import ({failure}); "
        f"reinstall it ({extra} --force-reinstall)"
    ) from failure
