"""`dqcad build`: build a model script and export it by suffix, one or many parameter sets."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

from dqcad.cli.common import (
    EXIT_FAILURE,
    EXIT_OK,
    EXIT_USAGE,
    PROG,
    CommandFailed,
    HelpFormatter,
    Progress,
    UsageError,
    add_common_options,
    add_parameter_options,
    check_model_path,
    check_output_dir,
    expand,
    format_number,
    positive_float,
    positive_int,
    report_error,
)
from dqcad.errors import (
    DqcadError,
    ExportError,
    GeometryError,
    InputError,
    KernelError,
    ModelError,
)

EXAMPLES = """\
examples:
  dqcad build spring.py -o spring.stl
  dqcad build spring.py -P turns=8 -P wire=1.2 -o spring.stl -o spring.step
  dqcad build spring.py --params sets.json -o 'out/{set}.3mf' -j 4
  dqcad build gearbox.py -o 'parts/{part}.stl'          # build() returns a dict of parts
  dqcad build gearbox.py --part housing -o housing.stl
  dqcad build spring.py -o spring.stl --summary -       # JSON measures on stdout

Outputs are written atomically: a failing build leaves existing files untouched.
Exit status: 0 success, 1 model, geometry or write error, 2 usage error.
"""


def add_parser(sub: Any) -> None:
    """Register the ``build`` sub-command."""
    parser = sub.add_parser(
        "build",
        help="build a model and export it (STL, 3MF, OBJ, GLB, STEP, BREP by suffix)",
        description="Build MODEL.py with its parameters and export the result; the output's "
        "suffix picks the format. Several -o outputs share one evaluation.",
        epilog=EXAMPLES,
        formatter_class=HelpFormatter,
    )
    parser.add_argument("model", metavar="MODEL.py", help="model script defining build(...)")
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
        "--brep-tolerance",
        metavar="MM",
        type=positive_float,
        help="largest deviation in mm of approximated STEP/BREP faces from the exact surfaces, "
        "independent of --tolerance (default 0.01; LERP motions give exact faces)",
    )
    parser.add_argument(
        "--summary",
        metavar="FILE.json|-",
        help="write parameters and per-output volume, area, bounds, triangles, validity, time",
    )
    add_common_options(parser)
    parser.set_defaults(run=run)


def _supported_suffixes() -> list[str]:
    from dqcad.export import supported_suffixes

    return supported_suffixes()


def run(args: argparse.Namespace) -> int:
    """Run ``dqcad build``; returns the exit status."""
    from dqcad.models import load_model, load_parameter_sets

    model_path = check_model_path(args.model)
    suffixes = _supported_suffixes()
    for out in args.outputs:
        if Path(out).suffix.lower() not in suffixes:
            raise UsageError(
                f"expected an output suffix among {', '.join(suffixes)}, got "
                f"{Path(out).suffix or 'none'!r} in {out}"
            )
    if args.summary and args.summary != "-":
        check_output_dir(args.summary)

    sets: dict[str, dict[str, Any]] | None = None
    if args.params:
        if not Path(args.params).is_file():
            raise UsageError(f"parameter file not found: {args.params}")
        try:
            sets = load_parameter_sets(args.params)
        except InputError as exc:
            raise UsageError(str(exc)) from None
        unknown = [s for s in args.sets if s not in sets]
        if unknown:
            raise UsageError(
                f"no parameter set {unknown[0]!r} in {args.params}; it has: {', '.join(sets)}"
            )
        chosen = list(dict.fromkeys(args.sets)) or list(sets)
    elif args.sets:
        raise UsageError("--set needs a parameter-set file: --params FILE.json")
    else:
        chosen = []
    if len(chosen) > 1:
        for out in args.outputs:
            if "{set}" not in out:
                raise UsageError(
                    f"{len(chosen)} parameter sets would all write {out}; put {{set}} in the "
                    f"output name (e.g. -o 'out/{{set}}{Path(out).suffix}') or pick one with --set"
                )

    progress = Progress.for_args(args)
    try:
        with progress.stage(f"loading {model_path.name}"):
            model = load_model(model_path)
        jobs: list[tuple[str | None, dict[str, Any], dict[str, Any]]] = []
        for name in chosen or [None]:
            values = sets[name] if sets is not None and name is not None else {}
            try:
                params = model.resolve(values, args.assignments)
            except InputError as exc:
                where = f"parameter set {name!r}: " if name is not None else ""
                raise UsageError(where + str(exc)) from None
            jobs.append((name, values, params))
        for name, _, _ in jobs:
            for out in args.outputs:
                target = expand(out, set_name=name or "default")
                if "{part}" not in str(Path(target).parent):
                    check_output_dir(target)

        started = time.perf_counter()
        workers = min(args.jobs or os.cpu_count() or 1, len(jobs))
        if len(jobs) > 1 and workers > 1:
            records = _run_parallel(args, model_path, jobs, workers, progress)
        else:
            records = []
            for index, (name, _, params) in enumerate(jobs, 1):
                label = f"[{index}/{len(jobs)}] {name}: " if len(jobs) > 1 else ""
                try:
                    # measuring re-reads the mesh: only when someone will see the figures
                    measure = bool(args.summary) or progress.enabled
                    records.append(build_one(model, name, params, args, progress, label, measure))
                except UsageError:
                    raise
                except DqcadError as exc:
                    if len(jobs) == 1:
                        if args.summary:  # the summary records the failure too
                            record = _failed_record(name, params, exc, EXIT_FAILURE)
                            _write_summary(args, model, [record], time.perf_counter() - started)
                        raise
                    progress.close()  # the next set's stage restarts the status line
                    status = report_error("build", exc, args.debug)
                    records.append(_failed_record(name, params, exc, status))
        failed = [r for r in records if not r["ok"]]
        if args.summary:
            _write_summary(args, model, records, time.perf_counter() - started)
    finally:
        progress.close()
    if failed:
        worst = max(r.get("status", EXIT_FAILURE) for r in failed)
        names = ", ".join(str(r["set"]) for r in failed)
        raise CommandFailed(
            f"{len(failed)} of {len(records)} parameter sets failed: {names}", worst
        )
    return EXIT_OK


def _failed_record(name, params, exc, status) -> dict[str, Any]:
    from dqcad.models import parameters_to_json

    return {
        "set": name,
        "parameters": parameters_to_json(params),
        "ok": False,
        "status": status,
        "error": str(exc),
        "outputs": [],
    }


def build_one(
    model: Any,
    set_name: str | None,
    params: dict[str, Any],
    args: argparse.Namespace,
    progress: Progress,
    label: str = "",
    measure: bool = True,
) -> dict[str, Any]:
    """Build one parameter set and write all its outputs (all or none); return its record."""
    import dqcad
    from dqcad.models import parameters_to_json

    started = time.perf_counter()
    brep_tolerance = getattr(args, "brep_tolerance", None)
    tolerance = (
        dqcad.tolerance(chordal=args.tolerance, brep=brep_tolerance)
        if args.tolerance or brep_tolerance
        else contextlib.nullcontext()
    )
    with tolerance:
        with progress.stage(f"{label}building {model.path.name}"):
            result = model.build(params)
        build_time = time.perf_counter() - started
        targets = plan_outputs(args.outputs, set_name, result, args.parts)
        outputs = write_outputs(targets, None, progress, label, measure, model.path)
    return {
        "set": set_name,
        "parameters": parameters_to_json(params),
        "ok": True,
        "error": None,
        "build_time": build_time,
        "time": time.perf_counter() - started,
        "outputs": outputs,
    }


def plan_outputs(
    templates: list[str], set_name: str | None, result: Any, wanted: list[str]
) -> list[tuple[Path, str, Any]]:
    """Expand the output templates over the parts; returns (path, part name, body) triples."""
    parts = result.parts
    if wanted:
        if result.single:
            raise UsageError(
                "--part selects from a dict of bodies, but build() returned a single body"
            )
        unknown = [p for p in wanted if p not in parts]
        if unknown:
            raise UsageError(f"build() returned no part {unknown[0]!r}; parts: {', '.join(parts)}")
        parts = {name: parts[name] for name in dict.fromkeys(wanted)}
    targets: list[tuple[Path, str, Any]] = []
    for template in templates:
        name = expand(template, set_name=set_name or "default")
        if len(parts) > 1 and "{part}" not in name:
            raise UsageError(
                f"build() returned {len(parts)} parts ({', '.join(parts)}); put {{part}} in the "
                f"output name (e.g. -o '{{part}}{Path(name).suffix}') or choose with --part"
            )
        for part, body in parts.items():
            targets.append((Path(expand(name, part=part)), part, body))
    seen: set[Path] = set()
    for path, _, _ in targets:
        key = path.resolve()
        if key in seen:
            raise UsageError(f"two outputs would both be written to {path}")
        seen.add(key)
        check_output_dir(str(path))
    return targets


def write_outputs(
    targets: list[tuple[Path, str, Any]],
    tolerance: float | None,
    progress: Progress,
    label: str = "",
    measure: bool = True,
    model_path: Path | None = None,
) -> list[dict[str, Any]]:
    """Export every target to a temporary file, then rename them all: all outputs or none.

    Bodies are evaluated lazily, so a CSG, meshing or B-rep failure surfaces here, after
    build() returned; it is reported as a ModelError naming the model and the part.
    """
    from dqcad.export import export

    done: list[tuple[Path, Path]] = []
    records: list[dict[str, Any]] = []
    try:
        for path, part, body in targets:
            started = time.perf_counter()
            with progress.stage(f"{label}meshing {part}"), _failure(model_path, part, "meshed"):
                body.mesh()
            stage = progress.stage(f"{label}writing {path}")
            with stage, _failure(model_path, part, f"written as {path.suffix.lower()}"):
                try:
                    fd, name = tempfile.mkstemp(
                        prefix=f".{path.name}.", suffix=f".part{path.suffix}", dir=path.parent
                    )
                except OSError as exc:
                    raise ExportError(f"cannot write {path}: {exc.strerror or exc}") from None
                os.close(fd)
                temp = Path(name)
                done.append((temp, path))
                export(body, temp, tolerance=tolerance)
            record = {"path": str(path), "part": part, "format": path.suffix.lower()[1:]}
            if measure:
                record.update(measure_body(body))
            record["time"] = time.perf_counter() - started
            records.append(record)
    except BaseException:
        for temp, _ in done:
            with contextlib.suppress(OSError):
                temp.unlink()
        raise
    for temp, path in done:
        try:
            os.replace(temp, path)
        except OSError as exc:
            for t, _ in done:
                with contextlib.suppress(OSError):
                    t.unlink()
            raise ExportError(f"could not write {path}: {exc.strerror or exc}") from None
    for record in records:
        tris = record.get("triangles")
        volume = record.get("volume")
        detail = f": {tris:,} triangles, volume {format_number(volume)} mm^3" if tris else ""
        progress.line(f"{label}wrote {record['path']}{detail} ({record['time']:.2f} s)")
    return records


@contextlib.contextmanager
def _failure(model_path: Path | None, part: str, what: str):  # type: ignore[no-untyped-def]
    """Re-raise a geometry failure of a part as a ModelError that names the model and part."""
    try:
        yield
    except (GeometryError, KernelError, InputError) as exc:
        where = f"{model_path}: " if model_path is not None else ""
        raise ModelError(
            f"{where}part {part!r} could not be {what}\n{type(exc).__name__}: {exc}"
        ) from exc


def measure_body(body: Any) -> dict[str, Any]:
    """Volume, area, bounds, triangle count and validity of a body's mesh."""
    from dqcad.cli.meshfiles import measure

    vertices, faces = body.triangles()
    m = measure(vertices, faces)
    return {
        "volume": m["volume"],
        "area": m["area"],
        "bounding_box": m["bounding_box"],
        "triangles": m["triangles"],
        "valid": m["valid"],
        "watertight": m["watertight"],
    }


