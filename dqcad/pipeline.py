"""The build pipeline: model + parameters + outputs -> built, written, measured records.

:func:`build_model` loads a model (a path, an imported module or a loaded
:class:`~dqcad.models.Model`), checks the parameters against its schema, calls
``build(**params)``, picks the parts, writes every output all or none and measures each one.
:func:`build_model_bytes` does the same and returns each output's bytes instead of writing it
(to build on one machine and write on another); both run one code path. :func:`build_sets`
builds several parameter sets, in worker processes when asked. ``dqcad build`` is a thin
command line over these functions.

Errors follow one rule: an :class:`~dqcad.errors.InputError` means the *call* is wrong
(unknown or out-of-range parameter, unknown part, bad output name, missing folder); a
:class:`~dqcad.errors.ModelError` means the model failed (build() raised, or a part could not
be meshed or written), naming the model's file; an :class:`~dqcad.errors.ExportError` means a
file could not be written. A failure leaves no output file and no temporary behind.
"""

from __future__ import annotations

import contextlib
import os
import time
import traceback
import types
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

from dqcad.errors import DqcadError, GeometryError, InputError, KernelError, ModelError
from dqcad.files import atomic_paths
from dqcad.models import Model, load_model, model_from_module, parameters_to_json

__all__ = [
    "BuildRecord",
    "OutputRecord",
    "Reporter",
    "build_model",
    "build_model_bytes",
    "build_sets",
    "check_outputs",
    "save_outputs",
]

ModelSource = str | os.PathLike[str] | types.ModuleType | Model


class Reporter(Protocol):
    """Receives the pipeline's stages (``dqcad build`` draws them as a live status line)."""

    def stage(self, text: str) -> contextlib.AbstractContextManager[Any]:
        """Return a context manager that is active while the stage ``text`` runs.

        Parameters
        ----------
        text : str
            What the stage does, e.g. ``"meshing"`` or ``"writing spring.stl"``.

        Returns
        -------
        contextlib.AbstractContextManager
        """
        ...


class _Silent:
    def stage(self, text: str) -> contextlib.AbstractContextManager[Any]:
        return contextlib.nullcontext()


@dataclass(frozen=True)
class OutputRecord:
    """One written (or encoded) output file.

    Attributes
    ----------
    path : str
        The file written (for :func:`build_model_bytes`: the name it would have).
    part : str
        The part it holds (the model's file stem when build() returned one body).
    format : str
        The format, as its suffix without the dot: ``"stl"``, ``"3mf"``, ``"step"``, ...
    time : float
        Seconds spent meshing, writing and measuring this output.
    volume, area : float or None
        Of the part's mesh, mm^3 and mm^2; None when not measured.
    bounding_box : dict or None
        ``{"min": [x, y, z], "max": [x, y, z]}`` in mm; None when not measured.
    triangles : int or None
        Triangle count of the part's mesh; None when not measured.
    valid, watertight : bool or None
        Closed, consistently oriented, positive volume / closed; None when not measured.
    brep : dict or None
        For a STEP or BREP output: which faces are exact and the largest deviation measured
        between the fitted faces and dqcad's exact evaluation
        (:func:`dqcad.kernels.brep.face_report`); None for mesh formats.
    data : bytes or None
        The file's content (only from :func:`build_model_bytes`).
    """

    path: str
    part: str
    format: str
    time: float
    volume: float | None = None
    area: float | None = None
    bounding_box: dict[str, list[float]] | None = None
    triangles: int | None = None
    valid: bool | None = None
    watertight: bool | None = None
    brep: dict[str, Any] | None = None
    data: bytes | None = field(default=None, repr=False)

    @property
    def measured(self) -> bool:
        """Whether the measures (volume, area, ...) were taken."""
        return self.triangles is not None

    def to_json(self) -> dict[str, Any]:
        """Return the record as a JSON-ready dict (no ``data``; measures only when taken).

        Returns
        -------
        dict
            ``path``, ``part``, ``format``, then ``volume``, ``area``, ``bounding_box``,
            ``triangles``, ``valid`` and ``watertight`` when measured, ``brep`` for a B-rep
            output, and ``time``.
        """
        out: dict[str, Any] = {"path": self.path, "part": self.part, "format": self.format}
        if self.measured:
            for key in ("volume", "area", "bounding_box", "triangles", "valid", "watertight"):
                out[key] = getattr(self, key)
        if self.brep is not None:
            out["brep"] = self.brep
        out["time"] = self.time
        return out


