"""Loading model scripts and calling their ``build()``."""

from __future__ import annotations

import contextlib
import importlib.util
import inspect
import itertools
import os
import re
import sys
import types
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dqcad.errors import InputError, ModelError
from dqcad.files import Terminated
from dqcad.models.schema import Parameter, parameters_of
from dqcad.models.tracebacks import exit_error, model_error
from dqcad.models.values import parse_assignment

_load_counter = itertools.count(1)


@dataclass(frozen=True)
class BuildResult:
    """What a model's build() returned, normalised to named bodies.

    Attributes
    ----------
    parts : dict of str to Body
        The bodies by part name.
    single : bool
        True when build() returned one body (its part is named after the model file).
    """

    parts: dict[str, Any]
    single: bool


class Model:
    """A loaded model script: its ``build`` function and its parameter schema.

    Use :func:`load_model` (or :func:`model_from_module`) to create one; loading runs the
    script's top level (imports and definitions) but never ``build()``.

    Parameters
    ----------
    path : pathlib.Path
        The model file.
    module : module
        The loaded script, with its ``build`` function.
    parameters : tuple of Parameter
        The schema read from ``build()``'s signature.

    Attributes
    ----------
    name : str
        The file's stem: the part name of a single-body model.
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
        """Return the parameter called ``name`` or raise InputError listing the parameters.

        Parameters
        ----------
        name : str

        Returns
        -------
        Parameter

        Raises
        ------
        InputError
            When the model has no such parameter (the message lists those it has).
        """
        for param in self.parameters:
            if param.name == name:
                return param
        raise InputError(f"{self.path.name} has no parameter '{name}'\n{self.describe()}")

    def describe(self) -> str:
        """Return a human-readable list of the parameters, one per line.

        Returns
        -------
        str
            What ``dqcad params --text`` prints.
        """
        if not self.parameters:
            return f"{self.path.name} takes no parameters"
        lines = [f"parameters of {self.path.name}:"]
        lines += [f"  {p.describe()}" for p in self.parameters]
        return "\n".join(lines)

    def schema(self) -> dict[str, Any]:
        """Return the JSON-ready parameter schema (what ``dqcad params`` prints).

        Returns
        -------
        dict
            ``model`` (the path), ``name``, ``description`` and ``parameters`` (a list of
            :meth:`Parameter.to_json` entries).
        """
        return {
            "model": str(self.path),
            "name": self.name,
            "description": self.description,
            "parameters": [p.to_json() for p in self.parameters],
        }

    def defaults(self) -> dict[str, Any]:
        """Return every parameter's default value, by name.

        Returns
        -------
        dict of str to object
        """
        return {p.name: p.default for p in self.parameters}

    def resolve(
        self,
        values: Mapping[str, Any] | None = None,
        assignments: list[str] | tuple[str, ...] = (),
    ) -> dict[str, Any]:
        """Return the full parameter dict: defaults, then ``values`` (JSON), then ``-P`` texts.

        Parameters
        ----------
        values : mapping of str to object, optional
            JSON values by name (e.g. one parameter set), converted by :meth:`Parameter.coerce`.
        assignments : sequence of str
            ``name=value`` texts, parsed by :meth:`Parameter.parse`; they override ``values``.

        Returns
        -------
        dict of str to object
            Every parameter, by name.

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

        Parameters
        ----------
        parameters : mapping of str to object, optional
            Resolved values (see :meth:`resolve`); the defaults when None.

        Returns
        -------
        BuildResult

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
            except Terminated:
                raise
            except SystemExit as exc:
                raise exit_error(exc, self.path, "build()") from None
            except (Exception, GeneratorExit) as exc:  # not interrupts, timeouts, SIGTERM
                raise model_error(exc, self.path) from exc
        if result is None:
            raise ModelError(
                f"{self.path}: build() returned None; expected a dqcad Body (or a dict of part "
                "names to Bodies): end build() with 'return BODY'"
            )
        return self._normalise(result)

    def _normalise(self, result: Any) -> BuildResult:
        if isinstance(result, Mapping):
            if not result:
                raise ModelError(f"{self.path}: build() returned an empty dict; expected bodies")
            parts = {}
            for key, value in result.items():
                if (
                    not isinstance(key, str)
                    or not re.fullmatch(r"[A-Za-z0-9_.\-]+", key)
                    or key in (".", "..")
                ):
                    raise ModelError(
                        f"{self.path}: build() returned a dict with key {key!r}; part names "
                        "must be non-empty strings of letters, digits, '_', '-' or '.' "
                        "(not '.' or '..')"
                    )
                parts[key] = _as_body(value, f"{self.path}: build()[{key!r}]")
            return BuildResult(parts, single=False)
        return BuildResult({self.name: _as_body(result, f"{self.path}: build()")}, single=True)


