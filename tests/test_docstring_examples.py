"""The Examples sections of dqcad's docstrings run and print what they show.

The API reference's doctest build (``sphinx-build -b doctest``) runs the same examples for the
names it documents; this test runs them for every module, as part of the test suite.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import dqcad

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def modules_with_examples() -> list[str]:
    names = []
    for info in pkgutil.walk_packages(dqcad.__path__, "dqcad."):
        if info.name.startswith("dqcad._compiled._numba") or info.name.endswith("__main__"):
            continue  # needs the optional numba; the entry point runs the CLI on import
        spec = importlib.util.find_spec(info.name)
        source = spec.loader.get_source(info.name) if spec and spec.loader else None
        if source and ">>> " in source:
            names.append(info.name)
    return names


MODULES = modules_with_examples()


def test_there_are_examples_to_run():
    assert len(MODULES) >= 5


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples that write files write them here
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    # The names the docs' doctest builder binds, and nothing of the module's own: an example
    # imports what it uses, as a reader copying it would.
    globs = {"np": importlib.import_module("numpy"), "dqcad": dqcad}
    tests = [t for t in finder.find(module, name, globs=globs) if t.examples]
    assert tests, f"{name} mentions '>>> ' but has no runnable examples"
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"
