"""`import dqcad` is lazy: its public names load on first use, from the modules that own them."""

from __future__ import annotations

import subprocess
import sys

import dqcad


def test_the_lazy_map_covers_the_submodules_public_names():
    import dqcad.bodies
    import dqcad.dsl

    for package in (dqcad.dsl, dqcad.bodies):
        lazy = {n for n, m in dqcad._LAZY.items() if m == package.__name__}
        assert lazy == set(package.__all__)


def test_every_public_name_resolves_to_its_modules_object():
    import importlib

    for name in dqcad.__all__:
        value = getattr(dqcad, name)
        if name in dqcad._LAZY:
            module = importlib.import_module(dqcad._LAZY[name])
            # A lazily loaded submodule (dqcad.parts) is the module itself.
            want = module if module.__name__ == f"dqcad.{name}" else getattr(module, name)
            assert value is want
    assert callable(dqcad.export) and dqcad.export.__module__ == "dqcad.export"
    assert set(dqcad.__all__) <= set(dir(dqcad))


def test_import_dqcad_loads_only_errors_the_exporter_and_the_limits():
    script = "import sys, dqcad; print(sorted(m for m in sys.modules if m.startswith('dqcad')))"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert eval(done.stdout) == [
        "dqcad",
        "dqcad.errors",
        "dqcad.export",
        "dqcad.files",
        "dqcad.limits",
    ]


def test_an_unknown_name_is_an_attribute_error():
    import pytest

    with pytest.raises(AttributeError, match="no_such_name"):
        dqcad.no_such_name  # noqa: B018


def test_a_submodule_is_an_attribute_once_asked_for():
    script = "import dqcad; print(dqcad.tolerances.get_tolerance().chordal > 0)"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == "True", done.stderr
