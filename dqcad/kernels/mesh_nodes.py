"""Triangle meshes of the sweep-like nodes: section grids joined into closed meshes in numpy.

The mesh kernel's handlers for ``Sweep``, ``Loft`` and ``Thicken`` build their meshes here from
the grids the nodes sample (:class:`~dqcad.bodies.nodes.SectionGrid`,
:class:`~dqcad.bodies.nodes.ThickenGrid`); planar caps and a vase's bottom plate are
triangulated with manifold3d, except a convex one-loop cap (a circle, a rectangle), which is
stripped directly (manifold3d, imported only when needed, is then never loaded).
"""

from __future__ import annotations

import numpy as np

from dqcad.bodies.nodes import Loft, SectionGrid, Sweep, Thicken, ThickenGrid
from dqcad.dsl.planar import signed_area
from dqcad.dsl.sampling import first_diagonal
from dqcad.errors import GeometryError

__all__ = ["ring_mesh", "shell_mesh", "swept_mesh", "thickened_meshes", "triangulate"]

Triangles = tuple[np.ndarray, np.ndarray]


def triangulate(polygons: list[np.ndarray]) -> np.ndarray:
    """Triangulate planar loops (outer CCW, holes CW) into (m, 3) indices of the stacked points.

    Parameters
    ----------
    polygons : list of (n_i, 2) float
        The loops in one plane, in mm.

    Returns
    -------
    (m, 3) int64

    Raises
    ------
    GeometryError
        When the loops enclose no area.
    """
    loops = [np.ascontiguousarray(p, dtype=np.float64) for p in polygons]
    triangles = _convex_strip(loops[0]) if len(loops) == 1 else None
    if triangles is None:
        import manifold3d

        triangles = np.asarray(manifold3d.triangulate(loops), dtype=np.int64).reshape(-1, 3)
    if len(triangles) == 0:
        raise GeometryError("expected a profile with positive area, got one with no triangles")
    return triangles


#: Smallest doubled area of a strip triangle, relative to the loop's squared size, that
#: :func:`_convex_strip` accepts (below it the loop goes to manifold3d's triangulation).
_STRIP_AREA = 1e-9


def _convex_strip(loop: np.ndarray) -> np.ndarray | None:
    """Triangles of a convex counter-clockwise loop, or None for any other loop.

    The loop is convex and simple when it never turns right and turns once around in all
    (points along a straight side, as a subdivided rectangle has, are allowed). Its triangles
    zig-zag from both ends of the point numbering, ``(0, 1, n-1), (1, n-2, n-1), (1, 2, n-2),
    ...``, as manifold3d's triangulation of a regular polygon does, without its import; a strip
    with a triangle of (almost) no area, which points along a side can give, is refused too.

    Parameters
    ----------
    loop : ndarray, shape (n, 2), mm

    Returns
    -------
    ndarray, shape (n - 2, 3), int64, or None
    """
    n = len(loop)
    if n < 3:
        return None
    edge = np.roll(loop, -1, axis=0) - loop
    after = np.roll(edge, -1, axis=0)
    cross = edge[:, 0] * after[:, 1] - edge[:, 1] * after[:, 0]
    size2 = float(np.einsum("ij,ij->", edge, edge))  # >= the squared longest edge
    if not (cross >= -_STRIP_AREA * size2).all():
        return None
    turning = float(np.arctan2(cross, np.einsum("ij,ij->i", edge, after)).sum())
    if abs(turning - 2.0 * np.pi) > 1e-6:  # winds more than once
        return None
    m = np.arange(n - 2)
    half = m // 2
    odd = m % 2 == 1
    lo = half + odd
    hi = n - 1 - half
    tri = np.stack([lo, np.where(odd, hi - 1, lo + 1), hi], axis=1).astype(np.int64)
    a, b, c = loop[tri[:, 0]], loop[tri[:, 1]], loop[tri[:, 2]]
    doubled = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    return tri if (doubled > _STRIP_AREA * size2).all() else None


def swept_mesh(node: Sweep | Loft) -> Triangles:
    """The closed triangle mesh ``(vertices (n, 3), faces (m, 3))`` of a sweep or loft.

    Parameters
    ----------
    node : Sweep or Loft

    Returns
    -------
    vertices : ndarray, shape (n, 3), mm
    faces : ndarray, shape (m, 3), int
        Wound outward; capped at both ends of an open path.
    """
    g: SectionGrid = node.grid
    start = end = None
    if not g.closed_path:
        start = triangulate([loop[0] for loop in g.local])
        end = start if node.end_cap_shared else triangulate([loop[-1] for loop in g.local])
    return ring_mesh(g.loops, g.closed_path, start, end, g.orientation, g.seam)


