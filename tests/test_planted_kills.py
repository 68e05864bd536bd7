"""Tests written for hand-planted bugs that the suite let through (docs/testing.md).

Each judges against something the code under test does not compute: scipy's rotations, the
corners of a box, closed-form areas and the bytes of the file as written.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import dqcad

SIZE = (10.0, 6.0, 4.0)  # all sides different: a swapped axis changes the answer
CORNER = (3.0, 1.0, 2.0)


def box_corners() -> np.ndarray:
    lo = np.array(CORNER)
    return np.array(
        [lo + np.array(SIZE) * [i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    )


@pytest.mark.parametrize("angles", [(30.0, 0.0, 0.0), (0.0, 50.0, 0.0), (30.0, 50.0, 70.0)])
def test_rotated_turns_about_fixed_x_then_y_then_z(angles):
    # the box's bounding box after the turn is that of its eight corners turned by scipy's
    # extrinsic "xyz" rotation (a box is convex: its corners are its extreme points)
    part = dqcad.box(SIZE).translated(*CORNER)
    turned = Rotation.from_euler("xyz", angles, degrees=True).apply(box_corners())
    lo, hi = part.rotated(*angles).bounding_box
    np.testing.assert_allclose(lo, turned.min(axis=0), atol=1e-9)
    np.testing.assert_allclose(hi, turned.max(axis=0), atol=1e-9)


def test_a_mirror_matrix_is_the_reflection_the_mesh_kernel_makes():
    # an oblique normal with a negative component; the reflection p - 2 (p.n) n, the matrix
    # Mirrored reports, and manifold3d's own mirror of the mesh must all agree
    normal = np.array([1.0, -2.0, 2.0])
    unit = normal / 3.0
    part = dqcad.box(SIZE).translated(*CORNER)
    image = part.mirrored(normal)
    m = image.matrix
    corners = box_corners()
    reflected = corners - 2.0 * np.outer(corners @ unit, unit)
    np.testing.assert_allclose(corners @ m[:3, :3].T + m[:3, 3], reflected, atol=1e-12)
    assert np.linalg.det(m[:3, :3]) == pytest.approx(-1.0, abs=1e-12)
    vertices = image.triangles()[0]
    # every mesh vertex is one of the reflected corners, and every corner is reached
    distance = np.linalg.norm(vertices[:, None, :] - reflected[None], axis=-1)
    assert distance.min(axis=1).max() < 1e-9
    assert distance.min(axis=0).max() < 1e-9


def test_text_formats_round_trip_every_float32_vertex(tmp_path):
    # dqcad writes the float32 mesh the file formats hold; OBJ and 3MF print it with "%.9g",
    # the fewest digits that give back every float32 exactly. A box turned by an irrational
    # angle and moved off the origin has no coordinate that is short in decimal, so 7 or 8
    # digits lose some.
    import xml.etree.ElementTree as ET
    import zipfile

    part = dqcad.box(SIZE).rotated(0, 0, 100.0 / 7.0).translated(123.456789, -0.0123456789, 7)
    want = part.triangles()[0].astype(np.float32)
    part.export(tmp_path / "p.3mf")
    with zipfile.ZipFile(tmp_path / "p.3mf") as archive:
        root = ET.fromstring(archive.read("3D/3dmodel.model"))
    ns = "{http://schemas.microsoft.com/3dmanufacturing/core/2015/02}"
    got = np.array([[float(v.get(k)) for k in "xyz"] for v in root.iter(f"{ns}vertex")])
    np.testing.assert_array_equal(got.astype(np.float32), want)
    part.export(tmp_path / "p.obj")
    lines = (tmp_path / "p.obj").read_text().splitlines()
    got = np.array([[float(x) for x in line.split()[1:]] for line in lines if line[:2] == "v "])
    np.testing.assert_array_equal(got.astype(np.float32), want)


def test_areas_are_the_closed_forms_on_both_mesh_routes():
    # a box through manifold3d, 2 (ab + bc + ca); a prism swept directly to triangles (no
    # manifold3d), two 4 x 2 caps and a 12 mm perimeter over 5 mm
    assert dqcad.box(SIZE).area == pytest.approx(2 * (60 + 40 + 24), rel=1e-12)
    path = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 5))], kind="bezier", method="lerp")
    prism = dqcad.sweep(dqcad.rect(4, 2), path)
    assert prism.area == pytest.approx(2 * 8 + 12 * 5, rel=1e-12)
    assert prism.volume == pytest.approx(40, rel=1e-12)


def test_glb_and_3mf_metadata_as_the_formats_define_them(tmp_path):
    # read with the standard library: the whole GLB node matrix (homogeneous row included)
    # and asset, the 3MF metadata element and a vertex list holding nothing but vertices
    import json
    import struct
    import xml.etree.ElementTree as ET
    import zipfile

    part = dqcad.box(SIZE).translated(*CORNER)
    part.export(tmp_path / "p.glb")
    data = (tmp_path / "p.glb").read_bytes()
    (length,) = struct.unpack_from("<I", data, 12)
    document = json.loads(data[20 : 20 + length])
    assert document["asset"] == {"version": "2.0", "generator": "dqcad"}
    matrix = np.array(document["nodes"][0]["matrix"]).reshape(4, 4).T  # column-major
    np.testing.assert_array_equal(
        matrix, [[1e-3, 0, 0, 0], [0, 0, 1e-3, 0], [0, -1e-3, 0, 0], [0, 0, 0, 1]]
    )
    part.export(tmp_path / "p.3mf")
    with zipfile.ZipFile(tmp_path / "p.3mf") as archive:
        root = ET.fromstring(archive.read("3D/3dmodel.model"))
    ns = "{http://schemas.microsoft.com/3dmanufacturing/core/2015/02}"
    (meta,) = root.findall(f"{ns}metadata")
    assert (meta.get("name"), meta.text) == ("Application", "dqcad")
    vertices = root.find(f"{ns}resources/{ns}object/{ns}mesh/{ns}vertices")
    assert (vertices.text or "").strip() == ""
    assert all((v.tail or "").strip() == "" for v in vertices)
    assert {v.tag for v in vertices} == {f"{ns}vertex"} and len(vertices) == 8


@pytest.mark.parametrize("suffix", [".stl", ".glb", ".3mf"])
def test_float32_formats_refuse_a_part_that_float32_cannot_hold(tmp_path, suffix):
    # a 1 um cube 200 m from the origin: float32 resolves 0.0156 mm there, so its corners merge
    from dqcad.errors import GeometryError

    part = dqcad.box(1e-3).translated(2e5, 0, 0)
    with pytest.raises(GeometryError, match="coordinates reach 200000 mm from the origin"):
        part.export(tmp_path / f"p{suffix}")
    assert not (tmp_path / f"p{suffix}").exists()
    part.export(tmp_path / "p.obj")  # text in full precision: fine
