"""What the viewer shows of a Body: its GLB, its frames, its frame curves and per-vertex fields.

Everything here is computed on the server side (in the build worker) from the Body tree; the
browser only draws it. Per-vertex fields follow the vertex order of the GLB that
:func:`scene_files` writes, so the client attaches them to the mesh as they come.
"""

from __future__ import annotations

import base64
import math
from collections.abc import Iterator
from typing import Any

import numpy as np

from dqcad.export import glb_bytes

__all__ = [
    "combined_mesh",
    "fold_margin",
    "net_twist_rate",
    "offset_fold_margin",
    "scene_data",
    "section_twist_rate",
    "shading_mesh",
    "view_payload",
    "write_glb",
]

#: Samples of each frame curve sent for the t-scrubber.
CURVE_SAMPLES = 257


def _b64(array: np.ndarray) -> str:
    """Little-endian float32 bytes of ``array``, base64-encoded (how the client reads arrays)."""
    return base64.b64encode(np.ascontiguousarray(array, dtype="<f4").tobytes()).decode("ascii")


def _column_major(matrices: np.ndarray) -> np.ndarray:
    """(n, 4, 4) homogeneous matrices flattened column by column (three.js Matrix4 order)."""
    return np.asarray(matrices, dtype=float).transpose(0, 2, 1).reshape(-1)


