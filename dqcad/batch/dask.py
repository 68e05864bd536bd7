"""The cluster route: one Dask task per parameter set on a ``distributed`` cluster.

Each task carries the model's sources (:class:`~dqcad.batch.sources.ModelSources`), so a worker
needs only dqcad installed: it writes the sources into a private folder once, loads the model,
and builds the set with :func:`~dqcad.pipeline.build_model_bytes`, the pipeline's own code
path. By default the worker returns the bytes and the client writes them atomically where the
outputs say (no shared file system); with fsspec URLs as outputs the worker writes them itself.

A set that fails is a record with its error; a task whose worker was lost is run again on
another worker by the scheduler (``distributed.scheduler.allowed-failures`` times), and a task
that raises is retried ``retries`` times; only a set that fails everywhere is a failure.
Ctrl-C cancels every task that has not finished.

This module imports ``distributed``; install it with ``pip install 'dqcad[dask]'``.
"""

from __future__ import annotations

import contextlib
import logging
import os
import weakref
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from dqcad.batch.outputs import check_templates, save_record, strip_data
from dqcad.batch.sources import ModelSources, release
from dqcad.errors import DqcadError, InputError
from dqcad.pipeline import BuildRecord, build_model_bytes, check_outputs

__all__ = ["build_on_cluster", "dashboard_link", "open_client"]

EXTRA = "pip install 'dqcad[dask]'"
_no_dashboard: weakref.WeakSet[Any] = weakref.WeakSet()  # local clients whose pages are empty


def _distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise InputError(
            f"--scheduler needs Dask's distributed scheduler, which is not installed: {EXTRA}"
        ) from None
    return distributed


