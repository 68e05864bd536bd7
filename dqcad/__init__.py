"""dqcad: parametric CAD scripting with dual-quaternion frames."""

# `dqcad.export` is imported here, while `import dqcad` runs, so that the package attribute is
# the function: a later `import dqcad.export` finds the module loaded and does not rebind it.
from typing import TYPE_CHECKING

from dqcad.algebra import DualQuaternion
from dqcad.bodies import *  # noqa: F403
from dqcad.bodies import __all__ as _bodies_all
from dqcad.curves import bezier_curve, bspline_curve, curve_velocity
from dqcad.dsl import *  # noqa: F403
from dqcad.dsl import __all__ as _dsl_all
from dqcad.errors import (
    DqcadError,
    ExportError,
    GeometryError,
    InputError,
    KernelError,
    MissingDependencyError,
    ModelError,
)
from dqcad.export import export
from dqcad.interpolation import dlb, lerp, sclerp
from dqcad.models import Param
from dqcad.surfaces import bezier_surface, bspline_surface
from dqcad.tolerances import Tolerance, get_brep_tolerance, get_tolerance, tolerance

if TYPE_CHECKING:
    from dqcad.pipeline import build_model

__version__ = "0.1.0"

__all__ = [
    "DqcadError",
    "DualQuaternion",
    "ExportError",
    "GeometryError",
    "InputError",
    "KernelError",
    "MissingDependencyError",
    "ModelError",
    "Param",
    "Tolerance",
    "__version__",
    "bezier_curve",
    "bezier_surface",
    "bspline_curve",
    "bspline_surface",
    "build_model",
    "curve_velocity",
    "dlb",
    "export",
    "get_brep_tolerance",
    "get_tolerance",
    "lerp",
    "sclerp",
    "tolerance",
    *_dsl_all,
    *_bodies_all,
]


def __getattr__(name: str):  # type: ignore[no-untyped-def]
    # The build pipeline loads on first use of `dqcad.build_model`: `import dqcad` stays light.
    if name == "build_model":
        from dqcad.pipeline import build_model

        return build_model
    raise AttributeError(f"module 'dqcad' has no attribute {name!r}")
