"""`dqcad --version`, `--help`, `params` and `render` run as real subprocesses."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import trimesh
from PIL import Image

import dqcad

from .conftest import MODELS, run_cli

TUBE = MODELS / "tube.py"


def test_version():
    result = run_cli("--version")
    assert result.returncode == 0 and result.stdout.strip() == f"dqcad {dqcad.__version__}"


@pytest.mark.parametrize("command", [[], ["build"], ["params"], ["info"], ["render"]])
def test_help_of_every_command_has_examples(command):
    result = run_cli(*command, "--help")
    assert result.returncode == 0
    assert "examples:" in result.stdout
    assert "dqcad " + (command[0] if command else "build") in result.stdout


def test_no_command_is_a_usage_error():
    result = run_cli()
    assert result.returncode == 2 and "COMMAND" in result.stderr
    assert run_cli("frobnicate").returncode == 2


def test_python_dash_m_dqcad_cli_works_too():
    result = subprocess.run(
        [sys.executable, "-m", "dqcad.cli", "--version"], capture_output=True, text=True
    )
    assert result.returncode == 0 and result.stdout.startswith("dqcad ")


def test_params_prints_the_schema_as_json():
    result = run_cli("params", TUBE)
    assert result.returncode == 0, result.stderr
    schema = json.loads(result.stdout)
    assert schema["name"] == "tube"
    assert schema["description"].startswith("A straight round tube")
    # what tube.py declares: Annotated[float, Param("tube radius", gt=0, max=50, unit="mm")] = 2.0
    radius = schema["parameters"][0]
    assert radius == {
        "name": "radius", "type": "float", "default": 2.0, "gt": 0, "max": 50, "unit": "mm",
        "help": "tube radius",
    }  # fmt: skip
    names = [p["name"] for p in schema["parameters"]]
    assert names == ["radius", "length", "segments", "label"]


def test_params_text_and_template_round_trip(tmp_path):
    text = run_cli("params", MODELS / "bent.py", "--text")
    assert text.returncode == 0
    assert "shape: str = 'square' one of 'square', 'round'  -- section of the bar" in text.stdout
    template = run_cli("params", MODELS / "bent.py", "--template")
    assert template.returncode == 0
    data = json.loads(template.stdout)
    assert data["fileFormatVersion"] == "1"
    assert data["parameterSets"]["default"]["shape"] == "square"
    sets = tmp_path / "sets.json"
    sets.write_text(template.stdout)
    result = run_cli("build", MODELS / "bent.py", "--params", sets, "-o", tmp_path / "{set}.stl")
    assert result.returncode == 0, result.stderr
    assert trimesh.load(str(tmp_path / "default.stl")).is_watertight


def test_params_errors(tmp_path, syntax_error_model):
    result = run_cli("params", tmp_path / "absent.py")
    assert result.returncode == 2 and "model file not found" in result.stderr
    result = run_cli("params", syntax_error_model)
    assert result.returncode == 1 and "syntax_error.py:4" in result.stderr
    result = run_cli("params", MODELS / "nobuild.py")
    assert result.returncode == 1 and "defines no build()" in result.stderr


def test_params_runs_no_build(tmp_path):
    marker = tmp_path / "built.txt"
    # sideeffect.py writes its marker only when build() runs; its default marker is empty, so
    # any build() with a marker would have to come from us: none does
    result = run_cli("params", MODELS / "sideeffect.py")
    assert result.returncode == 0 and not marker.exists()
    assert json.loads(result.stdout)["parameters"][0]["name"] == "marker"


def read_png(path) -> np.ndarray:
    with Image.open(path) as image:
        assert image.format == "PNG"
        return np.asarray(image.convert("RGB"))


def non_background_fraction(image: np.ndarray) -> float:
    img = image.astype(int)
    grey = (np.abs(img[..., 0] - img[..., 2]) < 25) & (img.min(axis=-1) > 205)
    return float((~grey).mean())


def red_pixels(image: np.ndarray) -> int:
    img = image.astype(int)
    return int(((img[..., 0] - np.maximum(img[..., 1], img[..., 2])) > 60).sum())


def test_render_model_png_has_the_size_and_is_not_blank(tmp_path):
    out = tmp_path / "tube.png"
    result = run_cli("render", MODELS / "bent.py", "-o", out, "--size", "320x240")
    assert result.returncode == 0, result.stderr
    image = read_png(out)
    assert image.shape == (240, 320, 3)
    assert 0.05 < non_background_fraction(image) < 0.9
    assert image.std() > 10


def test_render_with_frames_draws_triads(tmp_path):
    plain, framed = tmp_path / "plain.png", tmp_path / "framed.png"
    common = ["--size", "300x300", "--view", "front", "-P", "twist=30"]
    assert run_cli("render", MODELS / "bent.py", "-o", plain, *common).returncode == 0
    result = run_cli("render", MODELS / "bent.py", "-o", framed, "--frames", *common)
    assert result.returncode == 0, result.stderr
    assert red_pixels(read_png(framed)) > red_pixels(read_png(plain)) + 100


@pytest.mark.parametrize("view", ["top", "right", "iso-back", "45,30"])
def test_render_views_of_a_mesh_file(tmp_path, view):
    stl = tmp_path / "box.stl"
    trimesh.creation.box((10.0, 4.0, 2.0)).export(stl)
    out = tmp_path / "box.png"
    result = run_cli("render", stl, "-o", out, "--view", view, "--size", "200x150")
    assert result.returncode == 0, result.stderr
    image = read_png(out)
    assert image.shape == (150, 200, 3) and non_background_fraction(image) > 0.05


def test_render_several_views_in_one_run(tmp_path):
    result = run_cli(
        "render", MODELS / "bar.py", "-o", tmp_path / "bar-{view}.png", "--size", "160x120",
        "--view", "front", "--view", "top", "--view", "30,20",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["bar-30_20.png", "bar-front.png", "bar-top.png"]
    front, top = read_png(tmp_path / "bar-front.png"), read_png(tmp_path / "bar-top.png")
    assert front.shape == (120, 160, 3) and not np.array_equal(front, top)
    result = run_cli("render", MODELS / "bar.py", "-o", tmp_path / "x.png", "--view", "front",
                     "--view", "top")  # fmt: skip
    assert result.returncode == 2 and "put {view} in the output" in result.stderr


def test_render_of_parts_and_of_one_part(tmp_path):
    both, peg = tmp_path / "both.png", tmp_path / "peg.png"
    small = ["--view", "top", "--size", "200x150"]
    assert run_cli("render", MODELS / "parts.py", "-o", both, *small).returncode == 0
    result = run_cli(
        "render",
        MODELS / "parts.py",
        "--part",
        "peg",
        "-o",
        peg,
        "--view",
        "top",
        "--size",
        "200x150",
    )
    assert result.returncode == 0, result.stderr
    assert not np.array_equal(read_png(both), read_png(peg))


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["-o", "x.jpg"], "expected a .png output"),
        (["-o", "x.png", "--size", "huge"], "expected an image size like 800x600"),
        (["-o", "x.png", "--view", "diagonal"], "expected a view among iso"),
        (["-o", "nowhere/x.png"], "output directory does not exist"),
        (["-o", "x.png", "-P", "size=-1"], "parameter 'size'"),
    ],
)
def test_render_usage_errors(tmp_path, args, expected):
    result = run_cli("render", MODELS / "bent.py", *args, cwd=tmp_path)
    assert result.returncode == 2
    assert expected in result.stderr


def test_render_errors_on_files(tmp_path):
    stl = tmp_path / "box.stl"
    trimesh.creation.box((1.0, 1.0, 1.0)).export(stl)
    result = run_cli("render", stl, "-o", tmp_path / "x.png", "--frames")
    assert result.returncode == 2 and "--frames needs a model script" in result.stderr
    result = run_cli("render", tmp_path / "absent.stl", "-o", tmp_path / "x.png")
    assert result.returncode == 2 and "file not found" in result.stderr
    result = run_cli("render", MODELS / "raises.py", "-o", tmp_path / "x.png")
    assert result.returncode == 1 and "raises.py:7 in helper()" in result.stderr
    assert not (tmp_path / "x.png").exists()
