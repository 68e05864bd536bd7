"""Mutation testing of dqcad with mutmut: run it per module on a test subset, print scores.

A *target* is either a name from ``MODULES`` (which fixes its files and its test subset) or a path
inside the repository: a module (``dqcad/algebra.py``), a package or folder (``dqcad/bodies/``,
every ``.py`` under it) or a glob (``dqcad/kernels/mesh*.py``). A path takes its test subset from
``--tests``, or else from the ``MODULES`` entry that lists the same files. Each target is mutated
in a scratch copy of the repository of its own (``--workdir``, default
``/tmp/dqcad-mutation/<target>``), so runs of different targets neither share nor clobber
mutmut's ``mutants/`` directory and the worktree stays clean. Inside a copy, mutmut (3.x) runs
for every mutant only the tests of the subset that call the mutated function.

``--sample N`` checks only N mutants drawn at random (seeded, so a resumed run draws the same
ones) when a full run would take too long; the score is then over the mutants checked.
``--recheck`` copies the tests again after tests were added; mutmut then forgets the result of
every mutant whose tests changed, and the run checks those (of the sample, with ``--sample``).

Examples
--------
Run the core modules at low priority, one mutant at a time, then print the scores::

    nice -n 10 .venv/bin/python scripts/mutation_score.py run algebra curves
    nice -n 10 .venv/bin/python scripts/mutation_score.py run dqcad/export.py \\
        --tests tests/test_export.py tests/test_formats_readback.py
    nice -n 10 .venv/bin/python scripts/mutation_score.py run sweep --sample 150
    .venv/bin/python scripts/mutation_score.py report --survivors

Needs the ``mutation`` extra (``pip install '.[mutation]'``). Not part of CI: it is slow.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import random
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: Tests that pin the dual-quaternion algebra and everything built on it against independent
#: references (pytransform3d, scipy, closed forms).
_CORE_TESTS = [
    "tests/test_algebra.py",
    "tests/test_interpolation.py",
    "tests/test_curves.py",
    "tests/test_surfaces.py",
    "tests/test_fastpath.py",
    "tests/test_mutation_kills.py",
    "tests/test_mutation_kills_algebra.py",
    "tests/test_mutation_kills_curves.py",
    "tests/dsl/test_frames.py",
    "tests/dsl/test_framecurve.py",
    "tests/dsl/test_interpolate.py",
]

#: Tests of the core subsets left out of mutation runs: the compiled path (mutation runs use
#: numpy, ``DQCAD_ACCEL=numpy``) and the loader's subprocess tests, which judge no result of the
#: mutated modules and cost seconds each.
_CORE_SKIP = "not numba and not accel and not background and not forked and not import_"

#: name -> (paths to mutate, tests that judge them). A path is a module, a folder (all ``.py``
#: under it) or a glob; a path that no longer exists (a module split into a package) falls back
#: to the package of the same name.
MODULES: dict[str, tuple[list[str], list[str]]] = {
    "algebra": (["dqcad/algebra/"], _CORE_TESTS),
    "interpolation": (["dqcad/interpolation.py"], _CORE_TESTS),
    "curves": (["dqcad/curves.py"], _CORE_TESTS + ["tests/dsl/test_framenet.py"]),
    "surfaces": (["dqcad/surfaces.py"], _CORE_TESTS + ["tests/dsl/test_framenet.py"]),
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
        [
            "tests/test_export.py",
            "tests/test_formats_readback.py",
            "tests/test_planted_kills.py",
            "tests/test_mutation_kills_mesh.py",
        ],
    ),
    "measures": (
        ["dqcad/measures.py"],
        [
            "tests/cli/test_info.py",
            "tests/test_validity_failing.py",
            "tests/test_export.py",
            "tests/kernels/test_direct_mesh.py",
            "tests/test_mutation_kills_mesh.py",
        ],
    ),
    "meshfiles": (
        ["dqcad/cli/meshfiles.py"],
        [
            "tests/cli/test_info.py",
            "tests/cli/test_info_hostile.py",
            "tests/test_validity_failing.py",
            "tests/test_mutation_kills.py",
        ],
    ),
    "cli-args": (
        ["dqcad/cli/common.py", "dqcad/cli/build.py"],
        ["tests/cli/test_arguments.py"],
    ),
    "sections": (
        ["dqcad/bodies/sections.py"],
        [
            "tests/bodies/test_sweep.py",
            "tests/bodies/test_asymmetric.py",
            "tests/bodies/test_sweep_twist.py",
            "tests/test_mutation_kills.py",
        ],
    ),
    "sweep": (
        ["dqcad/bodies/sweep.py", "dqcad/bodies/swept.py", "dqcad/bodies/loft.py"],
        [
            "tests/bodies/test_sweep.py",
            "tests/bodies/test_sweep_curves.py",
            "tests/bodies/test_sweep_twist.py",
            "tests/bodies/test_asymmetric.py",
            "tests/bodies/test_loft.py",
            "tests/test_validity_failing.py",
            "tests/test_mutation_kills.py",
        ],
    ),
    "thicken": (
        ["dqcad/bodies/thicken.py"],
        ["tests/bodies/test_thicken.py"],
    ),
    "mesh-kernel": (
        [
            "dqcad/kernels/mesh.py",
            "dqcad/kernels/mesh_nodes.py",
            "dqcad/kernels/mesh_transforms.py",
        ],
        [
            "tests/kernels/test_mesh.py",
            "tests/kernels/test_direct_mesh.py",
            "tests/bodies/test_csg.py",
            "tests/test_planted_kills.py",
            "tests/test_mutation_kills_mesh.py",
        ],
    ),
}


def _expand(paths: list[str]) -> list[str]:
    """mutmut ``only_mutate`` patterns for ``paths`` (modules, folders or globs), checked."""
    patterns: list[str] = []
    for raw in paths:
        path = raw.rstrip("/")
        if (ROOT / path).is_dir():
            patterns.append(f"{path}/*")
        elif path.endswith(".py") and not (ROOT / path).exists() and (ROOT / path[:-3]).is_dir():
            patterns.append(f"{path[:-3]}/*")  # the module became a package of the same name
        elif glob.glob(str(ROOT / path)):
            patterns.append(path)
        else:
            raise SystemExit(f"{raw}: no such module, folder or glob under {ROOT}")
    return patterns


def _target(args: argparse.Namespace, target: str) -> tuple[str, list[str], list[str]]:
    """(name of the scratch copy, only_mutate patterns, test subset) for one target."""
    if target in MODULES:
        files, tests = MODULES[target]
        name = target
    else:
        files = [target]
        name = re.sub(r"[^\w.-]+", "_", target.strip("/").removesuffix(".py"))
        tests = next((t for f, t in MODULES.values() if f == files), [])
    if args.tests:
        tests = args.tests
    if not tests:
        raise SystemExit(f"{target}: say which tests judge it with --tests")
    return name, _expand(files), [t for t in tests if (ROOT / t).exists()]


def _section(files: list[str], tests: list[str], keyword: str = "") -> str:
    def quoted(items: list[str]) -> str:
        return "[" + ", ".join(json.dumps(i) for i in items) + "]"

    extra = ["-k", keyword] if keyword else []

    return (
        "[tool.mutmut]\n"
        'source_paths = ["dqcad/"]\n'
        f"only_mutate = {quoted(files)}\n"
        f"pytest_add_cli_args_test_selection = {quoted(tests)}\n"
        f"pytest_add_cli_args = {quoted(['-q', '-x', '-p', 'no:cacheprovider', *extra])}\n"
        "\n"
    )


def _with_section(pyproject: str, section: str) -> str:
    """``pyproject`` with its ``[tool.mutmut]`` table replaced by (or extended with) ``section``."""
    pattern = re.compile(r"^\[tool\.mutmut\]\n(?:(?!\[).*\n|\n)*", re.MULTILINE)
    if pattern.search(pyproject):
        return pattern.sub(section, pyproject, count=1)
    return pyproject.rstrip("\n") + "\n\n" + section


def _prepare(workdir: Path, files: list[str], tests: list[str], keyword: str) -> None:
    if workdir.exists():
        shutil.rmtree(workdir)
    workdir.mkdir(parents=True)
    shutil.copytree(ROOT / "dqcad", workdir / "dqcad", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "tests", workdir / "tests", ignore=shutil.ignore_patterns("__pycache__"))
    for extra in ("gallery", "README.md", "docs"):
        src = ROOT / extra
        if src.is_dir():
            shutil.copytree(src, workdir / extra, ignore=shutil.ignore_patterns("__pycache__"))
        elif src.exists():
            shutil.copy2(src, workdir / extra)
    text = (ROOT / "pyproject.toml").read_text()
    (workdir / "pyproject.toml").write_text(_with_section(text, _section(files, tests, keyword)))


def _sample(workdir: Path, mutmut: Path, env: dict[str, str], n: int, seed: int) -> list[str]:
    """Up to ``n`` mutant names drawn (by ``seed``) among all, minus those already checked."""
    if not _all_mutants(workdir):
        # Generate the mutants and the test-to-function map only: no name matches this filter,
        # so mutmut stops (with an assertion) before running any mutant.
        subprocess.run(
            [str(mutmut), "run", "--max-children", "1", "no-mutant-has-this-name"],
            cwd=workdir,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    names = sorted(_all_mutants(workdir))
    drawn = random.Random(seed).sample(names, min(n, len(names)))
    done = _results(workdir)
    return sorted(m for m in drawn if done.get(m, "not checked") == "not checked")


def run(args: argparse.Namespace) -> int:
    """Prepare a scratch copy per target and run mutmut in it."""
    mutmut = Path(sys.executable).parent / "mutmut"
    code = 0
    for target in args.targets:
        name, files, tests = _target(args, target)
        workdir = Path(args.workdir) / name
        if args.fresh or not (workdir / "mutants").is_dir():
            keyword = args.keyword
            if keyword is None:
                keyword = _CORE_SKIP if "tests/test_fastpath.py" in tests else ""
            _prepare(workdir, files, tests, keyword)
        # else: resume, mutmut checks only the mutants without a result yet
        env = dict(os.environ, DQCAD_ACCEL="numpy", PYTHONDONTWRITEBYTECODE="1")
        command = [str(mutmut), "run", "--max-children", str(args.max_children)]
        if args.recheck:
            # the tests grew since: copy them again. mutmut then forgets the result of every
            # mutant whose tests changed, and the run below checks those again.
            shutil.rmtree(workdir / "tests")
            shutil.copytree(
                ROOT / "tests", workdir / "tests", ignore=shutil.ignore_patterns("__pycache__")
            )
        if args.sample:
            chosen = _sample(workdir, mutmut, env, args.sample, args.seed)
            if not chosen:
                _report_one(args, name)
                continue
            command += chosen
        print(f"== {name}: mutmut run ({len(files)} patterns) in {workdir}", flush=True)
        with open(workdir / "mutmut.log", "w") as log:
            result = subprocess.run(command, cwd=workdir, env=env, stdout=log, stderr=log)
        if result.returncode:
            tail = (workdir / "mutmut.log").read_text(errors="replace").splitlines()[-15:]
            print(f"mutmut exited with {result.returncode}; its log ends:", *tail, sep="\n")
        code = code or result.returncode
        _report_one(args, name)
    return code


def _metas(workdir: Path) -> list[dict]:
    out = []
    for meta in (workdir / "mutants").rglob("*.meta"):
        try:
            out.append(json.loads(meta.read_text()))
        except json.JSONDecodeError:  # being written by a running mutmut
            continue
    return out


def _all_mutants(workdir: Path) -> list[str]:
    return [name for data in _metas(workdir) for name in data.get("exit_code_by_key", {})]


def _results(workdir: Path) -> dict[str, str]:
    from mutmut.stats import status_by_exit_code

    statuses: dict[str, str] = {}
    for data in _metas(workdir):
        for name, exit_code in data.get("exit_code_by_key", {}).items():
            statuses[name] = status_by_exit_code[exit_code]
    return statuses


def _report_one(args: argparse.Namespace, name: str) -> None:
    workdir = Path(args.workdir) / name
    statuses = _results(workdir)
    if not statuses:
        print(f"{name:14s} no results in {workdir}")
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
        f"{name:14s} score {100 * score:5.1f} %  ({killed}/{judged}); "
        f"without {len(marked)} judged equivalent {100 * adjusted:5.1f} %  [{detail}]"
    )
    if args.survivors:
        for mutant in survivors:
            print(f"    {'equivalent ' if mutant in equivalent else ''}{mutant}")


def report(args: argparse.Namespace) -> int:
    """Print the score of every target that has results (all of them when none is named)."""
    names = [_target(args, t)[0] for t in args.targets] if args.targets else None
    root = Path(args.workdir)
    found = (
        sorted(p.name for p in root.iterdir() if (p / "mutants").is_dir()) if root.is_dir() else []
    )
    for name in names or found:
        _report_one(args, name)
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workdir", default="/tmp/dqcad-mutation", help="scratch root")
    sub = parser.add_subparsers(dest="command", required=True)
    known = ", ".join(sorted(MODULES))
    p_run = sub.add_parser("run", help="mutate the named targets and run their tests")
    p_run.add_argument("targets", nargs="+", help=f"among {known}, or paths under dqcad/")
    p_run.add_argument("--max-children", type=int, default=1)
    p_run.add_argument(
        "--fresh", action="store_true", help="start over from a new copy (default: resume)"
    )
    p_run.add_argument("--sample", type=int, default=0, help="check only N mutants at random")
    p_run.add_argument("--seed", type=int, default=16, help="seed of --sample's draw")
    p_run.add_argument("-k", dest="keyword", help="pytest -k expression for the subset")
    p_run.add_argument(
        "--recheck",
        action="store_true",
        help="copy the tests again (after new tests); mutants whose tests changed are re-run",
    )
    p_run.set_defaults(func=run)
    p_report = sub.add_parser("report", help="print the score per target")
    p_report.add_argument("targets", nargs="*", help=f"among {known}, or paths")
    p_report.set_defaults(func=report)
    for p in (p_run, p_report):
        p.add_argument("--tests", nargs="+", help="the test subset for a path target")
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
    """Mutant names in the equivalent-survivor tables of docs/testing.md (first column)."""
    doc = ROOT / "docs" / "testing.md"
    if not doc.exists():
        return []
    return re.findall(r"^\| `(dqcad\.[\w.]+__mutmut_\d+)`", doc.read_text(), re.MULTILINE)


if __name__ == "__main__":
    sys.exit(main())
