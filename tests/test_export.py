"""Export by suffix: re-import every format independently, atomic writes, no OCP on STL."""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
import trimesh

import dqcad
from dqcad.errors import ExportError, GeometryError, InputError

NS = "{http://schemas.microsoft.com/3dmanufacturing/core/2015/02}"


@pytest.fixture(scope="module")
def part():
    """A holed block: a non-convex solid with a through-hole (genus 1)."""
    return dqcad.box((20, 10, 5)) - dqcad.cylinder(3, 20, center=True).moved(
        dqcad.DualQuaternion.from_translation((10, 5, 0))
    )


def load_3mf(path: Path) -> tuple[trimesh.Trimesh, ET.Element]:
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        assert {"[Content_Types].xml", "_rels/.rels", "3D/3dmodel.model"} <= names
        root = ET.fromstring(z.read("3D/3dmodel.model"))
    mesh = root.find(f"{NS}resources/{NS}object/{NS}mesh")
    v = np.array(
        [[float(e.get(a)) for a in "xyz"] for e in mesh.find(f"{NS}vertices")], dtype=float
    )
    f = np.array([[int(e.get(a)) for a in ("v1", "v2", "v3")] for e in mesh.find(f"{NS}triangles")])
    return trimesh.Trimesh(v, f, process=False), root


def check_mesh(mesh: trimesh.Trimesh, body) -> None:
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume
    assert mesh.volume == pytest.approx(body.volume, rel=1e-6)


def test_stl_round_trip(part, tmp_path):
    out = tmp_path / "part.stl"
    assert dqcad.export(part, out) == out
    data = out.read_bytes()
    (count,) = struct.unpack("<I", data[80:84])
    assert count == part.triangle_count
    assert len(data) == 84 + 50 * count
    mesh = trimesh.load(out, file_type="stl")
    check_mesh(mesh, part)
    np.testing.assert_allclose(mesh.bounds, np.array(part.bounding_box), atol=1e-5)


def test_3mf_round_trip_carries_units(part, tmp_path):
    out = tmp_path / "part.3mf"
    part.export(out)
    mesh, root = load_3mf(out)
    assert root.get("unit") == "millimeter"
    check_mesh(mesh, part)


def test_obj_round_trip(part, tmp_path):
    out = tmp_path / "part.obj"
    part.export(str(out))
    mesh = trimesh.load(out, file_type="obj", process=False, force="mesh")
    check_mesh(trimesh.Trimesh(mesh.vertices, mesh.faces), part)


def test_glb_round_trip_in_metres_y_up(part, tmp_path):
    out = tmp_path / "part.GLB"
    part.export(out)
    scene = trimesh.load(out, file_type="glb")
    mesh = scene.to_geometry() if hasattr(scene, "to_geometry") else scene.dump(concatenate=True)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(part.volume * 1e-9, rel=1e-6)
    lo, hi = part.bounding_box
    # (x, y, z) mm -> (x, z, -y) m
    np.testing.assert_allclose(mesh.bounds[0], [lo[0], lo[2], -hi[1]] * np.array(1e-3), atol=1e-8)
    np.testing.assert_allclose(mesh.bounds[1], [hi[0], hi[2], -lo[1]] * np.array(1e-3), atol=1e-8)
    header = out.read_bytes()[:20]
    magic, version, total, json_len, kind = struct.unpack("<4sIII4s", header)
    assert (magic, version, kind) == (b"glTF", 2, b"JSON")
    assert total == out.stat().st_size
    doc = json.loads(out.read_bytes()[20 : 20 + json_len])
    assert doc["asset"]["version"] == "2.0"


def test_sweep_exports_validly_to_every_mesh_format(tmp_path):
    path = np.stack([np.eye(4), np.eye(4)])
    path[1, 2, 3] = 7.0
    body = dqcad.sweep(dqcad.annulus(3, 2), path)
    for suffix in (".stl", ".3mf", ".obj"):
        out = tmp_path / f"tube{suffix}"
        body.export(out)
        if suffix == ".3mf":
            mesh, _ = load_3mf(out)
        else:
            mesh = trimesh.load(out, file_type=suffix[1:], force="mesh")
        check_mesh(mesh, body)


