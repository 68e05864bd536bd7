"""The one lazy seam from bodies up to the kernels: how ``Body`` methods reach a kernel.

Bodies describe solids; kernels (and the exporter) evaluate them and import bodies.  A few
``Body`` methods (``mesh``, ``volume``, ``export``, ``to_build123d``, ...) are conveniences that
need a kernel, so they look it up here, by name, when first called: this is the only place in
``dqcad`` where a lower layer imports a higher one, and ``tests/test_layering.py`` allows it
only here and only for the modules in :data:`KERNELS`.
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["KERNELS", "kernel"]

#: The modules a Body method may reach, by the name it asks for.
KERNELS: dict[str, str] = {
    "mesh": "dqcad.kernels.mesh",
    "brep": "dqcad.kernels.brep",
    "export": "dqcad.export",
    "viewer": "dqcad.viewer",  # Body._repr_html_: the notebook display
}


def kernel(name: str) -> ModuleType:
    """Return the kernel module registered as ``name`` (imported on first use).

    Parameters
    ----------
    name : {"mesh", "brep", "export", "viewer"}
        Which kernel: the manifold3d mesh kernel, the build123d/OCP B-rep kernel, the
        file exporter or the browser viewer.

    Returns
    -------
    module
    """
    return importlib.import_module(KERNELS[name])
