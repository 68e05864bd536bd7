"""`dqcad info` on mesh and STEP files written by us and by independent writers (trimesh)."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
import trimesh

from dqcad.cli.meshfiles import read_mesh
from dqcad.measures import measure_mesh as measure

from .conftest import MODELS, run_cli


def info_json(path) -> tuple[int, dict]:
    result = run_cli("info", path, "--json")
    return result.returncode, json.loads(result.stdout)


@pytest.fixture
def box_mesh() -> trimesh.Trimesh:
    mesh = trimesh.creation.box((4.0, 5.0, 6.0))
    mesh.apply_translation((1.0, 2.0, 3.0))
    return mesh


@pytest.mark.parametrize("suffix", [".stl", ".obj"])
def test_info_of_a_trimesh_written_box(tmp_path, box_mesh, suffix):
    path = tmp_path / f"box{suffix}"
    box_mesh.export(path)
    status, report = info_json(path)
    assert status == 0
    assert report["valid"] and report["watertight"] and report["consistent_winding"]
    assert report["volume"] == pytest.approx(120.0, rel=1e-6)
    assert report["area"] == pytest.approx(2 * (20 + 24 + 30), rel=1e-6)
    assert np.allclose(report["bounding_box"]["min"], [-1, -0.5, 0])
    assert np.allclose(report["bounding_box"]["max"], [3, 4.5, 6])
    assert report["triangles"] == 12 and report["vertices"] == 8 and report["shells"] == 1


def test_ascii_stl_is_read(tmp_path, box_mesh):
    path = tmp_path / "ascii.stl"
    path.write_bytes(trimesh.exchange.stl.export_stl_ascii(box_mesh).encode())
    status, report = info_json(path)
    assert status == 0 and report["volume"] == pytest.approx(120.0, rel=1e-6)


def test_human_readable_report(tmp_path, box_mesh):
    path = tmp_path / "box.stl"
    box_mesh.export(path)
    result = run_cli("info", path)
    assert result.returncode == 0
    assert "volume        120 mm^3" in result.stdout
    assert "size 4 x 5 x 6 mm" in result.stdout
    assert "watertight    yes" in result.stdout
    assert "valid closed solid" in result.stdout


def test_open_mesh_exits_1(tmp_path, box_mesh):
    open_box = trimesh.Trimesh(box_mesh.vertices, box_mesh.faces[:-1], process=False)
    path = tmp_path / "open.stl"
    open_box.export(path)
    status, report = info_json(path)
    assert status == 1
    assert report["watertight"] is False and report["boundary_edges"] == 3
    result = run_cli("info", path)
    assert result.returncode == 1
    assert "NOT a valid closed solid: 3 open (boundary) edges" in result.stdout


def test_inside_out_mesh_exits_1(tmp_path, box_mesh):
    path = tmp_path / "inverted.stl"
    trimesh.Trimesh(box_mesh.vertices, box_mesh.faces[:, ::-1], process=False).export(path)
    status, report = info_json(path)
    assert status == 1
    assert report["watertight"] is True and report["volume"] == pytest.approx(-120.0)


def test_inconsistent_winding_and_two_shells():
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    faces = box.faces.copy()
    faces[0] = faces[0][::-1]
    report = measure(box.vertices, faces)
    assert report["watertight"] and not report["consistent_winding"] and not report["valid"]
    assert report["misoriented_edges"] == 3
    far = box.copy()
    far.apply_translation((5, 0, 0))
    both = trimesh.util.concatenate([box, far])
    report = measure(both.vertices, both.faces)
    assert report["valid"] and report["shells"] == 2
    assert report["volume"] == pytest.approx(2.0)


def test_info_of_our_own_outputs(tmp_path):
    outputs = [tmp_path / f"tube{s}" for s in (".stl", ".3mf", ".obj", ".glb")]
    args = [a for o in outputs for a in ("-o", o)]
    assert run_cli("build", MODELS / "tube.py", *args, "-P", "segments=24").returncode == 0
    reference = trimesh.load(str(outputs[0]), force="mesh")
    for path in outputs:
        status, report = info_json(path)
        assert status == 0, path
        assert report["volume"] == pytest.approx(reference.volume, rel=1e-5), path
        assert report["triangles"] == len(reference.faces), path
        assert np.allclose(report["bounding_box"]["min"], reference.bounds[0], atol=1e-5), path
    # the mesh reader itself agrees with trimesh on the triangles of the 3MF
    vertices, faces = read_mesh(outputs[1])
    assert len(faces) == len(reference.faces)


def test_info_of_a_step_file(tmp_path):
    pytest.importorskip("build123d")
    path = tmp_path / "bar.step"
    assert run_cli("build", MODELS / "bar.py", "-o", path).returncode == 0
    status, report = info_json(path)
    assert status == 0
    assert report["solids"] == 1 and report["faces"] == 6 and report["watertight"]
    assert report["volume"] == pytest.approx(60.0, rel=1e-9)
    assert report["area"] == pytest.approx(2 * (6 + 30 + 20), rel=1e-9)
    assert np.allclose(report["bounding_box"]["min"], [-1.5, -1, 0], atol=1e-6)


def test_info_of_a_brep_file_written_by_build123d_and_by_us(tmp_path):
    build123d = pytest.importorskip("build123d")
    theirs = tmp_path / "theirs.brep"
    cylinder = build123d.Solid.make_cylinder(2.0, 5.0)
    build123d.export_brep(cylinder, str(theirs))
    status, report = info_json(theirs)
    assert status == 0 and report["format"] == "brep"
    assert report["solids"] == 1 and report["watertight"] and report["valid"]
    assert report["volume"] == pytest.approx(np.pi * 4.0 * 5.0, rel=1e-6)
    assert report["area"] == pytest.approx(2 * np.pi * 4.0 + 2 * np.pi * 2.0 * 5.0, rel=1e-6)
    ours = tmp_path / "bar.brep"
    assert run_cli("build", MODELS / "bar.py", "-o", ours).returncode == 0
    status, report = info_json(ours)
    assert status == 0 and report["faces"] == 6
    assert report["volume"] == pytest.approx(60.0, rel=1e-9)
    result = run_cli("info", ours)
    assert result.returncode == 0 and "(BREP)" in result.stdout


@pytest.mark.parametrize("suffix", [".step", ".brep"])
def test_unreadable_brep_file_is_an_error_on_stderr_only(tmp_path, suffix):
    pytest.importorskip("build123d")
    path = tmp_path / f"garbage{suffix}"
    path.write_text("not a CAD file at all\n")
    result = run_cli("info", path, "--json")
    assert result.returncode == 1
    assert "expected a readable" in result.stderr and str(path.name) in result.stderr
    # OCCT's own parser messages must not land on stdout, where the JSON goes
    assert result.stdout == ""


def test_step_of_a_single_face_is_not_a_solid(tmp_path):
    build123d = pytest.importorskip("build123d")
    path = tmp_path / "face.step"
    build123d.export_step(build123d.Face.make_rect(2, 3), str(path))
    status, report = info_json(path)
    assert status == 1
    assert report["solids"] == 0 and report["valid"] is False
    assert report["area"] == pytest.approx(6.0)


def test_info_of_several_files(tmp_path, box_mesh):
    good, bad = tmp_path / "good.stl", tmp_path / "open.stl"
    box_mesh.export(good)
    trimesh.Trimesh(box_mesh.vertices, box_mesh.faces[:-2], process=False).export(bad)
    result = run_cli("info", good, bad, "--json")
    assert result.returncode == 1
    reports = json.loads(result.stdout)
    assert [r["file"] for r in reports] == [str(good), str(bad)]
    assert [r["valid"] for r in reports] == [True, False]
    assert run_cli("info", good, good).returncode == 0


def test_an_unreadable_file_among_several_does_not_hide_the_others(tmp_path, box_mesh):
    good, garbage = tmp_path / "good.stl", tmp_path / "garbage.stl"
    box_mesh.export(good)
    garbage.write_bytes(b"\x00\x01 not an stl at all")
    result = run_cli("info", good, garbage, good, "--json")
    assert result.returncode == 1
    reports = json.loads(result.stdout)
    assert [r["file"] for r in reports] == [str(good), str(garbage), str(good)]
    assert [r["valid"] for r in reports] == [True, False, True]
    assert reports[0]["volume"] == pytest.approx(120.0, rel=1e-6)
    assert "neither binary STL" in reports[1]["error"]
    assert "garbage.stl" in result.stderr and "neither binary STL" in result.stderr
    text = run_cli("info", good, garbage)
    assert text.returncode == 1
    assert "volume        120 mm^3" in text.stdout
    assert "garbage.stl (STL)" in text.stdout and "NOT readable" in text.stdout


def test_obj_with_quads_texture_indices_and_negative_indices(tmp_path):
    corners = "".join(f"v {x} {y} {z}\n" for x in (0, 1) for y in (0, 1) for z in (0, 1))
    # the unit cube's six faces as counter-clockwise quads (seen from outside), 1-based
    quads = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    lines = [f"f {a}/1 {b}/1 {c}/1 {d}/1\n" for a, b, c, d in quads[:-1]]
    lines.append("f -7 -3 -1 -5\n")  # the last quad (2 6 8 4) by negative indices
    path = tmp_path / "cube.obj"
    path.write_text("# cube\n" + corners + "vt 0 0\n" + "".join(lines))
    status, report = info_json(path)
    assert status == 0, report
    assert report["triangles"] == 12 and report["volume"] == pytest.approx(1.0)


def test_empty_stl_is_not_a_solid(tmp_path):
    path = tmp_path / "empty.stl"
    path.write_bytes(b"\0" * 80 + (0).to_bytes(4, "little"))
    status, report = info_json(path)
    assert status == 1 and report["triangles"] == 0 and report["valid"] is False
    result = run_cli("info", path)
    assert result.returncode == 1 and "NOT a valid closed solid" in result.stdout


def test_3mf_build_item_transform_and_units(tmp_path, box_mesh):
    # a hand-written 3MF per the core spec: one object placed twice, in centimetres
    vertices = "".join(f'<vertex x="{x}" y="{y}" z="{z}"/>' for x, y, z in box_mesh.vertices)
    triangles = "".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in box_mesh.faces)
    model = (
        '<?xml version="1.0"?><model unit="centimeter" '
        'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02"><resources>'
        f'<object id="7" type="model"><mesh><vertices>{vertices}</vertices>'
        f"<triangles>{triangles}</triangles></mesh></object></resources><build>"
        '<item objectid="7" transform="1 0 0 0 1 0 0 0 1 10 20 30"/>'
        '<item objectid="7"/></build></model>'
    )
    path = tmp_path / "placed.3mf"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("3D/3dmodel.model", model)
    status, report = info_json(path)
    assert status == 0 and report["shells"] == 2
    assert report["volume"] == pytest.approx(2 * 120.0 * 1000)  # cm^3 -> mm^3
    assert np.allclose(report["bounding_box"]["min"], np.array([-1, -0.5, 0]) * 10)
    assert np.allclose(report["bounding_box"]["max"], (np.array([3, 4.5, 6]) + [10, 20, 30]) * 10)


def test_info_errors(tmp_path):
    result = run_cli("info", tmp_path / "absent.stl")
    assert result.returncode == 2 and "file not found" in result.stderr
    (tmp_path / "model.scad").write_text("cube(1);")
    result = run_cli("info", tmp_path / "model.scad")
    assert result.returncode == 2 and "expected a file ending in .stl" in result.stderr
    (tmp_path / "garbage.stl").write_bytes(b"\x00\x01 not an stl at all")
    result = run_cli("info", tmp_path / "garbage.stl")
    assert result.returncode == 1 and "neither binary STL" in result.stderr
    (tmp_path / "garbage.3mf").write_bytes(b"PK but not a zip")
    result = run_cli("info", tmp_path / "garbage.3mf")
    assert result.returncode == 1 and "cannot read" in result.stderr
