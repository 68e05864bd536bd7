"""Measures of a triangle mesh (volume, area, bounds, closedness, orientation), numpy only."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["edge_defects", "measure_mesh", "signed_volume", "surface_area"]


def measure_mesh(vertices: np.ndarray, faces: np.ndarray) -> dict[str, Any]:
    """Measure a triangle mesh and check whether it is a closed, consistently oriented solid.

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        Vertex positions, mm.
    faces : array_like of int, shape (m, 3)
        Vertex indices of each triangle, counter-clockwise seen from outside.

    Returns
    -------
    dict
        ``volume`` (mm^3, signed: negative when inside out), ``area`` (mm^2), ``bounding_box``
        ({"min", "max"}), ``triangles``, ``vertices``, ``boundary_edges``,
        ``non_manifold_edges``, ``misoriented_edges``, ``degenerate_triangles``, ``shells``,
        ``watertight``, ``consistent_winding`` and ``valid`` (closed, oriented, positive volume).
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    out: dict[str, Any] = {"triangles": int(len(faces)), "vertices": int(len(vertices))}
    if len(faces) == 0:
        out.update(
            volume=0.0, area=0.0, bounding_box=None, boundary_edges=0, non_manifold_edges=0,
            misoriented_edges=0, degenerate_triangles=0, shells=0, watertight=False,
            consistent_winding=False, valid=False,
        )  # fmt: skip
        return out
    used = np.unique(faces)
    tri = vertices[faces]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    doubled = np.linalg.norm(cross, axis=1)
    out["volume"] = float(np.einsum("ij,ij->i", tri[:, 0], cross).sum() / 6.0)
    out["area"] = float(doubled.sum() / 2.0)
    lo, hi = vertices[used].min(axis=0), vertices[used].max(axis=0)
    out["bounding_box"] = {"min": lo.tolist(), "max": hi.tolist()}
    out.update(edge_defects(faces, len(vertices)))
    a = faces.ravel()
    b = np.roll(faces, -1, axis=1).ravel()
    out["shells"] = _count_shells(a, b, used, len(vertices))
    out["watertight"] = out["boundary_edges"] == 0 and out["non_manifold_edges"] == 0
    out["consistent_winding"] = out["watertight"] and out["misoriented_edges"] == 0
    out["valid"] = bool(
        out["consistent_winding"] and out["volume"] > 0 and out["degenerate_triangles"] == 0
    )
    return out


def _count_shells(a: np.ndarray, b: np.ndarray, used: np.ndarray, n: int) -> int:
    """Connected components of the edge graph (hook roots + pointer jumping, numpy only)."""
    label = np.arange(n, dtype=np.int64)
    for _ in range(200):
        la, lb = label[a], label[b]
        if np.array_equal(la, lb):
            break
        low = np.minimum(la, lb)
        np.minimum.at(label, la, low)
        np.minimum.at(label, lb, low)
        while True:
            jumped = label[label]
            if np.array_equal(jumped, label):
                break
            label = jumped
    return int(len(np.unique(label[used])))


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
    a = faces.ravel()
    b = faces[:, [1, 2, 0]].ravel()
    n = np.int64(max(int(vertex_count), 1))
    # Undirected key and direction bit in one integer: the twins of an edge sort side by side.
    keys = np.minimum(a, b)
    keys *= n
    keys += np.maximum(a, b)
    keys <<= 1
    keys += a > b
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
    """Total area (mm^2) of the triangles ``faces`` of ``vertices`` ((n, 3) mm, (m, 3) int)."""
    p0 = vertices[faces[:, 0]]
    cross = np.cross(vertices[faces[:, 1]] - p0, vertices[faces[:, 2]] - p0)
    return float(np.sqrt(np.einsum("ij,ij->i", cross, cross)).sum() / 2.0)
