"""`dqcad build`: build a model script and export it by suffix, one or many parameter sets."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from dqcad.cli import batch
from dqcad.cli.common import (
    EXIT_FAILURE,
    EXIT_OK,
    EXIT_USAGE,
    PROG,
    CommandFailed,
    Progress,
    UsageError,
    add_parameter_options,
    check_model_path,
    check_output_dir,
    format_number,
    positive_int,
    timeout_seconds,
    tolerance_mm,
)
from dqcad.errors import DqcadError, InputError

EXAMPLES = """\
examples:
  dqcad build spring.py -o spring.stl
  dqcad build spring.py -P turns=8 -P wire=1.2 -o spring.stl -o spring.step
  dqcad build spring.py --params sets.json -o 'out/{set}.3mf' -j 4
  dqcad build gearbox.py -o 'parts/{part}.stl'          # build() returns a dict of parts
  dqcad build gearbox.py --part housing -o housing.stl
  dqcad build spring.py -o spring.stl --summary -       # JSON measures on stdout
  dqcad build spring.py --params sets.json -o 'out/{set}.stl' --scheduler tcp://HOST:8786 \\
      --manifest out/manifest.jsonl --contact-sheet out/sheet.png

Outputs are written atomically: a failing build leaves existing files untouched.
--timeout stops a parameter set that runs longer (default: no limit).
Exit status: 0 success, 1 model, geometry or write error or timeout, 2 usage error,
130 interrupted (Ctrl-C), 143 terminated (SIGTERM); no output file is left by a failure.
"""


#: The sub-command's name and help texts (the keywords of ``command_parser``).
COMMAND = dict(
    name="build",
    help="build a model and export it (STL, 3MF, OBJ, GLB, STEP, BREP by suffix)",
    description="Build MODEL.py with its parameters and export the result; the output's "
    "suffix picks the format. Several -o outputs share one evaluation.",
    epilog=EXAMPLES,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``dqcad build``:the outputs, ``-j``, ``--timeout``, ``--brep-tolerance``,
    ``--summary`` and the batch group.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser :func:`~dqcad.cli.common.command_parser` made from :data:`COMMAND`.
    """
    parser.add_argument(
        "-o",
        "--output",
        dest="outputs",
        metavar="OUT",
        action="append",
        required=True,
        help="output file (repeatable); {set} and {part} expand to the set and part names",
    )
    add_parameter_options(parser)
    parser.add_argument(
        "-j",
        "--jobs",
        type=positive_int,
        metavar="N",
        help="worker processes for several parameter sets (default: one per core)",
    )
    parser.add_argument(
        "--timeout",
        type=timeout_seconds,
        metavar="SECONDS",
        help="stop a parameter set (load, build, mesh, write) that takes longer; default: none",
    )
    parser.add_argument(
        "--brep-tolerance",
        metavar="MM",
        type=tolerance_mm,
        help="largest deviation in mm of approximated STEP/BREP faces from the exact surfaces, "
        "independent of --tolerance (default 0.01; LERP motions give exact faces)",
    )
    parser.add_argument(
        "--summary",
        metavar="FILE.json|-",
        help="write parameters and per-output volume, area, bounds, triangles, validity, time",
    )
    batch.add_options(parser)


def _keep_freed_memory() -> None:
    """Let this short-lived process reuse the memory numpy frees instead of returning it.

    glibc hands every large array its own fresh pages and unmaps them when freed, so each
    temporary of a big mesh costs one kernel page fault per 4 KiB page (a third of a 2048-frame
    sweep's build). A build process ends soon: keeping freed memory for the next array costs
    nothing. Other C libraries (no ``mallopt``) are left as they are.
    """
    import ctypes

    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (AttributeError, OSError):
        return
    m_trim_threshold, m_mmap_threshold = -1, -3
    mallopt(m_mmap_threshold, 1 << 30)  # arrays up to 1 GiB from the heap, reused when freed
    mallopt(m_trim_threshold, 1 << 30)  # and kept for the next one up to 1 GiB


