"""Measures of a triangle mesh (volume, area, bounds, closedness, orientation, overlaps).

:func:`measure_mesh` is dqcad's one validity predicate for meshes: ``dqcad info`` judges files
with it and the build pipeline judges every mesh it exports with it. Edges and orientation are
counted with numpy; a mesh of several closed shells is also checked for shells that overlap or
nest with the wrong orientation (a cube inside a cube, two cubes crossing), which no edge count
can see, with manifold3d's exact booleans on the shells.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

__all__ = [
    "check_exportable",
    "edge_defects",
    "judge_stored",
    "measure_mesh",
    "self_intersections",
    "signed_volume",
    "surface_area",
    "triangle_geometry",
    "weld_float32",
]


def weld_float32(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Round triangle corners to float32 and weld identical ones, as STL/GLB readers see them.

    Parameters
    ----------
    points : array_like, shape (3m, 3)
        The corners of m triangles, three rows each, mm.

    Returns
    -------
    vertices : ndarray, shape (n, 3), float64
        The distinct float32 positions.
    faces : ndarray, shape (m, 3), int64
        Indices into ``vertices``.
    """
    points = np.ascontiguousarray(points, dtype=np.float32) + np.float32(0.0)  # -0.0 -> 0.0
    if len(points) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    bits = points.view(np.uint32)
    order = np.argsort(_row_hash(bits))
    ranked = bits[order]
    same = (ranked[1:] == ranked[:-1]).all(axis=1)
    hashes = _row_hash(ranked)
    if not np.array_equal(same, hashes[1:] == hashes[:-1]):  # two rows share a hash: rare
        rows = points.view(np.dtype((np.void, 12))).ravel()
        _, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
        return points[first].astype(np.float64), inverse.reshape(-1, 3).astype(np.int64)
    new = np.empty(len(order), dtype=bool)
    new[0] = True
    np.logical_not(same, out=new[1:])
    inverse = np.empty(len(order), dtype=np.int64)
    inverse[order] = np.cumsum(new) - 1
    return points[order[new]].astype(np.float64), inverse.reshape(-1, 3)


def _row_hash(bits: np.ndarray) -> np.ndarray:
    """A 64-bit hash of each row of an (N, 3) uint32 array (equal rows, equal hashes)."""
    wide = bits.astype(np.uint64)
    h = (wide[:, 0] << np.uint64(32)) | wide[:, 1]
    h *= np.uint64(0x9E3779B97F4A7C15)
    h ^= h >> np.uint64(29)
    h += wide[:, 2] * np.uint64(0xC2B2AE3D27D4EB4F)
    h ^= h >> np.uint64(32)
    return h


def _rows_distinct(points: np.ndarray) -> bool:
    """True when no two rows of an (N, 3) float32 array are equal bit for bit (False: maybe)."""
    hashes = np.sort(_row_hash(np.ascontiguousarray(points).view(np.uint32)))
    return not (hashes[1:] == hashes[:-1]).any()


def _problems(m: dict[str, Any]) -> list[str]:
    """The reasons a measured mesh is not a valid solid, in words."""
    texts = (
        ("nonfinite_vertices", "vertices with NaN or infinite coordinates"),
        ("boundary_edges", "open (boundary) edges"),
        ("non_manifold_edges", "non-manifold edges (shared by more than two triangles)"),
        ("misoriented_edges", "edges with inconsistent winding"),
        ("degenerate_triangles", "degenerate triangles"),
        ("overlapping_shells", "overlapping or wrongly nested shells"),
        ("self_intersections", "pairs of triangles that cross (the surface passes through itself)"),
    )
    out = [f"{m[key]} {text}" for key, text in texts if m.get(key)]
    if m["triangles"] == 0:
        out.append("no triangles")
    elif not out and m["volume"] <= 0:
        out.append(f"volume {m['volume']:.6g} mm^3 (inside out or empty)")
    return out


