"""Model scripts: loading them, their parameter schema, parsing values and parameter-set files."""

from __future__ import annotations

import contextlib
import enum
import importlib.util
import inspect
import itertools
import json
import math
import os
import re
import sys
import traceback
import types
import typing
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from dqcad.errors import DqcadError, InputError, ModelError

__all__ = [
    "BuildResult",
    "Model",
    "Param",
    "Parameter",
    "load_model",
    "load_parameter_sets",
    "model_error",
    "parameters_to_json",
    "parse_assignment",
]

_load_counter = itertools.count(1)
_SCALARS = {bool: "bool", int: "int", float: "float", str: "str"}
_TRUE = {"true", "yes", "on", "1"}
_FALSE = {"false", "no", "off", "0"}


@dataclass(frozen=True)
class Param:
    """Metadata for a model parameter, used inside ``typing.Annotated``.

    Parameters
    ----------
    help : str, optional
        One-line description shown by ``dqcad params``.
    min, max : float, optional
        Inclusive bounds (for a list parameter, bounds on every item).
    gt, lt : float, optional
        Exclusive bounds, e.g. ``gt=0`` for a radius.
    step : float, optional
        Suggested increment for slider front ends (not enforced).
    choices : sequence, optional
        The allowed values.
    unit : str, optional
        Unit shown to users, e.g. ``"mm"`` or ``"deg"``.

    Examples
    --------
    >>> from typing import Annotated
    >>> def build(radius: Annotated[float, Param("tube radius", gt=0, max=50, unit="mm")] = 4.0):
    ...     ...
    """

    help: str | None = None
    min: float | None = None
    max: float | None = None
    gt: float | None = None
    lt: float | None = None
    step: float | None = None
    choices: tuple[Any, ...] | None = None
    unit: str | None = None

    def __post_init__(self) -> None:
        if self.choices is not None:
            object.__setattr__(self, "choices", tuple(self.choices))


