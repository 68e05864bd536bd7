"""Write errors name the file the user asked for, and no temporary exists while a body is made."""

import contextlib
import errno
import subprocess
import sys
from pathlib import Path

import pytest

from dqcad.errors import ExportError
from dqcad.export import _why
from dqcad.files import TEMPORARY_MARK, atomic_paths, shown_name
from dqcad.pipeline import build_model

TOUCHING = (
    "import dqcad\n\n\ndef build(size: float = 10):\n"
    "    return dqcad.box(size) + dqcad.box(size).translated(size, size, 0)\n"
)


def test_a_refused_mesh_names_the_output_not_its_temporary(tmp_path):
    model = tmp_path / "touch.py"
    model.write_text(TOUCHING)
    run = subprocess.run(
        [sys.executable, "-m", "dqcad", "build", str(model), "-o", str(tmp_path / "o.stl")],
        capture_output=True, text=True,
    )  # fmt: skip
    assert run.returncode == 1
    assert f"cannot write {tmp_path / 'o.stl'}: the mesh is not a valid closed solid" in run.stderr
    assert TEMPORARY_MARK not in run.stderr and "dqcad-tmp" not in run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["touch.py"]


def test_shown_name_maps_a_live_temporary_to_its_target(tmp_path):
    with atomic_paths([tmp_path / "a.stl"]) as (temporary,):
        assert shown_name(temporary) == str(tmp_path / "a.stl")
        temporary.write_bytes(b"x")
    assert shown_name(temporary) == str(temporary)  # committed: no longer a temporary


def test_a_full_disk_is_named_with_the_fix(tmp_path):
    text = _why(OSError(errno.ENOSPC, "No space left on device"), tmp_path / "a.step")
    assert text == (
        "No space left on device: the disk is full; check free space (df -h) and write again"
    )
    assert _why(OSError(errno.EACCES, "Permission denied"), tmp_path / "a.stl") == (
        "Permission denied"
    )


class _Lister:
    """A reporter that lists the output folder as each stage of the build begins."""

    def __init__(self, folder: Path):
        self.folder, self.seen = folder, []

    @contextlib.contextmanager
    def stage(self, text):
        self.seen.append((text, sorted(p.name for p in self.folder.iterdir())))
        yield


@pytest.mark.parametrize("suffix", [".stl", ".step"])
def test_no_temporary_exists_while_the_body_is_built(tmp_path, suffix):
    model = tmp_path / "m.py"
    model.write_text("import dqcad\n\n\ndef build():\n    return dqcad.cylinder(5, 10)\n")
    out = tmp_path / "out"
    out.mkdir()
    lister = _Lister(out)
    build_model(model, outputs=[out / f"a{suffix}"], reporter=lister)
    stages = [text for text, _ in lister.seen]
    # a mesh output is meshed first; a STEP is written from the B-rep without a mesh
    assert any(t.startswith("meshing") for t in stages) == (suffix == ".stl")
    assert any(t.startswith("writing") for t in stages)
    assert all(names == [] for _, names in lister.seen), lister.seen
    assert sorted(p.name for p in out.iterdir()) == [f"a{suffix}"]


def test_a_group_whose_writer_wrote_nothing_is_refused_and_leaves_nothing(tmp_path):
    with pytest.raises(ExportError, match=r"cannot write .*a\.stl"):
        with atomic_paths([tmp_path / "a.stl"]):
            pass
    assert list(tmp_path.iterdir()) == []
