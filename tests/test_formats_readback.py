"""Every written mesh format read back byte by byte with the standard library, against geometry.

Nothing here uses dqcad's readers or trimesh: the files are parsed with ``struct``, ``zipfile``,
``xml.etree`` and ``json`` and judged against closed forms (a box's face normals, the divergence
theorem, a prism's volume), so an inward normal, a swapped min/max or an off-by-one index fails.
"""

from __future__ import annotations

import json
import struct
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

import dqcad

NS = "{http://schemas.microsoft.com/3dmanufacturing/core/2015/02}"
SIZE = (20.0, 10.0, 4.0)  # all sides different: a swapped axis changes the answer
CORNER = (3.0, -2.0, 1.0)


@pytest.fixture(scope="module")
def block():
    """An axis-aligned box, off the origin: every face normal is known exactly."""
    return dqcad.box(SIZE).moved(dqcad.DualQuaternion.from_translation(CORNER))


@pytest.fixture(scope="module")
def holed():
    """A non-convex solid with a through hole (genus 1)."""
    return dqcad.box((20, 10, 5)) - dqcad.cylinder(3, 20, center=True).moved(
        dqcad.DualQuaternion.from_translation((10, 5, 0))
    )


def read_binary_stl(path):
    data = path.read_bytes()
    (count,) = struct.unpack_from("<I", data, 80)
    assert len(data) == 84 + 50 * count
    normals = np.empty((count, 3))
    tri = np.empty((count, 3, 3))
    for i in range(count):
        values = struct.unpack_from("<12fH", data, 84 + 50 * i)
        normals[i] = values[:3]
        tri[i] = np.reshape(values[3:12], (3, 3))
        assert values[12] == 0  # attribute byte count
    return data[:80], normals, tri


def signed_volume(tri: np.ndarray) -> float:
    """Volume enclosed by triangles (m, 3, 3) wound counter-clockwise seen from outside."""
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)


def test_stl_facet_normals_of_a_box_are_its_outward_face_normals(block, tmp_path):
    out = dqcad.export(block, tmp_path / "block.stl")
    header, normals, tri = read_binary_stl(out)
    assert header.startswith(b"binary STL")  # an ASCII reader must not take it for "solid"
    lo = np.asarray(CORNER)
    hi = lo + SIZE
    centre = (lo + hi) / 2
    for n, t in zip(normals, tri, strict=True):
        # The triangle lies on one face: the coordinate shared by its 3 vertices at a bound.
        axis = int(np.flatnonzero(np.ptp(t, axis=0) == 0)[0])
        outward = np.zeros(3)
        outward[axis] = np.sign(t[0, axis] - centre[axis])
        np.testing.assert_allclose(n, outward, atol=1e-6)
    assert len(tri) == 12


def test_stl_normals_agree_with_the_winding_and_point_out(holed, tmp_path):
    out = dqcad.export(holed, tmp_path / "holed.stl")
    _, normals, tri = read_binary_stl(out)
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area2 = np.linalg.norm(cross, axis=1)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-6)
    # The stored normal is the winding's normal (float32 vertices: 1e-4 covers the rounding
    # of the cross product of edges ~10 mm long).
    np.testing.assert_allclose(normals, cross / area2[:, None], atol=1e-4)
    # Divergence theorem with the *stored* normals: V = 1/3 sum A_i (c_i . n_i); inward
    # normals give -V. Tolerance: float32 vertices (relative rounding 6e-8) on a 20 mm part.
    flux = float(np.sum(0.5 * area2 * np.einsum("ij,ij->i", tri.mean(axis=1), normals)) / 3.0)
    assert flux == pytest.approx(holed.volume, rel=1e-5)
    assert signed_volume(tri) == pytest.approx(holed.volume, rel=1e-5)


def load_3mf(path):
    with zipfile.ZipFile(path) as z:
        types = ET.fromstring(z.read("[Content_Types].xml"))
        rels = ET.fromstring(z.read("_rels/.rels"))
        target = rels[0].get("Target").lstrip("/")
        root = ET.fromstring(z.read(target))
    return types, rels, root


def test_3mf_units_indices_and_vertex_order(block, tmp_path):
    out = dqcad.export(block, tmp_path / "block.3mf")
    types, rels, root = load_3mf(out)
    assert root.tag == f"{NS}model"
    assert root.get("unit") == "millimeter"
    extensions = {d.get("Extension"): d.get("ContentType") for d in types}
    assert extensions["model"] == "application/vnd.ms-package.3dmanufacturing-3dmodel+xml"
    assert rels[0].get("Type") == "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"
    obj = root.find(f"{NS}resources/{NS}object")
    assert obj.get("type") == "model"
    assert root.find(f"{NS}build/{NS}item").get("objectid") == obj.get("id")
    mesh = obj.find(f"{NS}mesh")
    v = np.array([[float(e.get(a)) for a in "xyz"] for e in mesh.find(f"{NS}vertices")])
    f = np.array([[int(e.get(a)) for a in ("v1", "v2", "v3")] for e in mesh.find(f"{NS}triangles")])
    # 0-based indices (3MF), every vertex used, none out of range.
    assert f.min() == 0 and f.max() == len(v) - 1
    assert set(np.unique(f)) == set(range(len(v)))
    # Vertices in mm at the box's corners.
    np.testing.assert_allclose(v.min(axis=0), CORNER, atol=1e-9)
    np.testing.assert_allclose(v.max(axis=0), np.add(CORNER, SIZE), atol=1e-9)
    # Counter-clockwise seen from outside (the 3MF rule): positive volume, the box's exactly.
    assert signed_volume(v[f]) == pytest.approx(np.prod(SIZE), rel=1e-12)