@dataclass(frozen=True)
class Parameter:
    """One parameter of a model's ``build()``: its type, default, bounds and help.

    ``kind`` is one of ``"bool"``, ``"int"``, ``"float"``, ``"str"`` or ``"list"``; a list has
    ``items`` (the kind of each item) and ``length`` (``None`` when any length is accepted).
    """

    name: str
    kind: str
    default: Any
    help: str | None = None
    min: float | None = None
    max: float | None = None
    gt: float | None = None
    lt: float | None = None
    step: float | None = None
    choices: tuple[Any, ...] | None = None
    unit: str | None = None
    items: str | None = None
    length: int | None = None
    enum_type: type | None = field(default=None, compare=False, repr=False)

    @property
    def type_name(self) -> str:
        """The type as users read it: ``float``, ``int``, ``list[float]``, ``float[3]``, ..."""
        if self.kind != "list":
            return self.kind
        return f"{self.items}[{self.length}]" if self.length is not None else f"list[{self.items}]"

    def to_json(self) -> dict[str, Any]:
        """Return the schema entry as a JSON-ready dict (absent facets are left out)."""
        out: dict[str, Any] = {"name": self.name, "type": self.type_name}
        out["default"] = _jsonable(self.default)
        for key in ("min", "max", "gt", "lt", "step", "unit", "help"):
            value = getattr(self, key)
            if value is not None:
                out[key] = value
        if self.choices is not None:
            out["choices"] = [_jsonable(c) for c in self.choices]
        if self.kind == "list":
            out["items"] = self.items
            out["length"] = self.length
        return out

    def describe(self) -> str:
        """Return one line such as ``radius: float = 4.0 in (0, 50] mm -- tube radius``."""
        text = f"{self.name}: {self.type_name} = {_show(self.default)}"
        bounds = self._bounds_text()
        if bounds:
            text += f" {bounds}"
        if self.choices is not None:
            text += " one of " + ", ".join(_show(c) for c in self.choices)
        if self.unit:
            text += f" {self.unit}"
        if self.help:
            text += f"  -- {self.help}"
        return text

    def _bounds_text(self) -> str:
        low = self.gt if self.gt is not None else self.min
        high = self.lt if self.lt is not None else self.max
        if low is None and high is None:
            return ""
        left = "(" if self.gt is not None or low is None else "["
        right = ")" if self.lt is not None or high is None else "]"
        low_text = "-inf" if low is None else _show(low)
        high_text = "inf" if high is None else _show(high)
        return f"in {left}{low_text}, {high_text}{right}"

    def parse(self, text: str) -> Any:
        """Parse a command-line value (``-P name=text``) by this parameter's type and check it."""
        if self.enum_type is not None:
            value = self._parse_enum(text)
        elif self.kind == "list":
            value = self._parse_list(text)
        else:
            value = _parse_scalar(self.kind, text, self.name)
            if self.choices is not None and value not in self.choices:
                value = text  # let check() report the choices
        return self.check(value)

    def coerce(self, value: Any) -> Any:
        """Convert a JSON value (string as OpenSCAD writes it, or a native value) and check it."""
        if isinstance(value, str) and self.kind != "str":
            return self.parse(value)
        if self.enum_type is not None:
            if isinstance(value, self.enum_type):
                return self.check(value)
            return self.parse(str(value))
        if self.kind == "list":
            if not isinstance(value, list | tuple):
                raise self._error(f"expected a list of {self.items}", value)
            return self.check(tuple(self._coerce_item(v) for v in value))
        return self.check(self._coerce_item(value, self.kind))

    def check(self, value: Any) -> Any:
        """Return ``value`` when it satisfies the bounds and choices, or raise InputError."""
        if self.choices is not None and value not in self.choices:
            shown = ", ".join(_show(c) for c in self.choices)
            raise self._error(f"expected one of {shown}", value)
        if self.kind == "list":
            if self.length is not None and len(value) != self.length:
                raise self._error(f"expected {self.length} values", value)
            for item in value:
                self._check_bounds(item, value)
        elif self.kind in ("int", "float"):
            self._check_bounds(value, value)
        return value

    def _check_bounds(self, number: float, shown: Any) -> None:
        ok = (
            (self.min is None or number >= self.min)
            and (self.max is None or number <= self.max)
            and (self.gt is None or number > self.gt)
            and (self.lt is None or number < self.lt)
        )
        if not ok:
            raise self._error(f"expected a {self.type_name} {self._bounds_text()}", shown)

    def _parse_enum(self, text: str) -> Any:
        assert self.enum_type is not None
        for member in self.enum_type:
            if text in (member.name, str(member.value)):
                return member
        shown = ", ".join(m.name for m in self.enum_type)
        raise self._error(f"expected one of {shown}", text)

    def _parse_list(self, text: str) -> tuple[Any, ...]:
        stripped = text.strip()
        if stripped.startswith("[") and stripped.endswith("]"):
            # An OpenSCAD/JSON vector, e.g. ["a, b", "c"], keeps quoted strings whole.
            values = None
            with contextlib.suppress(ValueError):
                values = json.loads(stripped)
            if isinstance(values, list):
                return tuple(self._coerce_item(v) for v in values)
            stripped = stripped[1:-1]
        pieces = [p for p in re.split(r"[,\s]+", stripped) if p]
        assert self.items is not None
        return tuple(_parse_scalar(self.items, p, self.name) for p in pieces)

    def _coerce_item(self, value: Any, kind: str | None = None) -> Any:
        kind = kind or self.items
        if kind == "bool":
            if isinstance(value, bool):
                return value
        elif kind == "int":
            if isinstance(value, int) and not isinstance(value, bool):
                return value
            if isinstance(value, float) and value.is_integer():
                return int(value)
        elif kind == "float":
            if isinstance(value, int | float) and not isinstance(value, bool):
                if math.isfinite(value):
                    return float(value)
        elif kind == "str":
            if isinstance(value, str):
                return value
        if isinstance(value, str):
            return _parse_scalar(kind, value, self.name)
        raise self._error(f"expected {_article(kind)} {kind}", value)

    def _error(self, expected: str, got: Any) -> InputError:
        return InputError(f"parameter '{self.name}': {expected}, got {_show(got)}")


def _parse_scalar(kind: str, text: str, name: str) -> Any:
    """Parse one scalar of ``kind`` from text, raising InputError naming the parameter."""
    stripped = text.strip()
    if kind == "str":
        return _unquoted(text)
    if kind == "bool":
        low = stripped.lower()
        if low in _TRUE:
            return True
        if low in _FALSE:
            return False
        raise InputError(f"parameter '{name}': expected true or false, got {text!r}")
    try:
        number = float(stripped)
    except ValueError:
        raise InputError(
            f"parameter '{name}': expected {_article(kind)} {kind}, got {text!r}"
        ) from None
    if not math.isfinite(number):
        raise InputError(f"parameter '{name}': expected a finite {kind}, got {text!r}")
    if kind == "int":
        if not number.is_integer():
            raise InputError(f"parameter '{name}': expected an int, got {text!r}")
        return int(number)
    return number