def _write_summary(args, model, records, total) -> None:
    import dqcad

    tol = dqcad.get_tolerance()
    summary = {
        "dqcad_version": dqcad.__version__,
        "model": str(model.path),
        "tolerance": {"chordal": args.tolerance or tol.chordal, "angular": tol.angular},
        "ok": all(r["ok"] for r in records),
        "time": total,
        "builds": records,
    }
    text = json.dumps(summary, indent=2) + "\n"
    if args.summary == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    from dqcad.render import write_atomic

    write_atomic(Path(args.summary), text.encode("utf-8"))


def _run_parallel(args, model_path, jobs, workers, progress) -> list[dict[str, Any]]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    tasks = [
        {
            "model": str(model_path),
            "set": name,
            "values": values,
            "assignments": list(args.assignments),
            "outputs": list(args.outputs),
            "parts": list(args.parts),
            "tolerance": args.tolerance,
            "brep_tolerance": getattr(args, "brep_tolerance", None),
            "debug": args.debug,
        }
        for name, values, _ in jobs
    ]
    records: dict[str, dict[str, Any]] = {}
    # spawn, not fork: the kernels run thread pools that a fork would copy mid-flight
    context = multiprocessing.get_context("spawn")
    label = f"building {len(tasks)} parameter sets on {workers} workers"
    with progress.stage(label):
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            futures = {pool.submit(run_task, task): task["set"] for task in tasks}
            for future in as_completed(futures):
                name = futures[future]
                try:
                    record = future.result()
                except Exception as exc:  # a worker died (killed, out of memory)
                    record = {"set": name, "ok": False, "status": EXIT_FAILURE,
                              "error": f"worker failed: {exc}", "outputs": []}  # fmt: skip
                records[name] = record
                progress.update(f"{label}: {len(records)} done")
                if record["ok"]:
                    for out in record["outputs"]:
                        progress.line(
                            f"[{len(records)}/{len(tasks)}] {name}: wrote {out['path']}: "
                            f"{out['triangles']:,} triangles ({out['time']:.2f} s)"
                        )
                else:
                    if record.get("traceback") and args.debug:
                        progress.error(record["traceback"])
                    progress.error(f"{PROG} build: error: [set {name}] {record['error']}")
    return [records[task["set"]] for task in tasks]


def run_task(task: dict[str, Any]) -> dict[str, Any]:
    """Worker entry point: build one parameter set; never raises, returns a JSON-able record."""
    from dqcad.models import load_model

    args = argparse.Namespace(
        outputs=task["outputs"],
        parts=task["parts"],
        tolerance=task["tolerance"],
        brep_tolerance=task.get("brep_tolerance"),
    )
    params: dict[str, Any] = {}
    try:
        model = load_model(task["model"])
        params = model.resolve(task["values"], task["assignments"])
        return build_one(model, task["set"], params, args, Progress(False), measure=True)
    except BaseException as exc:
        status = EXIT_USAGE if isinstance(exc, UsageError) else EXIT_FAILURE
        if isinstance(exc, DqcadError | UsageError):
            message = str(exc) if not isinstance(exc, DqcadError) else _error_text(exc)
        else:
            message = f"internal error {type(exc).__name__}: {exc}"
        record = _failed_record(task["set"], params, exc, status)
        record["error"] = message
        record["traceback"] = "".join(traceback.format_exception(exc)) if task["debug"] else None
        return record


def _error_text(exc: DqcadError) -> str:
    return str(exc) if isinstance(exc, ModelError) else f"{type(exc).__name__}: {exc}"
