"""Write the API reference pages from the public modules' ``__all__`` lists.

At ``config-inited`` (before Sphinx looks for source files) this extension writes ``api/*.rst``
under the docs directory: one page per public module, with an ``autosummary`` table of its
names grouped by the module that defines them. ``sphinx.ext.autosummary`` then writes one page
per name from its docstring. Nothing in ``api/`` is edited by hand (it is rebuilt every time and
ignored by git), so names that other code adds to ``__all__`` appear on their own.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
from pathlib import Path
from typing import Any

# (module, title): the public modules, in the order of the reference. A module that does not
# exist in this version of the package is left out; one that exists but fails to import fails
# the build.
MODULES = [
    ("dqcad", "dqcad: the library"),
    ("dqcad.parts", "dqcad.parts: ready-made parts"),
    ("dqcad.nodes", "dqcad.nodes: the body node classes"),
    ("dqcad.bodies.nodes", "dqcad.bodies.nodes: the body node classes"),
    ("dqcad.pipeline", "dqcad.pipeline: the build pipeline"),
    ("dqcad.models", "dqcad.models: model scripts and parameters"),
    ("dqcad.tolerances", "dqcad.tolerances: sampling tolerances"),
    ("dqcad.errors", "dqcad.errors: the error family"),
    ("dqcad.render", "dqcad.render: the headless renderer"),
    ("dqcad.viewer", "dqcad.viewer: the browser viewer"),
]


def public_names(module: Any) -> list[str]:
    """The names a module exports: its ``__all__``, else what it defines without a leading ``_``."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [
            name
            for name, value in vars(module).items()
            if not name.startswith("_")
            and not inspect.ismodule(value)
            and getattr(value, "__module__", module.__name__) == module.__name__
        ]
    # Dunder names (``__version__``) and submodules (``dqcad.parts``: a page of its own in
    # MODULES) are not listed as members.
    return [
        name
        for name in names
        if not (name.startswith("__") and name.endswith("__"))
        and not inspect.ismodule(getattr(module, name, None))
    ]


def home(value: Any, fallback: str) -> str:
    """The module that defines ``value`` (its group heading in the table)."""
    module = getattr(value, "__module__", None)
    return module if isinstance(module, str) and module.startswith("dqcad") else fallback


def summary(module_name: str) -> str:
    """First line of a module's docstring."""
    module = importlib.import_module(module_name)
    doc = inspect.getdoc(module) or ""
    return doc.splitlines()[0].strip() if doc else ""


def module_page(module_name: str, title: str, documented: dict[int, str], stubs: set[str]) -> str:
    """The reST source of one module's reference page.

    ``documented`` maps the ``id`` of each object already documented on an earlier page to its
    full name: such a name is listed as a link to that page (one description per object, so
    every cross-reference has one target), and new ones are added to it. The full names the
    page lists (the names of their autosummary pages) are added to ``stubs``.
    """
    module = importlib.import_module(module_name)
    groups: dict[str, list[str]] = {}
    again: list[str] = []
    for name in public_names(module):
        value = getattr(module, name)
        key = id(value)
        if key in documented and not isinstance(value, (int, float, str, tuple)):
            again.append(documented[key])
            continue
        documented[key] = f"{module_name}.{name}"
        stubs.add(f"{module_name}.{name}")
        groups.setdefault(home(value, module_name), []).append(name)
    lines = [title, "=" * len(title), "", f".. automodule:: {module_name}", "   :no-members:", ""]
    if again:
        links = ", ".join(f":py:obj:`{name.rsplit('.', 1)[1]} <{name}>`" for name in again)
        lines += [f"Also importable from here (documented once, on its first page): {links}.", ""]
    for group in sorted(groups, key=lambda g: (g != module_name, g)):
        heading = summary(group) or group
        heading = f"``{group}`` — {heading}" if group != module_name else "Defined here"
        lines += [heading, "-" * len(heading), ""]
        lines += [".. autosummary::", "   :toctree: generated", "   :nosignatures:", ""]
        lines += [f"   {name}" for name in groups[group]]
        lines.append("")
    return "\n".join(lines)


def write_if_changed(path: Path, text: str) -> None:
    """Write ``text`` unless the file already holds it (unchanged pages stay unchanged)."""
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)


def write_pages(app: Any, config: Any) -> None:
    """Write ``api/`` for the modules present in this version of the package.

    Pages are rewritten only when their text changes, and the per-name pages of names that
    are no longer exported are removed (autosummary writes the others).
    """
    out = Path(app.srcdir) / "api"
    out.mkdir(exist_ok=True)
    entries = []
    documented: dict[int, str] = {}
    stubs: set[str] = set()
    for module_name, title in MODULES:
        if module_name == "dqcad.bodies.nodes" and importlib.util.find_spec("dqcad.nodes"):
            continue  # the same classes under their public module name
        if importlib.util.find_spec(module_name) is None:
            continue
        page = module_page(module_name, title, documented, stubs)
        write_if_changed(out / f"{module_name}.rst", page)
        entries.append(module_name)
    for page in out.glob("*.rst"):
        if page.stem not in {*entries, "index", "cli"}:
            page.unlink()
    generated = out / "generated"
    if generated.is_dir():
        for stub in generated.glob("*.rst"):
            if stub.stem not in stubs:
                stub.unlink()
    index = [
        "API reference",
        "=============",
        "",
        "Generated from the docstrings of every public name. Shapes are numpy shapes, lengths",
        "are in model units (millimetres in the examples) and angles in degrees unless a name",
        "says radians.",
        "",
        ".. toctree::",
        "   :maxdepth: 1",
        "",
        *[f"   {name}" for name in entries],
        "   cli",
        "",
    ]
    write_if_changed(out / "index.rst", "\n".join(index))
    write_if_changed(
        out / "cli.rst",
        "The ``dqcad`` command line\n==========================\n\n"
        "Generated from the argument parser of ``dqcad`` (``dqcad COMMAND --help`` prints the\n"
        "same text).\n\n.. dqcad-cli::\n",
    )


def generate_from_pages(app: Any, config: Any) -> None:
    """Point autosummary at the pages written here, by name.

    With ``autosummary_generate = True`` autosummary reads the documents Sphinx knew at the
    previous build, so a page new in this build (a module added to the package) would get no
    stubs until the next one; listing the pages makes every build complete.
    """
    pages = sorted(str(p.relative_to(app.srcdir)) for p in (Path(app.srcdir) / "api").glob("*.rst"))
    config.autosummary_generate = pages


def setup(app: Any) -> dict[str, Any]:
    app.connect("config-inited", write_pages)
    app.connect("config-inited", generate_from_pages, priority=600)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