def _unquoted(text: str) -> str:
    """A string given in double quotes as OpenSCAD's ``-D`` wants it, without them."""
    stripped = text.strip()
    if len(stripped) >= 2 and stripped[0] == stripped[-1] == '"':
        with contextlib.suppress(ValueError):
            value = json.loads(stripped)
            if isinstance(value, str):
                return value
    return text


def _article(kind: str | None) -> str:
    return "an" if kind == "int" else "a"


def _show(value: Any) -> str:
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return f"{value:.1f}"
    if isinstance(value, str):
        return repr(value)
    return str(value)


def _jsonable(value: Any) -> Any:
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, tuple | list):
        return [_jsonable(v) for v in value]
    return value


def parameter_from_signature(
    name: str, annotation: Any, default: Any, doc_help: str | None = None
) -> Parameter:
    """Build a :class:`Parameter` from a ``build()`` keyword's annotation and default.

    Raises
    ------
    InputError
        When the type is not one dqcad can parse from the command line.
    """
    meta: list[Any] = []
    if typing.get_origin(annotation) is typing.Annotated:
        annotation, *meta = typing.get_args(annotation)
    facets: dict[str, Any] = {"help": doc_help}
    for item in meta:
        if isinstance(item, str):
            facets["help"] = item
        elif isinstance(item, Param):
            for key in ("help", "min", "max", "gt", "lt", "step", "choices", "unit"):
                value = getattr(item, key)
                if value is not None:
                    facets[key] = value
        else:
            # annotated_types / pydantic style markers (Ge, Le, Gt, Lt, Interval)
            for attr, key in (("ge", "min"), ("le", "max"), ("gt", "gt"), ("lt", "lt")):
                value = getattr(item, attr, None)
                if isinstance(value, int | float):
                    facets[key] = value
    if annotation is inspect.Parameter.empty:
        annotation = type(default) if default is not None else str
        if isinstance(default, list | tuple) and default:
            annotation = list[type(default[0])]
    kind, items, length, enum_type, choices = _classify(name, annotation)
    if choices is not None and facets.get("choices") is None:
        facets["choices"] = choices
    param = Parameter(
        name=name, kind=kind, default=default, items=items, length=length, enum_type=enum_type,
        **facets,
    )  # fmt: skip
    try:
        coerced = param.coerce(param.default)
    except InputError as exc:
        raise InputError(f"default of {exc}") from None
    return replace(param, default=coerced)


def _classify(name: str, annotation: Any) -> tuple[str, Any, Any, Any, Any]:
    """Return (kind, items, length, enum type, choices) for a supported annotation."""
    if annotation in _SCALARS:
        return _SCALARS[annotation], None, None, None, None
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        return "str", None, None, annotation, tuple(annotation)
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Literal:
        kinds = {type(a) for a in args}
        if len(kinds) == 1 and next(iter(kinds)) in _SCALARS:
            return _SCALARS[next(iter(kinds))], None, None, None, tuple(args)
    if origin in (tuple, list):
        if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
            args, length = args[:1], None
        elif origin is tuple:
            length = len(args)
        else:
            length = None
        kinds = set(args)
        if len(kinds) == 1 and next(iter(kinds)) in _SCALARS:
            return "list", _SCALARS[next(iter(kinds))], length, None, None
    raise InputError(
        f"parameter '{name}': expected a type hint of bool, int, float, str, a Literal, an Enum "
        f"or a tuple/list of numbers, got {annotation!r}"
    )


def _doc_help(doc: str | None) -> dict[str, str]:
    """Help text per parameter from a numpydoc ``Parameters`` section of build()'s docstring."""
    if not doc:
        return {}
    lines = inspect.cleandoc(doc).splitlines()
    out: dict[str, str] = {}
    in_section = False
    current: str | None = None
    for i, line in enumerate(lines):
        if (
            line.strip() == "Parameters"
            and i + 1 < len(lines)
            and set(lines[i + 1].strip()) == {"-"}
        ):
            in_section = True
            continue
        if not in_section or set(line.strip()) == {"-"}:
            continue
        if line and not line[0].isspace():
            if i + 1 < len(lines) and set(lines[i + 1].strip()) == {"-"}:
                break  # next section
            current = line.split(":")[0].strip()
            for name in current.split(","):
                out.setdefault(name.strip(), "")
        elif current and line.strip():
            for name in current.split(","):
                key = name.strip()
                out[key] = (out[key] + " " + line.strip()).strip()
    return {k: v for k, v in out.items() if v}


