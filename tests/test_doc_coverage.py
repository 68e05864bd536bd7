"""Every public name of dqcad has a docstring, with numpydoc sections when it takes arguments.

The rule is counted by ``scripts/doc_coverage.py``; these tests hold the package to it (the API
reference names and all the others) and check that the counter itself sees what it should.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "doc_coverage.py"

#: The B-rep kernel modules, held to the rule like the rest and also counted on their own.
BREP = "dqcad/kernels/brep*.py"


@pytest.fixture(scope="module")
def coverage():
    spec = importlib.util.spec_from_file_location("doc_coverage", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while building
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]


def test_every_public_name_has_numpydoc_sections(coverage):
    found = coverage.all_definitions()
    assert len(found) > 400  # the walk reached the package
    missing = [f"{d.path}: {d.qualname} ({d.kind})" for d in coverage.lacking_sections(found)]
    assert not missing, "public names without numpydoc sections:\n" + "\n".join(missing)


def test_the_counter_sees_a_missing_section_and_a_missing_docstring(coverage):
    source = '''
def documented(x):
    """Twice ``x``.

    Parameters
    ----------
    x : float

    Returns
    -------
    float
    """
    return 2 * x


def summary_only(x):
    """Twice ``x``."""
    return 2 * x


def bare():
    return 1


def no_arguments_no_value():
    """Nothing to document beyond this line."""


class Thing:
    """A thing."""

    def __init__(self, size):
        self.size = size

    @property
    def area(self):
        """A property needs a docstring, not sections."""
        return self.size**2

    def _private(self, y):
        return y
'''
    found = coverage.definitions_in(source, "probe", "dqcad/probe.py")
    lacking = {d.qualname for d in coverage.lacking_sections(found)}
    assert lacking == {"summary_only", "bare", "Thing"}
    assert {d.qualname for d in found} == {
        "documented",
        "summary_only",
        "bare",
        "no_arguments_no_value",
        "Thing",
        "Thing.area",
    }


def test_the_script_reports_the_brep_kernels_on_their_own(coverage):
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--only", BREP, "--list"],
        capture_output=True,
        text=True,
        check=True,
    )
    lines = done.stdout.splitlines()
    total = int(next(ln for ln in lines if "definitions:" in ln).rsplit(":", 1)[1])
    count = int(next(ln for ln in lines if "but without any" in ln).rsplit(":", 1)[1])
    brep = coverage.all_definitions(only=[BREP])
    assert total == len(brep) > 100  # only the B-rep kernels, all of them
    files = {p.relative_to(ROOT).as_posix() for p in ROOT.glob(BREP)}
    assert {d.path for d in brep} <= files and len({d.path for d in brep}) >= 10
    assert count == 0 and not [ln for ln in lines if ln.startswith("dqcad.")]
