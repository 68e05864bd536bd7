"""`dqcad info` on hostile files: bounded streaming readers, clear errors, overlap judgement."""

from __future__ import annotations

import os
import resource
import struct
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import trimesh

import dqcad
from dqcad.cli import meshfiles
from dqcad.errors import InputError
from dqcad.measures import measure_mesh

from .conftest import run_cli


def cube(size=10.0, at=(0.0, 0.0, 0.0), inward=False) -> trimesh.Trimesh:
    mesh = trimesh.creation.box((size, size, size))
    mesh.apply_translation(at)
    if inward:
        mesh = trimesh.Trimesh(mesh.vertices, mesh.faces[:, ::-1], process=False)
    return mesh


def write_obj(path: Path, *meshes: trimesh.Trimesh) -> Path:
    trimesh.util.concatenate(list(meshes)).export(path)
    return path


def capped(limit_bytes: int):
    def preexec() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))

    return preexec


def info(*args, memory: int | None = None, env=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "dqcad", "info", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=capped(memory) if memory else None,
        env={**os.environ, **(env or {})},
    )


# -- zip members ---------------------------------------------------------------------------------
def test_a_deflate_bomb_in_a_3mf_is_refused_without_reading_it(tmp_path):
    bomb = tmp_path / "bomb.3mf"
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as archive:
        with archive.open("3D/3dmodel.model", "w", force_zip64=True) as member:
            zeros = b"\0" * (1 << 24)
            for _ in range(64):  # 1 GiB of zeros, streamed
                member.write(zeros)
    assert bomb.stat().st_size < 2 * 2**20
    # a memory cap far below the member's size: reading it whole would fail with MemoryError
    done = info(bomb, memory=1 << 30)
    assert done.returncode == 1, done.stderr
    assert "zip bomb" in done.stderr and "1,073,741,824 bytes" in done.stderr
    assert "3D/3dmodel.model" in done.stderr and "internal error" not in done.stderr


def test_a_member_past_the_size_limit_is_refused(tmp_path):
    path = tmp_path / "big.3mf"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as archive:
        archive.writestr("3D/3dmodel.model", b"<model/>" + b" " * 5000)
    done = info(path, env={"DQCAD_LIMITS": "zip_member_bytes=1000"})
    assert done.returncode == 1
    assert "zip member bytes" in done.stderr and "DQCAD_LIMITS=zip_member_bytes" in done.stderr


@pytest.mark.parametrize(
    "xml, expected",
    [
        ("<model><resources><object id='1'><mesh><vertices><vertex x='1'", "malformed XML"),
        ("<model><resources></model>", "malformed XML"),
        ("", "malformed XML"),
        ("<model>&undefined;</model>", "malformed XML"),
        (
            "<model><resources><object id='1'><mesh><vertices><vertex x='1'/></vertices>"
            "</mesh></object></resources><build><item objectid='1'/></build></model>",
            "without its 'y' attribute",
        ),
        (
            "<model><resources><object id='1'><mesh><vertices><vertex x='a' y='0' z='0'/>"
            "</vertices></mesh></object></resources><build><item objectid='1'/></build></model>",
            "bad number",
        ),
        ("<model><resources/><build/></model>", "no items"),
    ],
)
def test_malformed_3mf_xml_is_a_clear_error(tmp_path, xml, expected):
    path = tmp_path / "bad.3mf"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("3D/3dmodel.model", xml)
    done = info(path)
    assert done.returncode == 1
    assert expected in done.stderr and "internal error" not in done.stderr
    assert "InputError" in done.stderr and "bad.3mf" in done.stderr


def test_not_a_zip_is_a_clear_error(tmp_path):
    path = tmp_path / "fake.3mf"
    path.write_bytes(b"PK\x03\x04 not really")
    done = info(path)
    assert done.returncode == 1 and "cannot read" in done.stderr
    assert "internal error" not in done.stderr