def combined_mesh(parts: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """The triangles of every part, side by side in one vertex and face array.

    Parameters
    ----------
    parts : dict of str to Body
        What the model's ``build()`` returned, by part name.

    Returns
    -------
    vertices : (n, 3) float
        Millimetres.
    faces : (m, 3) int
        Counter-clockwise seen from outside.
    """
    verts, faces, offset = [], [], 0
    for body in parts.values():
        v, f = body._cached_triangles()
        verts.append(np.asarray(v, dtype=float))
        faces.append(np.asarray(f, dtype=np.int64) + offset)
        offset += len(v)
    return np.concatenate(verts), np.concatenate(faces)


def shading_mesh(
    vertices: np.ndarray, faces: np.ndarray, crease: float = 30.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Vertex normals that are smooth across smooth surfaces and sharp along edges.

    A vertex's normal is the area-weighted mean of its faces' normals. Where one of its faces
    is more than ``crease`` degrees from that mean (a box's corner, a cap's rim), the vertex is
    split: each face's corner takes the mean over the faces within ``crease`` of it, and
    corners that agree share one new vertex. So edges stay crisp and both sides of a rim stay
    smooth, at the cost of pairing faces only around those few vertices.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    crease : float
        Degrees.

    Returns
    -------
    positions : (k, 3) float
    normals : (k, 3) float
        Unit normals.
    faces : (m, 3) int
        The same triangles over ``positions``.
    source : (k,) int
        The input vertex each output vertex copies (to carry per-vertex values over).
    """
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    n = len(v)
    area_normal = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    unit = area_normal / np.maximum(np.linalg.norm(area_normal, axis=1, keepdims=True), 1e-300)
    corner_vertex = f.ravel()
    corner_face = np.repeat(np.arange(len(f)), 3)
    smooth = np.stack(
        [np.bincount(corner_vertex, weights=area_normal[corner_face, k], minlength=n) for k in
         range(3)], axis=1,
    )  # fmt: skip
    smooth /= np.maximum(np.linalg.norm(smooth, axis=1, keepdims=True), 1e-300)
    cos = np.cos(np.radians(crease))
    off = np.einsum("ki,ki->k", unit[corner_face], smooth[corner_vertex]) < cos
    split = np.zeros(n, dtype=bool)
    split[corner_vertex[off]] = True
    # the corners around split vertices, grouped by vertex; every pair in a group compared
    corners = np.flatnonzero(split[corner_vertex])
    corners = corners[np.argsort(corner_vertex[corners], kind="stable")]
    sv = corner_vertex[corners]
    index = corner_vertex.copy()
    extra_normals = np.zeros((0, 3))
    extra_source = np.zeros(0, dtype=np.int64)
    if len(corners):
        starts = np.flatnonzero(np.r_[True, sv[1:] != sv[:-1]])
        sizes = np.diff(np.r_[starts, len(sv)])
        size_of = np.repeat(sizes, sizes)
        first = np.cumsum(size_of) - size_of  # where each corner's run of pairs begins
        i = np.repeat(np.arange(len(sv)), size_of)
        j = (
            np.repeat(np.repeat(starts, sizes), size_of)
            + np.arange(len(i))
            - np.repeat(first, size_of)
        )
        fi, fj = corner_face[corners[i]], corner_face[corners[j]]
        near = np.einsum("ki,ki->k", unit[fi], unit[fj]) >= cos
        summed = np.stack(
            [np.bincount(i[near], weights=area_normal[fj[near], k], minlength=len(sv)) for k in
             range(3)], axis=1,
        )  # fmt: skip
        # corners that agree share a vertex: the same first near corner in their group
        representative = np.minimum.reduceat(np.where(near, j, len(sv)), first)
        groups, which = np.unique(representative, return_inverse=True)
        index[corners] = n + which
        extra_normals = summed[groups]
        extra_normals /= np.maximum(np.linalg.norm(extra_normals, axis=1, keepdims=True), 1e-300)
        extra_source = sv[groups]
    source = np.concatenate([np.arange(n), extra_source])
    normals = np.concatenate([smooth, extra_normals])
    used, index = np.unique(index, return_inverse=True)  # drop the vertices that were split
    return v[source[used]], normals[used], index.reshape(-1, 3), source[used]


def write_glb(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray) -> bytes:
    """The mesh as GLB bytes with vertex normals: mm and Z up, as dqcad's GLB export writes.

    The node's matrix converts (x, y, z) mm to glTF's metres, Y up, like ``dqcad build -o
    x.glb``; the viewer reads the mesh in mm and ignores it.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    normals : (n, 3) float
        Unit vertex normals.

    Returns
    -------
    bytes
    """
    return glb_bytes(vertices, faces, normals, generator="dqcad view", name="mm")


def view_payload(parts: dict[str, Any]) -> tuple[bytes, dict[str, Any], np.ndarray, np.ndarray]:
    """What the page loads for built parts: the GLB, the scene JSON, and the plain mesh.

    Parameters
    ----------
    parts : dict of str to Body

    Returns
    -------
    glb : bytes
        The shading mesh (:func:`shading_mesh`) with normals.
    scene : dict
        :func:`scene_data`, its per-vertex fields in the GLB's vertex order.
    vertices, faces : ndarray
        The parts' meshes side by side (what STL and 3MF downloads hold).
    """
    vertices, faces = combined_mesh(parts)
    positions, normals, shaded, source = shading_mesh(vertices, faces)
    scene = scene_data(parts, vertices, faces, source)
    return write_glb(positions, shaded, normals), scene, vertices, faces


def _swept_nodes(body: Any) -> Iterator[tuple[np.ndarray, Any]]:
    """(placement (4, 4), node) for every sweep or loft in a Body tree (a grid with loops)."""
    for node, placement in body.placements():
        grid = getattr(node, "grid", None)
        if grid is not None and hasattr(grid, "loops") and hasattr(grid, "matrices"):
            yield placement, node


def _rotation_vectors(rel: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3), axis times angle in radians, of rotation matrices (..., 3, 3)."""
    cos = np.clip((np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    axis = np.stack(
        [
            rel[..., 2, 1] - rel[..., 1, 2],
            rel[..., 0, 2] - rel[..., 2, 0],
            rel[..., 1, 0] - rel[..., 0, 1],
        ],
        axis=-1,
    )
    sin = np.sin(angle)
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(sin > 1e-12, angle / (2.0 * sin), 0.5)
    return axis * factor[..., None]


def section_twist_rate(matrices: np.ndarray, closed: bool, seam: bool = False) -> np.ndarray:
    """Twist rate of sampled section frames: turn about the frame's own Z per mm of path.

    The rotation between consecutive frames, seen in the first one's axes, has a Z component
    (the twist of the section about the path) and X/Y components (the bend); the twist over
    the distance between the origins is the rate. A section's value is the mean of the steps
    on either side. A rotation-minimising frame has a twist rate of zero.

    Parameters
    ----------
    matrices : (k, ..., 4, 4) float
        Section frames, in path order (more axes: that many sequences side by side).
    closed : bool
        The last frame joins the first.
    seam : bool
        The closing step carries a seam's turn (a Möbius band's last section joins the first
        turned): that step is left out, so the seam's turn is not counted as twist.

    Returns
    -------
    (k, ...) float
        Degrees per millimetre, signed (right-handed about the frame's +Z); 0 where the origins
        do not move.
    """
    m = np.asarray(matrices, dtype=float)
    k = len(m)
    if k < 2:
        return np.zeros(m.shape[:-2])
    nxt = np.roll(np.arange(k), -1)
    steps = k if closed else k - 1
    r0, r1 = m[:steps, ..., :3, :3], m[nxt[:steps], ..., :3, :3]
    rel = np.einsum("...ji,...jl->...il", r0, r1)  # R0^T R1: the step in the first frame's axes
    twist = _rotation_vectors(rel)[..., 2]
    ds = np.linalg.norm(m[nxt[:steps], ..., :3, 3] - m[:steps, ..., :3, 3], axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = np.where(ds > 1e-12, np.degrees(twist) / ds, 0.0)
    used = np.arange(steps - 1 if closed and seam else steps)
    out = np.zeros(m.shape[:-2])
    count = np.zeros(k)
    np.add.at(out, used, rate[used])
    np.add.at(count, used, 1)
    np.add.at(out, nxt[used], rate[used])
    np.add.at(count, nxt[used], 1)
    return out / np.maximum(count, 1).reshape((k,) + (1,) * (out.ndim - 1))


def fold_margin(
    rings: list[np.ndarray], matrices: np.ndarray, closed: bool, seam: np.ndarray | None = None
) -> list[np.ndarray]:
    """How far each section point is from folding: its distance in mm to the fold line.

    Between consecutive frames every section point moves by ``d``; ``J = z . d`` (``z`` the
    mean frame Z) is the discrete Jacobian the sweep's fold check uses: the surface folds where
    ``J`` changes sign across the section. ``J`` is affine in the point's position in the
    section plane, so ``J = 0`` on a line there (for a bend of radius ``R`` it lies ``R`` from
    the path, on the inside of the bend). The margin is the point's distance to that line on
    the side the sweep advances: it is ``R`` minus the point's reach towards the bend's centre,
    and 0 where the section just folds. Where the frames do not turn (a straight path) the line
    is at infinity and the margin is ``inf``. A point's margin is the smaller of the steps
    before and after it.

    Parameters
    ----------
    rings : list of (k, n_i, 3) float
        World points of each profile loop in every section.
    matrices : (k, 4, 4) float
        The section frames.
    closed : bool
        The last section joins the first.
    seam : (sum n_i,) int, optional
        For a closed path whose last section joins the first turned (a Möbius band): the point
        of the first section each point of the last joins, over the stacked loops.

    Returns
    -------
    list of (k, n_i) float
        Millimetres, one array per loop; negative where the section has folded.
    """
    from dqcad.bodies.paths import following_rings

    m = np.asarray(matrices, dtype=float)
    k = len(m)
    if k < 2:
        return [np.full(r.shape[:2], np.inf) for r in rings]
    nxt = np.roll(np.arange(k), -1)
    steps = k if closed else k - 1
    nxt = nxt[:steps]
    z = m[:, :3, 2]
    zmid = z[:steps] + z[nxt]
    zmid /= np.maximum(np.linalg.norm(zmid, axis=1, keepdims=True), 1e-300)
    turn = np.einsum("kij,klj->kil", m[nxt, :3, :3], m[:steps, :3, :3]) - np.eye(3)
    gradient = np.einsum("kji,kj->ki", turn, zmid)  # dJ/dr = (R1 R0^T - I)^T zmid
    gradient -= np.einsum("ki,ki->k", gradient, z[:steps])[:, None] * z[:steps]
    slope = np.linalg.norm(gradient, axis=1)
    jacobians = []
    total = 0.0
    for ring, following in zip(rings, following_rings(rings, closed, seam), strict=True):
        j = np.einsum("kni,ki->kn", following - ring[:steps], zmid)
        jacobians.append(j)
        total += float(j.sum())
    sign = 1.0 if total > 0.0 else -1.0
    out = []
    for ring, j in zip(rings, jacobians, strict=True):
        with np.errstate(divide="ignore", invalid="ignore"):
            step_margin = np.where(slope[:, None] > 1e-12, sign * j / slope[:, None], np.inf)
        margin = np.full(ring.shape[:2], np.inf)
        margin[:steps] = step_margin
        margin[nxt] = np.minimum(margin[nxt], step_margin)
        out.append(margin)
    return out


def _index_derivative(p: np.ndarray, axis: int, closed: bool) -> np.ndarray:
    """Central differences of a sampled grid along ``axis`` per sample step (one-sided at open
    ends)."""
    if closed:
        return 0.5 * (np.roll(p, -1, axis=axis) - np.roll(p, 1, axis=axis))
    return np.gradient(p, axis=axis)


def net_twist_rate(matrices: np.ndarray, closed: tuple[bool, bool]) -> np.ndarray:
    """Twist rate of a sampled frame net along u: turn about each frame's own Z per mm.

    Each column of the net (the frames at one v, in u order) is read as a sweep's frames and
    given :func:`section_twist_rate`: the turn of the frame about its Z (the surface normal of a
    thickened net) per millimetre moved along u. Frames that keep their in-plane axes parallel
    from row to row have a twist rate of zero.

    Parameters
    ----------
    matrices : (ku, kv, 4, 4) float
        The sampled frames.
    closed : (bool, bool)
        Whether the net wraps in u and in v.

    Returns
    -------
    (ku, kv) float
        Degrees per millimetre, signed (right-handed about the frame's +Z).
    """
    return section_twist_rate(matrices, bool(closed[0]))  # the columns side by side


def offset_fold_margin(
    points: np.ndarray,
    normals: np.ndarray,
    closed: tuple[bool, bool],
    distance: np.ndarray | float,
    outwards: bool,
) -> np.ndarray:
    """How much further a sheet offset from a surface could move before it folds, in mm.

    A sheet ``q = p + s n`` has ``dq = (I + s W) dp`` with ``W = dn/dp`` the surface's shape
    operator (estimated from central differences of the sampled points and normals); it folds
    where ``1 + s k = 0`` for a principal curvature ``k`` of ``W``, i.e. at ``s = -1/k``: a
    distance ``R = 1/|k|`` away on the side the normal converges to. A sheet ``distance`` away
    on its side (outwards along ``n``, or inwards) has the margin ``R - distance`` for the
    nearest such ``R`` on that side: for a tube of radius ``R`` thickened inwards by ``t`` the
    inner sheet's margin is ``R - t``. Where the surface does not curve towards that side the
    margin is ``inf``.

    Parameters
    ----------
    points : (ku, kv, 3) float
        Surface points.
    normals : (ku, kv, 3) float
        Unit surface normals.
    closed : (bool, bool)
    distance : (ku, kv) float or float
        How far the sheet lies from the surface, mm (0 for a sheet on the surface itself).
    outwards : bool
        The sheet's side: along ``n`` (the outer sheet) or against it (the inner sheet).

    Returns
    -------
    (ku, kv) float
        Millimetres; negative where the sheet has folded, NaN where the net has no tangent
        plane (a pole).
    """
    p = np.asarray(points, dtype=float)
    n = np.asarray(normals, dtype=float)
    pu, pv = (_index_derivative(p, k, bool(closed[k])) for k in (0, 1))
    nu, nv = (_index_derivative(n, k, bool(closed[k])) for k in (0, 1))
    dot = lambda a, b: np.einsum("...i,...i->...", a, b)  # noqa: E731
    g11, g12, g22 = dot(pu, pu), dot(pu, pv), dot(pv, pv)
    b11, b22 = dot(nu, pu), dot(nv, pv)
    b12 = 0.5 * (dot(nu, pv) + dot(nv, pu))
    # the principal curvatures: det(B - k G) = 0, B = (n_i . p_j), G = (p_i . p_j)
    det_g = g11 * g22 - g12 * g12
    half_trace = 0.5 * (b11 * g22 + b22 * g11 - 2.0 * b12 * g12)
    det_b = b11 * b22 - b12 * b12
    live = det_g > 1e-12 * np.maximum(g11 * g22, 1e-300)
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = np.where(live, half_trace / det_g, np.nan)
        gauss = np.where(live, det_b / det_g, np.nan)
        root = np.sqrt(np.maximum(mean * mean - gauss, 0.0))
        curvatures = np.stack([mean - root, mean + root])
        towards = -curvatures if outwards else curvatures  # > 0 where that side converges
        radius = np.where(towards > 0.0, 1.0 / towards, np.inf).min(axis=0)
    return np.where(live, radius - np.asarray(distance, dtype=float), np.nan)


class _VertexMatch:
    """Find mesh vertices by position: coordinates that agree to ``scale`` are one vertex."""

    def __init__(self, vertices: np.ndarray, scale: float) -> None:
        self.scale = scale
        keys = self._keys(vertices)
        self.order = np.argsort(keys, kind="stable")
        self.sorted = keys[self.order]

    def _keys(self, points: np.ndarray) -> np.ndarray:
        rows = np.ascontiguousarray(np.round(points / self.scale).astype("<i8"))
        return rows.view("V24").ravel()  # one opaque 24-byte key per point

    def __call__(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return (mesh vertex indices, point indices) of the points that are mesh vertices."""
        keys = self._keys(points)
        at = np.minimum(np.searchsorted(self.sorted, keys), len(self.sorted) - 1)
        hit = self.sorted[at] == keys
        return self.order[at[hit]], np.flatnonzero(hit)


def _field_samples(body: Any) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """(placement, points (n, 3), twist (n,), fold margin (n,)) of every framed node's samples.

    Sweeps and lofts give their section points (:func:`section_twist_rate`,
    :func:`fold_margin`); thickened nets the points of both offset sheets
    (:func:`net_twist_rate`, :func:`offset_fold_margin`). Points are in the node's own
    coordinates.
    """
    from dqcad.bodies.nodes import ThickenGrid

    for node, placement in body.placements():
        grid = getattr(node, "grid", None)
        if isinstance(grid, ThickenGrid):
            twist = net_twist_rate(grid.matrices, grid.closed).reshape(-1)
            a, b = {"both": (0.5, 0.5), "out": (1.0, 0.0), "in": (0.0, 1.0)}[node.side]
            for sheet, share, outwards in ((grid.outer, a, True), (grid.inner, b, False)):
                distance = share * grid.thickness
                margin = offset_fold_margin(
                    grid.points, grid.normals, grid.closed, distance, outwards
                )
                yield placement, sheet.reshape(-1, 3), twist, margin.reshape(-1)
        elif grid is not None and hasattr(grid, "loops") and hasattr(grid, "matrices"):
            rings = [np.asarray(loop, dtype=float) for loop in grid.loops]
            closed = bool(grid.closed_path)
            seam = getattr(grid, "seam", None)
            rate = section_twist_rate(grid.matrices, closed, seam is not None)
            margins = fold_margin(rings, grid.matrices, closed, seam)
            for ring, margin in zip(rings, margins, strict=True):
                twist = np.repeat(rate, ring.shape[1])
                yield placement, ring.reshape(-1, 3), twist, margin.reshape(-1)


def _reach(body: Any) -> float:
    """The scale of "near folding": a section's largest reach, or a wall's largest thickness."""
    from dqcad.bodies.nodes import ThickenGrid

    reach = 0.0
    for node, _ in body.placements():
        grid = getattr(node, "grid", None)
        if isinstance(grid, ThickenGrid):
            reach = max(reach, float(np.max(grid.thickness)))
        elif grid is not None and hasattr(grid, "local"):
            reach = max(reach, *(float(np.abs(loc).max()) for loc in grid.local))
    return reach


def _fields(body: Any, vertices: np.ndarray) -> dict[str, Any]:
    """Twist rate and fold margin per mesh vertex, NaN where no framed node put the vertex."""
    twist = np.full(len(vertices), np.nan)
    least = np.full(len(vertices), np.inf)  # fold margin; inf also where nothing curves
    seen = np.zeros(len(vertices), dtype=bool)
    known = np.zeros(len(vertices), dtype=bool)  # a margin was measured (not at a pole)
    size = float(np.ptp(vertices, axis=0).max()) if len(vertices) else 1.0
    scale = max(size, 1e-9) * 1e-7  # coordinates that agree to 1e-7 of the part are one vertex
    match: _VertexMatch | None = None
    for placement, points, rate, margin in _field_samples(body):
        if match is None:  # only a body with framed nodes pays for it
            match = _VertexMatch(vertices, scale)
        world = points @ placement[:3, :3].T + placement[:3, 3]
        mesh_index, point = match(world)
        twist[mesh_index] = rate[point]
        # a vertex two sections share (a seam, a joint) keeps the smaller margin
        np.fmin.at(least, mesh_index, margin[point])
        seen[mesh_index] = True
        known[mesh_index[~np.isnan(margin[point])]] = True
    extent = _reach(body) if match is not None else 0.0
    fold = np.where(seen & known, least, np.nan)
    fields: dict[str, Any] = {}
    if np.isfinite(twist).any():
        peak = float(np.nanmax(np.abs(twist)))
        peak = peak if peak > 1e-9 else 1.0
        fields["twist"] = {
            "label": "twist rate",
            "unit": "deg/mm",
            "range": [-peak, peak],
            "diverging": True,
            "values": twist,
        }
    if not np.isnan(fold).all():
        # the colour scale spans the margins found (most of them), at least the section's reach
        # and at most ten times it: beyond that nothing is near folding
        finite = fold[np.isfinite(fold)]
        reach = extent if extent > 0 else 1.0
        cap = float(np.percentile(finite, 95)) if len(finite) else reach
        cap = float(np.clip(cap, reach, 10.0 * reach))
        shown = np.where(np.isnan(fold), np.nan, np.minimum(fold, cap))
        fields["fold"] = {
            "label": "fold margin",
            "unit": "mm",
            "range": [0.0, cap],
            "diverging": False,
            "capped": True,
            "min": float(np.nanmin(fold)) if np.isfinite(np.nanmin(fold)) else None,
            "values": shown,
        }
    return fields


def _curves(body: Any) -> list[dict[str, Any]]:
    """Dense samples of every frame curve a sweep runs along, for the t-scrubber."""
    out = []
    for placement, node in _swept_nodes(body):
        path = getattr(node, "path", None)
        if not (hasattr(path, "evaluate") and hasattr(path, "velocity")):
            continue  # a sweep along a given batch of frames: no curve to scrub along
        t = np.linspace(0.0, 1.0, CURVE_SAMPLES)
        matrices = placement @ np.asarray(path.evaluate(t).as_matrix(), dtype=float)
        linear, angular = path.velocity(t)
        z = matrices[:, :3, 2]
        speed = np.linalg.norm(linear, axis=1)
        world_angular = angular @ placement[:3, :3].T
        with np.errstate(divide="ignore", invalid="ignore"):
            twist = np.where(
                speed > 1e-12, np.degrees(np.einsum("ki,ki->k", world_angular, z)) / speed, 0.0
            )
        out.append({"t": _b64(t), "matrices": _b64(_column_major(matrices)), "twist": _b64(twist)})
    return out


def scene_data(
    parts: dict[str, Any],
    vertices: np.ndarray,
    faces: np.ndarray,
    source: np.ndarray | None = None,
) -> dict[str, Any]:
    """The JSON the page reads beside the GLB: bounds, frames, curves and per-vertex fields.

    Parameters
    ----------
    parts : dict of str to Body
        The built parts, in the order :func:`combined_mesh` stacked them.
    vertices : (n, 3) float
        The stacked vertices.
    faces : (m, 3) int
    source : (k,) int, optional
        The GLB's vertices as indices into ``vertices`` (:func:`shading_mesh`); the fields are
        given in that order. Default: the GLB has ``vertices`` themselves.

    Returns
    -------
    dict
        JSON-ready. Arrays are base64 float32; matrices are column-major 4 x 4. Each field has
        ``label``, ``unit``, ``range`` (the colour scale's ends), ``diverging`` and ``values``
        (NaN where no sweep or loft made the vertex).
    """
    from dqcad.render import collect_frame_sets

    frame_sets = []
    curves: list[dict[str, Any]] = []
    per_part: dict[str, list[dict[str, Any] | None]] = {"twist": [], "fold": []}
    sizes = []
    offset = 0
    for body in parts.values():
        for fs in collect_frame_sets(body):
            frame_sets.append(
                {
                    "control": _b64(_column_major(fs.control)),
                    "controlCount": len(fs.control),
                    "samples": _b64(_column_major(fs.samples)),
                    "sampleCount": len(fs.samples),
                    "shape": list(fs.shape) if fs.shape is not None else None,
                    "closed": list(fs.closed) if isinstance(fs.closed, tuple) else fs.closed,
                }
            )
        curves += _curves(body)
        n = len(body._cached_triangles()[0])
        fields = _fields(body, vertices[offset : offset + n])
        for name in per_part:
            per_part[name].append(fields.get(name))
        sizes.append(n)
        offset += n
    lo = vertices.min(axis=0) if len(vertices) else np.zeros(3)
    hi = vertices.max(axis=0) if len(vertices) else np.zeros(3)
    merged = _merge_fields(per_part, sizes)
    for field_ in merged.values():
        values = field_["values"] if source is None else field_["values"][source]
        field_["values"] = _b64(values)
    return {
        "bounds": [lo.tolist(), hi.tolist()],
        "vertexCount": len(vertices) if source is None else len(source),
        "triangleCount": len(faces),
        "frameSets": frame_sets,
        "curves": curves,
        "fields": merged,
    }


def _merge_fields(
    per_part: dict[str, list[dict[str, Any] | None]], sizes: list[int]
) -> dict[str, dict[str, Any]]:
    """One field over all parts' vertices (NaN on parts without it)."""
    out = {}
    for name, items in per_part.items():
        present = [f for f in items if f is not None]
        if not present:
            continue
        merged = dict(present[0])
        merged["range"] = [
            min(f["range"][0] for f in present),
            max(f["range"][1] for f in present),
        ]
        if "min" in merged:
            lows = [f["min"] for f in present if f.get("min") is not None]
            merged["min"] = min(lows) if lows else None
        merged["values"] = np.concatenate(
            [f["values"] if f is not None else np.full(n, np.nan) for f, n in
             zip(items, sizes, strict=True)]
        )  # fmt: skip
        assert all(math.isfinite(v) for v in merged["range"])
        out[name] = merged
    return out