@dataclass(frozen=True)
class BuildResult:
    """What a model's build() returned, normalised to named bodies.

    ``parts`` maps part names to ``Body``; ``single`` is true when build() returned one body
    (its part is named after the model file).
    """

    parts: dict[str, Any]
    single: bool


class Model:
    """A loaded model script: its ``build`` function and its parameter schema.

    Use :func:`load_model` to create one; loading runs the script's top level (imports and
    definitions) but never ``build()``.
    """

    def __init__(self, path: Path, module: types.ModuleType, parameters: tuple[Parameter, ...]):
        self.path = path
        self.module = module
        self.parameters = parameters
        self.name = path.stem

    def __repr__(self) -> str:
        return f"Model({str(self.path)!r}, parameters={[p.name for p in self.parameters]})"

    @property
    def description(self) -> str:
        """The first line of the module docstring (or of build()'s), or an empty string."""
        doc = self.module.__doc__ or self.module.build.__doc__ or ""
        lines = inspect.cleandoc(doc).splitlines()
        return lines[0] if lines else ""

    def parameter(self, name: str) -> Parameter:
        """Return the parameter called ``name`` or raise InputError listing the parameters."""
        for param in self.parameters:
            if param.name == name:
                return param
        raise InputError(f"{self.path.name} has no parameter '{name}'\n{self.describe()}")

    def describe(self) -> str:
        """Return a human-readable list of the parameters, one per line."""
        if not self.parameters:
            return f"{self.path.name} takes no parameters"
        lines = [f"parameters of {self.path.name}:"]
        lines += [f"  {p.describe()}" for p in self.parameters]
        return "\n".join(lines)

    def schema(self) -> dict[str, Any]:
        """Return the JSON-ready parameter schema (what ``dqcad params`` prints)."""
        return {
            "model": str(self.path),
            "name": self.name,
            "description": self.description,
            "parameters": [p.to_json() for p in self.parameters],
        }

    def defaults(self) -> dict[str, Any]:
        """Return every parameter's default value, by name."""
        return {p.name: p.default for p in self.parameters}

    def resolve(
        self,
        values: Mapping[str, Any] | None = None,
        assignments: list[str] | tuple[str, ...] = (),
    ) -> dict[str, Any]:
        """Return the full parameter dict: defaults, then ``values`` (JSON), then ``-P`` texts.

        Raises
        ------
        InputError
            For an unknown name, a wrong type or a value out of bounds; the message lists the
            model's parameters.
        """
        out = self.defaults()
        try:
            for name, value in (values or {}).items():
                out[name] = self.parameter(name).coerce(value)
            for text in assignments:
                name, raw = parse_assignment(text)
                out[name] = self.parameter(name).parse(raw)
        except InputError as exc:
            message = str(exc)
            if "\nparameters of" not in message and "takes no parameters" not in message:
                message += "\n" + self.describe()
            raise InputError(message) from None
        return out

    def build(self, parameters: Mapping[str, Any] | None = None) -> BuildResult:
        """Call the script's ``build(**parameters)`` and normalise what it returns.

        Raises
        ------
        InputError
            When ``parameters`` names a parameter the model does not have.
        ModelError
            When build() raises (the message names the model's file and line) or returns
            something that is not a Body or a dict of Bodies.
        """
        params = self.defaults() if parameters is None else dict(parameters)
        unknown = sorted(set(params) - {p.name for p in self.parameters})
        if unknown:
            raise InputError(f"{self.path.name} has no parameter '{unknown[0]}'\n{self.describe()}")
        with _model_path(self.path):
            try:
                result = self.module.build(**params)
            except Exception as exc:
                raise model_error(exc, self.path) from exc
        return self._normalise(result)

    def _normalise(self, result: Any) -> BuildResult:
        if isinstance(result, Mapping):
            if not result:
                raise ModelError(f"{self.path}: build() returned an empty dict; expected bodies")
            parts = {}
            for key, value in result.items():
                if not isinstance(key, str) or not re.fullmatch(r"[A-Za-z0-9_.\-]+", key):
                    raise ModelError(
                        f"{self.path}: build() returned a dict with key {key!r}; part names "
                        "must be non-empty strings of letters, digits, '_', '-' or '.'"
                    )
                parts[key] = _as_body(value, f"{self.path}: build()[{key!r}]")
            return BuildResult(parts, single=False)
        return BuildResult({self.name: _as_body(result, f"{self.path}: build()")}, single=True)


