"""The dqcad error family: every error also derives from the matching builtin."""

from __future__ import annotations


class DqcadError(Exception):
    """Base class of every error dqcad raises on purpose."""


class InputError(DqcadError, ValueError):
    """An argument has the wrong shape, type, range or value (NaN, zero quaternion, ...)."""


class GeometryError(DqcadError, ValueError):
    """The input is well formed but describes no valid solid (self-intersection, zero area, ...)."""


class KernelError(DqcadError, RuntimeError):
    """A geometry kernel (manifold3d, OCP) reported a failure status."""


class MissingDependencyError(DqcadError, ImportError):
    """An optional dependency is needed for this operation; the message names the extra."""


class ExportError(DqcadError, OSError):
    """An output file could not be written (unknown suffix, unwritable place, ...)."""


class ModelError(DqcadError, RuntimeError):
    """A model script could not be loaded or its build() failed or returned no Body."""