def check_exportable(
    vertices: np.ndarray,
    faces: np.ndarray,
    float32: bool,
    where: str,
    *,
    edges: dict[str, int] | None = None,
) -> dict[str, Any]:
    """Judge a mesh as a file will store it, with :func:`measure_mesh`; raise when not a solid.

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        Vertex positions, mm.
    faces : array_like of int, shape (m, 3)
        Triangles.
    float32 : bool
        The format is read as float32 (STL, GLB, and 3MF by slicers): judge the mesh after
        rounding and welding as a reader does, and refuse when rounding merges vertices.
        Otherwise vertices at one position are joined before judging (as slicers do), so
        two solids touching along an edge are refused in every format.
    where : str
        The file, for messages.
    edges : dict, optional
        :func:`edge_defects` of ``faces`` when the caller has counted them already (the mesh
        kernel's direct meshes); used when the stored mesh keeps these faces (float32 rounding
        merges no vertices), counted here otherwise.

    Returns
    -------
    dict
        The measures of the stored mesh (see :func:`measure_mesh`).

    Raises
    ------
    GeometryError
        When the stored mesh would not be a valid closed solid; the message says why and,
        for coordinates too far from the origin for float32, the range and the fix.
    """
    return judge_stored(vertices, faces, float32, where, edges=edges)[0]


def judge_stored(
    vertices: np.ndarray,
    faces: np.ndarray,
    float32: bool,
    where: str,
    *,
    edges: dict[str, int] | None = None,
) -> tuple[dict[str, Any], np.ndarray | None]:
    """:func:`check_exportable`, also handing back the stored triangles' unit normals.

    Parameters
    ----------
    vertices, faces, float32, where, edges
        As for :func:`check_exportable`.

    Returns
    -------
    measures : dict
        As :func:`check_exportable` returns them.
    normals : ndarray, shape (3, m), float64, or None
        Unit normals of ``faces`` at the stored (float32) positions, computed in float64 on
        the way (zero for a triangle of no area); None unless float32 rounding merged no
        vertex, so that the stored triangles are ``faces`` themselves.

    Raises
    ------
    GeometryError
        As :func:`check_exportable`.
    """
    from dqcad.errors import GeometryError

    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    if float32 and len(faces):
        used = _used(faces, len(vertices))
        rounded = vertices.astype(np.float32)
        rounded += np.float32(0.0)  # -0.0 -> 0.0
        kept = rounded if len(used) == len(rounded) else rounded[used]
        if _rows_distinct(kept):  # the common case: rounding merges nothing
            # The stored mesh is this one with float32 corners: same triangles, same edges.
            out: dict[str, Any] = {"triangles": int(len(faces)), "vertices": int(len(used))}
            normals: dict[str, np.ndarray] = {}
            with np.errstate(invalid="ignore", over="ignore"):
                m = _measure(rounded.astype(np.float64), faces, out, used, edges, normals)
            if not m["valid"]:
                raise GeometryError(
                    f"cannot write {where}: the mesh is not a valid closed solid "
                    f"({', '.join(_problems(m))}); as written, 'dqcad info' would reject it"
                )
            return m, normals["unit"]
        stored, stored_faces = weld_float32(vertices[faces].reshape(-1, 3))
        distinct = len(used)
        if len(stored) < distinct:  # some merged: were they distinct positions before?
            rows = np.ascontiguousarray(vertices[used]) + 0.0  # -0.0 -> 0.0
            distinct = len(np.unique(rows.view(np.dtype((np.void, 24))).ravel()))
        if len(stored) < distinct:
            reach = float(np.abs(vertices).max())
            step = float(np.spacing(np.float32(reach)))
            merged = f"{distinct - len(stored)} of {distinct} vertices would merge"
            centred = vertices - (vertices.min(axis=0) + vertices.max(axis=0)) / 2
            if len(weld_float32(centred[faces].reshape(-1, 3))[0]) < distinct:
                raise GeometryError(
                    f"cannot write {where}: the part has features thinner than float32 (the "
                    f"format's precision) resolves, so {merged}, wherever the part sits; make "
                    "thin walls thicker (more than about 1e-6 of the part's size) or write STEP"
                )
            raise GeometryError(
                f"cannot write {where}: coordinates reach {reach:.6g} mm from the origin, where "
                f"float32 (the format's precision) resolves only {step:.3g} mm, so {merged}; "
                "move the part nearer the origin (body.moved(dqcad.translate(-x, -y, -z))) "
                "or write STEP"
            )
        vertices, faces = stored, stored_faces
    elif len(faces):  # a reader (and a slicer) joins vertices by position: so do we
        vertices, inverse = np.unique(vertices, axis=0, return_inverse=True)
        faces = inverse.reshape(-1)[faces]
    m = measure_mesh(vertices, faces)
    if not m["valid"]:
        raise GeometryError(
            f"cannot write {where}: the mesh is not a valid closed solid "
            f"({', '.join(_problems(m))}); as written, 'dqcad info' would reject it"
        )
    return m, None


