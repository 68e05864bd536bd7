"""The one-direction import rule of DESIGN.md, and a light `import dqcad`."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import dqcad

PACKAGE = Path(dqcad.__file__).parent

# Layer of each top-level module or subpackage of dqcad; a module may import (at module level)
# only from layers at or before its own.  Private helper modules sit with the layer they serve.
LAYERS = {
    "errors": 0,
    "files": 1,
    "measures": 1,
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
    "cli": 11,
    "__main__": 12,
}


def layer_of(module_path: Path) -> tuple[str, int]:
    rel = module_path.relative_to(PACKAGE)
    name = rel.parts[0].removesuffix(".py")
    return name, LAYERS[name]


def module_level_dqcad_imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    found = []
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] == "dqcad":
                found.append(node.module)
        elif isinstance(node, ast.Import):
            found += [a.name for a in node.names if a.name.split(".")[0] == "dqcad"]
    return found


def test_every_module_has_a_layer():
    for path in PACKAGE.rglob("*.py"):
        if path.name == "__init__.py" and path.parent == PACKAGE:
            continue
        name = path.relative_to(PACKAGE).parts[0].removesuffix(".py")
        assert name in LAYERS, f"{path} is in no layer of tests/test_layering.py"


def test_modules_import_only_from_earlier_layers():
    offences = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name == "__init__.py" and path.parent == PACKAGE:
            continue
        name, layer = layer_of(path)
        for imported in module_level_dqcad_imports(path):
            parts = imported.split(".")
            if len(parts) < 2:
                offences.append(f"{path.name} imports the top-level dqcad package")
                continue
            target = parts[1]
            if LAYERS.get(target, 99) > layer:
                offences.append(f"{path.relative_to(PACKAGE)} (layer {name}) imports {imported}")
    assert not offences, "imports against the layer order:\n" + "\n".join(offences)


def test_import_dqcad_stays_light():
    code = (
        "import sys, dqcad; "
        "heavy = [m for m in ('build123d', 'OCP', 'cadquery', 'trimesh', 'matplotlib', 'numba',"
        " 'scipy') if m in sys.modules]; print(','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "", f"import dqcad pulled in {out.stdout.strip()}"
