"""`dqcad build` run as a real subprocess: outputs, parameters, sets, parts and every error path."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from .conftest import MODELS, run_cli, run_on_terminal

TUBE = MODELS / "tube.py"


def polygon_tube_volume(radius: float, length: float, sides: int) -> float:
    """Closed form: a regular n-gon of circumradius r has area (n/2) r^2 sin(2 pi / n)."""
    return sides / 2 * radius**2 * math.sin(2 * math.pi / sides) * length


def load_solid(path) -> trimesh.Trimesh:
    if str(path).endswith(".3mf"):
        mesh = load_3mf(path)
    else:
        mesh = trimesh.load(str(path), force="mesh")
    assert isinstance(mesh, trimesh.Trimesh) and len(mesh.faces) > 0
    return mesh


def load_3mf(path) -> trimesh.Trimesh:
    """A 3MF read with the standard library only (trimesh's 3MF reader needs networkx)."""
    import zipfile
    from xml.etree import ElementTree

    ns = "{http://schemas.microsoft.com/3dmanufacturing/core/2015/02}"
    with zipfile.ZipFile(path) as archive:
        root = ElementTree.fromstring(archive.read("3D/3dmodel.model"))
    assert root.get("unit") == "millimeter"
    vertices = [[float(v.get(k)) for k in "xyz"] for v in root.iter(f"{ns}vertex")]
    faces = [[int(t.get(k)) for k in ("v1", "v2", "v3")] for t in root.iter(f"{ns}triangle")]
    return trimesh.Trimesh(vertices, faces, process=False)


def test_build_stl_is_a_watertight_solid_of_the_closed_form_volume(tmp_path):
    out = tmp_path / "tube.stl"
    result = run_cli("build", TUBE, "-o", out, "-P", "radius=3", "-D", "length=12")
    assert result.returncode == 0, result.stderr
    assert result.stdout == "" and result.stderr == ""  # quiet when not on a terminal
    mesh = load_solid(out)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume
    assert mesh.volume == pytest.approx(polygon_tube_volume(3, 12, 64), rel=1e-5)
    assert np.allclose(mesh.bounds, [[-3, -3, 0], [3, 3, 12]], atol=1e-5)


def test_several_outputs_from_one_run_agree(tmp_path):
    names = ["t.stl", "t.3mf", "t.obj", "t.glb"]
    args = [a for n in names for a in ("-o", tmp_path / n)]
    result = run_cli("build", TUBE, *args, "-P", "segments=24")
    assert result.returncode == 0, result.stderr
    expected = polygon_tube_volume(2, 10, 24)
    for name in names[:3]:  # trimesh reads these in mm
        assert load_solid(tmp_path / name).volume == pytest.approx(expected, rel=1e-5), name
    glb = trimesh.load(str(tmp_path / "t.glb"), force="mesh")  # glTF: metres
    assert glb.volume * 1e9 == pytest.approx(expected, rel=1e-4)


def test_step_output_reimports_as_a_solid(tmp_path):
    build123d = pytest.importorskip("build123d")
    out = tmp_path / "bar.step"
    result = run_cli("build", MODELS / "bar.py", "-o", out, "-P", "length=7")
    assert result.returncode == 0, result.stderr
    shape = build123d.import_step(str(out))
    assert len(shape.solids()) == 1 and shape.is_valid
    assert shape.volume == pytest.approx(3 * 2 * 7, rel=1e-9)
    box = shape.bounding_box()
    assert box.size.X == pytest.approx(3) and box.size.Z == pytest.approx(7)


def test_summary_json_reports_parameters_and_measures(tmp_path):
    summary = tmp_path / "summary.json"
    out = tmp_path / "tube.stl"
    result = run_cli("build", TUBE, "-o", out, "-P", "segments=16", "--summary", summary)
    assert result.returncode == 0, result.stderr
    data = json.loads(summary.read_text())
    assert data["ok"] is True and data["model"] == str(TUBE)
    (build,) = data["builds"]
    assert build["set"] is None
    assert build["parameters"] == {"radius": 2.0, "length": 10.0, "segments": 16, "label": "tube"}
    (record,) = build["outputs"]
    mesh = load_solid(out)
    assert record["path"] == str(out) and record["part"] == "tube" and record["format"] == "stl"
    assert record["volume"] == pytest.approx(polygon_tube_volume(2, 10, 16), rel=1e-9)
    assert record["area"] == pytest.approx(mesh.area, rel=1e-5)
    assert record["triangles"] == len(mesh.faces)
    assert record["valid"] is True and record["watertight"] is True
    assert np.allclose([record["bounding_box"]["min"], record["bounding_box"]["max"]], mesh.bounds)
    assert record["time"] >= 0 and build["build_time"] >= 0


def test_summary_to_stdout(tmp_path):
    result = run_cli("build", TUBE, "-o", tmp_path / "t.stl", "--summary", "-")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["builds"][0]["outputs"][0]["valid"] is True


def test_tolerance_option_changes_the_sampling(tmp_path):
    coarse, fine = tmp_path / "coarse.stl", tmp_path / "fine.stl"
    model = MODELS / "bent.py"
    assert run_cli("build", model, "-o", coarse, "--tolerance", "0.5").returncode == 0
    assert run_cli("build", model, "-o", fine, "--tolerance", "0.005").returncode == 0
    assert len(load_solid(fine).faces) > len(load_solid(coarse).faces)


@pytest.mark.parametrize(
    ("assignment", "expected"),
    [
        ("radius=80", "parameter 'radius': expected a float in (0, 50], got 80.0"),
        ("radius=wide", "parameter 'radius': expected a float, got 'wide'"),
        ("segments=2.5", "parameter 'segments': expected an int"),
        ("colour=red", "tube.py has no parameter 'colour'"),
        ("radius", "expected -P name=value"),
    ],
)
def test_bad_parameter_is_a_usage_error_listing_the_parameters(tmp_path, assignment, expected):
    out = tmp_path / "t.stl"
    result = run_cli("build", TUBE, "-o", out, "-P", assignment)
    assert result.returncode == 2
    assert expected in result.stderr
    assert "parameters of tube.py:" in result.stderr
    for line in ("radius: float = 2.0 in (0, 50] mm  -- tube radius", "segments: int = 64"):
        assert line in result.stderr
    assert not out.exists()


def test_missing_model_file(tmp_path):
    result = run_cli("build", tmp_path / "absent.py", "-o", tmp_path / "t.stl")
    assert result.returncode == 2
    assert "model file not found" in result.stderr


def test_model_that_raises_reports_its_own_file_and_line(tmp_path):
    result = run_cli("build", "models/raises.py", "-o", tmp_path / "t.stl", cwd=MODELS.parent)
    assert result.returncode == 1
    lines = result.stderr.splitlines()
    assert lines[0] == "dqcad build: error: models/raises.py:7 in helper()"
    assert lines[1].strip() == "return dqcad.circle(r)"
    assert "called from line 11 in build()" in result.stderr
    assert lines[-1].startswith("InputError: expected a positive")
    assert "Traceback" not in result.stderr and len(lines) <= 5


def test_summary_records_a_failed_build(tmp_path):
    summary = tmp_path / "summary.json"
    result = run_cli("build", MODELS / "raises.py", "-o", tmp_path / "t.stl", "--summary", summary)
    assert result.returncode == 1
    data = json.loads(summary.read_text())
    assert data["ok"] is False
    assert "raises.py:7 in helper()" in data["builds"][0]["error"]


def test_debug_shows_the_full_traceback(tmp_path):
    result = run_cli("build", MODELS / "raises.py", "-o", tmp_path / "t.stl", "--debug")
    assert result.returncode == 1
    assert "Traceback (most recent call last)" in result.stderr
    assert "dqcad/dsl/profiles.py" in result.stderr  # the frames inside dqcad are shown too


def test_python_bug_in_a_model(tmp_path):
    result = run_cli("build", MODELS / "zerodiv.py", "-o", tmp_path / "t.stl")
    assert result.returncode == 1
    assert "zerodiv.py:5 in build()" in result.stderr
    assert "ZeroDivisionError: division by zero" in result.stderr


@pytest.mark.parametrize(
    ("model", "expected"),
    [
        ("notbody.py", "build() returned list; expected a dqcad Body"),
        ("nobuild.py", "defines no build() function"),
    ],
)
def test_broken_models_exit_1(tmp_path, model, expected):
    result = run_cli("build", MODELS / model, "-o", tmp_path / "t.stl")
    assert result.returncode == 1
    assert expected in result.stderr


def test_model_with_a_syntax_error(tmp_path, syntax_error_model):
    result = run_cli("build", syntax_error_model, "-o", tmp_path / "t.stl")
    assert result.returncode == 1
    assert "syntax_error.py:4" in result.stderr and "SyntaxError: expected ':'" in result.stderr


def test_empty_csg_result_fails_when_meshed(tmp_path):
    out = tmp_path / "empty.stl"
    result = run_cli("build", MODELS / "empty.py", "-o", out)
    assert result.returncode == 1
    assert "empty.py: part 'empty' could not be meshed" in result.stderr
    assert "GeometryError: " in result.stderr
    assert not out.exists()


def test_mesh_only_part_builds_to_stl_but_not_to_step(tmp_path):
    model = MODELS / "meshonly.py"
    result = run_cli("build", model, "-o", tmp_path / "m.stl", "-o", tmp_path / "m.step")
    assert result.returncode == 1
    assert "meshonly.py: part 'meshonly' could not be written as .step" in result.stderr
    assert list(tmp_path.iterdir()) == []  # the STL of the same run is not kept either
    result = run_cli("build", model, "-o", tmp_path / "m.stl")
    assert result.returncode == 0, result.stderr
    assert load_solid(tmp_path / "m.stl").volume == pytest.approx(6.0)


def test_output_directory_missing(tmp_path):
    result = run_cli("build", TUBE, "-o", tmp_path / "nowhere" / "t.stl")
    assert result.returncode == 2
    assert "output directory does not exist" in result.stderr


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc")
def test_unwritable_output_exits_1_and_writes_nothing(tmp_path):
    # /proc refuses new files even for root, unlike a chmod-ed directory
    good = tmp_path / "good.stl"
    result = run_cli("build", TUBE, "-o", good, "-o", "/proc/dqcad-test.stl")
    assert result.returncode == 1
    assert "cannot write /proc/dqcad-test.stl" in result.stderr
    assert not good.exists()  # all outputs or none
    assert list(tmp_path.iterdir()) == []  # and no temporary files left


def test_failing_build_leaves_an_existing_file_untouched(tmp_path):
    out = tmp_path / "part.stl"
    out.write_bytes(b"previous contents")
    result = run_cli("build", MODELS / "raises.py", "-o", out)
    assert result.returncode == 1
    assert out.read_bytes() == b"previous contents"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["part.stl"]


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["-o", "t.xyz"], "expected an output suffix among"),
        (["-o", "t.stl", "--tolerance", "-1"], "expected a positive finite number"),
        (["-o", "t.stl", "--set", "a"], "--set needs a parameter-set file"),
        (["-o", "t.stl", "-j", "0"], "expected a whole number >= 1"),
        ([], "the following arguments are required: -o/--output"),
    ],
)
def test_usage_errors_exit_2(tmp_path, args, expected):
    result = run_cli("build", TUBE, *args, cwd=tmp_path)
    assert result.returncode == 2
    assert expected in result.stderr


