"""Headless shaded rendering of triangle meshes and frame triads to PNG (numpy z-buffer)."""

from __future__ import annotations

import math
import os
import struct
import zlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.errors import InputError
from dqcad.files import write_atomic

__all__ = [
    "VIEWS",
    "FrameSet",
    "Scene",
    "collect_frame_sets",
    "render",
    "render_body",
    "save_png",
    "view_basis",
]

#: Named views: the direction the camera looks *from* and the screen's up direction.
VIEWS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "iso": ((1.0, -1.0, 1.0), (0.0, 0.0, 1.0)),
    "iso-back": ((-1.0, 1.0, 1.0), (0.0, 0.0, 1.0)),
    "iso-left": ((-1.0, -1.0, 1.0), (0.0, 0.0, 1.0)),
    "iso-right": ((1.0, 1.0, 1.0), (0.0, 0.0, 1.0)),
    "front": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    "back": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "right": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "left": ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "top": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    "bottom": ((0.0, 0.0, -1.0), (0.0, -1.0, 0.0)),
}

_BASE_COLOR = np.array([0.62, 0.70, 0.82])
_BACK_COLOR = np.array([0.85, 0.35, 0.30])  # inside faces of open meshes show up red
_BACKGROUND = (np.array([250.0, 250.0, 252.0]), np.array([214.0, 220.0, 230.0]))
_AXIS_COLORS = np.array([[0.86, 0.12, 0.12], [0.10, 0.62, 0.16], [0.12, 0.28, 0.90]])
_HIDDEN_ALPHA = 0.5  # frames inside the solid (a sweep's path runs inside it) stay readable
_PIXEL_BUDGET = 3_000_000  # candidate pixels per rasterisation chunk (bounds memory)


@dataclass(frozen=True)
class FrameSet:
    """Frames to draw as axis triads: a curve's control frames and its sampled frames.

    ``control`` is (n, 4, 4) and ``samples`` is (k, 4, 4), homogeneous world matrices.
    """

    control: np.ndarray
    samples: np.ndarray
    #: a closed curve (the control polygon wraps), or per direction (u, v) for a net
    closed: bool | tuple[bool, bool] = False
    #: (m, n) when the control frames are a net (drawn as rows and columns), else None
    shape: tuple[int, ...] | None = None


@dataclass
class Scene:
    """What :func:`render` draws: a mesh, frame sets and a camera."""

    vertices: np.ndarray
    faces: np.ndarray
    frame_sets: Sequence[FrameSet] = ()


