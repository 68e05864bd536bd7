"""The local viewer server: the page, its assets, the current model's outputs and live updates.

It binds to the loopback interface only, answers only requests whose ``Host`` is that address
(so a web page elsewhere cannot reach it by DNS rebinding), and serves exactly two kinds of
files: the viewer's own assets, listed once at start-up, and the outputs of the current build,
by fixed names. No request path is ever joined onto a directory, so ``..``, encoded dots,
absolute paths and symbolic links cannot lead anywhere else.
"""

from __future__ import annotations

import contextlib
import io
import ipaddress
import json
import os
import select
import shutil
import socket
import tempfile
import threading
import time
import urllib.parse
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from dqcad.errors import InputError
from dqcad.viewer import STATIC
from dqcad.viewer.builds import WorkerPool

__all__ = [
    "MAX_STREAMS",
    "STATIC",
    "ViewerServer",
    "check_loopback",
    "default_memory_limit",
    "static_files",
]

_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".txt": "text/plain; charset=utf-8",
    "": "text/plain; charset=utf-8",
}

#: Downloads of what is shown: name -> (content type, how it is made).
DOWNLOADS = {
    "stl": "model/stl",
    "3mf": "model/3mf",
    "step": "model/step",
}


#: Event streams (open pages) served at once; each holds a thread. More get a 503.
MAX_STREAMS = 32


