"""Reading mesh files (STL, 3MF, OBJ, GLB) and measuring triangle meshes with numpy alone."""

from __future__ import annotations

import re
import struct
from pathlib import Path

import numpy as np

from dqcad.errors import InputError

MESH_SUFFIXES = (".stl", ".3mf", ".obj", ".glb")
_3MF_UNITS = {
    "micron": 0.001,
    "millimeter": 1.0,
    "centimeter": 10.0,
    "inch": 25.4,
    "foot": 304.8,
    "meter": 1000.0,
}


def read_mesh(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a mesh file into ``(vertices (n, 3) float64 mm, faces (m, 3) int64)``.

    STL vertices are welded where their coordinates are identical (STL stores each triangle
    on its own). 3MF units are converted to mm; GLB (metres, Y up) to mm, Z up.

    Raises
    ------
    InputError
        When the file cannot be parsed as its suffix says.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    readers = {".stl": _read_stl, ".3mf": _read_3mf, ".obj": _read_obj, ".glb": _read_glb}
    if suffix not in readers:
        raise InputError(f"expected a mesh file ({', '.join(MESH_SUFFIXES)}), got {path}")
    import zipfile

    try:
        vertices, faces = readers[suffix](path)
    except InputError:
        raise
    except (OSError, ValueError, KeyError, IndexError, struct.error, zipfile.BadZipFile) as exc:
        raise InputError(f"cannot read {path} as {suffix[1:].upper()}: {exc}") from None
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise InputError(f"{path}: a face refers to a vertex that does not exist")
    return vertices, faces


def _read_stl(path: Path) -> tuple[np.ndarray, np.ndarray]:
    data = path.read_bytes()
    if len(data) >= 84:
        (count,) = struct.unpack_from("<I", data, 80)
        if len(data) == 84 + 50 * count:
            record = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
            tri = np.frombuffer(data, dtype=record, count=count, offset=84)["v"]
            return _weld(tri.reshape(-1, 3))
    text = data.decode("ascii", errors="replace")
    if not text.lstrip().lower().startswith("solid"):
        raise InputError(
            f"{path}: neither binary STL (size {len(data)} does not match its triangle count) "
            "nor ASCII STL (no 'solid' header)"
        )
    numbers = re.findall(r"vertex\s+(\S+)\s+(\S+)\s+(\S+)", text)
    if len(numbers) % 3:
        raise InputError(f"{path}: ASCII STL has {len(numbers)} vertices, not a multiple of 3")
    tri = np.array(numbers, dtype=np.float32).reshape(-1, 3)
    return _weld(tri)


def _weld(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    points = np.ascontiguousarray(points, dtype=np.float32) + np.float32(0.0)  # -0.0 -> 0.0
    rows = points.view(np.dtype((np.void, 12))).ravel()
    _, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
    return points[first].astype(np.float64), inverse.reshape(-1, 3).astype(np.int64)


def _read_obj(path: Path) -> tuple[np.ndarray, np.ndarray]:
    vertices: list[list[float]] = []
    faces: list[list[int]] = []
    with path.open("r", encoding="utf-8", errors="replace") as handle:
        for number, line in enumerate(handle, 1):
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                vertices.append([float(p) for p in parts[1:4]])
            elif parts[0] == "f":
                try:
                    index = [int(p.split("/")[0]) for p in parts[1:]]
                except ValueError:
                    raise InputError(f"{path}:{number}: bad face line {line.strip()!r}") from None
                index = [i - 1 if i > 0 else len(vertices) + i for i in index]
                faces.extend([index[0], index[k], index[k + 1]] for k in range(1, len(index) - 1))
    return np.array(vertices, dtype=np.float64).reshape(-1, 3), np.array(
        faces, dtype=np.int64
    ).reshape(-1, 3)


def _read_3mf(path: Path) -> tuple[np.ndarray, np.ndarray]:
    import zipfile
    from xml.etree import ElementTree

    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
        model_name = next(
            (n for n in names if n.lower() == "3d/3dmodel.model"),
            next((n for n in names if n.lower().endswith(".model")), None),
        )
        if model_name is None:
            raise InputError(f"{path}: no 3D model part (3D/3dmodel.model) in the archive")
        root = ElementTree.fromstring(archive.read(model_name))
    ns = root.tag[: root.tag.index("}") + 1] if root.tag.startswith("{") else ""
    unit = _3MF_UNITS.get(root.get("unit", "millimeter"), 1.0)
    meshes: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    components: dict[str, list[tuple[str, np.ndarray]]] = {}
    for obj in root.iter(f"{ns}object"):
        oid = obj.get("id", "")
        mesh = obj.find(f"{ns}mesh")
        if mesh is not None:
            v = [
                (float(e.get("x")), float(e.get("y")), float(e.get("z")))  # type: ignore[arg-type]
                for e in mesh.iter(f"{ns}vertex")
            ]
            f = [
                (int(e.get("v1")), int(e.get("v2")), int(e.get("v3")))  # type: ignore[arg-type]
                for e in mesh.iter(f"{ns}triangle")
            ]
            meshes[oid] = (
                np.array(v, dtype=np.float64).reshape(-1, 3),
                np.array(f, dtype=np.int64).reshape(-1, 3),
            )
        comps = obj.find(f"{ns}components")
        if comps is not None:
            components[oid] = [
                (c.get("objectid", ""), _3mf_transform(c.get("transform")))
                for c in comps.iter(f"{ns}component")
            ]
    parts: list[tuple[np.ndarray, np.ndarray]] = []

    def place(oid: str, matrix: np.ndarray, depth: int = 0) -> None:
        if depth > 32:
            raise InputError(f"{path}: 3MF components nest too deep (a cycle?)")
        if oid in meshes:
            v, f = meshes[oid]
            parts.append((v @ matrix[:3, :3].T + matrix[:3, 3], f))
        for child, m in components.get(oid, []):
            place(child, matrix @ m, depth + 1)

    build = root.find(f"{ns}build")
    items = list(build.iter(f"{ns}item")) if build is not None else []
    if not items:
        raise InputError(f"{path}: the 3MF build has no items")
    for item in items:
        place(item.get("objectid", ""), _3mf_transform(item.get("transform")))
    return _stack(parts, unit)


def _3mf_transform(text: str | None) -> np.ndarray:
    m = np.eye(4)
    if text:
        values = [float(v) for v in text.split()]
        if len(values) != 12:
            raise InputError(f"expected 12 numbers in a 3MF transform, got {len(values)}")
        # 3MF row-vector convention: p' = p M with M rows m00 m01 m02 / ... / m30 m31 m32
        rows = np.array(values).reshape(4, 3)
        m[:3, :3] = rows[:3].T
        m[:3, 3] = rows[3]
    return m


def _stack(parts: list[tuple[np.ndarray, np.ndarray]], unit: float = 1.0):
    vertices, faces, offset = [], [], 0
    for v, f in parts:
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    if not vertices:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    return np.concatenate(vertices) * unit, np.concatenate(faces)


def _read_glb(path: Path) -> tuple[np.ndarray, np.ndarray]:
    # A complete glTF reader (node trees, sparse accessors, draco) is trimesh's job; it is
    # imported only here, so every other command stays free of it.
    import json

    data = path.read_bytes()
    magic, version, _ = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF":
        raise InputError(f"{path}: not a binary glTF file (no glTF magic)")
    length, kind = struct.unpack_from("<I4s", data, 12)
    if kind != b"JSON":
        raise InputError(f"{path}: first GLB chunk is not JSON")
    json.loads(data[20 : 20 + length])
    try:
        import trimesh
    except ImportError:
        raise InputError("reading .glb needs trimesh: pip install trimesh") from None
    mesh = trimesh.load(str(path), force="mesh", process=False)
    metres = np.asarray(mesh.vertices, dtype=np.float64)
    # glTF is metres, Y up; dqcad reports mm, Z up: (x, y, z) -> 1000 (x, -z, y)
    vertices = 1000.0 * np.stack([metres[:, 0], -metres[:, 2], metres[:, 1]], axis=1)
    points = vertices[np.asarray(mesh.faces, dtype=np.int64)].reshape(-1, 3)
    # weld in float32 as for STL: glTF meshes are often split per attribute seam
    return _weld(points)
