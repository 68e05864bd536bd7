"""Write a Body to a file chosen by suffix (STL, 3MF, OBJ, GLB, STEP, BREP), atomically.

Every write goes through :func:`dqcad.files.atomic_path`.
"""

from __future__ import annotations

import errno
import functools
import importlib
import io
import os
import struct
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from dqcad.errors import (
    DqcadError,
    ExportError,
    GeometryError,
    InputError,
    MissingDependencyError,
)
from dqcad.files import atomic_path, shown_name

__all__ = ["export", "glb_bytes", "mesh_formats", "supported_suffixes"]


_STL_RECORD = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])
#: Records the STL writer fills and writes at a time (a buffer that stays in cache).
_STL_BLOCK = 16384


def _write_stl(
    vertices: np.ndarray,
    faces: np.ndarray,
    stream: io.BufferedWriter,
    normals: np.ndarray | None = None,
) -> None:
    # float32 (the format's precision): this is the hot path of every print. The normals come
    # from the export judgement (float64 at the stored positions) or are computed here
    # coordinate-major. One block of records is filled in place through a byte view and
    # written from its buffer, then reused for the next: no file-sized array (a 2048-frame
    # sweep's 13 MB were a quarter of its fresh pages).
    points = np.ascontiguousarray(vertices, dtype="<f4")
    unit = _stl_normals(points, faces) if normals is None else normals
    header = b"binary STL written by dqcad; units: mm".ljust(80, b" ")
    stream.write(header)
    stream.write(struct.pack("<I", len(faces)))
    data = np.zeros(min(len(faces), _STL_BLOCK), dtype=_STL_RECORD)  # attribute bytes stay 0
    record = data.view(np.uint8).reshape(-1, _STL_RECORD.itemsize)
    for start in range(0, len(faces), _STL_BLOCK):
        block = faces[start : start + _STL_BLOCK]
        size = len(block)
        data["normal"][:size] = unit[:, start : start + size].T
        tri = points.take(block, axis=0)  # (size, 3 corners, 3)
        record[:size, 12:48] = tri.view(np.uint8).reshape(-1, 36)
        stream.write(memoryview(record[:size]))