@contextlib.contextmanager
def open_client(
    scheduler: str, *, workers: int | None = None, dashboard: bool = True
) -> Iterator[Any]:
    """Connect to a cluster (or start a local one) and close everything on the way out.

    Parameters
    ----------
    scheduler : str
        A scheduler address (``tcp://HOST:8786``, ``tls://...``) or ``"local"`` for a
        ``distributed.LocalCluster`` of worker processes on this machine (on 127.0.0.1).
    workers : int, optional
        Worker processes of a local cluster (default: one per core).
    dashboard : bool, optional
        Report the dashboard of a local cluster (served on a free port; its pages need
        bokeh, and :func:`dashboard_link` gives None without it).

    Yields
    ------
    distributed.Client

    Raises
    ------
    InputError
        When distributed is not installed, or the scheduler cannot be reached.
    """
    distributed = _distributed()
    cluster = None
    client = None
    try:
        if scheduler == "local":
            import importlib.util

            # the scheduler's HTTP server always starts: on a free port, never a fixed one
            cluster = distributed.LocalCluster(
                n_workers=workers or os.cpu_count() or 1,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address="127.0.0.1:0",
                silence_logs=logging.CRITICAL,  # cancelled tasks, heartbeats at close: no news
            )
            client = distributed.Client(cluster)
            # the dashboard's pages need bokeh; without it the link would show nothing
            if not (dashboard and importlib.util.find_spec("bokeh") is not None):
                _no_dashboard.add(client)
        else:
            try:
                client = distributed.Client(scheduler, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise InputError(
                    f"cannot reach the Dask scheduler at {scheduler}: {exc}; start one with "
                    "'dask scheduler' and 'dask worker ADDRESS', or use --scheduler local"
                ) from None
        yield client
    finally:
        if client is not None:
            with contextlib.suppress(Exception):
                client.close()
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close()


def dashboard_link(client: Any) -> str | None:
    """Return the dashboard's address of the client's scheduler, or None when it has none.

    Parameters
    ----------
    client : distributed.Client

    Returns
    -------
    str or None
    """
    try:
        if client in _no_dashboard:
            return None
        if "dashboard" not in client.scheduler_info().get("services", {}):
            return None
        return str(client.dashboard_link)
    except Exception:
        return None


@dataclass(frozen=True)
class _Job:
    """One set for a worker (plain data)."""

    sources: ModelSources
    set_name: str
    values: dict[str, Any]
    assignments: tuple[str, ...]
    outputs: tuple[str, ...]
    tolerance: float | None
    parts: tuple[str, ...] | None
    with_traceback: bool
    direct: bool


def _build_on_worker(job: _Job) -> BuildRecord:
    """Build one set on a worker; a failure becomes a record, never an exception."""
    folder = None
    try:
        model, folder = job.sources.load()
        record = build_model_bytes(
            model, job.values, job.outputs, assignments=job.assignments,
            tolerance=job.tolerance, parts=job.parts, set_name=job.set_name, measure=True,
        )  # fmt: skip
        record = save_record(record) if job.direct else replace(record, bodies={})
    except Exception as exc:
        record = BuildRecord.failed(job.set_name, job.values, exc, job.with_traceback)
    if folder is not None and not record.ok:  # name the user's folder, not the private copy
        record = replace(
            record,
            error=(record.error or "").replace(str(folder), job.sources.origin),
            traceback=record.traceback
            and record.traceback.replace(str(folder), job.sources.origin),
        )
    return record


def build_on_cluster(
    client: Any,
    model: Any,
    sets: Mapping[str, Mapping[str, Any]],
    outputs: Sequence[str],
    *,
    assignments: Sequence[str] = (),
    tolerance: float | None = None,
    parts: Sequence[str] | None = None,
    retries: int = 2,
    with_traceback: bool = False,
    on_record: Callable[[BuildRecord], None] | None = None,
) -> list[BuildRecord]:
    """Build every set as one Dask task; write the outputs as the records come back.

    Parameters
    ----------
    client : distributed.Client
        A connected client (see :func:`open_client`).
    model : Model
        The loaded model (:func:`~dqcad.models.load_model`); its file and local imports are
        sent to the workers.
    sets : mapping of str to mapping
        Set name to parameter values.
    outputs : sequence of str
        Output names with ``{set}`` (and ``{part}``); local files (written by this client) or
        fsspec URLs (written by the workers).
    assignments, tolerance, parts
        As :func:`~dqcad.pipeline.build_sets`.
    retries : int, optional
        Times a task that raised is run again (a lost worker's tasks are rescheduled by the
        scheduler regardless).
    with_traceback : bool, optional
        Keep the traceback of a failed set.
    on_record : callable, optional
        Called as ``on_record(record)`` in completion order, after the set's files were
        written, with the outputs' ``data`` still attached (None for URL outputs).

    Returns
    -------
    list of BuildRecord
        One per set in the order of ``sets``, without the outputs' data.

    Raises
    ------
    InputError
        A set's parameters do not fit the model, or the outputs do not fit the sets. Nothing
        was submitted.
    KeyboardInterrupt
        After cancelling every unfinished task.
    """
    distributed = _distributed()
    direct = check_templates(outputs)
    names = tuple(check_outputs(outputs, list(sets), files=not direct))
    for name, values in sets.items():
        try:
            model.resolve(values, list(assignments))
        except InputError as exc:
            raise InputError(f"parameter set {name!r}: {exc}") from None
    sources = ModelSources.of(model.path)
    jobs = [
        _Job(sources, name, dict(values), tuple(assignments), names, tolerance,
             None if parts is None else tuple(parts), with_traceback, direct)
        for name, values in sets.items()
    ]  # fmt: skip
    if not jobs:
        return []
    token = os.urandom(4).hex()
    futures = client.map(
        _build_on_worker,
        jobs,
        key=[f"dqcad-build-{token}-{i}-{job.set_name}" for i, job in enumerate(jobs)],
        retries=retries,
        pure=False,
    )
    index = {future.key: i for i, future in enumerate(futures)}
    done: dict[int, BuildRecord] = {}
    notify = on_record or (lambda record: None)
    try:
        # results are fetched by the client's own event loop as tasks finish
        finished = distributed.as_completed(futures, with_results=True, raise_errors=False)
        for future, result in finished:
            i = index[future.key]
            record = _result(future, result, jobs[i])
            future.release()
            if record.ok and not direct:
                try:
                    save_record(record)
                except DqcadError as exc:
                    record = BuildRecord.failed(jobs[i].set_name, jobs[i].values, exc)
            notify(record)
            done[i] = strip_data(record)
    except KeyboardInterrupt:
        with contextlib.suppress(Exception):
            client.cancel([f for i, f in enumerate(futures) if i not in done], force=True)
        raise  # (the workers' copies go at their exit, or at the next load on the machine)
    # Each worker removes its private copy of the model's sources (see sources.release).
    with contextlib.suppress(Exception):
        client.run(release, sources.digest)
    return [done[i] for i in range(len(jobs))]


def _result(future: Any, result: Any, job: _Job) -> BuildRecord:
    """The record a task returned, or a failure record when it failed on every worker."""
    if future.status == "finished" and isinstance(result, BuildRecord):
        return result
    # KilledWorker (lost on too many workers), the task raised, or it was cancelled
    exc = result[1] if isinstance(result, tuple) and len(result) == 3 else result
    if not isinstance(exc, BaseException):
        exc = RuntimeError(f"task ended as {future.status}")
    record = BuildRecord.failed(job.set_name, job.values, exc)
    return replace(record, error=f"worker failed: {type(exc).__name__}: {exc}")