# -- NaN and inf ---------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("suffix", [".stl", ".obj", ".3mf"])
def test_nonfinite_vertices_are_named(tmp_path, bad, suffix):
    mesh = cube()
    vertices = mesh.vertices.copy()
    vertices[3, 1] = bad
    path = tmp_path / f"bad{suffix}"
    if suffix == ".3mf":
        xml = "".join(f"<vertex x='{x}' y='{y}' z='{z}'/>" for x, y, z in vertices)
        tris = "".join(f"<triangle v1='{a}' v2='{b}' v3='{c}'/>" for a, b, c in mesh.faces)
        with zipfile.ZipFile(path, "w") as archive:
            archive.writestr(
                "3D/3dmodel.model",
                f"<model><resources><object id='1'><mesh><vertices>{xml}</vertices><triangles>"
                f"{tris}</triangles></mesh></object></resources><build><item objectid='1'/>"
                "</build></model>",
            )
    else:
        trimesh.Trimesh(vertices, mesh.faces, process=False).export(path)
    done = info(path)
    assert done.returncode == 1
    assert "NaN or infinite coordinates" in done.stderr
    assert "open" not in done.stderr and "internal error" not in done.stderr


def test_measure_mesh_counts_nonfinite_vertices():
    mesh = cube()
    vertices = mesh.vertices.copy()
    vertices[0] = np.nan
    m = measure_mesh(vertices, mesh.faces)
    assert m["nonfinite_vertices"] == 1 and not m["valid"]


# -- overlapping shells --------------------------------------------------------------------------
@pytest.mark.parametrize(
    "meshes, valid",
    [
        ([cube(), cube(at=(5, 0, 0))], False),  # two cubes crossing
        ([cube(), cube(size=4)], False),  # a cube inside a cube, both outward
        ([cube(), cube(size=4, inward=True)], True),  # a hollow cube: a cavity
        ([cube(), cube(size=4, inward=True), cube(size=2)], True),  # an island in the cavity
        ([cube(), cube(size=4, at=(20, 0, 0))], True),  # apart
        ([cube(), cube(at=(10, 0, 0))], True),  # touching along a face, separate shells
        ([cube(), cube(size=4, at=(5, 0, 0), inward=True)], False),  # a cavity crossing out
        ([cube(), cube()], False),  # coincident shells
    ],
)
def test_overlapping_shells_are_not_a_valid_solid(tmp_path, meshes, valid):
    path = write_obj(tmp_path / "shells.obj", *meshes)
    done = info(path)
    assert (done.returncode == 0) == valid, done.stdout
    if not valid:
        assert "overlapping or wrongly nested shells" in done.stdout
    # independent judge: the closed-form volume of the region the shells enclose
    volume = measure_mesh(*meshfiles.read_mesh(path))["volume"]
    assert volume == pytest.approx(sum(m.volume for m in meshes), rel=1e-9)


# -- streaming and limits ------------------------------------------------------------------------
def test_ascii_stl_across_chunk_boundaries(tmp_path, monkeypatch):
    path = tmp_path / "ascii.stl"
    cube().export(path, file_type="stl_ascii")
    monkeypatch.setattr(meshfiles, "_CHUNK", 37)  # cut lines everywhere
    vertices, faces = meshfiles.read_mesh(path)
    m = measure_mesh(vertices, faces)
    assert m["valid"] and m["volume"] == pytest.approx(1000.0) and m["triangles"] == 12


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".3mf"])
def test_triangle_limit_is_checked_while_reading(tmp_path, suffix):
    path = tmp_path / f"cube{suffix}"
    dqcad.box(10).export(path)
    done = info(path, env={"DQCAD_LIMITS": "triangles=5"})
    assert done.returncode == 1
    assert "more than the limit of 5" in done.stderr and "DQCAD_LIMITS=triangles" in done.stderr


def test_binary_stl_with_a_lying_count(tmp_path):
    path = tmp_path / "lie.stl"
    path.write_bytes(b"\0" * 80 + struct.pack("<I", 10**9) + b"\0" * 50)
    done = info(path, memory=1 << 30)
    assert done.returncode == 1 and "neither binary STL" in done.stderr


@pytest.mark.parametrize(
    "text, expected",
    [
        ("v 1 2\nf 1 1 1\n", "expected 3 coordinates"),
        ("v 1 2 x\n", "expected a vertex"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "1-based vertex indices"),
        ("v 0 0 0\nf 1 2\n", "1-based vertex indices"),
        ("v 0 0 0\nf 1 2 9\n", "a vertex that does not exist"),
    ],
)
def test_malformed_obj_names_the_line(tmp_path, text, expected):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    with pytest.raises(InputError, match=expected):
        meshfiles.read_mesh(path)
    done = run_cli("info", path)
    assert done.returncode == 1 and expected in done.stderr
