"""Mutation testing of dqcad with mutmut: run it per module on a fast test subset, print scores.

Each module is mutated in a scratch copy of the repository of its own (``--workdir``, default
``/tmp/dqcad-mutation/<module>``), so runs of different modules neither share nor clobber
mutmut's ``mutants/`` directory and the worktree stays clean. Inside a copy, mutmut (3.x) runs
for every mutant only the tests of the module's subset that call the mutated function.

Examples
--------
Run the core modules at the lowest priority, one mutant at a time, then print the scores::

    nice -n 19 .venv/bin/python scripts/mutation_score.py run algebra interpolation curves surfaces
    .venv/bin/python scripts/mutation_score.py report --survivors

Needs the ``mutation`` extra (``pip install '.[mutation]'``). Not part of CI: it is slow.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: module -> (files to mutate, fast tests that judge them). Each subset is the module's own
#: tests plus the tests that pin its results against independent references.
MODULES: dict[str, tuple[list[str], list[str]]] = {
    "algebra": (
        ["dqcad/algebra/__init__.py", "dqcad/algebra/_convert.py", "dqcad/algebra/_kernels.py"],
        ["tests/test_algebra.py", "tests/test_mutation_kills.py"],
    ),
    "interpolation": (
        ["dqcad/interpolation.py"],
        [
            "tests/test_interpolation.py",
            "tests/test_fastpath.py",
            "tests/test_mutation_kills.py",
        ],
    ),
    "curves": (
        ["dqcad/curves.py"],
        ["tests/test_curves.py", "tests/test_fastpath.py", "tests/test_mutation_kills.py"],
    ),
    "surfaces": (
        ["dqcad/surfaces.py"],
        ["tests/test_surfaces.py", "tests/test_mutation_kills.py"],
    ),
    "compiled": (
        ["dqcad/_compiled/__init__.py"],
        [
            "tests/test_fastpath.py",
            "tests/test_interpolation.py",
            "tests/test_curves.py",
            "tests/test_mutation_kills.py",
        ],
    ),
    "export": (
        ["dqcad/export.py"],
        ["tests/test_export.py", "tests/test_formats_readback.py"],
    ),
    "measures": (
        ["dqcad/measures.py"],
        ["tests/cli/test_info.py", "tests/test_validity_failing.py"],
    ),
    "meshfiles": (
        ["dqcad/cli/meshfiles.py"],
        ["tests/cli/test_info.py", "tests/test_validity_failing.py"],
    ),
    "sections": (
        ["dqcad/bodies/sections.py"],
        ["tests/bodies/test_sweep.py", "tests/bodies/test_asymmetric.py"],
    ),
}


def _section(files: list[str], tests: list[str]) -> str:
    def quoted(items: list[str]) -> str:
        return "[" + ", ".join(json.dumps(i) for i in items) + "]"

    return (
        "[tool.mutmut]\n"
        'source_paths = ["dqcad/"]\n'
        f"only_mutate = {quoted(files)}\n"
        f"pytest_add_cli_args_test_selection = {quoted(tests)}\n"
        'pytest_add_cli_args = ["-q", "-x", "-p", "no:cacheprovider"]\n'
        "\n"
    )


def _with_section(pyproject: str, section: str) -> str:
    """``pyproject`` with its ``[tool.mutmut]`` table replaced by (or extended with) ``section``."""
    pattern = re.compile(r"^\[tool\.mutmut\]\n(?:(?!\[).*\n|\n)*", re.MULTILINE)
    if pattern.search(pyproject):
        return pattern.sub(section, pyproject, count=1)
    return pyproject.rstrip("\n") + "\n\n" + section


def _prepare(module: str, workdir: Path) -> None:
    files, tests = MODULES[module]
    tests = [t for t in tests if (ROOT / t).exists()]
    if workdir.exists():
        shutil.rmtree(workdir)
    workdir.mkdir(parents=True)
    shutil.copytree(ROOT / "dqcad", workdir / "dqcad", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "tests", workdir / "tests", ignore=shutil.ignore_patterns("__pycache__"))
    for extra in ("gallery", "README.md"):
        src = ROOT / extra
        if src.is_dir():
            shutil.copytree(src, workdir / extra, ignore=shutil.ignore_patterns("__pycache__"))
        elif src.exists():
            shutil.copy2(src, workdir / extra)
    text = (ROOT / "pyproject.toml").read_text()
    (workdir / "pyproject.toml").write_text(_with_section(text, _section(files, tests)))


def _workdir(args: argparse.Namespace, module: str) -> Path:
    return Path(args.workdir) / module


def run(args: argparse.Namespace) -> int:
    """Prepare a scratch copy per module and run mutmut in it."""
    mutmut = Path(sys.executable).parent / "mutmut"
    code = 0
    for module in args.modules:
        workdir = _workdir(args, module)
        if args.fresh or not (workdir / "mutants").is_dir():
            _prepare(module, workdir)
        # else: resume, mutmut checks only the mutants without a result yet
        env = dict(os.environ, DQCAD_ACCEL="numpy", PYTHONDONTWRITEBYTECODE="1")
        command = [str(mutmut), "run", "--max-children", str(args.max_children)]
        print(f"== {module}: {' '.join(command)} in {workdir}", flush=True)
        result = subprocess.run(command, cwd=workdir, env=env, stdout=subprocess.DEVNULL)
        code = code or result.returncode
        _report_one(args, module)
    return code


def _results(workdir: Path) -> dict[str, str]:
    from mutmut.stats import status_by_exit_code

    statuses: dict[str, str] = {}
    for meta in (workdir / "mutants").rglob("*.meta"):
        try:
            data = json.loads(meta.read_text())
        except json.JSONDecodeError:  # being written by a running mutmut
            continue
        for name, exit_code in data.get("exit_code_by_key", {}).items():
            statuses[name] = status_by_exit_code[exit_code]
    return statuses


def _report_one(args: argparse.Namespace, module: str) -> None:
    workdir = _workdir(args, module)
    statuses = _results(workdir)
    if not statuses:
        print(f"{module:14s} no results in {workdir}")
        return
    counts: dict[str, int] = {}
    for status in statuses.values():
        counts[status] = counts.get(status, 0) + 1
    killed = counts.get("killed", 0) + counts.get("timeout", 0) + counts.get("segfault", 0)
    judged = killed + counts.get("survived", 0) + counts.get("no tests", 0)
    equivalent = set(args.equivalent or [])
    survivors = sorted(n for n, s in statuses.items() if s in ("survived", "no tests"))
    marked = [n for n in survivors if n in equivalent]
    score = killed / judged if judged else float("nan")
    adjusted = killed / (judged - len(marked)) if judged > len(marked) else float("nan")
    detail = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
    print(
        f"{module:14s} score {100 * score:5.1f} %  ({killed}/{judged}); "
        f"without {len(marked)} judged equivalent {100 * adjusted:5.1f} %  [{detail}]"
    )
    if args.survivors:
        for name in survivors:
            print(f"    {'equivalent ' if name in equivalent else ''}{name}")


def report(args: argparse.Namespace) -> int:
    """Print the score of every module that has results."""
    unknown = sorted(set(args.modules) - set(MODULES))
    if unknown:
        raise SystemExit(f"unknown modules {unknown}; known: {', '.join(sorted(MODULES))}")
    for module in args.modules or list(MODULES):
        if (_workdir(args, module) / "mutants").is_dir():
            _report_one(args, module)
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workdir", default="/tmp/dqcad-mutation", help="scratch root")
    sub = parser.add_subparsers(dest="command", required=True)
    p_run = sub.add_parser("run", help="mutate the named modules and run their tests")
    p_run.add_argument("modules", nargs="+", choices=sorted(MODULES))
    p_run.add_argument("--max-children", type=int, default=1)
    p_run.add_argument(
        "--fresh", action="store_true", help="start over from a new copy (default: resume)"
    )
    p_run.set_defaults(func=run)
    p_report = sub.add_parser("report", help="print the score per module")
    p_report.add_argument("modules", nargs="*", help=f"among {', '.join(sorted(MODULES))}")
    p_report.set_defaults(func=report)
    for p in (p_run, p_report):
        p.add_argument("--survivors", action="store_true", help="list surviving mutants")
        p.add_argument(
            "--equivalent",
            nargs="*",
            default=_equivalent_from_docs(),
            help="mutant names judged equivalent (default: those listed in docs/testing.md)",
        )
    args = parser.parse_args()
    return args.func(args)


def _equivalent_from_docs() -> list[str]:
    """Mutant names in the equivalent-survivor table of docs/testing.md (first column)."""
    doc = ROOT / "docs" / "testing.md"
    if not doc.exists():
        return []
    return re.findall(r"^\| `(dqcad\.[\w.]+__mutmut_\d+)`", doc.read_text(), re.MULTILINE)


if __name__ == "__main__":
    sys.exit(main())