def _as_body(value: Any, where: str) -> Any:
    """Return ``value`` as a Body, wrapping manifold3d / build123d objects, or raise ModelError."""
    from dqcad.bodies import Body

    if isinstance(value, Body):
        return value
    module = type(value).__module__ or ""
    if module.startswith("manifold3d") and hasattr(Body, "from_manifold"):
        return Body.from_manifold(value)
    if module.split(".")[0] in ("build123d", "OCP", "cadquery") and hasattr(Body, "from_build123d"):
        return Body.from_build123d(value)
    raise ModelError(
        f"{where} returned {type(value).__name__}; expected a dqcad Body "
        "(or a dict of part names to Bodies)"
    )


@contextlib.contextmanager
def _model_path(path: Path) -> Iterator[None]:
    """Let a model import helper modules that sit beside it, as OpenSCAD's ``use <>`` does."""
    folder = str(path.resolve().parent)
    sys.path.insert(0, folder)
    try:
        yield
    finally:
        with contextlib.suppress(ValueError):
            sys.path.remove(folder)


def model_error(exc: BaseException, path: Path | str) -> ModelError:
    """Turn an exception raised by a model script into a ModelError naming its file and line.

    The location is the innermost traceback frame inside the model file, so an error raised deep
    in dqcad is reported at the model line that called it; outer model frames are listed as
    "called from". The original exception is kept as ``__cause__`` and in ``original``;
    ``filename`` and ``lineno`` hold the location.
    """
    shown = _display_path(Path(path))
    resolved = Path(path).resolve()
    lineno, source = None, None
    frames: list[traceback.FrameSummary] = []
    if isinstance(exc, SyntaxError) and exc.filename and _same_file(exc.filename, resolved):
        lineno, source = exc.lineno, (exc.text or "").strip() or None
    else:
        frames = [
            f for f in traceback.extract_tb(exc.__traceback__) if _same_file(f.filename, resolved)
        ]
        if frames:
            lineno, source = frames[-1].lineno, frames[-1].line
    where = shown + (f":{lineno}" if lineno else "")
    if frames and frames[-1].name != "<module>":
        where += f" in {frames[-1].name}()"
    lines = [where]
    if source:
        lines.append(f"    {source.strip()}")
    for outer in reversed(frames[:-1]):
        lines.append(f"  called from line {outer.lineno} in {outer.name}()")
    text = exc.msg if isinstance(exc, SyntaxError) else str(exc)
    lines.append(f"{type(exc).__name__}: {text}" if text else type(exc).__name__)
    inner = _internal_frame(exc)
    if inner is not None:
        lines.append(
            f"(raised inside dqcad at {inner}: this is a bug in dqcad, not in the model; "
            "please report it with the output of --debug)"
        )
    error = ModelError("\n".join(lines))
    error.filename = str(resolved)  # type: ignore[attr-defined]
    error.lineno = lineno  # type: ignore[attr-defined]
    error.original = exc  # type: ignore[attr-defined]
    return error


def _internal_frame(exc: BaseException) -> str | None:
    """Where a non-dqcad exception left dqcad's own code, or None when it did not."""
    if isinstance(exc, DqcadError | SyntaxError) or exc.__traceback__ is None:
        return None
    package = Path(__file__).resolve().parent
    last = traceback.extract_tb(exc.__traceback__)[-1]
    try:
        where = Path(last.filename).resolve().relative_to(package)
    except (OSError, ValueError):
        return None
    return f"dqcad/{where.as_posix()}:{last.lineno} in {last.name}()"


def _same_file(a: str | None, b: Path) -> bool:
    if not a:
        return False
    try:
        return Path(a).resolve() == b
    except OSError:
        return False


def _display_path(path: Path) -> str:
    """The path as the user gave it when relative and inside the working directory."""
    if not path.is_absolute():
        text = os.path.normpath(str(path))
        if not text.startswith(".."):
            return text
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return str(path)
    return rel if not rel.startswith("..") else str(path.resolve())


