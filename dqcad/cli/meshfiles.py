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
    on its own). 3MF units are converted to mm; GLB (metres, Y up) to mm, Z up. Every reader
    streams its file and stops at the limits of :mod:`dqcad.limits` (file size, triangles,
    vertices, zip member size and compression ratio) before allocating past them.

    Raises
    ------
    InputError
        When the file cannot be parsed as its suffix says, passes a limit, or has vertices
        with NaN or infinite coordinates.
    """
    import zipfile

    from dqcad.limits import check_limit

    path = Path(path)
    suffix = path.suffix.lower()
    readers = {".stl": _read_stl, ".3mf": _read_3mf, ".obj": _read_obj, ".glb": _read_glb}
    if suffix not in readers:
        raise InputError(f"expected a mesh file ({', '.join(MESH_SUFFIXES)}), got {path}")
    try:
        check_limit("file_bytes", path.stat().st_size, f"reading {path}")
        vertices, faces = readers[suffix](path)
    except InputError:
        raise
    except (OSError, ValueError, KeyError, IndexError, struct.error, zipfile.BadZipFile) as exc:
        raise InputError(f"cannot read {path} as {suffix[1:].upper()}: {exc}") from None
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise InputError(f"{path}: a face refers to a vertex that does not exist")
    _check_finite(path, vertices, faces)
    return vertices, faces


def _check_finite(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    used = vertices[np.unique(faces)] if faces.size else vertices[:0]
    bad = ~np.isfinite(used).all(axis=1)
    if bad.any():
        first = used[np.argmax(bad)]
        raise InputError(
            f"{path}: {int(bad.sum())} of {len(used)} vertices have NaN or infinite "
            f"coordinates (first: ({', '.join(str(float(c)) for c in first)})); the file is "
            "corrupt: export it again from its source"
        )


def _limit_triangles(path: Path, count: int) -> None:
    from dqcad.limits import check_limit

    check_limit("triangles", count, f"reading {path}")


_STL_RECORD = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
_STL_VERTEX = re.compile(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)")
_CHUNK = 1 << 24  # bytes read at a time by the streaming readers


def _read_stl(path: Path) -> tuple[np.ndarray, np.ndarray]:
    size = path.stat().st_size
    with path.open("rb") as stream:
        head = stream.read(84)
        if len(head) == 84:
            (count,) = struct.unpack_from("<I", head, 80)
            if size == 84 + 50 * count:
                _limit_triangles(path, count)
                tri = np.fromfile(stream, dtype=_STL_RECORD, count=count)["v"]
                return _weld(tri.reshape(-1, 3))
        if not head.lstrip().lower().startswith(b"solid"):
            raise InputError(
                f"{path}: neither binary STL (size {size} does not match its triangle count) "
                "nor ASCII STL (no 'solid' header)"
            )
        stream.seek(0)
        chunks: list[np.ndarray] = []
        total, rest = 0, b""
        while True:
            data = stream.read(_CHUNK)
            block = rest + data
            if data:  # keep the last (maybe cut) line for the next block
                cut = block.rfind(b"\n")
                block, rest = (block[: cut + 1], block[cut + 1 :]) if cut >= 0 else (b"", block)
            numbers = _STL_VERTEX.findall(block)
            if numbers:
                chunks.append(np.array(numbers, dtype=np.float32))
                total += len(numbers)
                _limit_triangles(path, total // 3)
            if not data:
                break
    if total % 3:
        raise InputError(f"{path}: ASCII STL has {total} vertices, not a multiple of 3")
    tri = np.concatenate(chunks) if chunks else np.zeros((0, 3), np.float32)
    return _weld(tri.reshape(-1, 3))


def _weld(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from dqcad.measures import weld_float32

    return weld_float32(points)


def _not_obj(path: Path) -> str:
    """Why a file with no vertex or face lines is no OBJ, and what it may be instead."""
    size = path.stat().st_size
    with path.open("rb") as handle:
        head = handle.read(84)
    if size == 0:
        return "the file is empty"
    if len(head) == 84 and size == 84 + 50 * int.from_bytes(head[80:84], "little"):
        return "it is a binary STL (its size matches its header's triangle count); name it .stl"
    if head.lstrip().lower().startswith(b"solid"):
        return "it looks like an ASCII STL (it starts with 'solid'); name it .stl"
    if head.startswith(b"glTF"):
        return "it is a GLB (glTF binary); name it .glb"
    if head.startswith(b"PK"):
        return "it is a zip archive (a 3MF?); name it .3mf"
    return "it has no 'v' (vertex) or 'f' (face) lines"


def _read_obj(path: Path) -> tuple[np.ndarray, np.ndarray]:
    from dqcad.limits import check_limit

    vertices: list[list[float]] = []
    faces: list[list[int]] = []
    with path.open("r", encoding="utf-8", errors="replace") as handle:
        for number, line in enumerate(handle, 1):
            parts = line.split()
            if not parts:
                continue
            where = f"{path}:{number}"
            if parts[0] == "v":
                try:
                    vertex = [float(p) for p in parts[1:4]]
                except ValueError:
                    raise InputError(
                        f"{where}: expected a vertex 'v X Y Z', got {line.strip()[:80]!r}"
                    ) from None
                if len(vertex) != 3:
                    raise InputError(
                        f"{where}: expected 3 coordinates after 'v', got {len(vertex)}"
                    )
                vertices.append(vertex)
                if len(vertices) % 65536 == 0:
                    check_limit("vertices", len(vertices), f"reading {path}")
            elif parts[0] == "f":
                try:
                    index = [int(p.split("/")[0]) for p in parts[1:]]
                except ValueError:
                    raise InputError(f"{where}: bad face line {line.strip()[:80]!r}") from None
                if len(index) < 3 or 0 in index:
                    raise InputError(
                        f"{where}: expected a face of 3 or more 1-based vertex indices, got "
                        f"{line.strip()[:80]!r}"
                    )
                if any(abs(i) > len(vertices) for i in index):
                    raise InputError(
                        f"{where}: a face refers to vertex {max(index, key=abs)}, a vertex that "
                        f"does not exist ({len(vertices):,} come before it); the file is damaged"
                    )
                index = [i - 1 if i > 0 else len(vertices) + i for i in index]
                faces.extend([index[0], index[k], index[k + 1]] for k in range(1, len(index) - 1))
                if len(faces) % 65536 < len(index):
                    _limit_triangles(path, len(faces))
    if not vertices and not faces:
        raise InputError(f"{path} is not an OBJ file: {_not_obj(path)}")
    check_limit("vertices", len(vertices), f"reading {path}")
    _limit_triangles(path, len(faces))
    return np.array(vertices, dtype=np.float64).reshape(-1, 3), np.array(
        faces, dtype=np.int64
    ).reshape(-1, 3)


def _zip_member(path: Path, archive, name: str):
    """Open a zip member for streaming after checking its size and compression ratio."""
    from dqcad.limits import check_limit, get_limits

    info = archive.getinfo(name)
    what = f"reading {path} (member {name})"
    check_limit("zip_member_bytes", info.file_size, what)
    ratio = info.file_size / max(info.compress_size, 1)
    if info.file_size > 1 << 20 and ratio > get_limits().zip_ratio:
        raise InputError(
            f"{what}: {info.file_size:,} bytes compressed {ratio:.0f}:1, past the limit of "
            f"{get_limits().zip_ratio:g}:1 (a zip bomb, not a model); if the file is genuine, "
            "raise it with DQCAD_LIMITS=zip_ratio=..."
        )
    limit = min(get_limits().zip_member_bytes, max(info.compress_size, 1) * get_limits().zip_ratio)
    return _Bounded(archive.open(name), int(max(limit, 1 << 20)), what)


class _Bounded:
    """A read-only stream that raises once more than ``limit`` bytes came out."""

    def __init__(self, stream, limit: int, what: str) -> None:
        self.stream, self.limit, self.what, self.count = stream, limit, what, 0

    def read(self, size: int = -1) -> bytes:
        data = self.stream.read(_CHUNK if size is None or size < 0 else min(size, _CHUNK))
        self.count += len(data)
        if self.count > self.limit:
            raise InputError(
                f"{self.what}: more than {self.limit:,} bytes uncompressed, past the size its "
                "header declares or the zip limits: the archive is corrupt or a zip bomb"
            )
        return data

    def close(self) -> None:
        self.stream.close()


def _read_3mf(path: Path) -> tuple[np.ndarray, np.ndarray]:
    import zipfile
    from xml.etree import ElementTree

    from dqcad.limits import check_limit

    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
        check_limit("zip_members", len(names), f"reading {path}")
        model_name = next(
            (n for n in names if n.lower() == "3d/3dmodel.model"),
            next((n for n in names if n.lower().endswith(".model")), None),
        )
        if model_name is None:
            raise InputError(f"{path}: no 3D model part (3D/3dmodel.model) in the archive")
        stream = _zip_member(path, archive, model_name)
        try:
            root = _parse_3mf_xml(path, model_name, stream, ElementTree)
        finally:
            stream.close()
    ns = root.tag[: root.tag.index("}") + 1] if root.tag.startswith("{") else ""
    unit = _3MF_UNITS.get(root.get("unit", "millimeter"), 1.0)
    meshes: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    components: dict[str, list[tuple[str, np.ndarray]]] = {}
    for obj in root.iter(f"{ns}object"):
        oid = obj.get("id", "")
        mesh = obj.find(f"{ns}mesh")
        if mesh is not None:
            meshes[oid] = _3mf_mesh(path, oid, mesh, ns)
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
        if oid not in meshes and oid not in components:
            raise InputError(
                f"{path}: the 3MF refers to object {oid!r}, which it does not define; the file "
                "is damaged: export it again"
            )
        if oid in meshes:
            v, f = meshes[oid]
            parts.append((v @ matrix[:3, :3].T + matrix[:3, 3], f))
            _limit_triangles(path, sum(len(p[1]) for p in parts))
        for child, m in components.get(oid, []):
            place(child, matrix @ m, depth + 1)

    build = root.find(f"{ns}build")
    items = list(build.iter(f"{ns}item")) if build is not None else []
    if not items:
        raise InputError(f"{path}: the 3MF build has no items")
    for item in items:
        place(item.get("objectid", ""), _3mf_transform(item.get("transform")))
    return _stack(parts, unit)


def _parse_3mf_xml(path: Path, member: str, stream, ElementTree):
    """Parse the model XML incrementally (bounded input), counting the mesh elements."""
    parser = ElementTree.XMLPullParser(events=("end",))
    elements, last = 0, None
    try:
        while True:
            data = stream.read(_CHUNK)
            if not data:
                break
            parser.feed(data)
            for _, element in parser.read_events():
                elements += 1
                last = element
            _limit_triangles(path, elements // 2)  # a triangle or a vertex per element
        parser.close()
        for _, element in parser.read_events():
            last = element
    except ElementTree.ParseError as exc:
        line, column = exc.position
        raise InputError(
            f"{path}: malformed XML in {member} at line {line}, column {column + 1} "
            f"({exc}); the file is damaged: export it again"
        ) from None
    if last is None:
        raise InputError(f"{path}: {member} is empty; expected a 3MF <model> document")
    return last


def _3mf_mesh(path: Path, oid: str, mesh, ns: str) -> tuple[np.ndarray, np.ndarray]:
    try:
        v = [
            (float(e.attrib["x"]), float(e.attrib["y"]), float(e.attrib["z"]))
            for e in mesh.iter(f"{ns}vertex")
        ]
        f = [
            (int(e.attrib["v1"]), int(e.attrib["v2"]), int(e.attrib["v3"]))
            for e in mesh.iter(f"{ns}triangle")
        ]
    except KeyError as exc:
        raise InputError(
            f"{path}: object {oid!r} has a vertex or triangle without its {exc} attribute"
        ) from None
    except ValueError as exc:
        raise InputError(f"{path}: object {oid!r} has a bad number ({exc})") from None
    return (
        np.array(v, dtype=np.float64).reshape(-1, 3),
        np.array(f, dtype=np.int64).reshape(-1, 3),
    )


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
        scale = float(np.abs(m[:3, :3]).max())
        if np.isfinite(m).all() and not abs(float(np.linalg.det(m[:3, :3]))) > 1e-12 * scale**3:
            raise InputError(
                f"expected an invertible 3MF transform, got {text!r}: it flattens the object"
            )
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

    data = path.read_bytes()  # bounded by the file_bytes limit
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