def _stl_normals(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit normals ``(3, m)`` of the stored (float32) triangles, zero for a triangle of no area."""
    from dqcad.measures import triangle_geometry  # with the judge, not at `import dqcad`

    return triangle_geometry(points, faces, normals=True)[3]


def _write_obj(vertices: np.ndarray, faces: np.ndarray, stream: io.BufferedWriter) -> None:
    text = ["# written by dqcad; units: mm\n"]
    text.append(("v %.9g %.9g %.9g\n" * len(vertices)) % tuple(vertices.ravel()))
    text.append(("f %d %d %d\n" * len(faces)) % tuple((faces + 1).ravel()))
    stream.write("".join(text).encode("ascii"))


_CONTENT_TYPES = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
    '<Default Extension="rels" '
    'ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
    '<Default Extension="model" '
    'ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>'
    "</Types>"
)
_RELS = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
    '<Relationship Target="/3D/3dmodel.model" Id="rel0" '
    'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>'
    "</Relationships>"
)


def _write_3mf(vertices: np.ndarray, faces: np.ndarray, stream: io.BufferedWriter) -> None:
    import zipfile  # here, not at the top: the STL path should not pay for it

    # 3MF requires every object to be a closed oriented manifold; the unit attribute carries mm.
    model = "".join(
        [
            '<?xml version="1.0" encoding="UTF-8"?>\n',
            '<model unit="millimeter" xml:lang="en-US" '
            'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">\n',
            '<metadata name="Application">dqcad</metadata>\n',
            '<resources>\n<object id="1" type="model">\n<mesh>\n<vertices>\n',
            ('<vertex x="%.9g" y="%.9g" z="%.9g"/>\n' * len(vertices)) % tuple(vertices.ravel()),
            "</vertices>\n<triangles>\n",
            ('<triangle v1="%d" v2="%d" v3="%d"/>\n' * len(faces)) % tuple(faces.ravel()),
            "</triangles>\n</mesh>\n</object>\n</resources>\n",
            '<build>\n<item objectid="1"/>\n</build>\n</model>\n',
        ]
    )
    with zipfile.ZipFile(stream, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("[Content_Types].xml", _CONTENT_TYPES)
        archive.writestr("_rels/.rels", _RELS)
        archive.writestr("3D/3dmodel.model", model)


def glb_bytes(
    vertices: np.ndarray,
    faces: np.ndarray,
    normals: np.ndarray | None = None,
    *,
    generator: str = "dqcad",
    name: str = "dqcad body (mm, Z up)",
) -> bytes:
    """The mesh as one binary glTF 2.0 file (GLB), optionally with vertex normals.

    glTF is metres and +Y up; the mesh stays in mm, Z up, and the node's matrix converts
    (x, y, z) mm -> (x, z, -y) m so viewers show the part upright at its true size.

    Parameters
    ----------
    vertices : (n, 3) float
        Vertex positions in mm, stored as little-endian float32.
    faces : (m, 3) int
        Triangles as vertex indices, stored as little-endian uint32.
    normals : (n, 3) float, optional
        Unit vertex normals, stored as the ``NORMAL`` attribute; omitted when None.
    generator : str
        The ``asset.generator`` string.
    name : str
        The node's name.

    Returns
    -------
    bytes
        The GLB: header, JSON chunk, binary chunk (each chunk padded to 4 bytes).
    """
    import json

    positions = np.ascontiguousarray(vertices, dtype="<f4")
    chunks = [positions.tobytes()]
    targets = [34962]
    attributes = {"POSITION": 0}
    accessors: list[dict[str, Any]] = [
        {
            "bufferView": 0,
            "componentType": 5126,
            "count": len(positions),
            "type": "VEC3",
            "min": positions.min(axis=0).astype(float).tolist(),
            "max": positions.max(axis=0).astype(float).tolist(),
        }
    ]
    if normals is not None:
        chunks.append(np.ascontiguousarray(normals, dtype="<f4").tobytes())
        targets.append(34962)
        attributes["NORMAL"] = 1
        accessors.append(
            {"bufferView": 1, "componentType": 5126, "count": len(positions), "type": "VEC3"}
        )
    chunks.append(np.ascontiguousarray(faces, dtype="<u4").tobytes())
    targets.append(34963)
    accessors.append(
        {
            "bufferView": len(accessors),
            "componentType": 5125,
            "count": int(np.size(faces)),
            "type": "SCALAR",
        }
    )
    views, offset = [], 0
    for data, target in zip(chunks, targets, strict=True):
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(data), "target": target})
        offset += len(data)
    binary = b"".join(chunks)
    binary += b"\x00" * (-len(binary) % 4)
    s = 0.001
    matrix = [s, 0, 0, 0, 0, 0, -s, 0, 0, s, 0, 0, 0, 0, 0, 1]  # column-major
    document = {
        "asset": {"version": "2.0", "generator": generator},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "matrix": matrix, "name": name}],
        "meshes": [
            {"primitives": [{"attributes": attributes, "indices": len(accessors) - 1, "mode": 4}]}
        ],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(binary)}],
    }
    text = json.dumps(document, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return b"".join(
        [
            struct.pack("<4sII", b"glTF", 2, total),
            struct.pack("<I4s", len(text), b"JSON"),
            text,
            struct.pack("<I4s", len(binary), b"BIN\x00"),
            binary,
        ]
    )


def _write_glb(vertices: np.ndarray, faces: np.ndarray, stream: io.BufferedWriter) -> None:
    stream.write(glb_bytes(vertices, faces))


#: Mesh writers by suffix: each takes (vertices (n, 3), faces (m, 3), binary stream).
mesh_formats: dict[str, Callable[[np.ndarray, np.ndarray, io.BufferedWriter], None]] = {
    ".stl": _write_stl,
    ".3mf": _write_3mf,
    ".obj": _write_obj,
    ".glb": _write_glb,
}

#: B-rep formats: suffix -> name of the writer function in dqcad.kernels.brep.
brep_formats: dict[str, str] = {".step": "write_step", ".stp": "write_step", ".brep": "write_brep"}


def _unpinched(
    vertices: np.ndarray, faces: np.ndarray, float32: bool, where: str, refused: GeometryError
) -> tuple[np.ndarray, np.ndarray, None]:
    """The mesh to store when, welded as a reader welds it, it is refused: one more try.

    Where the surface touches itself in a point (two vertices at one position, apart in the
    mesh, as a Boolean of faces that meet exactly can leave), welding pinches it. Collapsing
    the edges shorter than 1e-9 of the part's reach (far below float32's 6e-8, above a
    Boolean's float64 noise) removes the pinch; the result is judged again, and kept only if
    it is a valid solid whose surface moved by no more than that length.
    Otherwise ``refused`` is raised.
    """
    from dqcad.kernels.mesh import collapsed_short_edges
    from dqcad.measures import judge_stored, measure_mesh

    reach = float(np.abs(vertices).max()) if len(vertices) else 0.0
    if not np.isfinite(reach) or not measure_mesh(vertices, faces)["valid"]:
        raise refused
    try:
        v, f = collapsed_short_edges(vertices, faces, 1e-9 * max(reach, 1.0))
        _, _, (v, f) = judge_stored(v, f, float32, where)
    except DqcadError:
        raise refused from None
    return v, f, None


def supported_suffixes() -> list[str]:
    """Return the file suffixes :func:`export` understands.

    Returns
    -------
    list of str
        Sorted, with the dot: ``[".3mf", ".brep", ".glb", ...]``.
    """
    return sorted([*mesh_formats, *brep_formats])


def export(
    body: Any,
    path: str | os.PathLike[str],
    tolerance: float | None = None,
    *,
    format: str | None = None,
) -> Path:
    """Write ``body`` to ``path``; the suffix picks the format and the kernel.

    ``.stl`` (binary), ``.3mf`` (mm units), ``.obj`` and ``.glb`` come from the mesh kernel
    (manifold3d); ``.step``/``.stp`` and ``.brep`` from the B-rep kernel (build123d, installed
    with ``pip install dqcad[step]``). The body is evaluated before the file is opened and the
    file is written to a temporary name in the same directory, then renamed: a failure leaves an
    existing file untouched and no partial file behind.

    Parameters
    ----------
    body : Body
        The solid to write.
    path : str or os.PathLike
        Target file; its directory must exist.
    tolerance : float, optional
        Chordal tolerance (mm) for the B-rep writers; the mesh formats use the body's own
        sampling.
    format : str, optional
        The format as a suffix (``".stl"``, ``"step"``, ...) when ``path``'s own suffix is not
        it (e.g. a temporary file of :func:`dqcad.files.atomic_paths`).

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ExportError
        Unknown suffix, missing directory or a failed write.
    MissingDependencyError
        A STEP/BREP export without build123d installed.
    GeometryError
        A mesh format whose mesh, as stored, would not be a valid closed solid (the same
        judgement as ``dqcad info``; see :func:`dqcad.measures.check_exportable`).

    Examples
    --------
    >>> import dqcad
    >>> dqcad.export(dqcad.box(10), "cube.3mf").name
    'cube.3mf'
    """
    from dqcad.bodies import Body

    if not isinstance(body, Body):
        raise InputError(f"expected a dqcad Body to export, got {type(body).__name__}")
    try:
        target = Path(os.fspath(path))
    except TypeError:
        raise InputError(f"expected a file path to export to, got {path!r}") from None
    if "\0" in str(target):
        raise ExportError(f"cannot write {str(target)!r}: a file name cannot contain NUL")
    given = target.suffix if format is None else "." + str(format).lower().lstrip(".")
    suffix = given.lower()
    if suffix not in mesh_formats and suffix not in brep_formats:
        got = repr(given) if given not in ("", ".") else "no suffix"
        raise ExportError(
            f"expected a file suffix among {', '.join(supported_suffixes())}, "
            f"got {got} in {str(target)!r}"
        )
    if target.is_dir():
        raise ExportError(f"expected a file path, got the directory {str(target)!r}")
    if tolerance is not None:
        from dqcad.tolerances import check_tolerance

        tolerance = check_tolerance(tolerance, "the B-rep tolerance")
    shown = shown_name(target)  # the user's file, also when we write its temporary

    if suffix in mesh_formats:
        from dqcad.kernels.mesh import known_edge_defects
        from dqcad.measures import judge_stored

        vertices, faces = body._cached_triangles()
        float32 = suffix in (".stl", ".glb", ".3mf")
        edges = known_edge_defects(body, faces)
        try:
            _, normals, (vertices, faces) = judge_stored(
                vertices, faces, float32, shown, edges=edges
            )
        except GeometryError as refused:
            vertices, faces, normals = _unpinched(vertices, faces, float32, shown, refused)
        writer = mesh_formats[suffix]
        if suffix == ".stl" and normals is not None:  # the judgement's normals, in float64
            writer = functools.partial(_write_stl, normals=normals)
        try:
            with atomic_path(target) as temp, open(temp, "wb") as stream:
                writer(vertices, faces, stream)
        except DqcadError:
            raise
        except OSError as exc:
            raise ExportError(f"could not write {shown!r}: {_why(exc, target)}") from exc
        return target

    try:
        brep = importlib.import_module("dqcad.kernels.brep")
    except ImportError as exc:
        raise MissingDependencyError(
            f"writing {suffix} needs build123d: pip install dqcad[step] ({exc})"
        ) from exc
    write = getattr(brep, brep_formats[suffix])
    try:
        with atomic_path(target) as temp:
            try:
                write(body, temp, tolerance=tolerance)
            except ExportError as exc:  # the kernel names the temporary: name the target
                full = _full_disk(target)
                text = str(exc).replace(str(temp), shown) + (f"; {full}" if full else "")
                raise ExportError(text) from exc
    except DqcadError:
        raise
    except ModuleNotFoundError as exc:
        raise MissingDependencyError(
            f"writing {suffix} needs build123d: pip install dqcad[step] ({exc})"
        ) from exc
    except OSError as exc:
        raise ExportError(f"could not write {shown!r}: {_why(exc, target)}") from exc
    return target


#: Free bytes below which a failed write is put down to a full disk.
_LOW_SPACE = 1 << 20


def _full_disk(target: Path) -> str:
    """A hint when the file system of ``target`` is (nearly) full, else ``""``."""
    import shutil  # only on a failed write: the STL path does not load it

    try:
        free = shutil.disk_usage(target.parent).free
    except OSError:
        return ""
    if free >= _LOW_SPACE:
        return ""
    return (
        f"the disk holding {str(target.parent)!r} may be full ({free:,} bytes free): "
        "check free space (df -h) and write again"
    )


def _why(exc: OSError, target: Path) -> str:
    """An OSError in words, with the full-disk hint for ENOSPC/EDQUOT or a nearly full disk."""
    text = exc.strerror or str(exc)
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return f"{text}: the disk is full; check free space (df -h) and write again"
    full = _full_disk(target)
    return f"{text}; {full}" if full else text
