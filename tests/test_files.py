"""One atomic writer (dqcad.files): modes under the umask, no stray temporaries, one temporary."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import dqcad
from dqcad import files
from dqcad.errors import ExportError

MODELS = Path(__file__).parent / "cli" / "models"


def names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_every_format_gets_the_umask_mode(tmp_path):
    # A real `dqcad build` and `dqcad render` under umask 027: every file comes out 0o640 (a
    # private mkstemp file would be 0o600, a file ignoring the umask 0o644).
    outputs = [tmp_path / f"t{s}" for s in (".stl", ".3mf", ".obj", ".glb", ".step", ".brep")]
    summary = tmp_path / "summary.json"
    png = tmp_path / "t.png"
    flags = [a for o in outputs for a in ("-o", o)]
    commands = [
        ["build", MODELS / "tube.py", *flags, "--summary", summary],
        ["render", MODELS / "tube.py", "-o", png],
    ]
    for args in commands:
        done = subprocess.run(
            [sys.executable, "-m", "dqcad", *map(str, args)],
            capture_output=True,
            text=True,
            timeout=300,
            preexec_fn=lambda: os.umask(0o027),
        )
        assert done.returncode == 0, done.stderr
    for path in [*outputs, summary, png]:
        assert stat.S_IMODE(path.stat().st_mode) == 0o640, path.name
    assert names(tmp_path) == sorted(p.name for p in [*outputs, summary, png])


def test_write_atomic_replaces_and_names_its_temporary(tmp_path):
    target = tmp_path / "a.bin"
    target.write_bytes(b"old")
    with files.atomic_path(target) as temporary:
        assert temporary.parent == tmp_path
        assert temporary.name.startswith(".a.bin.dqcad-tmp-")
        # reserved, not created: the writer creates it when its bytes are ready
        assert not temporary.exists() and files.is_temporary(temporary)
        temporary.write_bytes(b"new")
        assert target.read_bytes() == b"old"  # nothing visible before the end
    assert target.read_bytes() == b"new" and not files.is_temporary(temporary)
    assert names(tmp_path) == ["a.bin"]
    files.write_atomic(target, b"again")
    assert target.read_bytes() == b"again" and names(tmp_path) == ["a.bin"]


@pytest.mark.parametrize("error", [RuntimeError, KeyboardInterrupt])
def test_a_writer_that_raises_midway_leaves_the_target_and_no_temporary(tmp_path, error):
    target = tmp_path / "kept.stl"
    target.write_bytes(b"previous")
    with pytest.raises(error):
        with files.atomic_path(target) as temporary:
            temporary.write_bytes(b"half a file")
            raise error("writer failed")
    assert target.read_bytes() == b"previous"
    assert names(tmp_path) == ["kept.stl"]


def test_a_group_is_all_or_none(tmp_path):
    first, second = tmp_path / "one.stl", tmp_path / "two.stl"
    with pytest.raises(ValueError):
        with files.atomic_paths([first, second]) as (a, b):
            a.write_bytes(b"1")
            b.write_bytes(b"2")
            raise ValueError("the second part failed")
    assert names(tmp_path) == []
    # a place that refuses new files (/proc does, even for root): the first is not written
    with pytest.raises(ExportError, match="cannot write /proc/dqcad-x.stl: cannot create a file"):
        with files.atomic_paths([first, "/proc/dqcad-x.stl"]):
            pytest.fail("the block must not run")
    assert names(tmp_path) == []
    with pytest.raises(ExportError, match="expected an existing directory"):
        files.write_atomic(tmp_path / "missing" / "x.json", b"{}")
    with files.atomic_paths([first, second]) as (a, b):
        a.write_bytes(b"1")
        b.write_bytes(b"2")
    assert first.read_bytes() == b"1" and second.read_bytes() == b"2"
    assert names(tmp_path) == ["one.stl", "two.stl"]


def test_a_live_temporary_is_written_in_place(tmp_path):
    target = tmp_path / "x.step"
    with files.atomic_path(target) as outer:
        with files.atomic_path(outer) as inner:
            assert inner == outer
            inner.write_bytes(b"data")
        assert not target.exists() and outer.exists()  # the outer group renames it
    assert target.read_bytes() == b"data" and names(tmp_path) == ["x.step"]


def count_temporaries(monkeypatch) -> list[Path]:
    """Spy on the one function that creates temporaries (it still runs)."""
    made: list[Path] = []
    create = files._create

    def spy(target):
        made.append(target)
        return create(target)

    monkeypatch.setattr(files, "_create", spy)
    return made


def test_a_step_build_passes_through_one_temporary(tmp_path, monkeypatch):
    made = count_temporaries(monkeypatch)
    record = dqcad.build_model(MODELS / "tube.py", outputs=[tmp_path / "t.step"], measure=False)
    assert record.ok and made == [tmp_path / "t.step"]
    made.clear()
    dqcad.box(2.0).export(tmp_path / "b.step")
    assert made == [tmp_path / "b.step"]
    assert names(tmp_path) == ["b.step", "t.step"]
    assert (tmp_path / "t.step").read_text().startswith("ISO-10303-21;")
