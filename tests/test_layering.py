"""The one-direction import rule (docs/internals.md), and a light `import dqcad`."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import dqcad

PACKAGE = Path(dqcad.__file__).parent

# Layer of each top-level module or subpackage of dqcad; a module may import (at module level or
# inside a function, with `import` or `importlib`) only from layers at or before its own, except
# through the one lazy seam below.  Private helper modules sit with the layer they serve.
LAYERS = {
    "errors": 0,
    "files": 1,
    "limits": 1,
    "measures": 1,
    "optional": 1,
    "tolerances": 1,
    "algebra": 2,
    "interpolation": 3,
    "_compiled": 3,
    "_fastpath": 3,
    "curves": 4,
    "surfaces": 5,
    "dsl": 6,
    "bodies": 7,
    "parts": 7,
    "kernels": 8,
    "export": 9,
    "models": 10,
    "render": 10,
    "pipeline": 10,
    "workers": 10,
    "batch": 10,
    "viewer": 10,
    "cli": 11,
    "__main__": 12,
}


#: The top-level package imports everything up to models, so only the CLI may import it.
PACKAGE_LAYER = 10.5

#: The one documented lazy seam (docs/internals.md): Body methods reach the kernels through
#: ``dqcad.bodies._seam.kernel(name)``, which imports a module of ``KERNELS`` by name.
SEAM = "bodies/_seam.py"

#: Modules that may call ``importlib.import_module`` with a computed name, and why.
COMPUTED_IMPORTS = {
    SEAM: "the lazy seam: a module of KERNELS",
    "optional.py": "optional extras (OCP, build123d, cadquery) named by the caller",
    "dsl/__init__.py": "the package's public names, each from its own module on first use",
    "cli/__init__.py": "the sub-command modules by name, only the one a command line names",
}


def layer_of(module_path: Path) -> tuple[str, int]:
    rel = module_path.relative_to(PACKAGE)
    name = rel.parts[0].removesuffix(".py")
    return name, LAYERS[name]


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE).with_suffix("")
    parts = ["dqcad", *rel.parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _absolute(package: list[str], node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = package[: len(package) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def dqcad_imports(path: Path) -> list[tuple[int, str, str]]:
    """The dqcad imports of one module of the package (see :func:`imports_in`)."""
    package = module_name(path).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    return imports_in(path.read_text(), package, str(path))


def imports_in(source: str, package: list[str], filename: str) -> list[tuple[int, str, str]]:
    """Every import of a dqcad module anywhere in a file: ``(line, module, how)``.

    Module-level and function-level ``import``/``from ... import`` (relative ones resolved),
    and ``importlib.import_module("...")`` calls with a literal name; ``how`` is ``"import"``,
    ``"importlib"`` or ``"computed"`` (an ``import_module`` call whose name is not a literal).
    """
    tree = ast.parse(source, filename=filename)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            module = _absolute(package, node)
            if module.split(".")[0] == "dqcad":
                found.append((node.lineno, module, "import"))
        elif isinstance(node, ast.Import):
            found += [
                (node.lineno, a.name, "import")
                for a in node.names
                if a.name.split(".")[0] == "dqcad"
            ]
        elif isinstance(node, ast.Call) and ast.unparse(node.func).endswith("import_module"):
            arg = node.args[0] if node.args else None
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                if arg.value.split(".")[0] == "dqcad":
                    found.append((node.lineno, arg.value, "importlib"))
            else:
                found.append((node.lineno, ast.unparse(arg) if arg else "", "computed"))
        elif isinstance(node, ast.Call) and ast.unparse(node.func) == "__import__":
            found.append((node.lineno, ast.unparse(node), "computed"))
    return found


def _modules() -> list[Path]:
    return [
        p
        for p in sorted(PACKAGE.rglob("*.py"))
        if not (p.name == "__init__.py" and p.parent == PACKAGE)
    ]


def test_every_module_has_a_layer():
    for path in PACKAGE.rglob("*.py"):
        if path.name == "__init__.py" and path.parent == PACKAGE:
            continue
        name = path.relative_to(PACKAGE).parts[0].removesuffix(".py")
        assert name in LAYERS, f"{path} is in no layer of tests/test_layering.py"


def test_modules_import_only_from_earlier_layers():
    """Imports anywhere in a module (functions included) go down the layers, or sideways."""
    offences = []
    for path in _modules():
        name, layer = layer_of(path)
        rel = path.relative_to(PACKAGE).as_posix()
        for line, imported, how in dqcad_imports(path):
            where = f"{rel}:{line} (layer {name})"
            if how == "computed":
                if rel not in COMPUTED_IMPORTS:
                    offences.append(f"{where} imports a computed name {imported}")
                continue
            parts = imported.split(".")
            target = PACKAGE_LAYER if len(parts) < 2 else LAYERS.get(parts[1], 99)
            if target > layer:
                offences.append(f"{where} imports {imported} ({how})")
    assert not offences, "imports against the layer order:\n" + "\n".join(offences)


def test_the_lazy_seam_reaches_only_kernels():
    """The seam is the one upward import; it names modules of later layers that exist."""
    from dqcad.bodies import _seam

    assert set(_seam.KERNELS) == {"mesh", "brep", "export", "viewer"}
    for module in _seam.KERNELS.values():
        assert LAYERS[module.split(".")[1]] > LAYERS["bodies"], module
        path = PACKAGE.joinpath(*module.split(".")[1:])
        assert path.with_suffix(".py").exists() or (path / "__init__.py").exists(), module
    computed = [how for _, _, how in dqcad_imports(PACKAGE / SEAM) if how == "computed"]
    assert computed == ["computed"], "the seam imports its kernels through one call"


def test_no_lower_module_reaches_the_kernels_by_itself():
    """Only the seam may import upward: bodies/dsl/... never name a kernel, export or models."""
    offences = []
    for path in _modules():
        rel = path.relative_to(PACKAGE).as_posix()
        if rel == SEAM or layer_of(path)[1] >= LAYERS["kernels"]:
            continue
        for line, imported, how in dqcad_imports(path):
            parts = imported.split(".")
            if len(parts) > 1 and parts[1] in ("kernels", "export", "models", "render", "cli"):
                offences.append(f"{rel}:{line} imports {imported} ({how})")
    assert not offences, "\n".join(offences)


def test_the_scanner_sees_function_level_and_importlib_imports():
    """The scanner itself: a function-level import and an importlib call are both found."""
    source = (
        "import importlib\n"
        "def f():\n"
        "    from dqcad.kernels import mesh\n"
        "    from ..export import export\n"
        "    return importlib.import_module('dqcad.models')\n"
    )
    found = {(module, how) for _, module, how in imports_in(source, ["dqcad", "bodies"], "probe")}
    assert found == {
        ("dqcad.kernels", "import"),
        ("dqcad.export", "import"),
        ("dqcad.models", "importlib"),
    }


def test_import_dqcad_stays_light():
    code = (
        "import sys, dqcad; "
        "heavy = [m for m in ('build123d', 'OCP', 'cadquery', 'trimesh', 'matplotlib', 'numba',"
        " 'scipy') if m in sys.modules]; print(','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"import dqcad pulled in {out.stdout.strip()}"