#: Largest mesh ``measure_mesh(..., self_check=True)`` judges for self-intersection (seconds).
SELF_CHECK_TRIANGLES = 1_000_000


def measure_mesh(
    vertices: np.ndarray, faces: np.ndarray, self_check: bool = False
) -> dict[str, Any]:
    """Measure a triangle mesh and check whether it is a closed, consistently oriented solid.

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        Vertex positions, mm.
    faces : array_like of int, shape (m, 3)
        Vertex indices of each triangle, counter-clockwise seen from outside.
    self_check : bool
        Also look for a surface that passes through itself (:func:`self_intersections`, about
        1 s per 100,000 triangles): meshes from outside (``dqcad info``, ``polyhedron``), whose
        making nothing else checked.

    Returns
    -------
    dict
        ``volume`` (mm^3, signed: negative when inside out), ``area`` (mm^2), ``bounding_box``
        ({"min", "max"}), ``triangles``, ``vertices``, ``boundary_edges``,
        ``non_manifold_edges``, ``misoriented_edges``, ``degenerate_triangles``, ``shells``,
        ``watertight``, ``consistent_winding``, ``nonfinite_vertices`` (NaN or infinite
        coordinates), ``overlapping_shells`` (pairs of shells whose insides cross, or nest with
        the same orientation) and ``valid`` (finite, closed, oriented, positive volume, no
        overlapping shells, no self-intersection), with ``self_check`` also
        ``self_intersections`` (crossing triangle pairs; None when not judged: an open mesh,
        more than :data:`SELF_CHECK_TRIANGLES` triangles or too many candidate pairs).
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    out: dict[str, Any] = {"triangles": int(len(faces)), "vertices": int(len(vertices))}
    if len(faces) == 0:
        out.update(
            volume=0.0, area=0.0, bounding_box=None, boundary_edges=0, non_manifold_edges=0,
            misoriented_edges=0, degenerate_triangles=0, shells=0, watertight=False,
            consistent_winding=False, nonfinite_vertices=0, overlapping_shells=0, valid=False,
        )  # fmt: skip
        return out
    with np.errstate(invalid="ignore", over="ignore"):  # NaN/inf are counted, not warned
        return _measure(vertices, faces, out, self_check=self_check)


#: Triangles per block of :func:`triangle_geometry`: its dozen temporaries of this many
#: coordinates stay in the L2 cache and are reused from block to block (no fresh pages).
GEOMETRY_BLOCK = 16384


def triangle_geometry(
    vertices: np.ndarray, faces: np.ndarray, normals: bool = False
) -> tuple[float, float, float, np.ndarray | None]:
    """Signed volume, area, the smallest triangle and optionally unit normals, in one pass.

    The edge cross products ``(p1 - p0) x (p2 - p0)`` are formed block by block of
    :data:`GEOMETRY_BLOCK` triangles, coordinate-major (each operation on contiguous rows),
    and reduced at once: about twice as fast as forming them for the whole mesh, and no
    temporary larger than a block.

    Parameters
    ----------
    vertices : ndarray, shape (n, 3), float
        Vertex positions, mm.
    faces : ndarray, shape (m, 3), int
        Triangles, counter-clockwise seen from outside.
    normals : bool
        Also return the unit normals (zero for a triangle of no area).

    Returns
    -------
    volume : float
        Signed enclosed volume, mm^3 (negative when inside out; NaN with NaN vertices).
    area : float
        Total area, mm^2.
    smallest : float
        The smallest doubled triangle area ``|(p1 - p0) x (p2 - p0)|``, mm^2 (inf for no
        triangles).
    unit : ndarray, shape (3, m), float64, or None
        The unit normals when ``normals``, coordinate-major.

    Examples
    --------
    >>> import numpy as np
    >>> from dqcad.measures import triangle_geometry
    >>> v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    >>> volume, area, smallest, _ = triangle_geometry(v, f)
    >>> round(volume * 6, 12), round(smallest, 12)
    (1.0, 1.0)
    """
    coords = np.ascontiguousarray(np.asarray(vertices, dtype=np.float64).T)
    faces = np.asarray(faces)
    m = len(faces)
    unit = np.empty((3, m)) if normals else None
    step = min(GEOMETRY_BLOCK, max(m, 1))
    cross = np.empty((3, step))
    volume = area = 0.0
    smallest = np.inf
    for start in range(0, m, step):
        corners = np.ascontiguousarray(faces[start : start + step].T)
        size = corners.shape[1]
        c = cross[:, :size] if unit is None else unit[:, start : start + size]
        p0 = coords.take(corners[0], axis=1)
        e1 = coords.take(corners[1], axis=1)
        e1 -= p0
        e2 = coords.take(corners[2], axis=1)
        e2 -= p0
        np.multiply(e1[1], e2[2], out=c[0])
        c[0] -= e1[2] * e2[1]
        np.multiply(e1[2], e2[0], out=c[1])
        c[1] -= e1[0] * e2[2]
        np.multiply(e1[0], e2[1], out=c[2])
        c[2] -= e1[1] * e2[0]
        volume += float(np.einsum("ij,ij->", p0, c))
        length = np.sqrt(np.einsum("ij,ij->j", c, c))
        area += float(length.sum())
        smallest = min(smallest, float(length.min()))
        if unit is not None:
            np.divide(c, length, out=c, where=length > 0)
    return volume / 6.0, area / 2.0, smallest, unit


def _used(faces: np.ndarray, n: int) -> np.ndarray:
    """The sorted vertex indices that ``faces`` uses (as ``np.unique(faces)``, without a sort)."""
    mask = np.zeros(n, dtype=bool)
    mask[faces] = True
    return np.flatnonzero(mask)


def _measure(
    vertices: np.ndarray,
    faces: np.ndarray,
    out: dict[str, Any],
    used: np.ndarray | None = None,
    edges: dict[str, int] | None = None,
    normals: dict[str, np.ndarray] | None = None,
    self_check: bool = False,
) -> dict[str, Any]:
    if used is None:
        used = _used(faces, len(vertices))
    coords = np.ascontiguousarray(vertices.T if len(used) == len(vertices) else vertices[used].T)
    lo, hi = coords.min(axis=1), coords.max(axis=1)  # NaN and inf show in the bounds
    finite = np.isfinite(lo).all() and np.isfinite(hi).all()
    out["nonfinite_vertices"] = 0 if finite else int((~np.isfinite(coords).all(axis=0)).sum())
    out["volume"], out["area"], _, unit = triangle_geometry(vertices, faces, normals is not None)
    if normals is not None:  # unit normals for a writer
        normals["unit"] = unit
    out["bounding_box"] = {"min": lo.tolist(), "max": hi.tolist()}
    out.update(edge_defects(faces, len(vertices)) if edges is None else edges)
    corner = faces[:, 0]  # two edges of each triangle join its three corners
    label = _shell_labels(np.concatenate([corner, corner]), faces[:, 1:].T.ravel(), len(vertices))
    out["shells"] = int((label[used] == used).sum())  # one root per shell, its lowest vertex
    out["watertight"] = out["boundary_edges"] == 0 and out["non_manifold_edges"] == 0
    out["consistent_winding"] = out["watertight"] and out["misoriented_edges"] == 0
    out["overlapping_shells"] = 0
    if out["consistent_winding"] and out["shells"] > 1 and not out["nonfinite_vertices"]:
        out["overlapping_shells"] = _overlapping_shells(vertices, faces, label[faces[:, 0]])
    if self_check:
        judged = out["consistent_winding"] and not out["nonfinite_vertices"]
        judged = judged and len(faces) <= SELF_CHECK_TRIANGLES
        out["self_intersections"] = self_intersections(vertices, faces) if judged else None
    out["valid"] = bool(
        out["consistent_winding"]
        and out["volume"] > 0
        and out["degenerate_triangles"] == 0
        and out["nonfinite_vertices"] == 0
        and out["overlapping_shells"] == 0
        and not out.get("self_intersections")
    )
    return out


def _shell_labels(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """Connected components of the edge graph: each vertex's label is its component's lowest.

    Hooking and pointer jumping in numpy: every round, each root joined by an edge to a lower
    root points to one such root (so pointers only go down and form a forest), then pointers
    are followed to the roots; only the edges still joining two trees stay for the next round.
    Each round removes at least one root; on a mesh numbered ring by ring it takes one.
    """
    label = np.arange(n, dtype=np.int64)
    la, lb = a, b  # every vertex is its own root
    while len(la):
        label[np.maximum(la, lb)] = np.minimum(la, lb)
        while True:
            jumped = label[label]
            if np.array_equal(jumped, label):
                break
            label = jumped
        la, lb = label[a], label[b]
        apart = la != lb
        a, b, la, lb = a[apart], b[apart], la[apart], lb[apart]
    return label


#: Pairs of shells (with overlapping bounding boxes) checked at most, to bound the cost.
_MAX_PAIRS = 2000


def _overlapping_shells(vertices: np.ndarray, faces: np.ndarray, shell_of: np.ndarray) -> int:
    """Count pairs of closed shells whose insides overlap, and shells nested wrongly.

    Two shells of a valid solid are either apart, or one lies inside the other with the
    opposite orientation (a cavity). Each shell becomes a positive manifold3d solid; a pair
    whose intersection volume is neither 0 nor the smaller shell's volume crosses, and a shell
    whose orientation does not alternate with its nesting depth (a cube in a cube, both
    outward) counts as overlapping too.
    """
    import manifold3d

    centre = (vertices.min(axis=0) + vertices.max(axis=0)) / 2  # float32 near the origin
    solids, signs, boxes = [], [], []
    for shell in np.unique(shell_of):
        tri = faces[shell_of == shell]
        index, local = np.unique(tri, return_inverse=True)
        points = vertices[index] - centre
        local = local.reshape(-1, 3)
        signed = np.einsum(
            "ij,ij->i", points[local[:, 0]], np.cross(points[local[:, 1]], points[local[:, 2]])
        ).sum()
        if signed < 0:
            local = local[:, ::-1]
        mesh = manifold3d.Mesh(
            vert_properties=np.ascontiguousarray(points, dtype=np.float32),
            tri_verts=np.ascontiguousarray(local, dtype=np.uint32),
        )
        solid = manifold3d.Manifold(mesh)
        if solid.status() != manifold3d.Error.NoError:
            return 0  # not judged: a shell manifold3d cannot take (edges already counted)
        solids.append(solid)
        signs.append(1 if signed >= 0 else -1)
        boxes.append((points.min(axis=0), points.max(axis=0)))
    count = len(solids)
    volumes = [s.volume() for s in solids]
    depth = [0] * count
    bad, pairs = 0, 0
    for i in range(count):
        for j in range(i + 1, count):
            if np.any(boxes[i][1] < boxes[j][0]) or np.any(boxes[j][1] < boxes[i][0]):
                continue
            pairs += 1
            if pairs > _MAX_PAIRS:
                return bad
            common = (solids[i] ^ solids[j]).volume()
            small, big = (i, j) if volumes[i] <= volumes[j] else (j, i)
            slack = 1e-6 * volumes[big] + 1e-9
            if common <= slack:
                continue
            if abs(common - volumes[small]) <= slack:
                depth[small] += 1
                continue
            bad += 1
    for i in range(count):
        if signs[i] != (1 if depth[i] % 2 == 0 else -1):
            bad += 1
    return bad


_DEFECTS = ("boundary_edges", "non_manifold_edges", "misoriented_edges", "degenerate_triangles")


def edge_defects(faces: np.ndarray, vertex_count: int) -> dict[str, int]:
    """Count the edges that keep a triangle mesh from being a closed, oriented 2-manifold.

    This is dqcad's one edge predicate: a mesh is closed and consistently oriented exactly when
    every undirected edge is used by two faces, once in each direction (all counts zero). The
    mesh kernel runs it on every mesh it writes without manifold3d, and :func:`measure_mesh`
    reports its counts. One sort of the ``3 m`` edge keys, no Python loop.

    Parameters
    ----------
    faces : (m, 3) int array
        Vertex indices of each triangle.
    vertex_count : int
        Number of vertices (indices are below it).

    Returns
    -------
    dict
        ``boundary_edges`` (used once), ``non_manifold_edges`` (used more than twice),
        ``misoriented_edges`` (used twice in the same direction), ``degenerate_triangles``
        (a repeated vertex index).
    """
    faces = np.asarray(faces, dtype=np.int64)
    keys = _edge_keys(faces, max(int(vertex_count), 1))
    keys.sort()
    degenerate = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2])
    degenerate |= faces[:, 0] == faces[:, 2]
    # The common case first: keys come in twins (2e, 2e + 1), and the edges strictly increase.
    if len(keys) % 2 == 0 and not degenerate.any():
        low, high = keys[0::2], keys[1::2]
        if ((low & 1) == 0).all() and (high - low == 1).all() and (low[1:] > high[:-1]).all():
            return dict.fromkeys(_DEFECTS, 0)
    edge = keys >> 1
    starts = np.flatnonzero(np.concatenate(([True], edge[1:] != edge[:-1])))
    counts = np.diff(np.append(starts, len(keys)))
    forward = np.add.reduceat(keys & 1, starts) if len(keys) else np.zeros(0, np.int64)
    return {
        "boundary_edges": int((counts == 1).sum()),
        "non_manifold_edges": int((counts > 2).sum()),
        "misoriented_edges": int(((counts == 2) & (forward != 1)).sum()),
        "degenerate_triangles": int(degenerate.sum()),
    }


def _edge_keys(faces: np.ndarray, n: int) -> np.ndarray:
    """Each triangle edge as one integer: its undirected edge, then its direction bit.

    Twins sort side by side and distinct edges in increasing order. The key is ``(lo * n + hi)
    * 2 + (a > b)`` for the edge ``a -> b`` with ``lo, hi = min, max``, or ``(lo * d + hi - lo)
    * 2 + (a > b)`` in 32 bits when ``d``, one more than the largest ``hi - lo``, keeps it
    below 2**32: a mesh numbered ring by ring joins nearby vertices, and numpy sorts 32-bit
    integers about four times faster than 64-bit ones (the work is in 32 bits then, too).
    """
    small = n < 2**31
    corners = faces.astype(np.int32) if small else faces
    a = corners.ravel()
    b = corners[:, [1, 2, 0]].ravel()
    lo = np.minimum(a, b)
    hi = np.maximum(a, b)
    hi -= lo  # the spread of each edge's two vertices
    d = int(hi.max(initial=0)) + 1
    if small and 2 * n * d < 2**32:
        keys = lo.view(np.uint32)  # indices are >= 0
        keys *= np.uint32(d)
        keys += hi.view(np.uint32)
        keys <<= np.uint32(1)
        keys += a > b
        return keys
    keys = lo.astype(np.int64)
    keys *= np.int64(n)
    keys += lo
    keys += hi
    keys <<= 1
    keys += a > b
    return keys


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Signed volume (mm^3) enclosed by a closed triangle mesh; negative when inside out.

    Parameters
    ----------
    vertices : (n, 3) float array
        Vertex positions, mm.
    faces : (m, 3) int array
        Vertex indices, counter-clockwise seen from outside.
    """
    p0, p1, p2 = (vertices[faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->", p0, np.cross(p1 - p0, p2 - p0)) / 6.0)


def surface_area(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Total area (mm^2) of the triangles ``faces`` of ``vertices`` ((n, 3) mm, (m, 3) int).

    Parameters
    ----------
    vertices : ndarray, shape (n, 3), mm
    faces : ndarray, shape (m, 3), int

    Returns
    -------
    float, mm^2

    Examples
    --------
    >>> import numpy as np
    >>> from dqcad.measures import surface_area
    >>> surface_area(np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]), np.array([[0, 1, 2]]))
    2.0
    """
    p0 = vertices[faces[:, 0]]
    cross = np.cross(vertices[faces[:, 1]] - p0, vertices[faces[:, 2]] - p0)
    return float(np.sqrt(np.einsum("ij,ij->i", cross, cross)).sum() / 2.0)


#: Grid cells each triangle's box may cover on average before the broad phase coarsens its grid.
_CELLS_PER_TRIANGLE = 8

#: Candidate pairs judged per vectorised batch (bounds the memory of the narrow phase).
_PAIR_BATCH = 1 << 19

#: Candidate pairs of the broad phase beyond which the self-intersection test gives up (None).
MAX_CANDIDATE_PAIRS = 100_000_000


def self_intersections(vertices: np.ndarray, faces: np.ndarray) -> int | None:
    """Count pairs of triangles that cross each other: a mesh that passes through itself.

    Two triangles *cross* when each has corners strictly on both sides of the other's plane and
    their pieces of the planes' common line overlap over a positive length. Triangles that
    share a vertex (neighbours), or that only touch (at a point, along an edge, or lying flat
    against each other) do not count, so a solid resting exactly on itself is not refused; a
    shell folded through itself, or two shells that cross, are counted. "On the plane" means
    within ``1e-9`` of the mesh's size.

    Broad phase: a uniform grid over the triangles' bounding boxes (numpy sorts, no Python loop
    over triangles); narrow phase: the plane-side and interval test, vectorised in batches.

    Parameters
    ----------
    vertices : ndarray, shape (n, 3), mm
        Finite positions.
    faces : ndarray, shape (m, 3), int

    Returns
    -------
    int or None
        Crossing pairs found (0: the mesh does not pass through itself); None when the broad
        phase finds more than :data:`MAX_CANDIDATE_PAIRS` candidates (not judged).

    Examples
    --------
    >>> import numpy as np
    >>> from dqcad.measures import self_intersections
    >>> v = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0.5, 0.5, -1], [0.5, 0.5, 1], [3, 3, 0]])
    >>> self_intersections(v.astype(float), np.array([[0, 1, 2], [3, 4, 5]]))
    1
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    if len(faces) < 2:
        return 0
    tri = vertices[faces]
    lo, hi = tri.min(axis=1), tri.max(axis=1)
    eps = 1e-9 * max(float((hi.max(axis=0) - lo.min(axis=0)).max()), 1e-300)
    lo, hi = lo - eps, hi + eps
    grid = _grid_cells(lo, hi)
    if grid is None:
        return None
    found = 0
    for a, b in _pairs_in_cells(*grid, lo, hi, faces):
        found += int(_crossing(tri[a], tri[b], eps).sum())
    return found


def _grid_cells(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, ...] | None:
    """Grid cells of the boxes: owners (k,) and cells (k, 3) sorted by cell, first cells (m, 3)."""
    m = len(lo)
    extent = hi - lo
    size = max(float(np.median(extent.max(axis=1))), 1e-12 * float(extent.max()), 1e-300)
    origin = lo.min(axis=0)
    while True:
        first = np.floor((lo - origin) / size).astype(np.int64)
        span = np.floor((hi - origin) / size).astype(np.int64) - first + 1
        count = span.prod(axis=1)
        if count.sum() <= _CELLS_PER_TRIANGLE * m:
            break
        size *= 2.0
    owner = np.repeat(np.arange(m), count)
    step = np.arange(len(owner)) - np.repeat(np.cumsum(count) - count, count)
    sx, sy = span[owner, 0], span[owner, 1]
    cell = first[owner] + np.stack([step % sx, (step // sx) % sy, step // (sx * sy)], axis=1)
    order = np.lexsort(cell.T[::-1])
    owner, cell = owner[order], cell[order]
    sizes = np.diff(np.r_[_starts(cell), len(owner)])
    if float((sizes * (sizes - 1) // 2).sum()) > MAX_CANDIDATE_PAIRS:
        return None
    return owner, cell, first


def _starts(cell: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.r_[True, (cell[1:] != cell[:-1]).any(axis=1)])


def _pairs_in_cells(
    owner: np.ndarray,
    cell: np.ndarray,
    first: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    faces: np.ndarray,
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Batches of pairs (a, b) of triangles sharing a cell, boxes overlapping, no shared vertex.

    A pair whose boxes share several cells is kept in one only: the cell at the larger of
    their first cells, which lies in both.
    """
    n = len(owner)
    starts = _starts(cell)
    ends = np.repeat(np.r_[starts[1:], n], np.diff(np.r_[starts, n]))
    later = ends - np.arange(n) - 1  # partners of entry i: the later entries of its cell
    total = np.cumsum(later)
    # Per entry, in cell order: the pairs gather from nearby rows (cache friendly).
    lo_s, hi_s, first_s, faces_s = lo[owner], hi[owner], first[owner], faces[owner]
    done = 0
    while done < n:
        base = int(total[done - 1]) if done else 0
        stop = max(done + 1, int(np.searchsorted(total, base + _PAIR_BATCH, "right")))
        idx = np.arange(done, stop)
        reps = later[idx]
        i = np.repeat(idx, reps)
        j = i + 1 + np.arange(len(i)) - np.repeat(np.cumsum(reps) - reps, reps)
        keep = (lo_s[i] <= hi_s[j]).all(axis=1) & (lo_s[j] <= hi_s[i]).all(axis=1)
        i, j = i[keep], j[keep]
        keep = (np.maximum(first_s[i], first_s[j]) == cell[i]).all(axis=1)
        i, j = i[keep], j[keep]
        keep = ~(faces_s[i][:, :, None] == faces_s[j][:, None, :]).any(axis=(1, 2))
        if keep.any():
            yield owner[i[keep]], owner[j[keep]]
        done = stop


def _crossing(p: np.ndarray, q: np.ndarray, eps: float) -> np.ndarray:
    """Which triangle pairs ``p``, ``q`` (k, 3, 3) cross (see :func:`self_intersections`)."""
    np_, nq = _unit_normals(p), _unit_normals(q)
    dq = np.einsum("kij,kj->ki", q - p[:, :1], np_)  # q's corners against p's plane
    dp = np.einsum("kij,kj->ki", p - q[:, :1], nq)
    both = (dq.max(1) > eps) & (dq.min(1) < -eps) & (dp.max(1) > eps) & (dp.min(1) < -eps)
    out = np.zeros(len(p), dtype=bool)
    if not both.any():
        return out
    k = np.flatnonzero(both)
    line = np.cross(np_[k], nq[k])
    line /= np.linalg.norm(line, axis=1, keepdims=True)
    lo_p, hi_p = _interval(p[k], dp[k], line, eps)
    lo_q, hi_q = _interval(q[k], dq[k], line, eps)
    out[k] = np.minimum(hi_p, hi_q) - np.maximum(lo_p, lo_q) > eps
    return out


def _unit_normals(t: np.ndarray) -> np.ndarray:
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.where(length > 0, length, 1.0)


def _interval(t: np.ndarray, d: np.ndarray, line: np.ndarray, eps: float) -> tuple[Any, Any]:
    """The piece of the common line inside triangles ``t`` (k, 3, 3), as parameters along
    ``line`` (k, 3): where its edges cross the other plane (signed distances ``d`` (k, 3))."""
    s = np.einsum("kij,kj->ki", t, line)
    lo = np.full(len(t), np.inf)
    hi = np.full(len(t), -np.inf)
    for i, j in ((0, 1), (1, 2), (2, 0)):
        di, dj = d[:, i], d[:, j]
        cut = di * dj < 0
        x = np.where(cut, s[:, i] + (s[:, j] - s[:, i]) * di / np.where(cut, di - dj, 1.0), 0.0)
        on = np.abs(di) <= eps
        for mask, value in ((cut, x), (on, s[:, i])):
            lo = np.where(mask, np.minimum(lo, value), lo)
            hi = np.where(mask, np.maximum(hi, value), hi)
    return lo, hi