def test_parts_need_a_placeholder_or_a_choice(tmp_path):
    model = MODELS / "parts.py"
    result = run_cli("build", model, "-o", tmp_path / "x.stl")
    assert result.returncode == 2
    assert "build() returned 2 parts (block, peg); put {part} in the output name" in result.stderr
    assert not (tmp_path / "x.stl").exists()

    result = run_cli("build", model, "-o", tmp_path / "{part}.stl", "-P", "size=8")
    assert result.returncode == 0, result.stderr
    assert load_solid(tmp_path / "block.stl").volume == pytest.approx(512.0)
    peg = load_solid(tmp_path / "peg.stl")
    assert peg.volume == pytest.approx(24 * 2**2 * math.sin(2 * math.pi / 48) * 8, rel=1e-6)

    result = run_cli("build", model, "--part", "peg", "-o", tmp_path / "only.stl")
    assert result.returncode == 0, result.stderr
    assert load_solid(tmp_path / "only.stl").volume == pytest.approx(
        24 * 1**2 * math.sin(2 * math.pi / 48) * 4, rel=1e-6
    )

    result = run_cli("build", model, "--part", "lid", "-o", tmp_path / "lid.stl")
    assert result.returncode == 2
    assert "build() returned no part 'lid'; parts: block, peg" in result.stderr

    result = run_cli("build", TUBE, "--part", "x", "-o", tmp_path / "x.stl")
    assert result.returncode == 2
    assert "returned a single body" in result.stderr


