"""The build worker: one fresh Python process per build, so the server survives any model.

The server starts ``python -m dqcad.viewer.worker`` ahead of time; the worker imports dqcad
(the slow part), prints one ``ready`` line and waits for one job on stdin, a JSON line::

    {"job": "build" | "step", "model": PATH, "values": {...}, "assignments": [...],
     "out": DIR, "timeout": SECONDS}

It loads and builds the model exactly as ``dqcad build`` does, writes ``model.glb``,
``scene.json``, ``vertices.npy`` and ``faces.npy`` (or ``model.step``) into ``out``, prints one
JSON line with the outcome and exits. A fresh process per build means an edited helper module
is imported anew, and an exception, an endless loop or a crash of the model cannot take the
server down: an endless loop is stopped by :func:`faulthandler.dump_traceback_later` after
``timeout`` seconds (the server kills the process shortly after, in case even that fails), and
a crash leaves its Python traceback on stderr, from which the server reads the model's file and
line.
"""

from __future__ import annotations

import faulthandler
import json
import os
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

#: Marks the stack printed on stderr when the model calls ``os._exit``.
EXIT_MARK = "dqcad-view: the model called os._exit"

#: The environment variable that gives a worker its memory limit in bytes (``RLIMIT_AS``).
MEMORY_ENV = "DQCAD_VIEW_MEMORY_LIMIT"


def memory_limit() -> int | None:
    """The worker's address-space limit in bytes from :data:`MEMORY_ENV` (None: no limit).

    Returns
    -------
    int or None
    """
    text = os.environ.get(MEMORY_ENV, "").strip()
    return int(text) if text and int(text) > 0 else None


def _limit_memory() -> None:
    """Cap this process's address space (soft and hard, so a model cannot lift it)."""
    limit = memory_limit()
    if limit is None:
        return
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def _memory_advice(exc: BaseException) -> str:
    """The line a MemoryError's report ends with: the limit and how to raise it."""
    limit = memory_limit()
    chain: list[BaseException] = []
    cause: BaseException | None = exc
    while isinstance(cause, BaseException) and cause not in chain:  # the pipeline wraps it
        chain.append(cause)
        cause = cause.__cause__ or getattr(cause, "original", None)
    if limit is None or not any(isinstance(e, MemoryError) for e in chain):
        return ""
    return (
        f"\nthe build went over the viewer's memory limit of {limit / 2**20:,.0f} MB; raise it "
        "with dqcad view --memory-limit MB, or make the model smaller"
    )


def build_model(
    path: str,
    values: dict[str, Any],
    assignments: list[str],
    loaded: Callable[[Any], None] | None = None,
) -> tuple[Any, dict[str, Any], dict[str, Any]]:
    """Load the model and build it with ``values`` then ``assignments``, as ``dqcad build`` does.

    This is the one place the viewer calls dqcad's model pipeline
    (:func:`dqcad.pipeline.build_model`).

    Parameters
    ----------
    path : str
        The model script.
    values : dict
        Parameter values as JSON (they override the defaults).
    assignments : list of str
        ``name=value`` texts as ``-P`` takes them (applied after ``values``).
    loaded : callable, optional
        Called with the loaded model before it is built (the page's inputs need the parameter
        schema even when the build then fails).

    Returns
    -------
    model : dqcad.models.Model
    parameters : dict
        The resolved parameter values, in JSON form.
    parts : dict of str to Body
        The built parts by name (the model file's stem when build() returned one body).

    Raises
    ------
    ModelError, InputError
        As ``dqcad build`` raises them.
    """
    from dqcad.models import load_model
    from dqcad.pipeline import build_model as pipeline_build

    model = load_model(path)
    if loaded is not None:
        loaded(model)
    record = pipeline_build(model, values, assignments=assignments, measure=False)
    return model, record.parameters, record.bodies


#: Module file -> its resolved path (None when it cannot be resolved), filled while the worker
#: waits for its job: resolving ~800 imported modules costs tenths of a second under load, which
#: the reply after a save must not wait for.
_RESOLVED: dict[str, Path | None] = {}


#: Folder -> its resolved path: modules share few folders, so one resolve serves many files.
_FOLDERS: dict[str, Path] = {}


def _resolve_modules() -> dict[str, Path | None]:
    """Resolve the file of every module in ``sys.modules`` not yet in :data:`_RESOLVED`.

    A file's folder is resolved once for all its modules; only a file that is itself a
    symbolic link is resolved on its own.
    """
    for module in list(sys.modules.values()):
        name = getattr(module, "__file__", None)
        if not isinstance(name, str) or name in _RESOLVED:
            continue
        try:
            if os.path.islink(name):
                _RESOLVED[name] = Path(name).resolve()
                continue
            folder, base = os.path.split(os.path.abspath(name))
            if folder not in _FOLDERS:
                _FOLDERS[folder] = Path(folder).resolve()
            _RESOLVED[name] = _FOLDERS[folder] / base
        except (OSError, RuntimeError):
            _RESOLVED[name] = None
    return _RESOLVED


def _local_modules(model_path: Path) -> list[str]:
    """The model file and every imported module file under the model's folder."""
    folder = model_path.resolve().parent
    files = {str(model_path.resolve())}
    for file in _resolve_modules().values():
        if file is None:
            continue
        local = file.is_relative_to(folder) and "site-packages" not in file.parts
        if file.suffix == ".py" and local:
            files.add(str(file))
    return sorted(files)


