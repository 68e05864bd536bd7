"""Importing optional dependencies: a missing package is named with its extra, nothing else is.

Loading a compiled kernel (OCP's shared libraries take a second or more) must not be mistaken
for a missing package when Ctrl-C arrives in the middle: an extension module whose
initialisation is interrupted reports a bare ``ImportError("initialization failed")``. So
:func:`require` holds SIGINT and SIGALRM (a build's ``--timeout``) back while the import runs
(in the main thread) and delivers them to their handlers right after; and an import that
fails although the package is installed is reported as a broken installation, not as a
missing extra.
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


#: The signals held back during an import: Ctrl-C, and the alarm of a build's --timeout.
_HELD = (signal.SIGINT, signal.SIGALRM)


@contextlib.contextmanager
def _interrupts_held() -> Iterator[list[tuple[int, object]]]:
    """Hold SIGINT and SIGALRM back while the block runs.

    Yields the list of ``(signal, handler)`` that arrived, each with the handler it would have
    run (the caller runs them once the block is over: Ctrl-C's ``KeyboardInterrupt``, the
    deadline's expiry).
    """
    arrived: list[tuple[int, object]] = []
    if threading.current_thread() is not threading.main_thread():
        yield arrived
        return
    previous = {number: signal.getsignal(number) for number in _HELD}
    held = [n for n, h in previous.items() if callable(h)]  # a Python handler would raise
    for number in held:
        signal.signal(number, lambda signum, frame: arrived.append((signum, previous[signum])))
    try:
        yield arrived
    finally:
        for number in held:
            signal.signal(number, previous[number])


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
    ModelError
        When a build's ``--timeout`` expired during the import (delivered after it finished,
        by :func:`dqcad.workers.deadline`'s handler).
    """
    with _interrupts_held() as arrived:
        try:
            loaded = importlib.import_module(module)
        except ImportError as error:
            failure: ImportError | None = error
        else:
            failure = None
    for number, handler in arrived:  # deliver what was held back (raises: Ctrl-C, timeout)
        handler(number, None)  # type: ignore[operator]
    if failure is None:
        return loaded
    if not _installed(module):
        raise MissingDependencyError(f"{what} needs {module}: {extra} ({failure})") from failure
    raise KernelError(
        f"{what} needs {module}, which is installed but failed to import ({failure}); "
        f"reinstall it ({extra} --force-reinstall)"
    ) from failure
