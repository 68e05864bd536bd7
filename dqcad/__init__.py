"""dqcad: parametric CAD scripting with dual-quaternion frames.

``import dqcad`` does no work beyond loading the error classes and the exporter: every other
public name is loaded from its module on first use (module ``__getattr__``), so a script pays
only for what it touches and ``import dqcad`` costs little more than ``import numpy``.
"""

# `dqcad.export` is imported here, while `import dqcad` runs, so that the package attribute is
# the function: a later `import dqcad.export` finds the module loaded and does not rebind it.
from typing import TYPE_CHECKING, Any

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

# Loaded eagerly (standard library only) for the same reason as export: the function
# `dqcad.limits` shares its name with its module, so a lazy load would bind the module.
from dqcad.limits import Limits, get_limits, limits, set_limits

if TYPE_CHECKING:
    from dqcad.algebra import DualQuaternion  # noqa: F401
    from dqcad.bodies import *  # noqa: F401, F403
    from dqcad.curves import bezier_curve, bspline_curve, curve_velocity  # noqa: F401
    from dqcad.dsl import *  # noqa: F401, F403
    from dqcad.interpolation import dlb, lerp, sclerp  # noqa: F401
    from dqcad.models import Param  # noqa: F401
    from dqcad.pipeline import build_model  # noqa: F401
    from dqcad.surfaces import bezier_surface, bspline_surface  # noqa: F401
    from dqcad.tolerances import Tolerance, get_brep_tolerance, get_tolerance, tolerance  # noqa: F401


__version__ = "0.1.0"

#: Where each lazily loaded public name lives (``tests/test_lazy_import.py`` checks that this
#: covers ``dqcad.dsl.__all__`` and ``dqcad.bodies.__all__`` exactly).
_LAZY: dict[str, str] = {
    "DualQuaternion": "dqcad.algebra",
    "bezier_curve": "dqcad.curves",
    "bspline_curve": "dqcad.curves",
    "curve_velocity": "dqcad.curves",
    "bezier_surface": "dqcad.surfaces",
    "bspline_surface": "dqcad.surfaces",
    "dlb": "dqcad.interpolation",
    "lerp": "dqcad.interpolation",
    "sclerp": "dqcad.interpolation",
    "Param": "dqcad.models",
    "build_model": "dqcad.pipeline",
    "parts": "dqcad.parts",  # a submodule: dqcad.parts.thread, bolt, nut, spring
    "Tolerance": "dqcad.tolerances",
    "get_brep_tolerance": "dqcad.tolerances",
    "get_tolerance": "dqcad.tolerances",
    "tolerance": "dqcad.tolerances",
    **dict.fromkeys(
        [
            "Body", "box", "cone", "cylinder", "extrude", "hole", "loft", "pattern",
            "polyhedron", "revolve", "sphere", "sweep", "thicken", "torus",
        ],
        "dqcad.bodies",
    ),
    **dict.fromkeys(
        [
            "ArcEdge", "CurveSamples", "Edge", "FrameCurve", "FrameNet", "InterpolationWarning",
            "LineEdge", "Loop", "NetSamples", "PoseCurve", "PoseError", "Profile",
            "ProfilePolygons", "SamplingWarning", "annulus", "circle", "ellipse", "frame",
            "frames", "frames_along", "look_at", "polygon", "rect", "regular_polygon",
            "rotate_about", "rotate_x", "rotate_y", "rotate_z", "screw", "translate",
        ],
        "dqcad.dsl",
    ),
}  # fmt: skip

__all__ = [
    "DqcadError",
    "ExportError",
    "GeometryError",
    "InputError",
    "KernelError",
    "MissingDependencyError",
    "ModelError",
    "__version__",
    "Limits",
    "export",
    "get_limits",
    "limits",
    "set_limits",
    *sorted(_LAZY),
]


def __getattr__(name: str) -> Any:
    import importlib
    import importlib.util

    module = _LAZY.get(name)
    if module is None:
        # A submodule (dqcad.tolerances, dqcad.kernels, ...) loads on first use too.
        if not name.startswith("_") and importlib.util.find_spec(f"dqcad.{name}") is not None:
            return importlib.import_module(f"dqcad.{name}")
        raise AttributeError(f"module 'dqcad' has no attribute {name!r}")

    loaded = importlib.import_module(module)
    value = loaded if module == f"dqcad.{name}" else getattr(loaded, name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