def load_model(path: str | os.PathLike[str]) -> Model:
    """Load a model script and read its parameter schema, without calling ``build()``.

    Parameters
    ----------
    path : str or path-like
        A ``.py`` file defining ``build(**params)``.

    Returns
    -------
    Model

    Raises
    ------
    ModelError
        When the file is missing or not Python, its top level raises, it defines no callable
        ``build``, or a parameter has no default or an unsupported type.
    """
    path = Path(path)
    if not path.is_file():
        raise ModelError(f"model file not found: {path}")
    if path.suffix != ".py":
        raise ModelError(f"expected a Python model script (.py), got {path}")
    resolved = path.resolve()
    # a fresh name per load: two models with one file name, or one model loaded twice, never
    # share a module object
    module_name = f"dqcad_model_{re.sub(r'[^0-9A-Za-z_]', '_', path.stem)}_{next(_load_counter)}"
    spec = importlib.util.spec_from_file_location(module_name, resolved)
    if spec is None or spec.loader is None:
        raise ModelError(f"cannot load {path} as a Python module")
    module = importlib.util.module_from_spec(spec)
    # registered before exec so dataclasses and pickling inside the model can find the module
    sys.modules[module_name] = module
    # no __pycache__ folder appears beside the user's model (compiling a script is cheap)
    writes_bytecode = sys.dont_write_bytecode
    sys.dont_write_bytecode = True
    with _model_path(resolved):
        try:
            spec.loader.exec_module(module)
        except Exception as exc:
            sys.modules.pop(module_name, None)
            raise model_error(exc, path) from exc
        finally:
            sys.dont_write_bytecode = writes_bytecode
    build = getattr(module, "build", None)
    if not callable(build):
        raise ModelError(f"{path} defines no build() function; a model must define build(...)")
    return Model(path, module, _parameters_of(build, path))


def _parameters_of(build: Callable[..., Any], path: Path) -> tuple[Parameter, ...]:
    try:
        hints = typing.get_type_hints(build, include_extras=True)
    except Exception as exc:
        raise ModelError(f"{path}: cannot resolve the type hints of build(): {exc}") from None
    helps = _doc_help(build.__doc__)
    params = []
    for name, sig in inspect.signature(build).parameters.items():
        if sig.kind in (sig.VAR_POSITIONAL, sig.VAR_KEYWORD):
            continue
        if sig.kind is sig.POSITIONAL_ONLY:
            raise ModelError(f"{path}: build() parameter '{name}' is positional-only")
        if sig.default is sig.empty:
            raise ModelError(
                f"{path}: build() parameter '{name}' has no default; every model parameter "
                "needs one so the model builds without arguments"
            )
        try:
            params.append(
                parameter_from_signature(
                    name, hints.get(name, sig.empty), sig.default, helps.get(name)
                )
            )
        except InputError as exc:
            raise ModelError(f"{path}: {exc}") from None
    return tuple(params)


def parse_assignment(text: str) -> tuple[str, str]:
    """Split ``name=value`` into its parts, or raise InputError."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name.isidentifier():
        raise InputError(f"expected -P name=value, got {text!r}")
    return name, value


def load_parameter_sets(path: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """Read an OpenSCAD-customizer style parameter-set file.

    The file is JSON: ``{"parameterSets": {"set name": {"param": value, ...}, ...},
    "fileFormatVersion": "1"}``. Values may be strings (as OpenSCAD writes them) or JSON values;
    they are checked against a model by :meth:`Model.resolve`.

    Returns
    -------
    dict
        Set name to its parameter values, in file order.

    Raises
    ------
    InputError
        When the file is missing, is not JSON or does not have that layout.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read parameter file {path}: {exc.strerror or exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}:{exc.lineno}: not valid JSON: {exc.msg}") from None
    expected = '{"parameterSets": {"name": {...}}, "fileFormatVersion": "1"}'
    if not isinstance(data, dict) or not isinstance(data.get("parameterSets"), dict):
        raise InputError(f"{path}: expected a JSON object like {expected}")
    version = data.get("fileFormatVersion", "1")
    if str(version) != "1":
        raise InputError(f'{path}: expected fileFormatVersion "1", got {version!r}')
    sets = data["parameterSets"]
    if not sets:
        raise InputError(f"{path}: parameterSets is empty; expected at least one set")
    for name, values in sets.items():
        if not isinstance(values, dict):
            raise InputError(
                f"{path}: parameter set {name!r} must be an object of values, "
                f"got {type(values).__name__}"
            )
        if not name or not re.fullmatch(r"[^/\\\x00]+", name):
            raise InputError(f"{path}: parameter set name {name!r} cannot be used in a file name")
    return {str(k): dict(v) for k, v in sets.items()}


def parameters_to_json(values: Mapping[str, Any]) -> dict[str, Any]:
    """Return resolved parameter values in JSON form (enums by name, tuples as lists)."""
    return {name: _jsonable(value) for name, value in values.items()}
