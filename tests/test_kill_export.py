"""``dqcad.export`` read back: the details the seeded mutation sample of ``export.py`` found unread.

Written for docs/testing.md's third run: the precision of STL facet normals (each the float64
unit normal of the stored float32 corners, rounded once), the STL writer's own normals when
the judgement has none, a successful STEP and BREP write read back through OCCT, the header
lines that carry the unit, and the refusal of a directory as the target.
"""

from __future__ import annotations

import importlib
import json
import struct

import numpy as np
import pytest

import dqcad
from dqcad.errors import ExportError

export_module = importlib.import_module("dqcad.export")  # the module, not the function


def read_stl(path):
    data = path.read_bytes()
    (count,) = struct.unpack("<I", data[80:84])
    record = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])
    rows = np.frombuffer(data[84:], dtype=record, count=count)
    return rows["normal"].astype(np.float64), rows["vertices"].astype(np.float64)


def float64_normals(triangles):
    """Unit normals of (m, 3, 3) corners in float64 (zero for no area)."""
    cross = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    length = np.linalg.norm(cross, axis=1, keepdims=True)
    return cross / np.where(length > 0, length, 1.0)


def test_stl_normals_are_the_float64_normals_of_the_stored_corners(tmp_path):
    # A torus of 256 segments has long thin triangles, whose normals computed in float32 are
    # off by up to about 1e-6; computed in float64 and rounded once they are within one
    # float32 step (6e-8 near 1) of the reference.
    path = tmp_path / "torus.stl"
    dqcad.torus(100, 3, segments=256).export(path)
    normals, corners = read_stl(path)
    reference = float64_normals(corners)
    assert np.abs(normals - reference).max() <= 6e-8
    assert np.abs(np.linalg.norm(normals, axis=1) - 1.0).max() < 3e-7


def test_the_stl_writer_computes_unit_normals_when_given_none(tmp_path):
    # Without the judgement's normals the writer finds them from its float32 corners: a box
    # turned about an oblique axis, every normal one of its six face normals.
    body = dqcad.box((4.0, 3.0, 2.0)).moved(dqcad.rotate_x(30) * dqcad.rotate_y(-50))
    vertices, faces = body.triangles()
    path = tmp_path / "own.stl"
    with open(path, "wb") as stream:
        export_module._write_stl(np.asarray(vertices), np.asarray(faces), stream)
    normals, corners = read_stl(path)
    assert np.abs(normals - float64_normals(corners)).max() < 1e-6
    rotation = body.matrix[:3, :3]
    faces_normals = np.concatenate([rotation.T, -rotation.T])  # the box's turned +-x, +-y, +-z
    nearest = np.abs(normals @ faces_normals.T).max(axis=1)
    assert nearest.min() > 1 - 1e-6


@pytest.mark.parametrize("suffix", [".step", ".brep"])
def test_a_box_written_as_step_or_brep_reads_back_as_that_box(tmp_path, suffix):
    pytest.importorskip("build123d")
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    path = tmp_path / f"box{suffix}"
    dqcad.box((4.0, 3.0, 2.0)).moved(dqcad.translate(1, -2, 5)).export(path)
    if suffix == ".step":
        from dqcad.kernels.brep_occ import read_step_file

        shape = read_step_file(path)
    else:
        from OCP.BRep import BRep_Builder
        from OCP.BRepTools import BRepTools
        from OCP.TopoDS import TopoDS_Shape

        shape = TopoDS_Shape()
        assert BRepTools.Read_s(shape, str(path), BRep_Builder())
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    assert props.Mass() == pytest.approx(24.0, rel=1e-9)
    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    lo, hi = box.CornerMin(), box.CornerMax()
    corners = (lo.X(), lo.Y(), lo.Z(), hi.X(), hi.Y(), hi.Z())
    assert np.allclose(corners, (1, -2, 5, 5, 1, 7), atol=1e-7)


def test_text_headers_and_the_glb_name_carry_the_unit(tmp_path):
    body = dqcad.box(2.0)
    obj = tmp_path / "b.obj"
    body.export(obj)
    assert obj.read_text().splitlines()[0] == "# written by dqcad; units: mm"
    stl = tmp_path / "b.stl"
    body.export(stl)
    assert stl.read_bytes()[:80] == b"binary STL written by dqcad; units: mm".ljust(80, b" ")
    glb = tmp_path / "b.glb"
    body.export(glb)
    data = glb.read_bytes()
    (length,) = struct.unpack("<I", data[12:16])
    document = json.loads(data[20 : 20 + length])
    assert document["nodes"][0]["name"] == "dqcad body (mm, Z up)"


def test_a_directory_as_the_target_is_named_in_the_refusal(tmp_path):
    target = tmp_path / "out.stl"
    target.mkdir()
    with pytest.raises(ExportError) as e:
        dqcad.box(1.0).export(target)
    assert str(e.value) == f"expected a file path, got the directory {str(target)!r}"
