"""Run builds in worker processes, with a timeout, and say what went wrong in the model's terms."""

from __future__ import annotations

import contextlib
import json
import linecache
import os
import queue
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

from dqcad.viewer.worker import EXIT_MARK, MEMORY_ENV

__all__ = ["WorkerPool", "crash_location"]

#: Bytes of a worker's stderr the server keeps (the end, where tracebacks are).
STDERR_KEPT = 1 << 20

#: Seconds the server waits beyond the build timeout before it kills a worker itself.
GRACE = 5.0

_FRAME = re.compile(r'File "([^"]+)", line (\d+)(?:,)? in (\S+)')


def crash_location(stderr: str, files: list[str]) -> tuple[str | None, int | None, str | None]:
    """The innermost frame in one of ``files`` of a traceback a dying worker left on stderr.

    faulthandler (a crash or a timeout) lists frames most recent first; Python's traceback
    module (the ``os._exit`` guard) most recent last. The model file is preferred over the other
    local modules.

    Parameters
    ----------
    stderr : str
        The worker's standard error.
    files : list of str
        The model file first, then the local modules it imports (resolved paths).

    Returns
    -------
    (file, line, function) or (None, None, None)
    """
    recent_last = EXIT_MARK in stderr
    text = stderr.split(EXIT_MARK, 1)[1] if recent_last else stderr
    if not recent_last and "most recent call first" in text:
        # the current thread's block only, when faulthandler dumped all threads
        blocks = re.split(r"\n(?=(?:Current thread|Thread) 0x)", text)
        current = [b for b in blocks if b.lstrip().startswith("Current thread")]
        if current:
            text = current[0]
    frames = [(m.group(1), int(m.group(2)), m.group(3)) for m in _FRAME.finditer(text)]
    if recent_last:
        frames.reverse()
    resolved = []
    for name, line, func in frames:
        with contextlib.suppress(OSError):
            name = str(Path(name).resolve())
        resolved.append((name, line, func))
    for wanted in files[:1], files[1:]:
        for name, line, func in resolved:
            if name in wanted:
                return name, line, func
    return None, None, None


def _signal_name(code: int) -> str:
    try:
        return f"{signal.Signals(-code).name}, signal {-code}"
    except ValueError:
        return f"signal {-code}"


