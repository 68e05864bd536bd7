"""The README's code runs as written: its model script builds and its library example works."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import trimesh

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README, flags=re.S)


def test_readme_has_the_quick_start_commands():
    assert "python3 -m venv .venv && .venv/bin/pip install . && .venv/bin/dqcad build" in README
    assert ".venv/bin/pip install '.[test]' && .venv/bin/python -m pytest" in README


def test_readme_model_script_builds_through_the_cli(tmp_path):
    model = next(b for b in python_blocks() if "def build(" in b)
    (tmp_path / "handle.py").write_text(model)
    out = tmp_path / "handle.stl"
    run = subprocess.run(
        [sys.executable, "-m", "dqcad", "build", "handle.py", "-P", "twist=270", "-o", str(out)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    mesh = trimesh.load(out)
    assert mesh.is_watertight and mesh.is_winding_consistent
    # Rounded rect 22 x 9, corner radius 3, swept 90 mm: area x length within 1 %.
    area = 22 * 9 - (4 - 3.141592653589793) * 3**2
    assert abs(mesh.volume - area * 90) < 0.01 * area * 90


def test_readme_library_example_runs(tmp_path):
    example = next(b for b in python_blocks() if "tube.export" in b)
    run = subprocess.run(
        [sys.executable, "-c", example], cwd=tmp_path, capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    volume = float(run.stdout.split()[0])
    assert volume > 0
    info = subprocess.run(
        [sys.executable, "-m", "dqcad", "info", "tube.3mf"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert info.returncode == 0, info.stdout + info.stderr
    assert "valid closed solid" in info.stdout


def test_readme_build_model_call_runs(tmp_path):
    model = next(b for b in python_blocks() if "def build(" in b)
    (tmp_path / "handle.py").write_text(model)
    call = next(b for b in python_blocks() if "dqcad.build_model(" in b)
    run = subprocess.run([sys.executable, "-c", call], cwd=tmp_path, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    volume, triangles, valid = run.stdout.split()
    mesh = trimesh.load(tmp_path / "handle.stl")  # an independent reader of the written file
    assert mesh.is_watertight and valid == "True" and int(triangles) == len(mesh.faces)
    assert abs(float(volume) - mesh.volume) < 1e-6 * mesh.volume
    assert (tmp_path / "handle.3mf").stat().st_size > 0


def test_readme_everyday_example_runs(tmp_path):
    example = next(b for b in python_blocks() if "dqcad.parts.bolt" in b)
    run = subprocess.run(
        [sys.executable, "-c", example], cwd=tmp_path, capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    tab, knob, bolt = (float(x) for x in run.stdout.split())
    assert tab > 0 and knob > 0 and bolt > 0


def test_readme_batch_commands_run_as_written(tmp_path):
    """The "Many variants" block, minus the cluster line, runs in a folder holding spring.py."""
    block = re.search(r"## Many variants.*?```console\n(.*?)```", README, flags=re.S).group(1)
    commands = [c for c in block.replace("\\\n", " ").splitlines() if "--scheduler" not in c]
    (tmp_path / "spring.py").write_text((ROOT / "gallery" / "spring.py").read_text())
    for command in commands:
        command = command.split("  #")[0].replace("-j 4", "-j 2")
        if command.startswith("dqcad "):
            command = f"{sys.executable} -m {command}"
        run = subprocess.run(command, shell=True, cwd=tmp_path, capture_output=True, text=True)
        assert run.returncode == 0, command + "\n" + run.stderr
    assert len(list((tmp_path / "out").glob("set*.stl"))) == 8
    assert (tmp_path / "out" / "sheet.png").stat().st_size > 0
    assert len((tmp_path / "out" / "manifest.jsonl").read_text().splitlines()) == 8
