"""Measures of a triangle mesh (volume, area, bounds, closedness, orientation), numpy only."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["measure_mesh"]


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
    out["degenerate_triangles"] = int(
        (
            (faces[:, 0] == faces[:, 1])
            | (faces[:, 1] == faces[:, 2])
            | (faces[:, 0] == faces[:, 2])
        ).sum()
    )

    n = np.int64(len(vertices))
    a = faces.ravel()
    b = np.roll(faces, -1, axis=1).ravel()
    directed = a * n + b
    undirected = np.minimum(a, b) * n + np.maximum(a, b)
    _, counts = np.unique(undirected, return_counts=True)
    out["boundary_edges"] = int((counts == 1).sum())
    out["non_manifold_edges"] = int((counts > 2).sum())
    # an edge used twice in one direction: its two faces disagree on orientation
    _, directed_counts = np.unique(directed, return_counts=True)
    out["misoriented_edges"] = int((directed_counts > 1).sum())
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