class WorkerPool:
    """Fresh worker processes, one per job, the next one started (and importing) ahead of time.

    Parameters
    ----------
    timeout : float
        Seconds a build may run; then the worker is stopped and the build reported as failed.
    memory_limit : int or None
        Bytes of address space a worker may use (``RLIMIT_AS``); a model that needs more fails
        with a MemoryError in the page. None: no limit.
    """

    def __init__(self, timeout: float, memory_limit: int | None = None) -> None:
        self.timeout = timeout
        self.memory_limit = memory_limit
        self._lock = threading.Lock()
        self._spare: subprocess.Popen[bytes] | None = None
        self._running: set[subprocess.Popen[bytes]] = set()
        self._closed = False

    def _spawn(self) -> subprocess.Popen[bytes]:
        env = dict(os.environ)
        env.setdefault("PYTHONUNBUFFERED", "1")
        env[MEMORY_ENV] = str(self.memory_limit or 0)
        return subprocess.Popen(
            [sys.executable, "-m", "dqcad.viewer.worker"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=env,
            start_new_session=True,  # its own process group: processes a model forks die with it
        )

    def warm(self) -> None:
        """Start the spare worker now if there is none (it imports dqcad while it waits)."""
        with self._lock:
            if self._spare is None and not self._closed:
                self._spare = self._spawn()

    def _take(self) -> subprocess.Popen[bytes]:
        with self._lock:
            proc, self._spare = self._spare, None
            if proc is None or proc.poll() is not None:
                proc = self._spawn()
            self._running.add(proc)
            return proc

    def run(self, job: dict[str, Any], files: list[str]) -> dict[str, Any]:
        """Run one job in a worker and return its reply (a failure reply when the worker died).

        Parameters
        ----------
        job : dict
            The job (see :mod:`dqcad.viewer.worker`); its timeout is set here.
        files : list of str
            The model file and its local modules, to find the model's line in a crash.

        Returns
        -------
        dict
            The worker's reply; for a timeout or a crash ``{"ok": False, "error", "file",
            "line", "watch"}``.
        """
        job = dict(job, timeout=self.timeout)
        proc = self._take()
        replies: queue.Queue[dict[str, Any] | None] = queue.Queue()
        errors: list[bytes] = []

        def read_stdout() -> None:
            assert proc.stdout is not None
            for raw in proc.stdout:
                with contextlib.suppress(json.JSONDecodeError, UnicodeDecodeError):
                    candidate = json.loads(raw)
                    if isinstance(candidate, dict) and "ok" in candidate:
                        replies.put(candidate)  # answer now, not after the process has exited
                        return
            replies.put(None)

        def read_stderr() -> None:
            assert proc.stderr is not None
            tail = bytearray()  # only the end: a model flooding stderr must not fill our memory
            while chunk := proc.stderr.read1(1 << 16):
                tail += chunk
                if len(tail) > 2 * STDERR_KEPT:
                    del tail[:-STDERR_KEPT]
            errors.append(bytes(tail[-STDERR_KEPT:]))

        readers = [threading.Thread(target=t, daemon=True) for t in (read_stdout, read_stderr)]
        for reader in readers:
            reader.start()
        timed_out = False
        try:
            assert proc.stdin is not None
            with contextlib.suppress(OSError):
                proc.stdin.write((json.dumps(job) + "\n").encode())
                proc.stdin.close()
            try:
                reply = replies.get(timeout=self.timeout + GRACE)
            except queue.Empty:
                reply, timed_out = None, True
                _kill_group(proc)
            if reply is None:  # the worker died (or was stopped): wait for its last words
                proc.wait()
                _kill_group(proc)  # what it forked holds the pipes open
                for reader in readers:
                    reader.join(timeout=5)
            else:
                threading.Thread(target=_reap, args=(proc,), daemon=True).start()
        finally:
            with self._lock:
                self._running.discard(proc)
        err = errors[0] if errors else b""
        self.warm()
        if reply is not None:
            return reply
        return self._death_reply(proc.returncode, err.decode(errors="replace"), files, timed_out)

    def _death_reply(
        self, code: int | None, stderr: str, files: list[str], killed: bool
    ) -> dict[str, Any]:
        file, line, func = crash_location(stderr, files)
        if killed or "Timeout (" in stderr:
            what = (
                f"the build did not finish within {self.timeout:g} s (an endless loop?) and was "
                "stopped; raise the limit with --timeout"
            )
        elif EXIT_MARK in stderr:
            status = re.search(re.escape(EXIT_MARK) + r" \((-?\d+)\)", stderr)
            shown = status.group(1) if status else "?"
            what = f"the model called os._exit({shown}); the build process ended without a result"
        elif code is not None and code < 0:
            what = f"the build process crashed ({_signal_name(code)})"
            if self.memory_limit is not None and code == -signal.SIGABRT:
                what += (  # C code that cannot allocate often aborts instead of raising
                    f"; if it ran out of memory: the limit is {self.memory_limit / 2**20:,.0f} MB, "
                    "raise it with --memory-limit MB"
                )
        else:
            what = f"the build process ended with exit status {code} without a result"
        where = ""
        if file is not None:
            where = f"{_shown(file)}:{line} in {func}()\n"
            linecache.checkcache(file)  # the model was edited since the last look
            source = linecache.getline(file, line).strip() if line else ""
            if source:
                where += f"    {source}\n"
        return {
            "ok": False,
            "error": where + what,
            "file": file,
            "line": line,
            "stderr": stderr[-4000:],
            "watch": files,
        }

    def close(self) -> None:
        """Stop the spare worker and any running one."""
        with self._lock:
            self._closed = True
            procs = [p for p in (self._spare, *self._running) if p is not None]
            self._spare = None
        for proc in procs:
            _kill_group(proc)
            with contextlib.suppress(Exception):
                proc.communicate(timeout=5)


def _kill_group(proc: subprocess.Popen[bytes]) -> None:
    """Kill a worker and every process it started (its process group)."""
    with contextlib.suppress(OSError):
        os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(OSError):
        proc.kill()


def _reap(proc: subprocess.Popen[bytes]) -> None:
    """Wait for a worker that has replied to exit, then end what it left running."""
    proc.wait()
    _kill_group(proc)


def _shown(file: str) -> str:
    try:
        rel = os.path.relpath(file)
    except ValueError:
        return file
    return rel if not rel.startswith("..") else file
