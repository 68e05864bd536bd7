"""The batch options of `dqcad build`: --scheduler, the build cache, --manifest, --contact-sheet.

``dqcad build`` hands a build to :func:`build` when it has several parameter sets (the cache
applies) or asks for a batch feature; the library work is :func:`dqcad.batch.runner.build_batch`.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from dqcad.cli.common import PROG, Progress, UsageError, check_output_dir

MESH_SUFFIXES = (".stl", ".3mf", ".obj", ".glb")


def add_options(parser: argparse.ArgumentParser) -> None:
    """Add ``--scheduler``, ``--retries``, ``--no-cache``, ``--cache-dir``, ``--manifest`` and
    ``--contact-sheet`` to ``dqcad build``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The ``build`` sub-command's parser; the options go into one argument group.
    """
    group = parser.add_argument_group("batches of parameter sets")
    group.add_argument(
        "--scheduler",
        metavar="ADDRESS|local",
        help="build each set as a Dask task on this distributed scheduler (tcp://HOST:8786), "
        "or on a local cluster of -j worker processes ('local'); needs dqcad[dask]",
    )
    group.add_argument(
        "--retries",
        type=int,
        default=2,
        metavar="N",
        help="with --scheduler: times a task that raised is run again (default 2)",
    )
    group.add_argument(
        "--no-cache",
        action="store_true",
        help="build every set, neither reading nor filling the build cache",
    )
    group.add_argument(
        "--cache-dir",
        metavar="DIR",
        help="the build cache folder (default $DQCAD_CACHE_DIR, else ~/.cache/dqcad)",
    )
    group.add_argument(
        "--manifest",
        metavar="FILE.jsonl",
        help="write one JSON line per set: parameters, outputs, volume, area, bounds, "
        "validity, time, cache hit, error",
    )
    group.add_argument(
        "--contact-sheet",
        metavar="FILE.png",
        help="write a grid of small renders of the sets, labelled with their names",
    )


def wanted(args: argparse.Namespace, sets: dict[str, Any] | None) -> bool:
    """Whether this build goes through the batch route (cache, cluster, manifest, sheet).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``dqcad build`` options.
    sets : dict of str to dict, or None
        The parameter sets chosen from ``--params`` (None without a file).

    Returns
    -------
    bool
        True for ``--scheduler``, ``--manifest``, ``--contact-sheet``, URL outputs, or several
        sets with the cache on.
    """
    from dqcad.batch.outputs import is_url

    if args.scheduler or args.manifest or args.contact_sheet:
        return True
    if any(is_url(o) for o in args.outputs):  # explained there: URLs need a cluster
        return True
    return sets is not None and len(sets) > 1 and not args.no_cache


def build(
    args: argparse.Namespace, model: Any, sets: dict[str, Any] | None, progress: Progress
) -> list[Any]:
    """Build the sets through :func:`~dqcad.batch.runner.build_batch`; return their records.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``dqcad build`` options.
    model : Model
        The loaded model script.
    sets : dict of str to dict, or None
        Parameter sets by name; None builds the defaults as the set ``default``.
    progress : Progress
        Where stage and result lines go.

    Returns
    -------
    list of BuildRecord
        One per set, in the order they finished.

    Raises
    ------
    UsageError
        Bad output templates, an unwritable manifest or sheet folder, a contact sheet without
        Pillow or without a mesh output.
    CommandFailed
        When some sets failed (each already reported).
    """
    from dqcad.batch.outputs import check_templates

    sets = sets if sets is not None else {"default": {}}
    with _usage():
        urls = check_templates(args.outputs)
    for path in (args.manifest, args.contact_sheet):
        if path:
            check_output_dir(path)
    if args.contact_sheet:
        from dqcad.batch.sheet import require_pillow

        with _usage():
            require_pillow()  # before anything is built
    if args.contact_sheet and not any(
        Path(o).suffix.lower() in MESH_SUFFIXES for o in args.outputs
    ):
        raise UsageError(
            f"--contact-sheet renders a mesh output; add one of {', '.join(MESH_SUFFIXES)} "
            "to the -o outputs"
        )
    finished: list[Any] = []
    started = time.perf_counter()
    workers = min(args.jobs or os.cpu_count() or 1, len(sets))
    on = f" on {workers} workers" if workers > 1 and not args.scheduler else ""
    report = _Reporter(progress, len(sets), f"building {len(sets)} parameter sets{on}", finished)
    try:
        with contextlib.ExitStack() as stack:
            connect = None
            if args.scheduler:
                connect = _connector(args, stack, report)
            with progress.stage(report.label), _usage():
                results = _run(args, model, sets, connect, urls, report)
    finally:
        if args.manifest and finished:
            from dqcad.batch.manifest import write_manifest

            order = {name: i for i, name in enumerate(sets)}
            write_manifest(
                args.manifest, sorted(finished, key=lambda r: order[r.record.set]), model.path
            )
    if args.contact_sheet:
        with progress.stage(f"rendering the contact sheet of {len(results)} sets"), _usage():
            _contact_sheet(args.contact_sheet, results, args.outputs)
        progress.line(f"wrote {args.contact_sheet}")
    if not args.quiet:
        hits = sum(r.cache_hit for r in results)
        failed = sum(not r.record.ok for r in results)
        sys.stderr.write(
            f"{len(results)} set{'s' if len(results) != 1 else ''} in "
            f"{time.perf_counter() - started:.1f} s: "
            f"{len(results) - failed - hits} built, {hits} from the cache, {failed} failed\n"
        )
    return [r.record for r in results]


def _run(args, model, sets, connect, urls, report) -> list[Any]:
    from dqcad.batch.cache import BuildCache
    from dqcad.batch.runner import build_batch

    cache = None if args.no_cache or urls else BuildCache(args.cache_dir)
    workers = min(args.jobs or os.cpu_count() or 1, len(sets))
    # a per-set time limit of the local route (`--timeout`, when this dqcad build has it)
    timeout = getattr(args, "timeout", None)
    if timeout is not None and args.scheduler:
        raise UsageError(
            "--timeout limits local builds (-j); on a cluster, a stuck set is the "
            "deployment's to stop (dashboard, worker limits): drop --timeout or --scheduler"
        )
    return build_batch(
        model, sets, args.outputs, assignments=args.assignments, tolerance=args.tolerance,
        parts=args.parts or None, jobs=workers, connect=connect, cache=cache,
        retries=args.retries, with_traceback=args.debug, on_result=report,
        local_options={"timeout": timeout} if timeout is not None else None,
    )  # fmt: skip


def _connector(args: argparse.Namespace, stack: contextlib.ExitStack, report: _Reporter) -> Any:
    """A ``connect()`` that opens the cluster on first use; the stack closes it."""
    if args.retries < 0:
        raise UsageError(f"expected --retries >= 0, got {args.retries}")
    from dqcad.batch.dask import dashboard_link, open_client

    def connect() -> Any:
        where = "a local cluster" if args.scheduler == "local" else args.scheduler
        report.progress.update(f"connecting to {where}")
        client = stack.enter_context(open_client(args.scheduler, workers=args.jobs))
        link = dashboard_link(client)
        if link and not args.quiet:
            report.progress.error(f"Dask dashboard: {link}")
        count = len(client.scheduler_info().get("workers", {}))
        report.label = f"{report.label} on {count} Dask workers"
        report.progress.update(report.label)
        return client

    return connect


class _Reporter:
    """Counts finished sets; draws done, failed, rate and ETA; prints each set's result."""

    def __init__(self, progress: Progress, total: int, label: str, finished: list[Any]):
        self.progress = progress
        self.total = total
        self.label = label
        self.finished = finished
        self.failed = 0
        self.started = time.perf_counter()

    def __call__(self, result: Any) -> None:
        record = result.record
        self.finished.append(result)
        done = len(self.finished)
        self.failed += not record.ok
        elapsed = max(time.perf_counter() - self.started, 1e-9)
        rate = done / elapsed
        eta = (self.total - done) / rate if rate > 0 else 0.0
        filled = int(20 * done / self.total)
        bar = "#" * filled + "-" * (20 - filled)
        self.progress.update(
            f"{self.label} [{bar}] {done}/{self.total} done, {self.failed} failed, "
            f"{rate:.1f}/s, ETA {eta:.0f}s"
        )
        prefix = f"[{done}/{self.total}] {record.set}: "
        if record.ok:
            cached = " (cached)" if result.cache_hit else ""
            for out in record.outputs:
                self.progress.line(f"{prefix}wrote {out.path}{cached}")
            return
        if record.traceback:
            self.progress.error(record.traceback)
        self.progress.error(f"{PROG} build: error: [set {record.set}] {record.error}")


def _contact_sheet(path: str, results: list[Any], outputs: list[str]) -> None:
    from dqcad.batch.sheet import contact_sheet
    from dqcad.cli.meshfiles import read_mesh

    tiles = []
    for result in results:
        record = result.record
        mesh = None
        if record.ok:
            shown = next(o for o in record.outputs if Path(o.path).suffix.lower() in MESH_SUFFIXES)
            mesh = _read(shown.path, read_mesh)
        tiles.append((str(record.set), mesh))
    contact_sheet(tiles, path)


def _read(path: str, read_mesh: Any) -> Any:
    from dqcad.batch.outputs import is_url

    if not is_url(path):
        return read_mesh(path)
    import tempfile

    import fsspec

    with fsspec.open(path, "rb") as stream, tempfile.TemporaryDirectory() as folder:
        local = Path(folder) / Path(path).name
        local.write_bytes(stream.read())
        return read_mesh(local)


@contextlib.contextmanager
def _usage() -> Iterator[None]:
    from dqcad.errors import InputError

    try:
        yield
    except InputError as exc:
        raise UsageError(str(exc)) from None