def run(args: argparse.Namespace) -> int:
    """Run ``dqcad build``; returns the exit status.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (model, outputs, parameters, tolerances, jobs, batch options).

    Returns
    -------
    int
        0 when every output of every set was written.

    Raises
    ------
    UsageError
        A bad command line: missing model, bad outputs or destinations, unknown sets or parts.
    DqcadError
        A model, geometry or write failure (reported by :func:`~dqcad.cli.main`).
    CommandFailed
        Some parameter sets failed; each was reported as it happened.
    """
    _keep_freed_memory()
    from dqcad.models import load_model
    from dqcad.pipeline import check_outputs
    from dqcad.workers import deadline

    model_path = check_model_path(args.model)
    with _usage():
        check_outputs(args.outputs, [None], files=False)
    sets = _chosen_sets(args)
    _check_destinations(args, sets)
    progress = Progress.for_args(args)
    started = time.perf_counter()
    import dqcad

    brep = getattr(args, "brep_tolerance", None)
    try:
        # One scope around loading and building: a tolerance() context is entered once.
        with dqcad.tolerance(brep=brep) if brep else contextlib.nullcontext():
            with progress.stage(f"loading {model_path.name}"), deadline(args.timeout, args.model):
                model = load_model(model_path)
            if batch.wanted(args, sets):  # the cache, --scheduler, --manifest, --contact-sheet
                records = batch.build(args, model, sets, progress)
            else:
                records = _build_all(args, model, sets, progress, started)
        if args.summary:
            _write_summary(args, model, records, time.perf_counter() - started)
    finally:
        progress.close()
    failed = [r for r in records if not r.ok]
    if failed:
        worst = max(_status(r) for r in failed)
        names = ", ".join(str(r.set) for r in failed)
        raise CommandFailed(
            f"{len(failed)} of {len(records)} parameter sets failed: {names}", worst
        )
    return EXIT_OK


def _check_destinations(args: argparse.Namespace, sets: dict[str, Any] | None) -> None:
    """Check every local file this run would write (outputs of every set, the summary, the
    manifest and contact sheet) up front; URL outputs are checked by the batch route."""
    from dqcad.batch.outputs import is_url
    from dqcad.pipeline import check_outputs

    local = [o for o in args.outputs if not is_url(o)]
    with _usage():
        check_outputs(local, list(sets) if sets else [None])
    seen = {os.path.abspath(o): "an output (-o)" for o in local}
    for option, path in (
        ("--summary", args.summary),
        ("--manifest", getattr(args, "manifest", None)),
        ("--contact-sheet", getattr(args, "contact_sheet", None)),
    ):
        if not path or path == "-" or is_url(path):
            continue
        check_output_dir(path)
        key = os.path.abspath(path)
        if key in seen:
            raise UsageError(f"{option} {path} is also {seen[key]}; pick another")
        seen[key] = option


@contextlib.contextmanager
def _usage(where: str = "") -> Iterator[None]:
    """Turn an InputError of the pipeline (the call is wrong) into a usage error (exit 2)."""
    try:
        yield
    except InputError as exc:
        raise UsageError(where + str(exc)) from None


def _chosen_sets(args: argparse.Namespace) -> dict[str, dict[str, Any]] | None:
    """The parameter sets picked by ``--params`` and ``--set``; None without ``--params``."""
    from dqcad.models import load_parameter_sets

    if not args.params:
        if args.sets:
            raise UsageError("--set needs a parameter-set file: --params FILE.json")
        return None
    if not Path(args.params).is_file():
        raise UsageError(f"parameter file not found: {args.params}")
    with _usage():
        sets = load_parameter_sets(args.params)
    unknown = [s for s in args.sets if s not in sets]
    if unknown:
        raise UsageError(
            f"no parameter set {unknown[0]!r} in {args.params}; it has: {', '.join(sets)}"
        )
    chosen = list(dict.fromkeys(args.sets)) or list(sets)
    if len(chosen) > 1:
        for out in args.outputs:
            if "{set}" not in out:
                raise UsageError(
                    f"{len(chosen)} parameter sets would all write {out}; put {{set}} in the "
                    f"output name (e.g. -o 'out/{{set}}{Path(out).suffix}') or pick one with --set"
                )
    return {name: sets[name] for name in chosen}