def default_memory_limit() -> int:
    """Half of this machine's physical memory, in bytes: the default limit of a build worker.

    A model that would need more is stopped with a MemoryError instead of making the machine
    swap; ``dqcad view --memory-limit`` sets another.

    Returns
    -------
    int
        Bytes (4 GiB when the machine does not say how much memory it has).
    """
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 4 * 2**30
    return max(total // 2, 2**30)


def check_loopback(host: str) -> str:
    """Return ``host`` when it is a loopback address, else raise InputError.

    Parameters
    ----------
    host : str
        ``127.0.0.1``, ``::1`` or ``localhost``.

    Raises
    ------
    InputError
        For any other address: the viewer runs the model's code and serves its files, so it must
        not be reachable from other machines.
    """
    if host == "localhost":
        return "127.0.0.1"
    try:
        address = ipaddress.ip_address(host)
    except ValueError:
        address = None
    if address is None or not address.is_loopback:
        raise InputError(
            f"expected a loopback address (127.0.0.1, ::1 or localhost) to bind the viewer to, "
            f"got {host!r}; the viewer runs model code and serves its files, so it listens on "
            "this machine only"
        )
    return host


def static_files(root: Path = STATIC) -> dict[str, Path]:
    """Every regular file under ``root`` by its ``/``-separated relative path; links are skipped.

    Parameters
    ----------
    root : pathlib.Path

    Returns
    -------
    dict of str to pathlib.Path
    """
    files: dict[str, Path] = {}
    for folder, dirs, names in os.walk(root, followlinks=False):
        dirs[:] = [d for d in dirs if not (Path(folder) / d).is_symlink()]
        for name in names:
            path = Path(folder) / name
            if path.is_symlink() or not path.is_file():
                continue
            files[path.relative_to(root).as_posix()] = path
    return files


class _State:
    """The server's view of the model: the last good build, the last error, who is waiting."""

    def __init__(self) -> None:
        self.changed = threading.Condition()
        self.seq = 0  # bumps on every change the page should hear about
        self.version = 0  # bumps on every successful build
        self.status = "building"
        self.error: dict[str, Any] | None = None
        self.schema: dict[str, Any] | None = None
        self.values: dict[str, Any] = {}
        self.build_time: float | None = None
        self.triangles: int | None = None
        self.build_dir: Path | None = None
        self.sources: dict[str, tuple[int, int] | None] = {}  # stamps of the shown build's files
        self.changed_at: float | None = None  # when the watcher saw the file change
        self.timing: dict[str, float] = {}  # the last build: stage times (epoch s), durations (s)

    def snapshot(self) -> dict[str, Any]:
        return {
            "seq": self.seq,
            "version": self.version,
            "status": self.status,
            "error": self.error,
            "schema": self.schema,
            "values": self.values,
            "buildTime": self.build_time,
            "triangles": self.triangles,
            "changedAt": self.changed_at,
            "timing": self.timing,
        }


class ViewerServer:
    """Build a model in worker processes and serve the viewer page for it on the loopback.

    Parameters
    ----------
    model : str or path-like
        The model script.
    assignments : list of str
        ``name=value`` parameter texts (``-P``), applied before the page's own values.
    host : str
        A loopback address (anything else raises InputError).
    port : int
        0 picks a free port.
    timeout : float
        Seconds a build may take.
    watch : bool
        Rebuild when the model or a local module it imports changes.
    polling : bool or None
        Poll file times instead of using ``watchfiles``; None uses watchfiles when installed.
    memory_limit : int, None or "default"
        Bytes of address space a build worker may use; "default" is
        :func:`default_memory_limit`, None no limit.
    max_streams : int
        Pages that may listen for updates at once (:data:`MAX_STREAMS`); more get a 503.

    Raises
    ------
    InputError
        For a non-loopback host, or a memory limit or stream count that is not positive.
    """

    def __init__(
        self,
        model: str | os.PathLike[str],
        assignments: list[str] | tuple[str, ...] = (),
        host: str = "127.0.0.1",
        port: int = 0,
        timeout: float = 60.0,
        watch: bool = True,
        polling: bool | None = None,
        memory_limit: int | str | None = "default",
        max_streams: int = MAX_STREAMS,
    ) -> None:
        self.host = check_loopback(host)
        self.model = Path(model)
        self.assignments = list(assignments)
        if memory_limit == "default":
            memory_limit = default_memory_limit()
        if memory_limit is not None and not (isinstance(memory_limit, int) and memory_limit > 0):
            raise InputError(
                f"expected a memory limit in bytes (a positive int) or None, got {memory_limit!r}"
            )
        if not (isinstance(max_streams, int) and max_streams > 0):
            raise InputError(f"expected a positive number of event streams, got {max_streams!r}")
        self.memory_limit = memory_limit
        self.max_streams = max_streams
        self._streams = threading.BoundedSemaphore(max_streams)
        self.pool = WorkerPool(timeout, memory_limit)
        self.state = _State()
        self.static = static_files()
        self.outputs = Path(tempfile.mkdtemp(prefix="dqcad-view-"))
        self.watch_files = [str(self.model.resolve())]
        self._requested: dict[str, Any] = {}
        self._wake = threading.Condition()
        self._pending = True
        self._builds = 0
        self._stop = threading.Event()
        self._step_lock = threading.Lock()
        self._watch_enabled = watch
        self._polling = polling
        self._watch_restart = threading.Event()
        #: the watched files' stamps as the latest build saw them: a watcher that starts (or
        #: restarts) compares against these, so a save before it was watching is not lost
        self._build_stamps: dict[str, tuple[int, int] | None] = {}
        self.httpd = ThreadingHTTPServer((self.host, port), _handler(self))
        self.httpd.daemon_threads = True
        self.port = self.httpd.server_address[1]
        self._threads: list[threading.Thread] = []

    @property
    def url(self) -> str:
        """The page's address."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    # ---- life cycle -----------------------------------------------------------------------

    def start(self) -> ViewerServer:
        """Start serving, building and watching in background threads; returns self.

        Returns
        -------
        ViewerServer
            ``self``, serving at :attr:`url`.
        """
        self.pool.warm()
        for target in (self.httpd.serve_forever, self._build_loop, self._watch_loop):
            if target == self._watch_loop and not self._watch_enabled:
                continue
            name = f"dqcad-view-{target.__name__}"
            thread = threading.Thread(target=target, daemon=True, name=name)
            thread.start()
            self._threads.append(thread)
        return self

    def close(self) -> None:
        """Stop the server, the watcher and the workers; remove the build outputs."""
        self._stop.set()
        with self._wake:
            self._wake.notify_all()
        with self.state.changed:
            self.state.changed.notify_all()
        self.httpd.shutdown()
        self.httpd.server_close()
        self.pool.close()
        for thread in self._threads:
            thread.join(timeout=5)
        shutil.rmtree(self.outputs, ignore_errors=True)

    def __enter__(self) -> ViewerServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- builds ---------------------------------------------------------------------------

    def request_build(self, values: dict[str, Any] | None = None, changed_at: float | None = None):
        """Ask for a rebuild (with new parameter values, when given); builds coalesce.

        Parameters
        ----------
        values : dict, optional
            Parameter values from the page; once given they replace the ``-P`` assignments.
        changed_at : float, optional
            When the watcher saw the file change (``time.time()``); the page is told it with
            the build's state.
        """
        with self._wake:
            if values is not None:
                self._requested = dict(values)
                self.assignments = []  # -P gave the starting values; the page's now win
            self._pending = True
            if changed_at is not None:
                self.state.changed_at = changed_at
            self._wake.notify_all()

    def _publish(self, **changes: Any) -> None:
        with self.state.changed:
            for key, value in changes.items():
                setattr(self.state, key, value)
            self.state.seq += 1
            self.state.changed.notify_all()

    def _build_loop(self) -> None:
        while not self._stop.is_set():
            with self._wake:
                while not self._pending and not self._stop.is_set():
                    self._wake.wait()
                if self._stop.is_set():
                    return
                self._pending = False
                values = dict(self._requested)
            self._publish(status="building")
            self._build_once(values)

    def _build_once(self, values: dict[str, Any]) -> None:
        self._builds += 1
        folder = self.outputs / f"build{self._builds}"
        folder.mkdir()
        job = {
            "job": "build",
            "model": str(self.model),
            "values": values,
            "assignments": self.assignments,
            "out": str(folder),
        }
        before = _stamps(self.watch_files)
        timing = {"changed": self.state.changed_at or 0.0, "started": time.time()}
        reply = self.pool.run(job, self.watch_files)
        timing["replied"] = time.time()
        for key, name in (("worker", "time"), ("worker_cpu", "cpu"), ("build_cpu", "build_cpu")):
            timing[key] = reply.get(name) or 0.0  # durations in seconds
        if reply.get("watch"):
            folders = _folders(self.watch_files)
            self.watch_files = list(reply["watch"])
            # what this build saw: the stamps from before it ran, and the files it found now
            self._build_stamps = {**_stamps(self.watch_files), **before}
            if _folders(self.watch_files) != folders:
                self._watch_restart.set()
        # a save while the worker ran (or while the watcher restarted) must not be lost
        after = _stamps(before)
        if after != before:
            self.request_build()
        schema = reply.get("schema") or self.state.schema
        if reply.get("ok"):
            previous = self.state.build_dir
            self._publish(
                status="ready",
                error=None,
                schema=schema,
                values=reply.get("values", {}),
                build_time=reply.get("build_time"),
                triangles=reply.get("triangles"),
                build_dir=folder,
                sources=before,  # the stamps of what is shown's sources, for the STEP export
                version=self.state.version + 1,
                timing=timing,
            )
            if previous is not None:
                shutil.rmtree(previous, ignore_errors=True)
        else:
            error = {k: reply.get(k) for k in ("error", "file", "line")}
            self._publish(status="error", error=error, schema=schema)
            shutil.rmtree(folder, ignore_errors=True)

    def wait_for(self, predicate, timeout: float = 60.0) -> dict[str, Any]:  # type: ignore[no-untyped-def]
        """Block until ``predicate(state snapshot)`` holds; return the snapshot.

        Raises
        ------
        TimeoutError
            When it does not hold within ``timeout`` seconds.
        """
        deadline = time.monotonic() + timeout
        with self.state.changed:
            while True:
                snap = self.state.snapshot()
                if predicate(snap):
                    return snap
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"viewer state did not settle: {snap}")
                self.state.changed.wait(left)

    def step_bytes(self) -> bytes:
        """The STEP file of what is shown, built in a worker once per build.

        The file is written to a folder of its own, so a rebuild that replaces the shown model
        meanwhile does not take it away: the answer is the STEP of what was shown when asked.

        Returns
        -------
        bytes

        Raises
        ------
        InputError
            When there is no model to export, the model's files changed since the shown build,
            or the export fails (the message says why).
        """
        with self._step_lock:
            with self.state.changed:  # one build's folder, values and sources
                folder, values = self.state.build_dir, self.state.values
                shown = dict(self.state.sources)
            if folder is None:
                raise InputError("no model has been built yet")
            cached = folder / "model.step"
            with contextlib.suppress(OSError):
                return cached.read_bytes()
            _check_sources(shown)
            out = Path(tempfile.mkdtemp(prefix="step", dir=self.outputs))
            try:
                job = {
                    "job": "step",
                    "model": str(self.model),
                    "values": values,
                    "assignments": [],
                    "out": str(out),
                }
                reply = self.pool.run(job, self.watch_files)
                target = out / "model.step"
                if not reply.get("ok") or not target.is_file():
                    raise InputError(f"STEP export failed: {reply.get('error')}")
                _check_sources(shown)  # a save while the worker ran
                data = target.read_bytes()
                with contextlib.suppress(OSError):  # kept for the next download of this build
                    if folder.is_dir():
                        os.replace(target, cached)
                return data
            finally:
                shutil.rmtree(out, ignore_errors=True)

    def mesh_file(self, kind: str) -> bytes:
        """STL or 3MF bytes of what is shown, written from the build's mesh.

        Raises
        ------
        InputError
            When there is no model yet, or a rebuild replaced it while it was read.
        """
        import numpy as np

        from dqcad.export import mesh_formats

        folder = self.state.build_dir
        if folder is None:
            raise InputError("no model has been built yet")
        try:
            vertices, faces = np.load(folder / "vertices.npy"), np.load(folder / "faces.npy")
        except OSError:
            raise InputError(
                "a rebuild replaced the shown model meanwhile; download again"
            ) from None
        stream = io.BytesIO()
        mesh_formats["." + kind](vertices, faces, stream)  # type: ignore[arg-type]
        return stream.getvalue()

    # ---- watching -------------------------------------------------------------------------

    def _watch_loop(self) -> None:
        use_polling = self._polling
        if use_polling is None:
            try:
                import watchfiles  # noqa: F401
            except ImportError:
                use_polling = True
            else:
                use_polling = False
        while not self._stop.is_set():
            self._watch_restart.clear()
            if use_polling:
                self._poll()
            else:
                self._watchfiles(_folders(self.watch_files))

    def _changed(self) -> None:
        self.request_build(changed_at=time.time())

    def _catch_up(self) -> None:
        """Rebuild when a watched file differs from what the latest build saw.

        A watcher sees changes from the moment it watches; this covers the time before (its
        start, a restart on new folders, a thread the machine's load kept waiting).
        """
        seen = dict(self._build_stamps)
        if seen and _stamps(seen) != seen:
            self._changed()

    def _as_built(self, now: dict[str, Any]) -> dict[str, Any]:
        """``now``'s files with the stamps the latest build saw (``now``'s own for the rest)."""
        recorded = self._build_stamps
        return {name: recorded.get(name, stamp) for name, stamp in now.items()}

    def _poll(self) -> None:
        seen = self._as_built(_stamps(self.watch_files))
        while not self._stop.is_set() and not self._watch_restart.is_set():
            time.sleep(0.1)
            now = _stamps(self.watch_files)  # the list of the latest build
            if set(now) != set(seen):
                # new files: compare them with what the build that found them saw, so a save
                # between that build and this look is not taken as the starting point
                seen = self._as_built(now)
            if now != seen:
                seen = now
                self._changed()

    def _watchfiles(self, folders: set[str]) -> None:
        import watchfiles

        stop = threading.Event()

        def relay() -> None:
            while not self._stop.is_set() and not self._watch_restart.is_set():
                self._watch_restart.wait(0.2)
            stop.set()

        threading.Thread(target=relay, daemon=True).start()

        # the folders, not the files: an editor that saves by renaming a new file over the old
        # one replaces the file the watch would be on
        def wanted(_change: Any, path: str) -> bool:
            return str(Path(path).resolve()) in self.watch_files  # the list of the latest build

        caught_up = False
        for changes in watchfiles.watch(
            *sorted(folders),
            watch_filter=wanted,
            recursive=False,
            step=20,
            stop_event=stop,
            rust_timeout=500,
            yield_on_timeout=True,  # the first yield says the watch is up: then catch up
        ):
            if changes:
                self._changed()
            if not caught_up:
                caught_up = True
                self._catch_up()
        stop.set()


def _check_sources(shown: dict[str, tuple[int, int] | None]) -> None:
    """Refuse a STEP export when the model's files changed since the shown build."""
    if _stamps(list(shown)) != shown:
        raise InputError(
            "the model's files changed since the shown build, so its STEP file would not "
            "be what is shown; wait for the rebuild and download again"
        )


def _folders(files: list[str] | set[str]) -> set[str]:
    return {str(Path(f).parent) for f in files}


def _stamps(files) -> dict[str, tuple[int, int] | None]:  # type: ignore[no-untyped-def]
    """Modification time and size of each file (None when it is missing)."""
    out: dict[str, tuple[int, int] | None] = {}
    for name in files:
        try:
            st = os.stat(name)
            out[name] = (st.st_mtime_ns, st.st_size)
        except OSError:
            out[name] = None
    return out


def _handler(server: ViewerServer) -> type[BaseHTTPRequestHandler]:
    class Handler(_Handler):
        viewer = server

    return Handler


class _Handler(BaseHTTPRequestHandler):
    viewer: ViewerServer
    server_version = "dqcad-view"
    protocol_version = "HTTP/1.1"
    timeout = 30.0  # a client that stops sending (a short body, an idle socket) frees its thread

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002
        pass  # the terminal shows build results, not every request

    # ---- helpers --------------------------------------------------------------------------

    def _send(self, status: int, body: bytes, kind: str, extra: dict[str, str] | None = None):
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("Referrer-Policy", "no-referrer")
        for key, value in (extra or {}).items():
            self.send_header(key, value)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _error(self, status: int, message: str) -> None:
        self._send(status, (message + "\n").encode(), "text/plain; charset=utf-8")

    def _json(self, data: Any, status: int = 200) -> None:
        self._send(status, json.dumps(data).encode(), "application/json")

    def _host_ok(self) -> bool:
        host = self.headers.get("Host", "")
        port = self.viewer.port
        allowed = {f"127.0.0.1:{port}", f"localhost:{port}", f"[::1]:{port}"}
        return host in allowed

    # ---- requests -------------------------------------------------------------------------

    def do_HEAD(self) -> None:
        self.do_GET()

    def do_GET(self) -> None:
        if not self._host_ok():
            return self._error(HTTPStatus.FORBIDDEN, "unexpected Host header")
        parsed = urllib.parse.urlsplit(self.path)
        path = parsed.path
        if path in ("/", "/index.html"):
            return self._static("index.html")
        if path.startswith("/static/"):
            return self._static(path[len("/static/") :])
        if path == "/api/state":
            return self._json(self.viewer.state.snapshot())
        if path == "/api/events":
            return self._events()
        if path in ("/api/model.glb", "/api/scene.json"):
            return self._output(path.rsplit("/", 1)[1])
        if path.startswith("/api/download/"):
            return self._download(path[len("/api/download/") :])
        return self._error(HTTPStatus.NOT_FOUND, "not found")

    def do_POST(self) -> None:
        if not self._host_ok():
            return self._error(HTTPStatus.FORBIDDEN, "unexpected Host header")
        origin = self.headers.get("Origin")
        if origin is not None and origin.rstrip("/") + "/" != self.viewer.url:
            return self._error(HTTPStatus.FORBIDDEN, "cross-origin request refused")
        if urllib.parse.urlsplit(self.path).path != "/api/params":
            return self._error(HTTPStatus.NOT_FOUND, "not found")
        # a JSON content type needs a CORS preflight from other origins, which we never grant
        if self.headers.get("Content-Type", "").split(";")[0].strip() != "application/json":
            return self._error(HTTPStatus.UNSUPPORTED_MEDIA_TYPE, "expected application/json")
        try:
            length = int(self.headers.get("Content-Length", "0"))
        except ValueError:
            length = -1
        if not 0 <= length <= 1_000_000:
            return self._error(HTTPStatus.BAD_REQUEST, "expected a JSON body under 1 MB")
        try:
            body = self.rfile.read(length)
        except TimeoutError:
            self.close_connection = True
            return self._error(HTTPStatus.REQUEST_TIMEOUT, "the request body did not arrive")
        try:
            data = json.loads(body or b"{}")
        except json.JSONDecodeError as exc:
            return self._error(HTTPStatus.BAD_REQUEST, f"expected JSON: {exc}")
        except RecursionError:
            return self._error(HTTPStatus.BAD_REQUEST, "expected JSON nested less deeply")
        values = data.get("values") if isinstance(data, dict) else None
        if not isinstance(values, dict):
            return self._error(HTTPStatus.BAD_REQUEST, 'expected {"values": {name: value}}')
        self.viewer.request_build(values)
        self._json({"accepted": True}, HTTPStatus.ACCEPTED)

    def _static(self, name: str) -> None:
        path = self.viewer.static.get(name)  # exact names only: nothing is joined to a folder
        if path is None:
            return self._error(HTTPStatus.NOT_FOUND, "not found")
        kind = _TYPES.get(path.suffix, "application/octet-stream")
        self._send(HTTPStatus.OK, path.read_bytes(), kind)

    def _output(self, name: str) -> None:
        folder = self.viewer.state.build_dir
        if folder is None:
            return self._error(HTTPStatus.NOT_FOUND, "no model has been built yet")
        try:
            body = (folder / name).read_bytes()
        except OSError:
            return self._error(HTTPStatus.NOT_FOUND, "the build was replaced; reload")
        kind = "model/gltf-binary" if name.endswith(".glb") else "application/json"
        self._send(HTTPStatus.OK, body, kind)

    def _download(self, name: str) -> None:
        stem, _, kind = name.rpartition(".")
        if kind not in DOWNLOADS or not stem or stem != self.viewer.model.stem:
            return self._error(HTTPStatus.NOT_FOUND, "not found")
        try:
            if kind == "step":
                body = self.viewer.step_bytes()
            else:
                body = self.viewer.mesh_file(kind)
        except InputError as exc:
            return self._error(HTTPStatus.CONFLICT, str(exc))
        disposition = f'attachment; filename="{self.viewer.model.stem}.{kind}"'
        self._send(HTTPStatus.OK, body, DOWNLOADS[kind], {"Content-Disposition": disposition})

    def _events(self) -> None:
        streams = self.viewer._streams
        if not streams.acquire(blocking=False):  # each stream holds a thread: bound them
            self.close_connection = True
            return self._error(
                HTTPStatus.SERVICE_UNAVAILABLE,
                f"too many pages are listening to this dqcad view (the limit is "
                f"{self.viewer.max_streams} event streams); close some of its tabs and reload",
            )
        try:
            self._stream_events()
        finally:
            streams.release()

    def _peer_closed(self) -> bool:
        """Whether the page hung up: its socket reads as closed (a page sends nothing here)."""
        try:
            poller = select.poll()  # not select(): no limit on the descriptor's number
            poller.register(self.connection, select.POLLIN)
            readable = poller.poll(0)
            return bool(readable) and self.connection.recv(1, socket.MSG_PEEK) == b""
        except (OSError, ValueError):
            return True

    def _stream_events(self) -> None:
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "keep-alive")
        self.end_headers()
        state = self.viewer.state
        last = -1
        quiet_since = time.monotonic()
        try:
            while not self.viewer._stop.is_set() and not self._peer_closed():
                with state.changed:
                    if state.seq == last:
                        state.changed.wait(0.5)  # short waits: a closed page frees its slot soon
                    snap = state.snapshot()
                if snap["seq"] != last:
                    last = snap["seq"]
                    self.wfile.write(f"event: state\ndata: {json.dumps(snap)}\n\n".encode())
                elif time.monotonic() - quiet_since > 15.0:
                    self.wfile.write(b": keep-alive\n\n")
                else:
                    continue
                quiet_since = time.monotonic()
                self.wfile.flush()
        except (BrokenPipeError, ConnectionResetError, OSError):
            pass
        with contextlib.suppress(OSError):
            self.close_connection = True
