"""Tolerances coarser than LARGEST_TOLERANCE are refused in the library and on the command line."""

import subprocess
import sys

import pytest

import dqcad
from dqcad.errors import InputError
from dqcad.tolerances import LARGEST_TOLERANCE


@pytest.mark.parametrize("value", [5.000001, 50, 1000, 1e300])
def test_a_coarser_tolerance_is_refused_everywhere_it_is_given(value, tmp_path):
    with pytest.raises(InputError, match="at most 5 mm"):
        dqcad.Tolerance(chordal=value)
    with pytest.raises(InputError, match="at most 5 mm"):
        with dqcad.tolerance(brep=value):
            pass
    with pytest.raises(InputError, match="at most 5 mm"):
        dqcad.sweep(dqcad.circle(1), dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 5))]),
                    tolerance=value)  # fmt: skip
    with pytest.raises(InputError, match="at most 5 mm"):
        dqcad.box(1).export(tmp_path / "a.step", tolerance=value)
    assert list(tmp_path.iterdir()) == []


def test_the_largest_tolerance_itself_is_accepted():
    assert dqcad.Tolerance(chordal=LARGEST_TOLERANCE).chordal == 5.0
    with dqcad.tolerance(chordal=5, brep=5):
        assert dqcad.get_tolerance().chordal == 5.0


@pytest.mark.parametrize("option", ["--tolerance", "--brep-tolerance"])
def test_the_command_line_refuses_a_coarser_tolerance_as_a_usage_error(option, tmp_path):
    model = tmp_path / "m.py"
    model.write_text("import dqcad\n\n\ndef build():\n    return dqcad.box(1)\n")
    run = subprocess.run(
        [sys.executable, "-m", "dqcad", "build", str(model), "-o", str(tmp_path / "a.stl"),
         option, "50"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert run.returncode == 2
    assert f"argument {option}: expected a tolerance at most 5 mm" in run.stderr
    assert not (tmp_path / "a.stl").exists()