def test_placeholders_without_sets_or_parts(tmp_path):
    result = run_cli("build", TUBE, "-o", tmp_path / "{set}-{part}.stl")
    assert result.returncode == 0, result.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["default-tube.stl"]
    result = run_cli("build", TUBE, "-o", tmp_path / "a.stl", "-o", tmp_path / "a.stl")
    assert result.returncode == 2
    assert "two outputs would both be written to" in result.stderr


def write_sets(path, sets) -> None:
    path.write_text(json.dumps({"parameterSets": sets, "fileFormatVersion": "1"}))


def test_parameter_sets_build_in_parallel_workers(tmp_path):
    sets = tmp_path / "sets.json"
    write_sets(
        sets,
        {
            "thin": {"radius": "1", "length": "5"},  # strings, as OpenSCAD writes them
            "fat": {"radius": 3, "segments": 32},
            "long": {"length": 40.0},
        },
    )
    (tmp_path / "out").mkdir()
    summary = tmp_path / "summary.json"
    result = run_cli(
        "build", TUBE, "--params", sets, "-o", tmp_path / "out" / "{set}.stl", "-j", "2",
        "-P", "segments=20", "--summary", summary,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    expected = {"thin": (1, 5), "fat": (3, 10), "long": (2, 40)}
    for name, (radius, length) in expected.items():
        mesh = load_solid(tmp_path / "out" / f"{name}.stl")
        # -P overrides the sets: every set has 20 sides
        assert mesh.volume == pytest.approx(polygon_tube_volume(radius, length, 20), rel=1e-5)
    data = json.loads(summary.read_text())
    assert [b["set"] for b in data["builds"]] == ["thin", "fat", "long"]
    assert data["builds"][0]["parameters"]["radius"] == 1.0
    assert all(b["outputs"][0]["valid"] for b in data["builds"])


def test_one_set_of_a_file(tmp_path):
    sets = tmp_path / "sets.json"
    write_sets(sets, {"a": {"radius": 1}, "b": {"radius": 2}})
    result = run_cli("build", TUBE, "--params", sets, "--set", "b", "-o", tmp_path / "b.stl")
    assert result.returncode == 0, result.stderr
    assert load_solid(tmp_path / "b.stl").volume == pytest.approx(
        polygon_tube_volume(2, 10, 64), rel=1e-5
    )


def test_parameter_set_errors(tmp_path):
    sets = tmp_path / "sets.json"
    write_sets(sets, {"a": {"radius": 1}, "b": {"radius": 2}})
    result = run_cli("build", TUBE, "--params", sets, "-o", tmp_path / "x.stl")
    assert result.returncode == 2
    assert "2 parameter sets would all write" in result.stderr and "{set}" in result.stderr

    result = run_cli("build", TUBE, "--params", sets, "--set", "c", "-o", tmp_path / "x.stl")
    assert result.returncode == 2
    assert "no parameter set 'c'" in result.stderr and "it has: a, b" in result.stderr

    write_sets(sets, {"ok": {}, "bad": {"radius": "-4"}})
    result = run_cli("build", TUBE, "--params", sets, "-o", tmp_path / "{set}.stl")
    assert result.returncode == 2
    assert "parameter set 'bad': parameter 'radius'" in result.stderr
    assert not (tmp_path / "ok.stl").exists()  # checked before anything is built

    sets.write_text("{broken")
    result = run_cli("build", TUBE, "--params", sets, "-o", tmp_path / "x.stl")
    assert result.returncode == 2 and "not valid JSON" in result.stderr

    result = run_cli("build", TUBE, "--params", tmp_path / "none.json", "-o", tmp_path / "x.stl")
    assert result.returncode == 2 and "parameter file not found" in result.stderr


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_failing_set_fails_the_run_but_not_the_others(tmp_path, jobs):
    sets = tmp_path / "sets.json"
    write_sets(sets, {"good": {"radius": 1}, "broken": {}})  # raises.py's default radius is -1
    summary = tmp_path / "summary.json"
    result = run_cli(
        "build", MODELS / "raises.py", "--params", sets, "-o", tmp_path / "{set}.stl",
        "-j", jobs, "--summary", summary,
    )  # fmt: skip
    assert result.returncode == 1
    assert "raises.py:7 in helper()" in result.stderr
    assert "1 of 2 parameter sets failed: broken" in result.stderr
    assert load_solid(tmp_path / "good.stl").is_watertight
    assert not (tmp_path / "broken.stl").exists()
    data = json.loads(summary.read_text())
    assert data["ok"] is False
    assert [b["ok"] for b in data["builds"]] == [True, False]


def test_progress_on_a_terminal_and_quiet_option(tmp_path):
    status, text = run_on_terminal("build", TUBE, "-o", tmp_path / "t.stl")
    assert status == 0
    assert f"wrote {tmp_path / 't.stl'}: 252 triangles" in text
    assert "building tube.py" in text  # the live stage line
    status, text = run_on_terminal("build", TUBE, "-o", tmp_path / "t.stl", "-q")
    assert status == 0 and text == ""


def test_stl_path_imports_no_heavy_libraries(tmp_path):
    code = (
        "import sys\n"
        "from dqcad.cli import main\n"
        f"status = main(['build', {str(TUBE)!r}, '-o', {str(tmp_path / 't.stl')!r}])\n"
        "heavy = {'build123d', 'OCP', 'matplotlib', 'trimesh', 'scipy', 'PIL', 'cadquery'}\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & heavy), status)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[] 0"
    assert (tmp_path / "t.stl").stat().st_size == 84 + 50 * 252


def test_installed_console_script(tmp_path):
    script = shutil.which("dqcad") or str(Path(sys.executable).with_name("dqcad"))
    result = subprocess.run(
        [script, "build", TUBE, "-o", tmp_path / "t.stl"], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    assert load_solid(tmp_path / "t.stl").is_watertight
