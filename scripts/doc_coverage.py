"""Count the public names of dqcad whose docstrings lack numpydoc sections.

Run: ``python scripts/doc_coverage.py [--list] [--reference | --non-reference]
[--only GLOB] [--exclude GLOB]``.

A public definition is a module-level function or class whose name has no leading ``_``, in a
module whose path has no component with a leading ``_`` (``__init__.py`` aside), and every
method of such a class whose name has no leading ``_``. It *needs* numpydoc sections when it
takes arguments (besides ``self``/``cls``) or returns a value: functions and methods with
parameters or a return annotation other than ``None``, and classes whose constructor takes
arguments (their own ``__init__``, or dataclass fields). Properties need a docstring, not
sections. A docstring has sections when it has at least one of the underlined headings
Parameters, Returns, Yields, Raises, Attributes or Examples.

``--reference`` keeps only the names the API reference documents (the public modules'
``__all__`` lists, as in ``docs/_ext/dqcad_api.py``) and the methods of its classes;
``--non-reference`` keeps the others. ``--only GLOB`` and ``--exclude GLOB`` (repeatable) keep or
drop module files by their path from the repository root, e.g.
``--only 'dqcad/kernels/brep*.py'``. ``tests/test_doc_coverage.py`` holds every name to the
rule through :func:`lacking_sections`.
"""

from __future__ import annotations

import argparse
import ast
import fnmatch
import re
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "dqcad"
SECTION = re.compile(
    r"^\s*(Parameters|Returns|Yields|Raises|Attributes|Examples)\s*\n\s*-{3,}\s*$", re.M
)


@dataclass(frozen=True)
class Definition:
    """One public definition: where it is, what it is, and the state of its docstring."""

    module: str
    path: str  # from the repository root, e.g. "dqcad/cli/common.py"
    qualname: str
    kind: str  # "function", "class", "method" or "property"
    has_doc: bool
    has_sections: bool
    needs_sections: bool