def test_obj_is_one_based_and_counter_clockwise(block, tmp_path):
    out = dqcad.export(block, tmp_path / "block.obj")
    v, f = [], []
    for line in out.read_text().splitlines():
        if line.startswith("v "):
            v.append([float(x) for x in line.split()[1:]])
        elif line.startswith("f "):
            f.append([int(x.split("/")[0]) for x in line.split()[1:]])
    v, f = np.array(v), np.array(f)
    assert f.min() == 1 and f.max() == len(v)
    np.testing.assert_allclose(v.min(axis=0), CORNER, atol=1e-9)
    np.testing.assert_allclose(v.max(axis=0), np.add(CORNER, SIZE), atol=1e-9)
    assert signed_volume(v[f - 1]) == pytest.approx(np.prod(SIZE), rel=1e-12)


def read_glb(path):
    data = path.read_bytes()
    magic, version, total = struct.unpack_from("<4sII", data, 0)
    assert (magic, version, total) == (b"glTF", 2, len(data))
    json_length, json_type = struct.unpack_from("<I4s", data, 12)
    assert json_type == b"JSON" and json_length % 4 == 0
    document = json.loads(data[20 : 20 + json_length])
    offset = 20 + json_length
    bin_length, bin_type = struct.unpack_from("<I4s", data, offset)
    assert bin_type == b"BIN\x00" and bin_length % 4 == 0
    assert offset + 8 + bin_length == len(data)
    return document, data[offset + 8 : offset + 8 + bin_length]


def accessor_data(document, binary, index):
    accessor = document["accessors"][index]
    view = document["bufferViews"][accessor["bufferView"]]
    dtype = {5126: "<f4", 5125: "<u4", 5123: "<u2", 5121: "u1"}[accessor["componentType"]]
    width = {"SCALAR": 1, "VEC3": 3}[accessor["type"]]
    start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
    itemsize = np.dtype(dtype).itemsize
    # byteLength is exactly what the accessor reads (tightly packed, no stride).
    assert "byteStride" not in view
    assert view["byteLength"] == accessor["count"] * width * itemsize
    assert view["byteOffset"] % itemsize == 0
    assert view.get("byteOffset", 0) + view["byteLength"] <= len(binary)
    values = np.frombuffer(binary, dtype=dtype, count=accessor["count"] * width, offset=start)
    return accessor, values.reshape(-1, width) if width > 1 else values


@pytest.mark.parametrize("which", ["block", "holed"])
def test_glb_accessors_min_max_indices_and_lengths(which, request, tmp_path):
    body = request.getfixturevalue(which)
    out = dqcad.export(body, tmp_path / f"{which}.glb")
    document, binary = read_glb(out)
    assert document["asset"]["version"] == "2.0"
    # The BIN chunk is the buffer padded to 4 bytes: at most 3 bytes more.
    assert len(binary) - 3 <= document["buffers"][0]["byteLength"] <= len(binary)
    primitive = document["meshes"][0]["primitives"][0]
    assert primitive.get("mode", 4) == 4  # triangles
    position, xyz = accessor_data(document, binary, primitive["attributes"]["POSITION"])
    # min/max must be the data's own per-component bounds (the glTF validator checks this).
    assert position["min"] == xyz.min(axis=0).astype(float).tolist()
    assert position["max"] == xyz.max(axis=0).astype(float).tolist()
    index_accessor, indices = accessor_data(document, binary, primitive["indices"])
    assert index_accessor["type"] == "SCALAR" and index_accessor["count"] % 3 == 0
    assert indices.min() == 0 and indices.max() == position["count"] - 1
    tri = xyz.astype(np.float64)[indices.reshape(-1, 3)]
    assert signed_volume(tri) == pytest.approx(body.volume, rel=1e-5)
    # The node matrix takes mm, Z up to metres, Y up: (x, y, z) -> (x, z, -y) / 1000.
    matrix = np.array(document["nodes"][0]["matrix"]).reshape(4, 4).T  # column-major
    lo, hi = (np.asarray(b) for b in body.bounding_box)
    world = xyz.astype(np.float64) @ matrix[:3, :3].T + matrix[:3, 3]
    np.testing.assert_allclose(
        world.min(axis=0), [lo[0], lo[2], -hi[1]] / np.float64(1000), atol=1e-8
    )
    np.testing.assert_allclose(
        world.max(axis=0), [hi[0], hi[2], -lo[1]] / np.float64(1000), atol=1e-8
    )
    assert np.linalg.det(matrix[:3, :3]) > 0  # a rotation and a scale: winding kept


def test_stl_of_an_asymmetric_sweep_has_the_scaled_extents(tmp_path):
    # A 4 x 2 rectangle at scale (2, 1): the file's vertices span 8 x 2.
    m = np.tile(np.eye(4), (2, 1, 1))
    m[1, 2, 3] = 5.0
    body = dqcad.sweep(dqcad.rect(4, 2), m, scale=(2, 1))
    _, normals, tri = read_binary_stl(dqcad.export(body, tmp_path / "bar.stl"))
    points = tri.reshape(-1, 3)
    np.testing.assert_allclose(np.ptp(points, axis=0), [8.0, 2.0, 5.0], atol=1e-6)
    assert signed_volume(tri) == pytest.approx(8.0 * 2.0 * 5.0, rel=1e-6)