@dataclass(frozen=True)
class BuildRecord:
    """What building one parameter set gave: its parameters, outputs, times or its error.

    Attributes
    ----------
    set : str or None
        The parameter set's name; None for a build without sets.
    parameters : dict
        Every parameter's resolved value in JSON form (enums by name, tuples as lists).
    ok : bool
        True when every output was written.
    outputs : tuple of OutputRecord
        One per written file (empty when not ok).
    build_time : float or None
        Seconds inside the model's build(); None when it was not reached.
    time : float or None
        Seconds for the whole set (build, mesh, write, measure).
    error : str or None
        The error message, prefixed with the error type unless it is a ModelError.
    error_type : str or None
        The error's class name (``"ModelError"``, ``"InputError"``, ``"ExportError"``, ...).
    traceback : str or None
        The formatted traceback, when it was asked for.
    bodies : dict of str to Body
        The built parts by name, for a caller that renders or inspects them; not part of
        :meth:`to_json`, and empty in the records of :func:`build_sets` and of failures.
    """

    set: str | None
    parameters: dict[str, Any]
    ok: bool
    outputs: tuple[OutputRecord, ...] = ()
    build_time: float | None = None
    time: float | None = None
    error: str | None = None
    error_type: str | None = None
    traceback: str | None = field(default=None, repr=False)
    bodies: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def to_json(self) -> dict[str, Any]:
        """Return the record as a JSON-ready dict (what ``dqcad build --summary`` lists).

        Returns
        -------
        dict
            ``set``, ``parameters``, ``ok``, ``error``, ``build_time``, ``time`` and ``outputs``
            (each :meth:`OutputRecord.to_json`), plus ``error_type`` when not ok.
        """
        out: dict[str, Any] = {
            "set": self.set,
            "parameters": self.parameters,
            "ok": self.ok,
            "error": self.error,
            "build_time": self.build_time,
            "time": self.time,
            "outputs": [o.to_json() for o in self.outputs],
        }
        if not self.ok:
            out["error_type"] = self.error_type
        return out

    @classmethod
    def failed(
        cls,
        set_name: str | None,
        parameters: Mapping[str, Any],
        exc: BaseException,
        with_traceback: bool = False,
    ) -> BuildRecord:
        """Return the record of a set that raised ``exc``.

        Parameters
        ----------
        set_name : str or None
            The parameter set's name.
        parameters : mapping
            The values known when it failed (resolved, or as given).
        exc : BaseException
            The error.
        with_traceback : bool, optional
            Keep the formatted traceback in the record.

        Returns
        -------
        BuildRecord
        """
        if isinstance(exc, ModelError):
            message = str(exc)
        elif isinstance(exc, DqcadError):
            message = f"{type(exc).__name__}: {exc}"
        else:
            message = f"internal error {type(exc).__name__}: {exc}"
        return cls(
            set=set_name,
            parameters=parameters_to_json(parameters),
            ok=False,
            error=message,
            error_type=type(exc).__name__,
            traceback="".join(traceback.format_exception(exc)) if with_traceback else None,
        )


def _as_model(source: ModelSource) -> Model:
    if isinstance(source, Model):
        return source
    if isinstance(source, types.ModuleType):
        return model_from_module(source)
    return load_model(source)


def _suffix(name: str) -> str:
    from dqcad.export import supported_suffixes

    suffix = Path(name).suffix.lower()
    if suffix not in supported_suffixes():
        raise InputError(
            f"expected an output suffix among {', '.join(supported_suffixes())}, got "
            f"{Path(name).suffix or 'none'!r} in {name}"
        )
    return suffix