def thickened_meshes(node: Thicken) -> list[Triangles]:
    """Closed meshes whose union is a thickened net: the shell, plus a vase's bottom plate.

    Parameters
    ----------
    node : Thicken

    Returns
    -------
    list of (vertices (n, 3), faces (m, 3))
        One or two closed meshes.
    """
    parts = [shell_mesh(node.grid)]
    if node.bottom:
        parts.append(_bottom_plate(node.grid, node.thickness))  # the rim's mean thickness
    return parts


def ring_mesh(
    loops: tuple[np.ndarray, ...],
    closed: bool,
    start_cap: np.ndarray | None,
    end_cap: np.ndarray | None,
    orientation: int,
    seam: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Triangles joining stacked rings: side quads split in two, plus planar end caps.

    Quad ``(j, i)`` is split along the diagonal from ring ``j`` point ``i`` when ``i + j`` is
    even, along the other one when it is odd.

    Parameters
    ----------
    loops : tuple of (k, n_i, 3) float
        Rings of each loop; ring ``j`` point ``i`` joins ring ``j + 1`` point ``i``.
    closed : bool
        Join the last ring to the first (no caps).
    start_cap, end_cap : (m, 3) int or None
        Triangles of the section polygons in the stacked point numbering of one ring
        (counter-clockwise seen from the frame's +Z).
    orientation : int
        +1 when the rings advance along their frames' +Z.
    seam : (sum n_i,) int, optional
        For a closed path, the point of the first ring each point of the last ring joins
        (stacked loop numbering, as :attr:`SectionGrid.seam`); default: the same point.

    Returns
    -------
    vertices : (k * sum n_i, 3) float
    faces : (f, 3) int64, wound outward
    """
    k = loops[0].shape[0]
    counts = [loop.shape[1] for loop in loops]
    offsets = np.concatenate([[0], np.cumsum([k * n for n in counts])])
    vertices = np.concatenate([loop.reshape(-1, 3) for loop in loops])
    steps = k if closed else k - 1
    j = np.arange(steps)[:, None]
    j1 = (j + 1) % k
    caps = [] if closed else [start_cap, end_cap]
    out = np.empty((2 * steps * sum(counts) + sum(len(c) for c in caps), 3), dtype=np.int64)
    # Columns in winding order: reversed when the rings advance against their frames' +Z.
    x, y, z = (0, 1, 2) if orientation >= 0 else (2, 1, 0)
    stacked = np.concatenate([[0], np.cumsum(counts)])
    # The first ring's vertex for each point of the stacked numbering of one ring.
    first_ring = np.concatenate(
        [offset + np.arange(n) for offset, n in zip(offsets, counts, strict=False)]
    )
    row = 0
    for loop, (offset, n) in enumerate(zip(offsets[:-1], counts, strict=True)):
        i = np.arange(n)[None, :]
        a = offset + j * n + i
        b = offset + j * n + (i + 1) % n
        c = offset + j1 * n + (i + 1) % n
        d = offset + j1 * n + i
        if closed and seam is not None:
            joined = first_ring[seam[stacked[loop] : stacked[loop + 1]]]
            c[-1], d[-1] = np.roll(joined, -1), joined
        # Diagonals alternate like a checkerboard: a twisted (saddle) quad's two triangles lie
        # on one side of it, the side set by the diagonal, so a fixed diagonal biases the
        # volume; alternating it keeps each quad's deviation and lets neighbours' cancel.
        odd = (j + i) % 2 == 1
        first = out[row : row + steps * n].reshape(steps, n, 3)
        second = out[row + steps * n : row + 2 * steps * n].reshape(steps, n, 3)
        first[..., x], first[..., y] = a, b
        first[..., z] = np.where(odd, d, c)
        second[..., x] = np.where(odd, b, a)
        second[..., y], second[..., z] = c, d
        row += 2 * steps * n
    if not closed:
        last = first_ring + np.repeat([(k - 1) * n for n in counts], counts)
        for ring, cap, flip in ((first_ring, start_cap, True), (last, end_cap, False)):
            block = out[row : row + len(cap)]
            order = (z, y, x) if flip else (x, y, z)
            for column, source in zip(order, ring[cap].T, strict=True):
                block[:, column] = source
            row += len(cap)
    return vertices, out


def _grid_faces(grid: ThickenGrid, offset: int) -> np.ndarray:
    """Two triangles per cell of the grid, split along :func:`first_diagonal`'s choice."""
    ku, kv = grid.points.shape[:2]
    closed = grid.closed
    nu = ku if closed[0] else ku - 1
    nv = kv if closed[1] else kv - 1
    i = np.arange(nu)[:, None]
    j = np.arange(nv)[None, :]
    i1, j1 = (i + 1) % ku, (j + 1) % kv
    a, b = offset + i * kv + j, offset + i1 * kv + j
    c, d = offset + i1 * kv + j1, offset + i * kv + j1
    quads = np.stack(np.broadcast_arrays(a, b, c, d), axis=-1).reshape(-1, 4)
    points, u, v = grid.points, np.asarray(grid.u, float), np.asarray(grid.v, float)
    if closed[0]:
        points, u = np.concatenate([points, points[:1]]), np.append(u, 1.0)
    if closed[1]:
        points, v = np.concatenate([points, points[:, :1]], axis=1), np.append(v, 1.0)
    first = first_diagonal(points, u, v).reshape(-1, 1)
    return np.concatenate(
        [
            np.where(first, quads[:, [0, 1, 2]], quads[:, [0, 1, 3]]),
            np.where(first, quads[:, [0, 2, 3]], quads[:, [1, 2, 3]]),
        ]
    )


def _strip(outer_idx: np.ndarray, inner_idx: np.ndarray, wrap: bool) -> np.ndarray:
    n = len(outer_idx)
    s = np.arange(n if wrap else n - 1)
    s1 = (s + 1) % n
    a, b, c, d = outer_idx[s], outer_idx[s1], inner_idx[s1], inner_idx[s]
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def _signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    t = vertices[faces]
    return float(np.einsum("ki,ki->", t[:, 0], np.cross(t[:, 1], t[:, 2]))) / 6.0


def shell_mesh(grid: ThickenGrid) -> tuple[np.ndarray, np.ndarray]:
    """Closed triangle mesh ``(vertices, faces)`` of the two sheets joined along open edges.

    Parameters
    ----------
    grid : ThickenGrid

    Returns
    -------
    vertices : ndarray, shape (2 ku kv, 3), mm
    faces : ndarray, shape (m, 3), int
        Wound outward.
    """
    ku, kv = grid.points.shape[:2]
    n = ku * kv
    vertices = np.concatenate([grid.outer.reshape(-1, 3), grid.inner.reshape(-1, 3)])
    faces = [_grid_faces(grid, 0), _grid_faces(grid, n)[:, ::-1]]
    idx = np.arange(n).reshape(ku, kv)
    if not grid.closed[0]:
        faces.append(_strip(idx[0], idx[0] + n, grid.closed[1]))
        faces.append(_strip(idx[-1], idx[-1] + n, grid.closed[1])[:, ::-1])
    if not grid.closed[1]:
        faces.append(_strip(idx[:, 0], idx[:, 0] + n, grid.closed[0])[:, ::-1])
        faces.append(_strip(idx[:, -1], idx[:, -1] + n, grid.closed[0]))
    tri = np.concatenate(faces).astype(np.int64)
    if _signed_volume(vertices, tri) < 0.0:
        tri = tri[:, ::-1]
    return vertices, np.ascontiguousarray(tri)


def _bottom_plate(grid: ThickenGrid, thickness: float) -> Triangles:
    """A plate closing the open start of a tube: the mid-wall ring, extruded inward by thickness.

    The plate overlaps the wall, so their union (done by the mesh kernel) is one solid vase.
    """
    rim = grid.bottom_rim()
    ring, flat = rim.ring, rim.flat()
    if signed_area(flat) < 0.0:
        ring, flat = ring[::-1], flat[::-1]
    cap = triangulate([flat])
    k = len(ring)
    vertices = np.concatenate([ring, ring + thickness * rim.axis])
    faces = [cap[:, ::-1], cap + k]
    bottom = np.arange(k)
    faces.append(_strip(bottom, bottom + k, True))
    tri = np.concatenate(faces).astype(np.int64)
    if _signed_volume(vertices, tri) < 0.0:
        tri = tri[:, ::-1]
    return vertices, tri
