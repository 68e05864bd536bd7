"""Model scripts: loading them, their parameter schema, parsing values and parameter-set files.

One module per concern: :mod:`~dqcad.models.schema` (``Param``, ``Parameter``),
:mod:`~dqcad.models.values` (parsing and showing values), :mod:`~dqcad.models.docstrings`
(parameter help from ``build()``'s docstring), :mod:`~dqcad.models.loading` (``load_model``,
``Model``, ``BuildResult``), :mod:`~dqcad.models.tracebacks` (``model_error``) and
:mod:`~dqcad.models.sets` (parameter-set files).
"""

from dqcad.models.loading import BuildResult, Model, load_model, model_from_module
from dqcad.models.schema import Param, Parameter, parameter_from_signature
from dqcad.models.sets import load_parameter_sets
from dqcad.models.tracebacks import model_error
from dqcad.models.values import parameters_to_json, parse_assignment

__all__ = [
    "BuildResult",
    "Model",
    "Param",
    "Parameter",
    "load_model",
    "load_parameter_sets",
    "model_from_module",
    "model_error",
    "parameter_from_signature",
    "parameters_to_json",
    "parse_assignment",
]