def _component(value: str, what: str, template: str) -> str:
    """``value`` when it is safe as one file-name component, else InputError naming it.

    What ``{set}`` and ``{part}`` expand to stays inside the output folder: no ``/``, ``\\``,
    NUL, ``.`` or ``..``, and short enough for a file name.
    """
    bad = (
        not value
        or value in (".", "..")
        or any(c in value for c in "/\\\x00")
        or len(os.fsencode(value)) > 200
    )
    if bad:
        raise InputError(
            f"{what} {value!r} cannot be used in the file name {template}: expected a name "
            "without '/', '\\' or NUL, not '.' or '..', at most 200 bytes; rename it"
        )
    return value


def _expand(template: str, set_name: str | None = None, part: str | None = None) -> str:
    out = template
    if set_name is not None and "{set}" in out:
        out = out.replace("{set}", _component(set_name, "parameter set name", template))
    if part is not None and "{part}" in out:
        out = out.replace("{part}", _component(part, "part name", template))
    return out


def _check_folder(name: str) -> None:
    path = Path(name)
    if len(os.fsencode(path.name)) > 255:
        raise InputError(
            f"output file name is {len(os.fsencode(path.name))} bytes long, more than the 255 "
            f"a file system allows: {path.name[:40]}...; shorten it"
        )
    if not path.parent.is_dir():
        raise InputError(
            f"output directory does not exist: {path.parent} (for {name}); create it first"
        )
    if path.is_dir():
        raise InputError(f"expected an output file name, got the directory {name}")
    if not os.access(path.parent, os.W_OK | os.X_OK):
        raise InputError(
            f"output directory is not writable: {path.parent} (for {name}); choose another "
            "folder or change its permissions"
        )


def check_outputs(
    outputs: Sequence[str | os.PathLike[str]], set_names: Sequence[str | None], files: bool = True
) -> list[str]:
    """Check output names before anything is built; return them as strings.

    Parameters
    ----------
    outputs : sequence of str or os.PathLike
        Output names; ``{set}`` and ``{part}`` expand to the set and part names.
    set_names : sequence of str or None
        The parameter sets that will write them (``[None]`` for a build without sets).
    files : bool, optional
        Also check that every output's folder exists (not for :func:`build_model_bytes`).

    Returns
    -------
    list of str

    Raises
    ------
    InputError
        An unsupported suffix, several sets without ``{set}`` in a name, or a missing folder.
    """
    names = [os.fspath(o) for o in outputs]
    for name in names:
        _suffix(name)
    if len(set_names) > 1:
        for name in names:
            if "{set}" not in name:
                raise InputError(
                    f"{len(set_names)} parameter sets would all write {name}; put {{set}} in "
                    f"the output name (e.g. 'out/{{set}}{Path(name).suffix}') or pick one set"
                )
    if files:
        for set_name in set_names:
            for name in names:
                target = _expand(name, set_name=set_name or "default")
                if "{part}" not in str(Path(target).parent):
                    _check_folder(target)
    return names


def _pick(parts: dict[str, Any], single: bool, wanted: Sequence[str] | None) -> dict[str, Any]:
    """The parts asked for (all of them when ``wanted`` is empty)."""
    if not wanted:
        return dict(parts)
    if single:
        raise InputError(
            f"parts {', '.join(wanted)} (--part) select from a dict of bodies, but build() "
            "returned a single body"
        )
    unknown = [p for p in wanted if p not in parts]
    if unknown:
        raise InputError(f"build() returned no part {unknown[0]!r}; parts: {', '.join(parts)}")
    return {name: parts[name] for name in dict.fromkeys(wanted)}


