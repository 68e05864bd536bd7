"""`dqcad info` of a file that is not what its suffix says: our error, named, nothing else."""

import pytest

import dqcad

from .conftest import run_cli


def test_a_binary_stl_named_obj_is_said_to_be_no_obj(tmp_path):
    dqcad.box(10).export(tmp_path / "cube.stl")
    (tmp_path / "cube.stl").rename(tmp_path / "cube.obj")
    done = run_cli("info", tmp_path / "cube.obj")
    assert done.returncode == 1
    assert "cube.obj is not an OBJ file: it is a binary STL" in done.stderr
    assert "name it .stl" in done.stderr and "0 triangles" not in done.stdout + done.stderr


@pytest.mark.parametrize(
    "content, why",
    [(b"", "the file is empty"), (b"solid x\nendsolid x\n", "ASCII STL"),
     (b"# only a comment\n", "no 'v' (vertex) or 'f' (face) lines")],
)  # fmt: skip
def test_other_files_without_vertices_are_no_obj_either(tmp_path, content, why):
    (tmp_path / "x.obj").write_bytes(content)
    done = run_cli("info", tmp_path / "x.obj")
    assert done.returncode == 1 and "is not an OBJ file" in done.stderr and why in done.stderr


@pytest.mark.parametrize("text", ["ISO-10303-21;\nHEADER;\ngarbage\n", "\x00\x01 not a step"])
def test_a_garbage_step_file_gives_our_error_and_no_occt_console_line(tmp_path, text):
    (tmp_path / "bad.step").write_text(text)
    done = run_cli("info", tmp_path / "bad.step")
    assert done.returncode == 1
    assert "expected a readable STEP file, could not parse" in done.stderr
    assert (
        "\x1b[" not in done.stderr and "****" not in done.stderr and "StepFile" not in done.stderr
    )
    assert done.stderr.count("\n") == 1, done.stderr


def test_a_bound_on_an_int_parameter_reads_an_int(tmp_path):
    model = tmp_path / "m.py"
    model.write_text(
        "from typing import Annotated\nimport dqcad\n\n\n"
        "def build(n: Annotated[int, dqcad.Param('count', min=1)] = 2):\n    return dqcad.box(n)\n"
    )
    done = run_cli("build", model, "-P", "n=0", "-o", tmp_path / "a.stl")
    assert done.returncode == 2 and "expected an int" in done.stderr, done.stderr
    assert "a int" not in done.stderr