def view_basis(view: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the camera's (right, up, forward) unit vectors for a named or ``az,el`` view.

    Parameters
    ----------
    view : str
        A key of :data:`VIEWS`, or ``"AZ,EL"``: azimuth from +X towards +Y and elevation above
        the XY plane, in degrees, of the direction the camera looks from.

    Returns
    -------
    right, up, forward : ndarray, each (3,)
        ``forward`` points from the camera into the scene.
    """
    if view in VIEWS:
        eye, up_hint = (np.asarray(v, dtype=float) for v in VIEWS[view])
    else:
        try:
            az, el = (float(v) for v in view.split(","))
        except ValueError:
            names = ", ".join(VIEWS)
            raise InputError(
                f"expected a view among {names} or 'AZ,EL' degrees, got {view!r}"
            ) from None
        if not (math.isfinite(az) and math.isfinite(el)) or abs(el) > 90:
            raise InputError(f"expected an elevation within [-90, 90] degrees, got {view!r}")
        a, e = math.radians(az), math.radians(el)
        eye = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
        up_hint = (
            np.array([0.0, 0.0, 1.0])
            if abs(el) < 89.9
            else np.array([-math.cos(a), -math.sin(a), 0.0])
        )
    forward = -eye / np.linalg.norm(eye)
    right = np.cross(forward, up_hint)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    return right, up, forward


def check_size(size: Any) -> tuple[int, int]:
    """Parse ``"WxH"`` or a pair into (width, height) pixels, each in [16, 8192]."""
    if isinstance(size, str):
        parts = size.lower().split("x")
        try:
            width, height = (int(p) for p in parts)
        except ValueError:
            raise InputError(f"expected an image size like 800x600, got {size!r}") from None
    else:
        try:
            width, height = (int(v) for v in size)
        except (TypeError, ValueError):
            raise InputError(f"expected an image size (width, height), got {size!r}") from None
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise InputError(f"expected width and height within 16..8192 pixels, got {width}x{height}")
    return width, height


def render(
    vertices: np.ndarray,
    faces: np.ndarray,
    *,
    size: Any = (800, 600),
    view: str = "iso",
    frame_sets: Iterable[FrameSet] = (),
    supersample: int = 2,
    edges: bool = True,
) -> np.ndarray:
    """Render a triangle mesh (and optional frame triads) with flat Lambert shading.

    Orthographic camera, z-buffer, two lights, crease and silhouette lines. No display or GPU.

    Parameters
    ----------
    vertices : array_like, (n, 3)
        Vertex positions.
    faces : array_like, (m, 3)
        Vertex indices, counter-clockwise seen from outside.
    size : str or (int, int)
        Image size ``"WxH"`` or (width, height) in pixels.
    view : str
        A name in :data:`VIEWS` or ``"AZ,EL"`` degrees.
    frame_sets : iterable of FrameSet
        Frames drawn as triads: x red, y green, z blue; control frames larger, with the
        control polygon; parts hidden behind the solid are drawn faint.
    supersample : int
        Anti-aliasing factor (1 to 4).
    edges : bool
        Draw silhouette and crease lines.

    Returns
    -------
    ndarray, (height, width, 3) uint8
    """
    width, height = check_size(size)
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise InputError(f"expected vertices with shape (n, 3), got {vertices.shape}")
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise InputError(f"expected faces with shape (m, 3), got {faces.shape}")
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise InputError(
            f"face indices must lie in [0, {len(vertices)}), got {faces.min()}..{faces.max()}"
        )
    if not np.isfinite(vertices).all():
        raise InputError("expected finite vertex coordinates, got NaN or inf")
    if not 1 <= int(supersample) <= 4:
        raise InputError(f"expected supersample within 1..4, got {supersample}")
    # keep the supersampled buffers to about 16 megapixels whatever the image size
    s = max(1, min(int(supersample), int(math.sqrt(16e6 / (width * height)))))
    frame_sets = list(frame_sets)
    right, up, forward = view_basis(view)
    basis = np.stack([right, up, forward])

    # fit everything that will be drawn (mesh and triads) into the frame with a margin
    extent_points = [vertices] if len(vertices) else []
    triads = _triad_segments(frame_sets, vertices)
    if len(triads[0]):
        extent_points.append(triads[0].reshape(-1, 3))
    if not extent_points:
        raise InputError("nothing to render: the mesh is empty and no frames were given")
    cam = np.concatenate(extent_points) @ basis.T
    lo, hi = cam.min(axis=0), cam.max(axis=0)
    centre = (lo + hi) / 2
    span = np.maximum(hi - lo, 1e-9)
    W, H = width * s, height * s
    scale = 0.9 * min(W / span[0], H / span[1])

    def to_screen(p: np.ndarray) -> np.ndarray:
        c = (p @ basis.T) - centre
        return np.stack([W / 2 + c[..., 0] * scale, H / 2 - c[..., 1] * scale, c[..., 2]], axis=-1)

    screen = to_screen(vertices) if len(vertices) else np.zeros((0, 3))
    tri_id, depth = _rasterise(screen, faces, W, H)

    # flat shading from world-space face normals
    image = _background(W, H)
    covered = tri_id >= 0
    if faces.size:
        tri = vertices[faces]
        normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        lengths = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = normals / np.where(lengths > 0, lengths, 1.0)
        # orthographic camera: each face is seen from one side, so its colour is per face
        facing = normals @ forward < 0
        n = np.where(facing[:, None], normals, -normals)
        key = _unit(-forward + 0.6 * up - 0.5 * right)
        fill = _unit(-forward - 0.3 * up + 0.6 * right)
        light = 0.30 + 0.62 * np.clip(n @ key, 0, 1) + 0.22 * np.clip(n @ fill, 0, 1)
        colour = np.where(facing[:, None], _BASE_COLOR, _BACK_COLOR) * light[:, None]
        image[covered] = np.clip(colour, 0, 1)[tri_id[covered]] * 255
        if edges:
            _draw_edges(image, tri_id, normals, depth, span, s)

    if len(triads[0]):
        _draw_segments(image, depth, to_screen(triads[0]), triads[1], triads[2] * s, scale)
    return _downsample(image, s)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _background(W: int, H: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, H)[:, None, None]
    top, bottom = _BACKGROUND
    return np.broadcast_to((1 - t) * top + t * bottom, (H, W, 3)).copy()


def _rasterise(
    screen: np.ndarray, faces: np.ndarray, W: int, H: int
) -> tuple[np.ndarray, np.ndarray]:
    """Return per-pixel triangle index (-1 for none) and depth, (H, W) each."""
    tri_id = np.full(H * W, -1, dtype=np.int64)
    depth = np.full(H * W, np.inf)
    if not faces.size:
        return tri_id.reshape(H, W), depth.reshape(H, W)
    p = screen[faces]  # (m, 3, 3)
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    x0 = np.clip(np.ceil(x.min(axis=1) - 0.5), 0, W).astype(np.int64)
    x1 = np.clip(np.floor(x.max(axis=1) - 0.5), -1, W - 1).astype(np.int64)
    y0 = np.clip(np.ceil(y.min(axis=1) - 0.5), 0, H).astype(np.int64)
    y1 = np.clip(np.floor(y.max(axis=1) - 0.5), -1, H - 1).astype(np.int64)
    w = x1 - x0 + 1
    h = y1 - y0 + 1
    keep = np.flatnonzero((w > 0) & (h > 0) & (np.abs(area) > 1e-12))
    if not keep.size:
        return tri_id.reshape(H, W), depth.reshape(H, W)
    # depth quantised above the triangle index in one int64: a single minimum per pixel
    # resolves the nearest triangle and its depth together
    index_bits = max(1, int(len(faces)).bit_length())
    zmin, zmax = z[keep].min(), z[keep].max()
    zscale = (2.0 ** (62 - index_bits) - 1) / max(zmax - zmin, 1e-12)
    key_buffer = np.full(H * W, np.iinfo(np.int64).max, dtype=np.int64)
    # chunks bounded by bounding-box area, an upper bound of the pixels a chunk can produce
    cumulative = np.cumsum((w * h)[keep])
    start = 0
    while start < len(keep):
        base = cumulative[start - 1] if start else 0
        stop = max(int(np.searchsorted(cumulative, base + _PIXEL_BUDGET, side="right")), start + 1)
        chunk = keep[start:stop]
        start = stop
        # one (triangle, pixel row) pair per row the triangle spans; its exact x-span from the
        # three edges keeps thin slanted triangles from scanning their whole bounding box
        rows = h[chunk]
        t = np.repeat(chunk, rows)
        py = y0[t] + np.arange(rows.sum()) - np.repeat(np.cumsum(rows) - rows, rows)
        cy = py + 0.5
        low = np.full(len(t), np.inf)
        high = np.full(len(t), -np.inf)
        for a, b in ((0, 1), (1, 2), (2, 0)):
            ya, yb = y[t, a], y[t, b]
            crosses = (np.minimum(ya, yb) <= cy) & (cy <= np.maximum(ya, yb)) & (ya != yb)
            with np.errstate(divide="ignore", invalid="ignore"):
                xc = x[t, a] + (cy - ya) * (x[t, b] - x[t, a]) / (yb - ya)
            low = np.where(crosses, np.minimum(low, xc), low)
            high = np.where(crosses, np.maximum(high, xc), high)
        first = np.clip(np.ceil(low - 0.5), 0, W).astype(np.int64, copy=False)
        last = np.clip(np.floor(high - 0.5), -1, W - 1)
        count = np.where(np.isfinite(low), last - first + 1, 0).astype(np.int64)
        count = np.maximum(count, 0)
        t, py, first = np.repeat(t, count), np.repeat(py, count), np.repeat(first, count)
        px = first + np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        cx, cy = px + 0.5, py + 0.5
        xa, ya = x[t, 0], y[t, 0]
        inv = 1.0 / area[t]
        l1 = ((cx - xa) * (y[t, 2] - ya) - (cy - ya) * (x[t, 2] - xa)) * inv
        l2 = ((x[t, 1] - xa) * (cy - ya) - (y[t, 1] - ya) * (cx - xa)) * inv
        zz = (1.0 - l1 - l2) * z[t, 0] + l1 * z[t, 1] + l2 * z[t, 2]
        q = np.clip((zz - zmin) * zscale, 0, 2.0 ** (62 - index_bits) - 1).astype(np.int64)
        np.minimum.at(key_buffer, py * W + px, (q << index_bits) | t)
    hit = key_buffer != np.iinfo(np.int64).max
    ids = key_buffer[hit] & ((1 << index_bits) - 1)
    tri_id[hit] = ids
    depth[hit] = (key_buffer[hit] >> index_bits) / zscale + zmin
    return tri_id.reshape(H, W), depth.reshape(H, W)


def _draw_edges(image, tri_id, normals, depth, span, s) -> None:
    """Darken silhouettes (coverage or depth jumps) and creases (normal turns > ~35 deg)."""
    covered = tri_id >= 0
    edge = np.zeros(covered.shape, dtype=bool)
    jump = 0.02 * float(span.max())
    finite = np.where(covered, depth, 0.0)
    for axis in (0, 1):
        a = [slice(None)] * 2
        b = [slice(None)] * 2
        a[axis], b[axis] = slice(1, None), slice(None, -1)
        ta, tb = tuple(a), tuple(b)
        ia, ib = tri_id[ta], tri_id[tb]
        both = (ia >= 0) & (ib >= 0)
        mark = (ia >= 0) ^ (ib >= 0)
        mark |= both & (np.abs(finite[ta] - finite[tb]) > jump)
        differ = both & (ia != ib)  # normals can only turn where the triangle changes
        turn = np.einsum("ij,ij->i", normals[ia[differ]], normals[ib[differ]]) < 0.82
        mark[differ] |= turn
        edge[ta] |= mark
        edge[tb] |= mark
    if s > 1:
        # thicken to about one output pixel
        grown = edge.copy()
        grown[1:] |= edge[:-1]
        grown[:, 1:] |= edge[:, :-1]
        edge = grown
    image[edge] = image[edge] * 0.35 + np.array([30.0, 34.0, 42.0]) * 0.65


def _triad_segments(frame_sets: list[FrameSet], vertices: np.ndarray):
    """Return segment endpoints (n, 2, 3), colours (n, 3) and widths (n,) for the triads."""
    if not frame_sets:
        return np.zeros((0, 2, 3)), np.zeros((0, 3)), np.zeros(0)
    pts = [vertices] if len(vertices) else []
    pts += [f.control[:, :3, 3] for f in frame_sets] + [f.samples[:, :3, 3] for f in frame_sets]
    allp = np.concatenate(pts)
    diag = float(np.linalg.norm(allp.max(axis=0) - allp.min(axis=0))) or 1.0
    segs, cols, widths = [], [], []

    def triads(m: np.ndarray, length: float, width: float, fade: float) -> None:
        origin = m[:, :3, 3]
        for axis in range(3):
            tip = origin + length * m[:, :3, axis]
            segs.append(np.stack([origin, tip], axis=1))
            colour = _AXIS_COLORS[axis] * fade + (1 - fade) * 0.95
            cols.append(np.broadcast_to(colour, (len(m), 3)))
            widths.append(np.full(len(m), width))

    for fs in frame_sets:
        samples = fs.samples
        if len(samples) > 48:
            samples = samples[np.linspace(0, len(samples) - 1, 48).round().astype(int)]
        if len(samples):
            triads(samples, min(0.035 * diag, 0.8 * _spacing(samples)), 1.6, 0.7)
        c = fs.control[:, :3, 3]
        if fs.shape is not None and len(fs.shape) == 2:
            net = c.reshape(*fs.shape, 3)
            wrap_u, wrap_v = fs.closed if isinstance(fs.closed, tuple) else (False, False)
            along_v = np.concatenate([net, net[:, :1]], axis=1) if wrap_v else net
            along_u = np.concatenate([net, net[:1]], axis=0) if wrap_u else net
            rows = np.stack([along_v[:, :-1], along_v[:, 1:]], axis=2).reshape(-1, 2, 3)
            columns = np.stack([along_u[:-1], along_u[1:]], axis=2).reshape(-1, 2, 3)
            ends = np.concatenate([rows, columns])
        elif len(c) > 1:
            ends = np.stack([c[:-1], c[1:]], axis=1)
            if fs.closed is True:
                ends = np.concatenate([ends, np.stack([c[-1:], c[:1]], axis=1)])
        else:
            ends = np.zeros((0, 2, 3))
        if len(ends):
            segs.append(ends)
            cols.append(np.full((len(ends), 3), 0.35))
            widths.append(np.full(len(ends), 1.4))
        if len(fs.control):
            triads(fs.control, min(0.08 * diag, 0.7 * _spacing(fs.control)), 3.2, 1.0)
    return np.concatenate(segs), np.concatenate(cols), np.concatenate(widths)


def _spacing(matrices: np.ndarray) -> float:
    """Median distance from each frame origin to its nearest neighbour (inf for one frame)."""
    p = matrices[:, :3, 3]
    if len(p) < 2:
        return math.inf
    if len(p) > 400:
        p = p[np.linspace(0, len(p) - 1, 400).round().astype(int)]
    d = np.linalg.norm(p[:, None] - p[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    nearest = d.min(axis=1)
    nearest = nearest[nearest > 0]
    return float(np.median(nearest)) if len(nearest) else math.inf


def _draw_segments(image, depth, ends, colours, widths, scale) -> None:
    """Stamp each segment as discs along its length; parts behind the solid are faint."""
    H, W = depth.shape
    a, b = ends[:, 0], ends[:, 1]
    length = np.linalg.norm(b[:, :2] - a[:, :2], axis=1)
    steps = np.maximum(2, np.ceil(length / 0.5).astype(np.int64) + 1)
    owner = np.repeat(np.arange(len(ends)), steps)
    t = (np.arange(steps.sum()) - np.repeat(np.cumsum(steps) - steps, steps)) / np.repeat(
        steps - 1, steps
    )
    p = a[owner] + (b - a)[owner] * t[:, None]
    bias = 2.0 / scale
    reach = int(math.ceil(widths.max() / 2))
    # per pixel the topmost segment wins (later ones are drawn over earlier ones) and within
    # one segment a visible sample over a hidden one; blending once keeps hidden parts faint
    top = np.full(H * W, -1, dtype=np.int64)
    for dy in range(-reach, reach + 1):
        for dx in range(-reach, reach + 1):
            sel = math.hypot(dx, dy) <= widths[owner] / 2
            if not sel.any():
                continue
            px = np.floor(p[sel, 0]).astype(np.int64) + dx
            py = np.floor(p[sel, 1]).astype(np.int64) + dy
            ok = (px >= 0) & (px < W) & (py >= 0) & (py < H)
            px, py = px[ok], py[ok]
            visible = p[sel][ok, 2] <= depth[py, px] + bias
            np.maximum.at(top, py * W + px, owner[sel][ok] * 2 + visible)
    drawn = np.flatnonzero(top >= 0)
    alpha = np.where(top[drawn] % 2 == 1, 1.0, _HIDDEN_ALPHA)[:, None]
    flat = image.reshape(-1, 3)
    flat[drawn] = flat[drawn] * (1 - alpha) + colours[top[drawn] // 2] * 255 * alpha


def _downsample(image: np.ndarray, s: int) -> np.ndarray:
    if s > 1:
        H, W = image.shape[0] // s, image.shape[1] // s
        image = image[: H * s, : W * s].reshape(H, s, W, s, 3).mean(axis=(1, 3))
    return np.clip(image + 0.5, 0, 255).astype(np.uint8)


def save_png(image: np.ndarray, path: str | os.PathLike[str]) -> None:
    """Write an (H, W, 3) uint8 image as PNG, atomically (temporary file then rename)."""
    image = np.ascontiguousarray(image, dtype=np.uint8)
    if image.ndim != 3 or image.shape[2] != 3:
        raise InputError(f"expected an image with shape (H, W, 3), got {image.shape}")
    height, width = image.shape[:2]
    rows = np.concatenate(
        [np.zeros((height, 1), dtype=np.uint8), image.reshape(height, -1)], axis=1
    )

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
    data += chunk(b"IDAT", zlib.compress(rows.tobytes(), 6)) + chunk(b"IEND", b"")
    write_atomic(path, data)


def collect_frame_sets(body: Any) -> list[FrameSet]:
    """Find the frames of every sweep, loft and thickened net in a Body tree, in world space.

    A sweep along a FrameCurve gives the curve's control frames and the sampled section frames;
    a sweep along a frame batch and a loft give their frames; a thickened FrameNet gives its
    control net. ``Moved`` placements (and so patterns) are composed onto the frames below.
    Each node says which frames it is built from (:meth:`Body.node_frames`).

    Returns
    -------
    list of FrameSet
    """
    out: list[FrameSet] = []
    for node, placement in body.placements():
        frames = node.node_frames()
        if frames is None:
            continue
        samples = np.asarray(frames.samples, dtype=float)
        if samples.ndim == 4:  # a sampled net: an even sub-grid of at most 9 x 9 triads
            rows = np.unique(np.linspace(0, samples.shape[0] - 1, 9).round().astype(int))
            cols = np.unique(np.linspace(0, samples.shape[1] - 1, 9).round().astype(int))
            samples = samples[rows][:, cols].reshape(-1, 4, 4)
        control = np.asarray(frames.control, dtype=float)
        out.append(FrameSet(placement @ control, placement @ samples, frames.closed, frames.shape))
    return out


def render_body(body: Any, *, frames: bool = False, **kwargs: Any) -> np.ndarray:
    """Render a Body's mesh, optionally with the frames of every sweep/loft/net in it.

    Keyword arguments go to :func:`render`.
    """
    vertices, faces = body.triangles()
    sets = collect_frame_sets(body) if frames else []
    return render(vertices, faces, frame_sets=sets, **kwargs)