def _plan(
    names: list[str], set_name: str | None, parts: dict[str, Any], files: bool
) -> list[tuple[str, str, Any]]:
    """Expand the output names over the parts: (name, part, body) triples."""
    targets: list[tuple[str, str, Any]] = []
    for template in names:
        name = _expand(template, set_name=set_name or "default")
        if len(parts) > 1 and "{part}" not in name:
            raise InputError(
                f"build() returned {len(parts)} parts ({', '.join(parts)}); put {{part}} in the "
                f"output name (e.g. '{{part}}{Path(name).suffix}') or choose parts with --part"
            )
        targets += [(_expand(name, part=part), part, body) for part, body in parts.items()]
    seen: set[str] = set()
    for name, _, _ in targets:
        key = os.path.abspath(name)
        if key in seen:
            raise InputError(f"two outputs would both be written to {name}")
        seen.add(key)
        if files:
            _check_folder(name)
    return targets


@contextlib.contextmanager
def _failure(model: Model, part: str, what: str) -> Iterator[None]:
    """Re-raise a geometry failure of a part as a ModelError that names the model and part."""
    try:
        yield
    except (GeometryError, KernelError, InputError) as exc:
        raise ModelError(
            f"{model.path}: part {part!r} could not be {what}\n{type(exc).__name__}: {exc}"
        ) from exc


def _measure(body: Any) -> dict[str, Any]:
    from dqcad.measures import measure_mesh

    m = measure_mesh(*body.triangles())
    keys = ("volume", "area", "bounding_box", "triangles", "valid", "watertight")
    return {key: m[key] for key in keys}


def _face_report(body: Any) -> dict[str, Any]:
    """Which faces of the body's B-rep (already built for its export) are exact, and how far
    the fitted ones are from the exact evaluation."""
    from dqcad.kernels.brep import face_report

    return face_report(body)


def _scratch_place(scratch: Path, index: int, name: str) -> Path:
    """A private place for output ``index`` that keeps its file name (STEP product names)."""
    folder = scratch / str(index)
    folder.mkdir()
    return folder / Path(name).name


def _run(
    model: ModelSource,
    params: Mapping[str, Any] | None,
    outputs: Sequence[str | os.PathLike[str]],
    *,
    assignments: Sequence[str],
    tolerance: float | None,
    parts: Sequence[str] | None,
    set_name: str | None,
    measure: bool,
    reporter: Reporter | None,
    scratch: Path | None,
    timeout: float | None = None,
) -> BuildRecord:
    """The one code path: into the outputs' own folders, or into ``scratch`` to read back."""
    from dqcad.workers import deadline

    what = f"{model if not isinstance(model, Model) else model.path}" + (
        f", parameter set {set_name!r}" if set_name is not None else ""
    )
    folders = [
        str(Path(_expand(os.fspath(o), set_name=set_name or "default")).parent)
        for o in outputs
        if scratch is None
    ]
    with deadline(timeout, what, [f for f in folders if "{part}" not in f]):
        return _run_in_time(
            model, params, outputs, assignments=assignments, tolerance=tolerance, parts=parts,
            set_name=set_name, measure=measure, reporter=reporter, scratch=scratch,
        )  # fmt: skip


#: Output suffixes written from the B-rep (the mesh is not built for them).
BREP_SUFFIXES = (".step", ".stp", ".brep")