def _build_all(args, model, sets, progress: Progress, started: float) -> list[Any]:
    if sets is None or len(sets) == 1:
        return [_build_one(args, model, sets, progress, started)]
    return _build_many(args, model, sets, progress)


def _build_one(args, model, sets, progress: Progress, started: float) -> Any:
    """Build without sets, or one set: errors are raised (after the summary records them)."""
    from dqcad.pipeline import BuildRecord, build_model

    name, values = next(iter(sets.items())) if sets else (None, {})
    where = f"parameter set {name!r}: " if name is not None else ""
    with _usage(where):
        params = model.resolve(values, args.assignments)
    try:
        with _usage():
            record = build_model(
                model, params, args.outputs, tolerance=args.tolerance, parts=args.parts or None,
                set_name=name, measure=bool(args.summary) or progress.enabled, reporter=progress,
                timeout=args.timeout,
            )  # fmt: skip
    except DqcadError as exc:
        if args.summary:  # the summary records the failure too
            failed = BuildRecord.failed(name, params, exc)
            _write_summary(args, model, [failed], time.perf_counter() - started)
        raise
    _print_outputs(progress, record)
    return record


def _build_many(args, model, sets, progress: Progress) -> list[Any]:
    """Build several sets (in worker processes with -j); a failing set is reported and kept."""
    from dqcad.pipeline import build_sets

    workers = min(args.jobs or os.cpu_count() or 1, len(sets))
    label = f"building {len(sets)} parameter sets" + (
        f" on {workers} workers" if workers > 1 else ""
    )
    finished: list[Any] = []

    def report(record: Any) -> None:
        finished.append(record)
        progress.update(f"{label}: {len(finished)} done")
        prefix = f"[{len(finished)}/{len(sets)}] {record.set}: "
        if record.ok:
            _print_outputs(progress, record, prefix)
            return
        if record.traceback:
            progress.error(record.traceback)
        progress.error(f"{PROG} build: error: [set {record.set}] {record.error}")

    with progress.stage(label), _usage():
        return build_sets(
            model, sets, args.outputs, assignments=args.assignments, tolerance=args.tolerance,
            parts=args.parts or None, measure=bool(args.summary) or progress.enabled,
            jobs=workers, with_traceback=args.debug, on_record=report, timeout=args.timeout,
        )  # fmt: skip


def _print_outputs(progress: Progress, record: Any, prefix: str = "") -> None:
    for out in record.outputs:
        detail = ""
        if out.triangles:
            detail = f": {out.triangles:,} triangles, volume {format_number(out.volume)} mm^3"
        if out.brep is not None:
            b = out.brep
            detail += (
                f"; B-rep faces exact {b['exact_faces']}, fitted {b['fitted_faces']} (max "
                f"deviation {format_number(b['max_deviation_mm'])} mm of "
                f"{format_number(b['brep_tolerance_mm'])})"
            )
        progress.line(f"{prefix}wrote {out.path}{detail} ({out.time:.2f} s)")


def _status(record: Any) -> int:
    """The exit status a failed set stands for: 2 when the call was wrong, else 1."""
    return EXIT_USAGE if record.error_type == "InputError" else EXIT_FAILURE


def _write_summary(args: argparse.Namespace, model: Any, records: list[Any], total: float) -> None:
    import dqcad
    from dqcad.files import write_atomic

    tol = dqcad.get_tolerance()
    builds = []
    for record in records:
        entry = record.to_json()
        if not record.ok:
            entry["status"] = _status(record)
        builds.append(entry)
    summary = {
        "dqcad_version": dqcad.__version__,
        "model": str(model.path),
        "tolerance": {"chordal": args.tolerance or tol.chordal, "angular": tol.angular},
        "ok": all(r.ok for r in records),
        "time": total,
        "builds": builds,
    }
    text = json.dumps(summary, indent=2) + "\n"
    if args.summary == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    write_atomic(args.summary, text.encode("utf-8"))
