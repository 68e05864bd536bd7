"""Sizes and coordinates outside what the kernels and the mesh formats represent are refused."""

import subprocess
import sys

import numpy as np
import pytest

import dqcad
from dqcad.errors import InputError
from dqcad.tolerances import LARGEST_LENGTH, SMALLEST_LENGTH


@pytest.mark.parametrize(
    "make",
    [
        lambda s: dqcad.box(s),
        lambda s: dqcad.box((10, s, 10)),
        lambda s: dqcad.cylinder(s, 10),
        lambda s: dqcad.cylinder(5, s),
        lambda s: dqcad.sphere(s),
    ],
)
@pytest.mark.parametrize("size", [5e-324, 1e-40, 0.9e-6, 1.1e9, 1e308])
def test_a_size_outside_the_range_is_refused_at_construction(make, size):
    with pytest.raises(InputError, match=r"between 1e-06 mm and 1e\+09 mm"):
        make(size)


@pytest.mark.parametrize("offset", [1.1e9, 1e308, -1e200])
def test_a_coordinate_beyond_the_range_is_refused_at_construction(offset):
    with pytest.raises(InputError, match=r"within \+-1e\+09 mm"):
        dqcad.translate(offset, 0, 0)
    with pytest.raises(InputError, match=r"within \+-1e\+09 mm"):
        dqcad.frame((0, offset, 0))
    with pytest.raises(InputError, match=r"within \+-1e\+09 mm"):
        dqcad.box(1).translated((0, 0, offset))


def test_the_ends_of_the_range_build_with_their_closed_forms():
    assert dqcad.box(SMALLEST_LENGTH).volume == pytest.approx(SMALLEST_LENGTH**3, rel=1e-12)
    assert dqcad.box(LARGEST_LENGTH).volume == pytest.approx(LARGEST_LENGTH**3, rel=1e-12)
    # the smallest box survives a Boolean with a part of ordinary size: two shells
    both = dqcad.box(SMALLEST_LENGTH).translated(20, 0, 0) + dqcad.cylinder(5, 10)
    _, faces = both.triangles()
    assert len(faces) > 12 and both.volume == pytest.approx(np.pi * 25 * 10, rel=1e-2)
    mins, maxs = both.bounding_box
    assert maxs[0] == pytest.approx(20 + SMALLEST_LENGTH, abs=1e-12)


def test_a_huge_parameter_on_the_command_line_is_refused_before_writing(tmp_path):
    script = tmp_path / "cube.py"
    script.write_text(
        "import dqcad\n\n\ndef build(size: float = 10):\n    return dqcad.box(size)\n"
    )
    run = subprocess.run(
        [sys.executable, "-m", "dqcad", "build", str(script), "-P", "size=1e308",
         "-o", str(tmp_path / "cube.stl")],
        capture_output=True, text=True, cwd=tmp_path,
    )  # fmt: skip
    assert run.returncode == 1, run.stderr
    assert "between 1e-06 mm and 1e+09 mm" in run.stderr and "RuntimeWarning" not in run.stderr
    assert not (tmp_path / "cube.stl").exists()