def _run_in_time(
    model: ModelSource,
    params: Mapping[str, Any] | None,
    outputs: Sequence[str | os.PathLike[str]],
    *,
    assignments: Sequence[str],
    tolerance: float | None,
    parts: Sequence[str] | None,
    set_name: str | None,
    measure: bool,
    reporter: Reporter | None,
    scratch: Path | None,
) -> BuildRecord:
    from dqcad.export import export
    from dqcad.tolerances import tolerance as tolerance_in_force

    reporter = reporter or _Silent()
    started = time.perf_counter()
    loaded = _as_model(model)
    resolved = loaded.resolve(params, list(assignments))
    names = check_outputs(outputs, [set_name], files=scratch is None)
    scope = tolerance_in_force(chordal=tolerance) if tolerance else contextlib.nullcontext()
    with scope:
        with reporter.stage(f"building {loaded.path.name}"):
            result = loaded.build(resolved)
        build_time = time.perf_counter() - started
        picked = _pick(result.parts, result.single, parts)
        targets = _plan(names, set_name, picked, scratch is None)
        places = [
            name if scratch is None else _scratch_place(scratch, i, name)
            for i, (name, *_) in enumerate(targets)
        ]
        records = []
        with atomic_paths(places) as temporaries:
            for temporary, (name, part, body) in zip(temporaries, targets, strict=True):
                began = time.perf_counter()
                suffix = _suffix(name)
                if suffix not in BREP_SUFFIXES:
                    # A B-rep output is built from the exact surfaces: it needs no mesh.
                    with reporter.stage(f"meshing {part}"), _failure(loaded, part, "meshed"):
                        body._cached_triangles()
                with (
                    reporter.stage(f"writing {name}"),
                    _failure(loaded, part, f"written as {suffix}"),
                ):
                    # The B-rep keeps its own tolerance in force (not the mesh's chordal one).
                    export(body, temporary, format=suffix)
                figures = _measure(body) if measure else {}
                if suffix in BREP_SUFFIXES:
                    figures["brep"] = _face_report(body)
                records.append(
                    OutputRecord(name, part, suffix[1:], time.perf_counter() - began, **figures)
                )
    if scratch is not None:
        records = [
            replace(r, data=Path(p).read_bytes()) for r, p in zip(records, places, strict=True)
        ]
    return BuildRecord(
        set=set_name,
        parameters=parameters_to_json(resolved),
        ok=True,
        outputs=tuple(records),
        build_time=build_time,
        time=time.perf_counter() - started,
        bodies=picked,
    )


def build_model(
    model: ModelSource,
    params: Mapping[str, Any] | None = None,
    outputs: Sequence[str | os.PathLike[str]] = (),
    *,
    assignments: Sequence[str] = (),
    tolerance: float | None = None,
    parts: Sequence[str] | None = None,
    set_name: str | None = None,
    measure: bool = True,
    reporter: Reporter | None = None,
    timeout: float | None = None,
) -> BuildRecord:
    """Build a model with one set of parameters and write its outputs, all or none.

    Parameters
    ----------
    model : str, os.PathLike, module or Model
        A model script (``.py`` defining ``build(...)``), an imported module with ``build``,
        or a :class:`~dqcad.models.Model` from :func:`~dqcad.models.load_model`.
    params : mapping, optional
        Parameter values by name, native or as JSON / OpenSCAD strings; checked and coerced
        against the model's schema. Missing ones take their defaults.
    outputs : sequence of str or os.PathLike, optional
        Files to write (none: only build, see ``bodies``); the suffix picks the format
        (``.stl``, ``.3mf``, ``.obj``, ``.glb``, ``.step``, ``.stp``, ``.brep``). ``{part}``
        expands to each part's name (needed when build() returns several parts), ``{set}`` to
        ``set_name`` (``"default"`` when None).
    assignments : sequence of str, optional
        ``"name=value"`` texts parsed by each parameter's type, applied after ``params``.
    tolerance : float, optional
        Chordal tolerance in mm for the build and the B-rep writers; the one in force by
        default.
    parts : sequence of str, optional
        Build only these parts of a build() that returns a dict of bodies.
    set_name : str, optional
        The parameter set's name, recorded and used for ``{set}``.
    measure : bool, optional
        Measure every output's mesh (volume, area, bounds, triangles, validity); default True.
    reporter : Reporter, optional
        Told each stage (building, meshing, writing) as it starts.
    timeout : float, optional
        Seconds the whole build (loading a model path, build(), meshing, writing) may take;
        default none. Uses SIGALRM, so only from the main thread.

    Returns
    -------
    BuildRecord
        ``ok`` is True; one :class:`OutputRecord` per file written.

    Raises
    ------
    InputError
        Unknown or invalid parameter, unknown part, bad output name or missing folder (all
        checked before any file is touched; output folders before build() runs).
    ModelError
        build() raised, exited or returned no bodies, a part could not be meshed or written,
        or the build ran past ``timeout``.
    ExportError
        A file could not be written. No output is written and no temporary is left.

    Examples
    --------
    >>> import dqcad, pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "cube.py").write_text(
    ...     "import dqcad\\ndef build(size: float = 10.0):\\n    return dqcad.box(size)\\n")
    >>> record = dqcad.build_model(folder / "cube.py", {"size": 4}, [folder / "cube.stl"])
    >>> record.ok, record.parameters, round(record.outputs[0].volume, 6)
    (True, {'size': 4.0}, 64.0)
    """
    return _run(
        model, params, outputs, assignments=assignments, tolerance=tolerance, parts=parts,
        set_name=set_name, measure=measure, reporter=reporter, scratch=None, timeout=timeout,
    )  # fmt: skip