def _error_reply(exc: BaseException, model_path: Path) -> dict[str, Any]:
    from dqcad.errors import DqcadError, ModelError
    from dqcad.models import model_error

    if not isinstance(exc, ModelError):
        located = model_error(exc, model_path)
        if getattr(located, "lineno", None) is not None and not isinstance(exc, DqcadError):
            exc = located
        elif getattr(located, "lineno", None) is not None:
            where = str(located).splitlines()[0]
            text = f"{where}\n{type(exc).__name__}: {exc}"
            return {
                "ok": False,
                "error": text,
                "file": getattr(located, "filename", None),
                "line": located.lineno,  # type: ignore[attr-defined]
            }
    text = str(exc) if isinstance(exc, ModelError) else f"{type(exc).__name__}: {exc}"
    return {
        "ok": False,
        "error": text,
        "file": getattr(exc, "filename", None),
        "line": getattr(exc, "lineno", None),
        "traceback": "".join(traceback.format_exception(exc)),
    }


def run_job(job: dict[str, Any]) -> dict[str, Any]:
    """Do one job and return the JSON-ready reply; never raises for a model's failure.

    Parameters
    ----------
    job : dict
        As described in the module docstring.

    Returns
    -------
    dict
        ``ok``, and on success ``build_time`` (and ``build_cpu``, its CPU seconds),
        ``triangles``; on failure ``error``, ``file`` and ``line``; always ``time`` and ``cpu``
        (the whole job's wall and CPU seconds), ``watch`` (the files to watch) and, once the
        model loaded, ``schema`` and ``values``.
    """
    import numpy as np

    model_path = Path(job["model"])
    out = Path(job["out"])
    reply: dict[str, Any] = {"ok": False}
    started, cpu_started = time.perf_counter(), time.process_time()

    def loaded(model: Any) -> None:
        reply["schema"] = model.schema()

    try:
        _, params, parts = build_model(
            str(model_path), job.get("values") or {}, job.get("assignments") or [], loaded
        )
        reply["values"] = params
        if job.get("job") == "step":
            from dqcad.export import export

            bodies = list(parts.values())
            body = bodies[0] if len(bodies) == 1 else sum(bodies[1:], bodies[0])
            export(body, out / "model.step")
            reply.update(ok=True, build_time=time.perf_counter() - started)
        else:
            from dqcad.viewer.scene import combined_mesh, view_payload

            vertices, faces = combined_mesh(parts)  # the meshing: part of the build's time
            reply["build_time"] = time.perf_counter() - started
            reply["build_cpu"] = time.process_time() - cpu_started
            if len(faces) == 0:
                raise ValueError("build() returned an empty body: no triangles to show")
            glb, scene, vertices, faces = view_payload(parts)
            (out / "scene.json").write_text(json.dumps(scene), encoding="utf-8")
            (out / "model.glb").write_bytes(glb)
            np.save(out / "vertices.npy", vertices)
            np.save(out / "faces.npy", faces)
            reply.update(ok=True, triangles=int(len(faces)), parts=list(parts))
    except (Exception, SystemExit) as exc:  # sys.exit() in a model: its line, not a dead worker
        reply.update(_error_reply(exc, model_path))
        reply["error"] += _memory_advice(exc)
    reply["watch"] = _local_modules(model_path)
    reply["time"] = time.perf_counter() - started
    reply["cpu"] = time.process_time() - cpu_started
    return reply


def _guard_exit() -> None:
    """Print the caller's stack before ``os._exit`` so the server can name the model's line."""
    real_exit = os._exit

    def _exit(status: int) -> None:
        sys.stderr.write(EXIT_MARK + f" ({status})\n")
        sys.stderr.write("".join(traceback.format_stack()[:-1]))
        sys.stderr.flush()
        real_exit(status)

    os._exit = _exit  # type: ignore[assignment]


def main() -> int:
    """Entry point of ``python -m dqcad.viewer.worker``; returns the exit status.

    The worker imports the pipeline, prints ``{"ready": pid}`` as one JSON line, reads one job
    as a JSON line from stdin, runs it (with a faulthandler time limit when the job has a
    ``timeout``) and prints the reply as one JSON line; a model's own prints go to stderr.

    Returns
    -------
    int
        0 (also when stdin closes without a job).
    """
    faulthandler.enable(file=sys.stderr, all_threads=True)
    # the slow imports happen while the worker waits for its job, not after the save
    import numpy.ma  # noqa: F401  (numpy loads it on first use of some functions)

    import dqcad.algebra
    import dqcad.bodies
    import dqcad.curves
    import dqcad.dsl
    import dqcad.export
    import dqcad.interpolation
    import dqcad.kernels.mesh
    import dqcad.models
    import dqcad.pipeline
    import dqcad.render
    import dqcad.surfaces
    import dqcad.viewer.scene  # noqa: F401  (what import dqcad loads lazily: not after a save)

    _resolve_modules()  # what is imported by now, before the job: only the model's are left
    _limit_memory()  # after dqcad's imports, before the model's code runs
    # the reply goes to a private copy of fd 1; fd 1 itself becomes stderr, so neither a model's
    # print() nor what C code or os.write(1, ...) puts there can garble the reply line
    sys.stdout.flush()
    stdout = os.fdopen(os.dup(1), "w", encoding="utf-8")
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    stdout.write(json.dumps({"ready": os.getpid()}) + "\n")
    stdout.flush()
    line = sys.stdin.readline()
    if not line.strip():
        return 0
    job = json.loads(line)
    timeout = float(job.get("timeout") or 0)
    if timeout > 0:
        faulthandler.dump_traceback_later(timeout, exit=True, file=sys.stderr)
    _guard_exit()
    reply = run_job(job)
    faulthandler.cancel_dump_traceback_later()
    stdout.write(json.dumps(reply) + "\n")
    stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