def module_name(path: Path) -> str | None:
    """The dotted name of a module file, or None when it is private."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    if any(part.startswith("_") for part in parts):
        return None
    return ".".join(parts)


def takes_arguments(node: ast.FunctionDef | ast.AsyncFunctionDef, method: bool) -> bool:
    args = node.args
    names = [a.arg for a in (*args.posonlyargs, *args.args, *args.kwonlyargs)]
    if method and names and names[0] in ("self", "cls"):
        names = names[1:]
    return bool(names or args.vararg or args.kwarg)


def returns_value(node: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    if node.returns is None:
        return any(isinstance(n, ast.Return) and n.value is not None for n in ast.walk(node))
    return not (isinstance(node.returns, ast.Constant) and node.returns.value in (None, "None"))


def decorator_names(node: ast.AST) -> set[str]:
    names = set()
    for dec in getattr(node, "decorator_list", []):
        target = dec.func if isinstance(dec, ast.Call) else dec
        names.add(target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", ""))
    return names


def class_takes_arguments(node: ast.ClassDef) -> bool:
    for item in node.body:
        if isinstance(item, ast.FunctionDef) and item.name == "__init__":
            return takes_arguments(item, method=True)
    if "dataclass" in decorator_names(node):
        return any(isinstance(item, ast.AnnAssign) for item in node.body)
    return False


def definitions(path: Path) -> list[Definition]:
    """The public definitions of one module file."""
    name = module_name(path)
    if name is None:
        return []
    return definitions_in(path.read_text(), name, path.relative_to(ROOT).as_posix())


def definitions_in(source: str, name: str, path: str) -> list[Definition]:
    """The public definitions in the ``source`` of the module ``name`` at ``path``."""
    tree = ast.parse(source)
    found = []

    def add(node: ast.AST, qualname: str, kind: str, needs: bool) -> None:
        doc = ast.get_docstring(node) or ""
        has = bool(SECTION.search(doc))
        found.append(Definition(name, path, qualname, kind, bool(doc), has, needs))

    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and not node.name.startswith(
            "_"
        ):
            add(node, node.name, "function", takes_arguments(node, False) or returns_value(node))
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            add(node, node.name, "class", class_takes_arguments(node))
            for item in node.body:
                if not isinstance(item, ast.FunctionDef) or item.name.startswith("_"):
                    continue
                decorators = decorator_names(item)
                if decorators & {"setter", "deleter"}:
                    continue
                if decorators & {"property", "cached_property"}:
                    add(item, f"{node.name}.{item.name}", "property", False)
                else:
                    method = "staticmethod" not in decorators
                    needs = takes_arguments(item, method) or returns_value(item)
                    add(item, f"{node.name}.{item.name}", "method", needs)
    return found


def reference_names() -> set[tuple[str, str]]:
    """(defining module, qualname) of every name the API reference documents."""
    import importlib
    import importlib.util
    import inspect

    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    from dqcad_api import MODULES, public_names

    names = set()
    for module_name_, _ in MODULES:
        if importlib.util.find_spec(module_name_) is None:
            continue
        module = importlib.import_module(module_name_)
        for name in public_names(module):
            value = getattr(module, name)
            home = getattr(value, "__module__", None)
            qual = getattr(value, "__qualname__", None)
            if not (isinstance(home, str) and qual):
                continue
            names.add((home, qual))
            if inspect.isclass(value):
                for attr in vars(value):
                    if not attr.startswith("_"):
                        names.add((home, f"{qual}.{attr}"))
    return names


def all_definitions(only: list[str] = (), exclude: list[str] = ()) -> list[Definition]:
    """Every public definition of the package, in files matching an ``only`` glob (all when
    none is given) and no ``exclude`` glob (paths from the repository root)."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if only and not any(fnmatch.fnmatch(rel, g) for g in only):
            continue
        if any(fnmatch.fnmatch(rel, g) for g in exclude):
            continue
        found += definitions(path)
    return found


def lacking_sections(found: list[Definition]) -> list[Definition]:
    """The definitions without a docstring, or needing numpydoc sections and having none."""
    return [d for d in found if not d.has_doc or (d.needs_sections and not d.has_sections)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--list", action="store_true", help="list the names lacking sections")
    scope = parser.add_mutually_exclusive_group()
    scope.add_argument("--reference", action="store_true", help="only the API reference names")
    scope.add_argument("--non-reference", action="store_true", help="only the other names")
    parser.add_argument("--only", action="append", default=[], metavar="GLOB", help="files kept")
    parser.add_argument(
        "--exclude", action="append", default=[], metavar="GLOB", help="files left out"
    )
    args = parser.parse_args(argv)
    found = all_definitions(args.only, args.exclude)
    if args.reference or args.non_reference:
        keep = reference_names()
        found = [d for d in found if ((d.module, d.qualname) in keep) == args.reference]
    no_doc = [d for d in found if not d.has_doc]
    needing = [d for d in found if d.needs_sections]
    lacking = [d for d in needing if not d.has_sections]
    scope = "API reference" if args.reference else "other" if args.non_reference else "all public"
    if args.only or args.exclude:
        scope += f" (files: only {args.only or 'all'}, excluding {args.exclude or 'none'})"
    print(f"{scope} definitions: {len(found)}")
    print(f"  without a docstring: {len(no_doc)}")
    print(f"  with numpydoc sections: {sum(d.has_sections for d in found)}")
    print(f"  needing sections (arguments or a return value): {len(needing)}")
    print(f"  needing sections but without any: {len(lacking)}")
    if args.list:
        for d in sorted(lacking_sections(found), key=lambda d: (d.module, d.qualname)):
            state = "no docstring" if not d.has_doc else "no sections"
            print(f"{d.module}.{d.qualname}  [{d.kind}, {state}]")
    return 0


if __name__ == "__main__":
    sys.exit(main())