def build_model_bytes(
    model: ModelSource,
    params: Mapping[str, Any] | None = None,
    outputs: Sequence[str | os.PathLike[str]] = (),
    *,
    assignments: Sequence[str] = (),
    tolerance: float | None = None,
    parts: Sequence[str] | None = None,
    set_name: str | None = None,
    measure: bool = True,
    reporter: Reporter | None = None,
    timeout: float | None = None,
) -> BuildRecord:
    """Build like :func:`build_model`, but return each output's bytes instead of writing it.

    The outputs are written into a private scratch folder through the same code path and read
    back; each :class:`OutputRecord` carries ``data`` and ``path`` is the expanded name (its
    folder need not exist here). Write them later with :func:`save_outputs`.

    Parameters
    ----------
    model, params, outputs, assignments, tolerance, parts, set_name, measure, reporter, timeout
        As :func:`build_model`.

    Returns
    -------
    BuildRecord
        ``ok`` is True; every output has ``data``.

    Raises
    ------
    InputError, ModelError, ExportError
        As :func:`build_model`.
    """
    import tempfile

    with tempfile.TemporaryDirectory(prefix="dqcad-build-") as scratch:
        return _run(
            model, params, outputs, assignments=assignments, tolerance=tolerance, parts=parts,
            set_name=set_name, measure=measure, reporter=reporter, scratch=Path(scratch),
            timeout=timeout,
        )  # fmt: skip


def save_outputs(record: BuildRecord) -> list[Path]:
    """Write the ``data`` of every output of a :func:`build_model_bytes` record, all or none.

    Parameters
    ----------
    record : BuildRecord
        A successful record whose outputs carry ``data``.

    Returns
    -------
    list of pathlib.Path
        The files written, in the record's order.

    Raises
    ------
    InputError
        When an output has no data (the record came from :func:`build_model`).
    ExportError
        When a file cannot be written; then none is.
    """
    missing = [o.path for o in record.outputs if o.data is None]
    if missing:
        raise InputError(
            f"expected outputs with data (from build_model_bytes), got none for {missing[0]}"
        )
    paths = [Path(o.path) for o in record.outputs]
    with atomic_paths(paths) as temporaries:
        for temporary, out in zip(temporaries, record.outputs, strict=True):
            temporary.write_bytes(out.data or b"")
    return paths


@dataclass(frozen=True)
class _Task:
    """One parameter set for a worker process (plain data, picklable)."""

    model: str
    set_name: str | None
    values: dict[str, Any]
    assignments: tuple[str, ...]
    outputs: tuple[str, ...]
    tolerance: float | None
    parts: tuple[str, ...] | None
    measure: bool
    with_traceback: bool
    timeout: float | None = None
    brep_tolerance: float | None = None


def _build_task(task: _Task, model: ModelSource | None = None) -> BuildRecord:
    """Build one set; never raises: a failure becomes a record with ``ok=False``."""
    from dqcad.tolerances import tolerance as tolerance_in_force

    try:
        with tolerance_in_force(brep=task.brep_tolerance):
            record = build_model(
                model if model is not None else task.model, task.values, task.outputs,
                assignments=task.assignments, tolerance=task.tolerance, parts=task.parts,
                set_name=task.set_name, measure=task.measure, timeout=task.timeout,
            )  # fmt: skip
        return replace(record, bodies={})  # plain data: cheap to send back from a worker
    except Exception as exc:
        return BuildRecord.failed(task.set_name, task.values, exc, task.with_traceback)