def test_unknown_suffix_and_bad_targets(part, tmp_path):
    with pytest.raises(ExportError, match=r"\.3mf.*\.stl"):
        part.export(tmp_path / "part.dxf")
    with pytest.raises(ExportError, match="got no suffix in"):
        part.export(tmp_path / "part")
    with pytest.raises(ExportError, match="existing directory"):
        part.export(tmp_path / "missing" / "part.stl")
    (tmp_path / "dir.stl").mkdir()
    with pytest.raises(ExportError, match="directory"):
        part.export(tmp_path / "dir.stl")
    with pytest.raises(InputError, match="Body"):
        dqcad.export("not a body", tmp_path / "x.stl")
    with pytest.raises(InputError, match="file path"):
        dqcad.export(part, 42)


def test_failed_build_leaves_existing_file_and_no_temp(tmp_path):
    out = tmp_path / "keep.stl"
    out.write_bytes(b"previous content")
    empty = dqcad.box(1) & dqcad.box(1).moved(dqcad.DualQuaternion.from_translation((5, 0, 0)))
    with pytest.raises(GeometryError):
        empty.export(out)
    assert out.read_bytes() == b"previous content"
    assert sorted(os.listdir(tmp_path)) == ["keep.stl"]


def test_failed_write_midway_leaves_existing_file_and_no_temp(part, tmp_path):
    # A mesh-only body cannot be written as STEP: the B-rep writer fails inside the atomic
    # block, after the temporary file exists.
    out = tmp_path / "keep.step"
    out.write_text("previous")
    leaf = dqcad.Body.from_mesh(*part.triangles())
    with pytest.raises(dqcad.DqcadError):
        leaf.export(out)
    assert out.read_text() == "previous"
    assert sorted(os.listdir(tmp_path)) == ["keep.step"]


def run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def test_stl_path_never_imports_ocp(tmp_path):
    target = tmp_path / "spring.stl"
    proc = run(
        f"""
        import sys
        import dqcad
        a = dqcad.DualQuaternion.from_translation((10, 0, 0))
        curve = dqcad.FrameCurve([a, dqcad.DualQuaternion.from_translation((0, 0, 30)) * a])
        body = dqcad.sweep(dqcad.circle(1), curve) + dqcad.box(3)
        body.export({str(target)!r})
        dqcad.export(body, {str(target.with_suffix(".3mf"))!r})
        heavy = sorted(m for m in ("build123d", "OCP", "cadquery", "trimesh", "matplotlib")
                       if m in sys.modules)
        print(heavy)
        """
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"
    assert target.stat().st_size > 84


def test_export_name_stays_the_function_after_importing_the_module():
    proc = run(
        """
        import dqcad
        import dqcad.export
        from dqcad.export import export
        assert callable(dqcad.export) and dqcad.export is export, dqcad.export
        print("ok")
        """
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "ok"


def test_step_without_build123d_names_the_extra(tmp_path):
    proc = run(
        f"""
        import sys
        sys.modules["build123d"] = None
        sys.modules["OCP"] = None
        import dqcad
        try:
            dqcad.box(1).export({str(tmp_path / "b.step")!r})
        except dqcad.MissingDependencyError as exc:
            print("missing:", exc)
        """
    )
    assert proc.returncode == 0, proc.stderr
    assert "pip install dqcad[step]" in proc.stdout
    assert not (tmp_path / "b.step").exists()
    assert os.listdir(tmp_path) == []


def test_unwritable_place_is_an_export_error(part):
    # /proc accepts no new files, even for root.
    with pytest.raises(ExportError, match="cannot create a file"):
        part.export("/proc/dqcad-part.stl")


def test_written_file_gets_ordinary_permissions(part, tmp_path):
    out = tmp_path / "part.stl"
    part.export(out)
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask
