"""Atomic file writes: the one place where dqcad creates, syncs and renames output files.

Every writer (mesh formats, STEP/BREP, PNG, JSON summaries) writes into a temporary file beside
its target, named ``.NAME.dqcad-tmp-XXXXXXXX``, and the temporary is renamed onto the target
only when everything succeeded. A failure (an exception of any kind, including
``KeyboardInterrupt``) removes the temporaries and leaves existing targets untouched.

The ``XXXXXXXX`` part is the writing process's id and a random number (``PID-RANDOM`` in hex),
and ``NAME`` is shortened when the whole name would pass the 255-byte limit of file names, so
any target name that fits the file system has a temporary that fits too. A run that was killed
(SIGKILL, power loss) leaves its temporaries behind; the next write of the same target removes
those whose process is gone. While a group is open in the main thread, SIGTERM removes its
temporaries and ends the process with status 143 (see :class:`Terminated`).

Temporaries are created with mode ``0o666`` less the umask, the permissions any newly written
file gets (``tempfile.mkstemp`` would make them private, ``0o600``).

A path handed out by :func:`atomic_paths` is itself private until its group commits, so writing
*into* it needs no second temporary: :func:`atomic_paths` passes such a path through unchanged
(the outer group renames it). This is what lets ``export()`` and the B-rep writers be atomic on
their own and still cost one temporary when the build pipeline groups several outputs.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path

from dqcad.errors import ExportError

__all__ = [
    "TEMPORARY_MARK",
    "Terminated",
    "atomic_path",
    "atomic_paths",
    "is_temporary",
    "remove_open_temporaries",
    "remove_temporaries_of",
    "terminate_on_sigterm",
    "write_atomic",
]

#: The marker in every temporary file name: ``.NAME.dqcad-tmp-XXXXXXXX``.
TEMPORARY_MARK = ".dqcad-tmp-"

_live: dict[str, Path] = {}  # temporaries of open groups, by absolute path: their targets
_lock = threading.Lock()
_NAME_BYTES = 255  # the longest file name (in bytes) of common file systems


class Terminated(SystemExit):
    """Raised in the main thread by SIGTERM while output files are being written.

    A ``SystemExit`` (not an ``Exception``) so that no ``except Exception`` swallows it: every
    open group removes its temporaries on the way out, and a program that does not catch it
    exits with status :attr:`status` (143 = 128 + SIGTERM), as if SIGTERM had ended it.

    Parameters
    ----------
    message : str
        Why the program stops (default ``"terminated by SIGTERM"``).
    """

    status = 128 + int(signal.SIGTERM)

    def __init__(self, message: str = "terminated by SIGTERM") -> None:
        super().__init__(self.status)
        self.message = message

    def __str__(self) -> str:
        return self.message


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated(f"terminated by signal {signum}")


@contextlib.contextmanager
def terminate_on_sigterm() -> Iterator[None]:
    """Turn SIGTERM into :class:`Terminated` while the block runs (main thread, default handler).

    Outside the main thread, or when the program installed its own SIGTERM handler, this does
    nothing.

    Yields
    ------
    None
        While the block runs, SIGTERM raises :class:`Terminated` in the main thread; the
        previous handler is restored afterwards.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    try:
        previous = signal.getsignal(signal.SIGTERM)
    except ValueError:  # pragma: no cover - no signals on this platform
        yield
        return
    if previous is not signal.SIG_DFL:
        yield
        return
    signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _prefix(target: Path) -> str:
    """``.NAME.dqcad-tmp-``, NAME shortened so that the whole temporary name fits 255 bytes."""
    room = _NAME_BYTES - len(f".{TEMPORARY_MARK}") - 8 - 1 - 8  # pid (hex) - random (hex)
    name = os.fsencode(target.name)[:room]
    # cut on a character boundary (a name may be UTF-8 or any bytes)
    text = os.fsdecode(name)
    while len(os.fsencode(text)) > room:
        text = text[:-1]
    return f".{text}{TEMPORARY_MARK}"


def _remove_stale(folder: Path, prefix: str) -> None:
    """Remove temporaries for this target left by processes that no longer run."""
    try:
        entries = [e for e in os.scandir(folder) if e.name.startswith(prefix)]
    except OSError:
        return
    for entry in entries:
        pid_text = entry.name[len(prefix) :].partition("-")[0]
        try:
            pid = int(pid_text, 16)
        except ValueError:
            pid = -1
        if pid == os.getpid():
            with _lock:
                alive = os.path.abspath(entry.path) in _live
        elif pid > 0:
            try:
                os.kill(pid, 0)
                alive = True
            except ProcessLookupError:
                alive = False
            except OSError:  # exists, owned by someone else
                alive = True
        else:
            alive = False
        if not alive:
            with contextlib.suppress(OSError):
                os.unlink(entry.path)


def is_temporary(path: str | os.PathLike[str]) -> bool:
    """Return whether ``path`` is a temporary of a group that has not committed yet.

    Parameters
    ----------
    path : str or os.PathLike
        Any file path.

    Returns
    -------
    bool
    """
    with _lock:
        return os.path.abspath(os.fspath(path)) in _live


def shown_name(path: str | os.PathLike[str]) -> str:
    """The name to show for ``path`` in a message: its target when it is a live temporary.

    Parameters
    ----------
    path : str or os.PathLike
        Any file path.

    Returns
    -------
    str
        The file the user asked for (``out.stl``, not ``.out.stl.dqcad-tmp-...``).
    """
    with _lock:
        target = _live.get(os.path.abspath(os.fspath(path)))
    return os.fspath(path) if target is None else str(target)


def remove_open_temporaries() -> None:
    """Remove the temporaries of every open group of this process (before a hard exit)."""
    with _lock:
        paths = list(_live)
    for path in paths:
        with contextlib.suppress(OSError):
            os.unlink(path)


def remove_temporaries_of(folder: str | os.PathLike[str], pid: int) -> None:
    """Remove the temporaries that process ``pid`` left in ``folder`` (a killed worker's).

    Parameters
    ----------
    folder : str or os.PathLike
        A folder outputs were written into.
    pid : int
        The process id of the writer that was killed.
    """
    tag = f"{TEMPORARY_MARK}{pid:x}-"
    try:
        entries = [e.path for e in os.scandir(folder) if e.name.startswith(".") and tag in e.name]
    except OSError:
        return
    for path in entries:
        with contextlib.suppress(OSError):
            os.unlink(path)


def _create(target: Path) -> Path:
    """Reserve a temporary name beside ``target`` and register it; the writer creates the file.

    A file is created and removed at once, so that a folder that takes no file is refused
    before anything is built; the temporary itself exists only from when its writer opens it
    (the bytes ready) until it is renamed, so a process killed while it builds leaves none.
    """
    folder = target.parent
    if not folder.is_dir():
        raise ExportError(
            f"cannot write {target}: expected an existing directory, but {folder} does not exist"
        )
    prefix = _prefix(target)
    _remove_stale(folder, prefix)
    temporary = folder / f"{prefix}{os.getpid():x}-{os.urandom(4).hex()}"
    try:  # the folder takes a file: know it now, but leave no file while the body is made
        os.close(os.open(temporary, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
        os.unlink(temporary)
    except OSError as exc:
        raise ExportError(
            f"cannot write {target}: cannot create a file in {folder} ({exc.strerror or exc})"
        ) from None
    with _lock:
        _live[os.path.abspath(temporary)] = target
    return temporary


def _release(temporary: Path, remove: bool) -> None:
    with _lock:
        _live.pop(os.path.abspath(temporary), None)
    if remove:
        with contextlib.suppress(OSError):
            os.unlink(temporary)


def _sync(temporary: Path, target: Path) -> None:
    try:
        fd = os.open(temporary, os.O_RDONLY)
    except OSError as exc:  # a writer removed or renamed its file
        raise ExportError(f"cannot write {target}: {exc.strerror or exc}") from None
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_paths(targets: Sequence[str | os.PathLike[str]]) -> Iterator[list[Path]]:
    """Write several files all or none: yield one temporary path per target, rename at the end.

    Each temporary is a name reserved beside its target (its folder checked to take a file);
    the writer creates it, by path or with ``open(temporary, "wb")``, once the bytes are ready.
    When the block ends normally every temporary is synced to disk and renamed onto its target
    (one never written is an error); when it raises, every temporary is removed and the targets
    are left as they were. A target that is itself a live temporary of an enclosing group is passed
    through unchanged (no second temporary; the enclosing group renames it).

    Parameters
    ----------
    targets : sequence of str or os.PathLike
        Destination files; their folders must exist.

    Yields
    ------
    list of pathlib.Path
        The temporaries, in the order of ``targets``.

    Raises
    ------
    ExportError
        When a folder is missing or a temporary cannot be created, synced or renamed
        (``cannot write TARGET: REASON``). Exceptions raised inside the block propagate
        unchanged after the clean-up.

    Notes
    -----
    The renames run one after another: if the file system refuses one of them (rare, since
    every temporary already sits in its target's folder), the targets renamed before it keep
    their new content and the remaining temporaries are removed.
    """
    paths = [Path(os.fspath(t)) for t in targets]
    owned: list[tuple[Path, Path]] = []  # (temporary, target) that this group renames
    yielded: list[Path] = []
    guard = contextlib.ExitStack()
    try:
        guard.enter_context(terminate_on_sigterm())
        for target in paths:
            if is_temporary(target):
                yielded.append(target)
            else:
                temporary = _create(target)
                owned.append((temporary, target))
                yielded.append(temporary)
        yield yielded
        for temporary, target in owned:
            _sync(temporary, target)
        for index, (temporary, target) in enumerate(owned):
            try:
                os.replace(temporary, target)
            except OSError as exc:
                for rest, _ in owned[index:]:
                    _release(rest, remove=True)
                del owned[index:]
                raise ExportError(f"cannot write {target}: {exc.strerror or exc}") from None
            _release(temporary, remove=False)
        owned.clear()
    finally:
        for temporary, _ in owned:
            _release(temporary, remove=True)
        guard.close()


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike[str]) -> Iterator[Path]:
    """Write one file atomically: :func:`atomic_paths` for a single target.

    Parameters
    ----------
    target : str or os.PathLike
        Destination file; its folder must exist.

    Yields
    ------
    pathlib.Path
        The temporary to write (or ``target`` itself when it is a live temporary).

    Raises
    ------
    ExportError
        As :func:`atomic_paths`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from dqcad.files import atomic_path
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(folder / "note.txt") as temporary:
    ...     _ = temporary.write_text("hello")
    >>> (folder / "note.txt").read_text(), sorted(p.name for p in folder.iterdir())
    ('hello', ['note.txt'])
    """
    with atomic_paths([target]) as (temporary,):
        yield temporary


def write_atomic(target: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``target`` atomically (see :func:`atomic_paths`).

    Parameters
    ----------
    target : str or os.PathLike
        Destination file; its folder must exist.
    data : bytes
        The complete content.

    Returns
    -------
    pathlib.Path
        ``target``.

    Raises
    ------
    ExportError
        ``cannot write TARGET: REASON`` when the file cannot be written; the target is untouched.
    """
    path = Path(os.fspath(target))
    with atomic_path(path) as temporary:
        try:
            with open(temporary, "wb") as stream:
                stream.write(data)
        except OSError as exc:
            raise ExportError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path
