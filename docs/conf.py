"""Sphinx configuration of the dqcad documentation.

Build with ``sphinx-build -W --keep-going -b html docs docs/_build/html`` (and ``-b doctest``
for the examples in the docstrings). The API reference is generated from the ``__all__`` lists
of the public modules each time the docs build (see ``_ext/dqcad_api.py``), so a name added to
``dqcad.__all__`` appears in the reference without editing any page.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import dqcad  # noqa: E402

project = "dqcad"
author = "the dqcad authors"
copyright = "the dqcad authors"  # noqa: A001
release = dqcad.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.doctest",
    "dqcad_api",
    "dqcad_cli",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
templates_path = ["_templates"]

# The reference: one page per public name, from its docstring (numpydoc sections via napoleon).
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_preserve_defaults = True
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
napoleon_preprocess_types = False
napoleon_use_ivar = True
napoleon_use_param = False

# Cross-references to names that are not in these docs (numpy types, builtins in annotations)
# stay plain text instead of failing the warnings-as-errors build.
nitpicky = False

myst_heading_anchors = 3
myst_enable_extensions = ["colon_fence"]
suppress_warnings = ["myst.header"]

# The doctest builder runs every ``>>>`` example of the docstrings with these names bound,
# in a temporary directory (examples that write files write them there, not in the checkout).
doctest_global_setup = """
import os as _os
import tempfile as _tempfile
_previous_dir = _os.getcwd()
_example_dir = _tempfile.TemporaryDirectory()
_os.chdir(_example_dir.name)
import numpy as np
import dqcad
"""
doctest_global_cleanup = """
_os.chdir(_previous_dir)
_example_dir.cleanup()
"""
doctest_default_flags = 0
import doctest as _doctest  # noqa: E402

doctest_default_flags = (
    _doctest.ELLIPSIS | _doctest.NORMALIZE_WHITESPACE | _doctest.DONT_ACCEPT_TRUE_FOR_1
)

html_theme = "alabaster"
html_static_path = ["_static"]
html_title = f"dqcad {release}"
html_theme_options = {
    "description": "CAD scripting with dual-quaternion frames",
    "page_width": "1200px",
}
