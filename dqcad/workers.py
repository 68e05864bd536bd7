"""Running builds under a deadline, and in isolated worker processes.

:func:`deadline` stops the block it guards after a number of seconds: SIGALRM raises inside the
main thread, so every ``finally`` (the atomic writer's clean-up included) runs, and the block
ends with a :class:`~dqcad.errors.ModelError` that says so. Code stuck inside a compiled kernel
holds the GIL and does not see the signal until it returns; when the process is a dqcad
command or worker (:func:`hard_deadlines`), faulthandler's timer thread ends it with status 1
(the status of every timeout) a few seconds past the deadline, and a small watchdog process
removes its temporaries and prints why (SIGKILL is its last resort).

:func:`run_isolated` runs tasks in spawned worker processes, one task per worker at a time. A
worker that dies (``os._exit``, a segfault, SIGKILL, out of memory) fails only the task it was
running: the pool starts a new worker for the rest. Workers ignore SIGINT (Ctrl-C reaches the
whole process group): the parent decides, and on an interrupt or any error it terminates every
worker (SIGTERM, then SIGKILL after :data:`GRACE` seconds), removes their temporaries and
re-raises.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from dqcad.errors import InputError, ModelError

__all__ = ["GRACE", "deadline", "hard_deadlines", "run_isolated"]

#: Seconds a worker gets to end after SIGTERM, and the watchdog's wait past a deadline.
GRACE = 0.5
_WATCHDOG_GRACE = 5.0

_hard = False


def hard_deadlines(enabled: bool = True) -> None:
    """Let :func:`deadline` kill the process when the guarded code cannot be interrupted.

    Parameters
    ----------
    enabled : bool, optional
        Turn the watchdog on (the ``dqcad`` command and its workers) or off (library use).
    """
    global _hard
    _hard = enabled


class _Expired(BaseException):
    """Raised by SIGALRM inside the guarded block (a BaseException: no ``except Exception``
    in a model can swallow it)."""


def _describe(seconds: float, what: str) -> str:
    return (
        f"{what} did not finish within {seconds:g} s (--timeout); it was stopped and no file "
        "was written. Look for a loop that never ends, or allow more time with a larger --timeout"
    )


@contextlib.contextmanager
def deadline(seconds: float | None, what: str, folders: Iterable[str] = ()) -> Iterator[None]:
    """Stop the block after ``seconds`` with a ModelError naming ``what``.

    Parameters
    ----------
    seconds : float or None
        The time allowed, in seconds (> 0); None guards nothing.
    what : str
        What runs, for the message (``"model.py, parameter set 'a'"``).
    folders : iterable of str, optional
        Where the block writes: the watchdog of :func:`hard_deadlines` removes this process's
        temporaries there when it has to kill it.

    Raises
    ------
    ModelError
        When the time ran out (the block was interrupted; its clean-up ran).
    InputError
        When ``seconds`` is not a positive number, or the caller is not the main thread
        (signals reach only the main thread).
    """
    if seconds is None:
        yield
        return
    if not (isinstance(seconds, int | float) and 0 < seconds < float("inf")):
        raise InputError(f"expected a timeout in seconds > 0, got {seconds!r}")
    if threading.current_thread() is not threading.main_thread():
        raise InputError("a build timeout works only in the main thread (it uses SIGALRM)")
    token = _Expired()

    def expire(signum: int, frame: Any) -> None:
        raise token

    previous = signal.signal(signal.SIGALRM, expire)
    watchdog = _Watchdog(seconds, what, folders) if _hard else None
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    except _Expired as exc:
        if exc is not token:
            raise
        raise ModelError(_describe(seconds, what)) from None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if watchdog is not None:
            watchdog.cancel()


#: The watchdog: a tiny separate process, since code stuck in a kernel holds the GIL and no
#: thread of ours would run. Past the deadline plus the grace, faulthandler's own thread (C,
#: no GIL needed) writes its report into the watchdog's stdin and ends the process with status
#: 1, the documented status of a timeout; the watchdog, seeing the report, removes that
#: process's temporaries and says why (the report itself, a traceback dump, is dropped). An
#: end of its stdin with no report means the block ended (in time, or by a crash of its own):
#: nothing to do. SIGKILL remains the last resort if no report comes at all.
_WATCHER = """
import os, select, signal, sys, time
pid, wait, message, tag = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3], sys.argv[4]
ready, _, _ = select.select([sys.stdin], [], [], wait)
if ready and not os.read(sys.stdin.fileno(), 65536):
    sys.exit(0)
if ready:
    while select.select([sys.stdin], [], [], 5.0)[0] and os.read(sys.stdin.fileno(), 65536):
        pass
try:
    os.kill(pid, signal.SIGKILL if not ready else 0)
    for _ in range(100):
        os.kill(pid, 0)
        time.sleep(0.02)
except OSError:
    pass
for folder in sys.argv[5:]:
    try:
        names = os.listdir(folder)
    except OSError:
        continue
    for name in names:
        if name.startswith(".") and tag in name:
            try:
                os.unlink(os.path.join(folder, name))
            except OSError:
                pass