def _as_body(value: Any, where: str) -> Any:
    """Return ``value`` as a Body, wrapping manifold3d / build123d / CadQuery objects.

    Raises
    ------
    ModelError
        When ``value`` is none of those.
    """
    from dqcad.bodies import Body

    if isinstance(value, Body):
        return value
    package = (type(value).__module__ or "").split(".")[0]
    if package == "manifold3d":
        return Body.from_manifold(value)
    if package == "cadquery":
        return Body.from_cadquery(value)
    if package in ("build123d", "OCP"):
        return Body.from_build123d(value)
    raise ModelError(
        f"{where} returned {type(value).__name__}; expected a dqcad Body "
        "(or a dict of part names to Bodies)"
    )


@contextlib.contextmanager
def _model_path(path: Path) -> Iterator[None]:
    """Run model code: it may import helper modules beside it (as OpenSCAD's ``use <>``).

    While it runs, ``os._exit`` in this process raises a ModelError (a model that ends the
    process would leave exit status 0 and no file), and the recursion limit it may raise is
    put back afterwards.
    """
    folder = str(path.resolve().parent)
    sys.path.insert(0, folder)
    real_exit, depth, owner = os._exit, sys.getrecursionlimit(), os.getpid()

    def refuse_exit(status: int) -> None:
        if os.getpid() != owner:  # a child the model forked ends as it asked
            real_exit(status)
        raise ModelError(
            f"the model called os._exit({status!r}), which would end dqcad without a result or "
            "an error; return a Body from build() or raise an exception"
        )

    os._exit = refuse_exit  # type: ignore[assignment]
    try:
        yield
    finally:
        os._exit = real_exit
        sys.setrecursionlimit(depth)
        with contextlib.suppress(ValueError):
            sys.path.remove(folder)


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
        except SystemExit as exc:
            sys.modules.pop(module_name, None)
            raise exit_error(exc, path, "its top level") from None
        except (Exception, GeneratorExit) as exc:
            sys.modules.pop(module_name, None)
            raise model_error(exc, path) from exc
        finally:
            sys.dont_write_bytecode = writes_bytecode
    build = getattr(module, "build", None)
    if not callable(build):
        raise ModelError(f"{path} defines no build() function; a model must define build(...)")
    return Model(path, module, parameters_of(build, path))


def model_from_module(module: types.ModuleType) -> Model:
    """Wrap an imported module that defines ``build(...)`` as a :class:`Model`.

    Parameters
    ----------
    module : module
        A module with a callable ``build``; its ``__file__`` names the model in messages.

    Returns
    -------
    Model

    Raises
    ------
    ModelError
        When the module defines no callable ``build`` or a parameter has no default or an
        unsupported type.
    """
    path = Path(getattr(module, "__file__", None) or f"{module.__name__}.py")
    build = getattr(module, "build", None)
    if not callable(build):
        raise ModelError(f"{path} defines no build() function; a model must define build(...)")
    return Model(path, module, parameters_of(build, path))
