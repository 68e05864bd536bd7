"""The parameter schema of a model: ``Param`` metadata and the ``Parameter`` it becomes."""

from __future__ import annotations

import contextlib
import enum
import inspect
import json
import math
import re
import typing
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from dqcad.errors import InputError, ModelError
from dqcad.models.docstrings import doc_help
from dqcad.models.values import article, jsonable, parse_scalar, show_value

_SCALARS = {bool: "bool", int: "int", float: "float", str: "str"}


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
    >>> from dqcad import Param
    >>> def build(radius: Annotated[float, Param("tube radius", gt=0, max=50, unit="mm")] = 4.0):
    ...     path = dqcad.frames([dqcad.frame(), dqcad.frame((0, 0, 9))])
    ...     return dqcad.sweep(dqcad.circle(radius), path)
    >>> import types
    >>> from dqcad.models import model_from_module
    >>> script = types.ModuleType("tube")
    >>> script.build = build
    >>> print(model_from_module(script).describe())
    parameters of tube.py:
      radius: float = 4.0 in (0, 50] mm  -- tube radius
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

    Made by :func:`parameter_from_signature` from ``build()``'s signature; the fields are
    those of :class:`Param` plus what the type hint says.

    Parameters
    ----------
    name : str
        The keyword of ``build()``.
    kind : {"bool", "int", "float", "str", "list"}
        The value type; a list has ``items`` (the kind of each item) and ``length`` (``None``
        when any length is accepted).
    default : object
        The keyword's default value.
    help : str, optional
        From :class:`Param` or the ``Parameters`` section of ``build()``'s docstring.
    min, max, gt, lt : float, optional
        Inclusive (``min``/``max``) and exclusive (``gt``/``lt``) bounds of numbers (of every
        item of a list).
    step : float, optional
        Step of a customizer slider (not enforced).
    choices : tuple, optional
        The allowed values (a ``Literal`` or an ``Enum`` hint).
    unit : str, optional
        Unit shown in help texts, e.g. ``"mm"``.
    items : str, optional
        Kind of the items of a list.
    length : int, optional
        Required length of a list.
    enum_type : type, optional
        The ``Enum`` class of an enum parameter.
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
        """Return the schema entry as a JSON-ready dict (absent facets are left out).

        Returns
        -------
        dict
            ``name``, ``type`` and ``default``, then whichever of ``min``, ``max``, ``gt``, ``lt``,
            ``step``, ``unit``, ``help``, ``choices`` are set (``items``/``length`` for lists).
        """
        out: dict[str, Any] = {"name": self.name, "type": self.type_name}
        out["default"] = jsonable(self.default)
        for key in ("min", "max", "gt", "lt", "step", "unit", "help"):
            value = getattr(self, key)
            if value is not None:
                out[key] = value
        if self.choices is not None:
            out["choices"] = [jsonable(c) for c in self.choices]
        if self.kind == "list":
            out["items"] = self.items
            out["length"] = self.length
        return out

    def describe(self) -> str:
        """Return one line such as ``radius: float = 4.0 in (0, 50] mm -- tube radius``.

        Returns
        -------
        str
        """
        text = f"{self.name}: {self.type_name} = {show_value(self.default)}"
        bounds = self._bounds_text()
        if bounds:
            text += f" {bounds}"
        if self.choices is not None:
            text += " one of " + ", ".join(show_value(c) for c in self.choices)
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
        low_text = "-inf" if low is None else show_value(low)
        high_text = "inf" if high is None else show_value(high)
        return f"in {left}{low_text}, {high_text}{right}"

    def parse(self, text: str) -> Any:
        """Parse a command-line value (``-P name=text``) by this parameter's type and check it.

        Parameters
        ----------
        text : str
            The value as typed: a number, ``true``/``false``, a string (optionally in double
            quotes), an enum member's name or value, or a list as ``1,2,3`` or ``[1, 2, 3]``.

        Returns
        -------
        object
            The value, of the parameter's type.

        Raises
        ------
        InputError
            When the text is not of the type, or the value breaks a bound or the choices (the
            message names the parameter).
        """
        if self.enum_type is not None:
            value = self._parse_enum(text)
        elif self.kind == "list":
            value = self._parse_list(text)
        else:
            value = parse_scalar(self.kind, text, self.name)
            if self.choices is not None and value not in self.choices:
                value = text  # let check() report the choices
        return self.check(value)

    def coerce(self, value: Any) -> Any:
        """Convert a JSON value (string as OpenSCAD writes it, or a native value) and check it.

        Parameters
        ----------
        value : object
            A JSON value from a parameter-set file: strings are parsed as by :meth:`parse`.

        Returns
        -------
        object
            The value, of the parameter's type (lists become tuples).

        Raises
        ------
        InputError
            When the value is not of the type, or breaks a bound or the choices.
        """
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
        """Return ``value`` when it satisfies the bounds and choices, or raise InputError.

        Parameters
        ----------
        value : object
            A value of the parameter's type.

        Returns
        -------
        object
            ``value`` itself.

        Raises
        ------
        InputError
            When it is not among the choices, breaks a bound, or is a list of another length.
        """
        if self.choices is not None and value not in self.choices:
            shown = ", ".join(show_value(c) for c in self.choices)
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
            article = "an" if self.type_name[:1].lower() in "aeiou" else "a"
            raise self._error(f"expected {article} {self.type_name} {self._bounds_text()}", shown)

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
        return tuple(parse_scalar(self.items, p, self.name) for p in pieces)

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
            return parse_scalar(kind, value, self.name)
        raise self._error(f"expected {article(kind)} {kind}", value)

    def _error(self, expected: str, got: Any) -> InputError:
        return InputError(f"parameter '{self.name}': {expected}, got {show_value(got)}")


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
            for facet in fields(Param):
                value = getattr(item, facet.name)
                if value is not None:
                    facets[facet.name] = value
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


def parameters_of(build: Callable[..., Any], path: Path) -> tuple[Parameter, ...]:
    """The schema of a model's ``build()``: one Parameter per keyword, or ModelError.

    Parameters
    ----------
    build : callable
        The model's ``build`` function; every parameter needs a default.
    path : pathlib.Path
        The model file, for messages.

    Returns
    -------
    tuple of Parameter
        In the order of the signature (``*args``/``**kwargs`` are left out).

    Raises
    ------
    ModelError
        Unresolvable type hints, a positional-only parameter, one without a default, or an
        unsupported type hint.
    """
    try:
        hints = typing.get_type_hints(build, include_extras=True)
    except Exception as exc:
        raise ModelError(f"{path}: cannot resolve the type hints of build(): {exc}") from None
    helps = doc_help(build.__doc__)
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