def build_sets(
    model: ModelSource,
    sets: Mapping[str, Mapping[str, Any]],
    outputs: Sequence[str | os.PathLike[str]],
    *,
    assignments: Sequence[str] = (),
    tolerance: float | None = None,
    parts: Sequence[str] | None = None,
    measure: bool = True,
    jobs: int = 1,
    with_traceback: bool = False,
    on_record: Callable[[BuildRecord], None] | None = None,
    timeout: float | None = None,
) -> list[BuildRecord]:
    """Build several parameter sets; a failing set is recorded and the others still build.

    Every set's parameters and every output name are checked before anything is built.

    Parameters
    ----------
    model : str, os.PathLike, module or Model
        As :func:`build_model`; worker processes reload it from its file.
    sets : mapping of str to mapping
        Set name to parameter values (e.g. from :func:`~dqcad.models.load_parameter_sets`).
    outputs : sequence of str or os.PathLike
        Output names; with more than one set each must contain ``{set}``.
    assignments, tolerance, parts, measure
        As :func:`build_model`, for every set (``assignments`` override the sets' values).
    jobs : int, optional
        Worker processes (spawned; default 1 builds in this process). A worker that dies
        (killed, out of memory, a crash in a kernel) fails only the set it was building; an
        interrupt (Ctrl-C) stops every worker and propagates.
    with_traceback : bool, optional
        Keep the traceback of a failed set in its record.
    on_record : callable, optional
        Called as ``on_record(record)`` when each set finishes (in completion order).
    timeout : float, optional
        Seconds each set may take (see :func:`build_model`); a set past it fails alone.

    Returns
    -------
    list of BuildRecord
        One per set, in the order of ``sets``.

    Raises
    ------
    InputError
        A set's parameters do not fit the model (``parameter set 'NAME': ...``), or the
        output names do not fit the sets (see :func:`check_outputs`). Nothing was built.
    ModelError
        The model cannot be loaded.
    """
    loaded = _as_model(model)
    names = tuple(check_outputs(outputs, list(sets)))
    for name, values in sets.items():
        try:
            loaded.resolve(values, list(assignments))
        except InputError as exc:
            raise InputError(f"parameter set {name!r}: {exc}") from None
    from dqcad.tolerances import get_brep_tolerance

    tasks = [
        _Task(str(loaded.path), name, dict(values), tuple(assignments), names, tolerance,
              None if parts is None else tuple(parts), measure, with_traceback, timeout,
              get_brep_tolerance())
        for name, values in sets.items()
    ]  # fmt: skip
    notify = on_record or (lambda record: None)
    if jobs <= 1 or len(tasks) <= 1:
        records = []
        for task in tasks:
            records.append(_build_task(task, loaded))
            notify(records[-1])
        return records
    return _build_in_workers(tasks, min(jobs, len(tasks)), notify)


def _build_in_workers(
    tasks: list[_Task], workers: int, notify: Callable[[BuildRecord], None]
) -> list[BuildRecord]:
    from dqcad.workers import run_isolated

    def died(index: int, how: str) -> BuildRecord:
        task = tasks[index]
        error = ModelError(
            f"{task.model}: the worker process building parameter set {task.set_name!r} {how}; "
            "the other sets were not affected. Build this set alone (--set "
            f"{task.set_name}) to see what went wrong"
        )
        return BuildRecord.failed(task.set_name, task.values, error)

    def folders(index: int) -> list[str]:
        task = tasks[index]
        names = [_expand(o, set_name=task.set_name or "default") for o in task.outputs]
        return [str(Path(n).parent) for n in names if "{part}" not in str(Path(n).parent)]

    return run_isolated(
        _build_task, tasks, workers, lambda index, record: notify(record), died, folders
    )