sys.stderr.write(message + chr(10))
"""

_armed = False  # faulthandler's single timer is in use by an enclosing deadline


class _Watchdog:
    def __init__(self, seconds: float, what: str, folders: Iterable[str]) -> None:
        import faulthandler
        import subprocess

        from dqcad.files import TEMPORARY_MARK

        global _armed
        message = f"dqcad: error: {_describe(seconds, what)} (stuck in compiled code: stopped)"
        self.process = subprocess.Popen(
            [sys.executable, "-I", "-S", "-c", _WATCHER, str(os.getpid()),
             str(seconds + 2 * _WATCHDOG_GRACE), message, f"{TEMPORARY_MARK}{os.getpid():x}-",
             *sorted(set(folders))],
            stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
        )  # fmt: skip
        self.armed = not _armed
        if self.armed:
            assert self.process.stdin is not None
            faulthandler.dump_traceback_later(
                seconds + _WATCHDOG_GRACE, exit=True, file=self.process.stdin
            )
            _armed = True

    def cancel(self) -> None:
        import faulthandler

        global _armed
        if self.armed:
            faulthandler.cancel_dump_traceback_later()
            _armed = False
        assert self.process.stdin is not None
        with contextlib.suppress(OSError):
            self.process.stdin.close()
        self.process.wait()


# -- isolated workers ---------------------------------------------------------------------------
def _worker_main(connection: Any, function: Callable[[Any], Any]) -> None:
    """A worker's loop: receive a task, send back ``function(task)``, until None or EOF."""
    from dqcad.files import Terminated, _raise_terminated

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _raise_terminated)
    hard_deadlines()
    try:
        while True:
            try:
                task = connection.recv()
            except (EOFError, OSError):
                return
            if task is None:
                return
            connection.send(function(task))
    except Terminated:
        os._exit(Terminated.status)  # every open group removed its temporaries


@dataclass
class _Worker:
    process: Any
    connection: Any
    task: int | None = None


def _ending(exitcode: int | None) -> str:
    if exitcode is None:
        return "stopped"
    if exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        return f"was killed by {name}"
    return f"exited with status {exitcode}"


def run_isolated(
    function: Callable[[Any], Any],
    tasks: Sequence[Any],
    workers: int,
    on_result: Callable[[int, Any], None],
    on_death: Callable[[int, str], Any],
    folders: Callable[[int], Iterable[str]] = lambda index: (),
) -> list[Any]:
    """Run ``function(task)`` for every task in ``workers`` spawned processes.

    Parameters
    ----------
    function : callable
        A module-level function (workers import it by name); it should not raise.
    tasks : sequence
        Picklable tasks.
    workers : int
        Worker processes (>= 1).
    on_result : callable
        Called as ``on_result(index, result)`` when a task finishes, in completion order.
    on_death : callable
        Called as ``on_death(index, how)`` when the worker running task ``index`` died
        (``how`` says how: "was killed by SIGKILL", ...); its return value is that task's
        result (and is passed to ``on_result`` too).
    folders : callable, optional
        ``folders(index)``: the folders task ``index`` writes into, searched for the
        temporaries of a worker that had to be killed.

    Returns
    -------
    list
        The results, in the order of ``tasks``.
    """
    import multiprocessing
    from multiprocessing.connection import wait

    context = multiprocessing.get_context("spawn")
    results: dict[int, Any] = {}
    pending = list(range(len(tasks)))[::-1]
    pool: list[_Worker] = []

    def start() -> _Worker:
        mine, theirs = context.Pipe()
        process = context.Process(
            target=_worker_main, args=(theirs, function), daemon=True, name="dqcad-worker"
        )
        process.start()
        theirs.close()
        return _Worker(process, mine)

    def assign(worker: _Worker) -> None:
        worker.task = pending.pop()
        worker.connection.send(tasks[worker.task])

    def finish(index: int, result: Any) -> None:
        results[index] = result
        on_result(index, result)

    try:
        for _ in range(min(workers, len(tasks))):
            pool.append(start())
            assign(pool[-1])
        while any(w.task is not None for w in pool):
            busy = [w for w in pool if w.task is not None]
            ready = wait([w.connection for w in busy] + [w.process.sentinel for w in busy])
            for worker in busy:
                if worker.connection not in ready and worker.process.sentinel not in ready:
                    continue
                index = worker.task
                assert index is not None
                try:
                    if not worker.connection.poll():
                        raise EOFError
                    result = worker.connection.recv()
                except (EOFError, OSError):
                    worker.process.join(GRACE)
                    result = on_death(index, _ending(worker.process.exitcode))
                    _clean(worker, folders(index))
                    worker.task = None
                    pool.remove(worker)
                    if pending:
                        pool.append(start())
                        assign(pool[-1])
                    finish(index, result)
                    continue
                worker.task = None
                if pending:
                    assign(worker)
                finish(index, result)
        for worker in pool:
            with contextlib.suppress(OSError):
                worker.connection.send(None)
        for worker in pool:
            worker.process.join(GRACE)
    finally:
        _stop(pool, [f for w in pool if w.task is not None for f in folders(w.task)])
    return [results[i] for i in range(len(tasks))]


def _stop(pool: list[_Worker], folders: list[str]) -> None:
    """Terminate every live worker (SIGTERM, then SIGKILL) and remove their temporaries."""
    alive = [w for w in pool if w.process.is_alive()]
    for worker in alive:
        with contextlib.suppress(OSError):
            worker.process.terminate()
    for worker in alive:
        worker.process.join(GRACE)
        if worker.process.is_alive():
            worker.process.kill()
            worker.process.join(GRACE)
    for worker in alive:
        _clean(worker, folders)
    for worker in pool:
        worker.connection.close()


def _clean(worker: _Worker, folders: Iterable[str]) -> None:
    from dqcad.files import remove_temporaries_of

    for folder in set(folders):
        remove_temporaries_of(folder, worker.process.pid)
