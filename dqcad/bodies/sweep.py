"""Sweeps: a profile placed in sampled frames (lofts: `loft.py`; their shared base: `swept.py`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dqcad.dsl.framecurve import CurveSamples
from dqcad.errors import GeometryError, InputError
from dqcad.limits import per_sample
from dqcad.tolerances import Tolerance, as_tolerance, check_segments

from .loft import Loft, loft
from .paths import (
    align_to_tangent,
    check_folds,
    check_overlaps,
    is_frame_curve,
    path_samples,
    place_rings,
    refine_for_scale,
    refine_for_tangent,
)
from .sections import (
    Section,
    seam_permutation,
    section_of,
    split_segments,
    symmetry_turns,
)
from .swept import (
    Align,
    SectionGrid,
    _check_align,
    _check_closed,
    _check_node,
    _frozen_batch,
    _limit_rings,
    _line_pieces,
    _Swept,
)
from .tree import NodeFrames, control_matrices

__all__ = ["Align", "Loft", "SectionGrid", "Sweep", "loft", "sweep"]


def _scale_values(scale: Any, path: CurveSamples, where: str) -> np.ndarray:
    k = len(path.t)
    if scale is None:
        attrs = path.attributes
        if "scale" in attrs:
            scale = np.column_stack([attrs["scale"], attrs["scale"]])
        elif "scale_x" in attrs or "scale_y" in attrs:
            scale = np.column_stack(
                [attrs.get("scale_x", np.ones(k)), attrs.get("scale_y", np.ones(k))]
            )
        else:
            return np.ones((k, 2))
    elif callable(scale):
        scale = call_scale(scale, path.t, where)
        if np.shape(scale) == (k,):
            # A callable answers per path parameter: (k,) is uniform even when k == 2.
            scale = np.column_stack([scale, scale])
    try:
        s = np.asarray(scale, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"expected numbers for the scale of {where}, got {scale!r}") from None
    if s.ndim == 0:
        s = np.full((k, 2), float(s))
    elif s.shape == (2,):
        s = np.broadcast_to(s, (k, 2)).copy()
    elif s.shape == (k,):
        s = np.column_stack([s, s])
    elif s.shape != (k, 2):
        raise InputError(
            f"expected scale as a number, (2,), ({k},) or ({k}, 2) for the {k} frames of "
            f"{where}, got shape {s.shape}"
        )
    bad = ~np.isfinite(s) | (s <= 0.0)
    if bad.any():
        j = int(np.flatnonzero(bad.any(axis=1))[0])
        raise InputError(
            f"expected positive finite scale factors for {where}, got {s[j].tolist()} at "
            f"t = {path.t[j]:.6g} (frame {j})"
        )
    return s


def call_scale(scale: Any, t: np.ndarray, where: str = "the sweep") -> Any:
    """``scale(t)`` for a user's scale function; what it raises becomes an InputError.

    Parameters
    ----------
    scale : callable (ndarray (k,)) -> array_like
    t : ndarray, shape (k,)
        Path parameters in [0, 1].
    where : str
        The operation, for the message.

    Returns
    -------
    array_like
        What the function returned (checked by the caller).

    Raises
    ------
    InputError
        Naming the exception the function raised (kept as the cause).
    """
    try:
        return scale(t)
    except Exception as exc:
        raise InputError(
            f"the scale function given to {where} raised {type(exc).__name__}: {exc} when "
            f"called with {len(t)} path parameters t in [{t.min():.4g}, {t.max():.4g}]; it must "
            "take an array of t and return one scale (or an (x, y) pair) per t"
        ) from exc


def _largest_scale(scale: Any, path: Any) -> float:
    """An estimate (>= 1) of the largest factor a varying scale reaches, for the curve sampling.

    A callable is probed on a uniform grid; ``scale_x``/``scale_y`` attributes are blended with
    non-negative weights, so their largest control value bounds them. Malformed values give 1
    here and are reported by :func:`_scale_values` with their shape.
    """
    try:
        if callable(scale):
            values = np.asarray(call_scale(scale, np.linspace(0.0, 1.0, 65)), dtype=np.float64)
        elif scale is None and is_frame_curve(path):
            attrs = path.attributes
            values = np.array(
                [np.abs(attrs[n]).max() for n in ("scale_x", "scale_y") if n in attrs]
            )
        else:
            return 1.0
    except (TypeError, ValueError):
        return 1.0
    finite = values[np.isfinite(values)]
    return max(1.0, float(np.abs(finite).max(initial=1.0)))


def _sweep_grid(
    profile: Any,
    path: Any,
    align: str,
    closed: bool | None,
    scale: Any,
    samples: int | None,
    segments: int | None,
    tol: Tolerance,
    own_pieces: tuple[np.ndarray, ...] | None = None,
) -> SectionGrid:
    where = "the sweep"
    section = section_of(profile, tol, segments, f"{where} profile")
    reach = section.extent
    if isinstance(scale, int | float) or (
        isinstance(scale, tuple | list) and all(isinstance(x, int | float) for x in scale)
    ):
        # A fixed scale is known before sampling: let the curve's sampling see the true reach.
        reach *= max(1.0, float(np.max(np.abs(np.asarray(scale, dtype=np.float64)), initial=1)))
    else:
        reach *= _largest_scale(scale, path)

    def seam_ok(angle: float) -> bool:
        return seam_permutation(section.points, angle, tol.chordal) is not None

    if isinstance(samples, int) and samples > 0:  # known before the path is sampled
        _limit_rings(where, samples, section.points)
    around = sum(len(p) for p in section.points)
    with per_sample("triangles", 2 * around, f"{where} (a section of {around:,} points)"):
        frames = _frames(path, align, closed, samples, tol, reach, seam_ok, scale, section.extent)
    s = _scale_values(scale, frames, where)
    local, loops, seam = _placed(section.points, s, frames, tol, where)
    index, parameter = section.edge_index, section.edge_parameter
    pieces = _line_pieces(loops, frames, seam, section.straight_segments(), tol)
    straight = section.straight_segments()
    if samples is None:
        own_pieces = pieces
    elif is_frame_curve(path) and any(f.any() for f in straight):
        # The cuts are a property of the tolerance, not of the sample count: at least as many
        # as the tolerance's own sampling needs, so a sweep resampled more densely (as the
        # B-rep kernel does to check its fit) keeps the same points around the section.
        if own_pieces is None:
            with per_sample("triangles", 2 * around, f"{where} (a section of {around:,} points)"):
                own_pieces = _own_sweep_pieces(
                    section, path, align, closed, scale, tol, reach, seam_ok
                )
        if own_pieces is not None:
            pieces = tuple(np.maximum(a, b) for a, b in zip(pieces, own_pieces, strict=True))
    if any((p > 1).any() for p in pieces):
        base, index, parameter = split_segments(section.points, index, parameter, pieces)
        local, loops, seam = _placed(base, s, frames, tol, where)
    extent = max(float(np.linalg.norm(p, axis=-1).max()) for p in local)
    sign = check_folds(list(loops), frames.matrices, frames.t, frames.closed, extent, where, seam)
    check_overlaps(list(loops), list(local), frames.matrices, frames.t, frames.closed, where)
    return SectionGrid(
        frames.t,
        frames.matrices,
        loops,
        local,
        index,
        parameter,
        frames.closed,
        sign,
        seam,
        frames.seam_turn,
        own_pieces,
    )


def _own_sweep_pieces(
    section: Section,
    path: Any,
    align: str,
    closed: bool | None,
    scale: Any,
    tol: Tolerance,
    reach: float,
    seam_ok: Any,
) -> tuple[np.ndarray, ...] | None:
    """The straight-segment cuts of the tolerance's own sampling of a sweep, or None."""
    where = "the sweep"
    own = _frames(path, align, closed, None, tol, reach, seam_ok, scale, section.extent)
    try:
        own_scale = _scale_values(scale, own, where)
    except InputError:
        # Per-frame scale values fit the given samples only.
        return None
    _, own_loops, own_seam = _placed(section.points, own_scale, own, tol, where)
    return _line_pieces(own_loops, own, own_seam, section.straight_segments(), tol)


def _frames(
    path: Any,
    align: str,
    closed: bool | None,
    samples: int | None,
    tol: Tolerance,
    reach: float,
    seam_ok: Any,
    scale: Any = None,
    extent: float = 0.0,
) -> CurveSamples:
    """Sampled frames of ``path``; a FrameCurve is refined where a varying ``scale`` bulges.

    ``reach`` is the section's reach at its largest scale (for the curve's sampling),
    ``extent`` the unscaled one (a change of scale moves section points by that much).
    """
    where = "the sweep path"
    frames = path_samples(path, closed, samples, tol, where, extent=reach, seam_ok=seam_ok)
    if samples is None and is_frame_curve(path):
        varying = callable(scale) or (
            scale is None and ({"scale_x", "scale_y"} & set(frames.attributes))
        )
        if varying:

            def scale_of(p: CurveSamples, t: np.ndarray) -> np.ndarray:
                if callable(scale):
                    s = np.asarray(call_scale(scale, t), dtype=np.float64)
                    return np.broadcast_to(s.reshape(s.shape + (1,) * (2 - s.ndim)), (len(t), 2))
                ones = np.ones(len(t))
                return np.column_stack(
                    [
                        np.asarray(path.attribute(n, t)) if n in p.attributes else ones
                        for n in ("scale_x", "scale_y")
                    ]
                )

            try:
                frames = refine_for_scale(path, frames, scale_of, tol, extent)
            except (TypeError, ValueError):
                pass  # a malformed callable is reported by _scale_values with its shape
    if align == "tangent":
        if samples is None and is_frame_curve(path):
            frames = refine_for_tangent(path, frames, tol, reach)
        frames = align_to_tangent(frames, where)
    return frames


def _placed(
    points: tuple[np.ndarray, ...],
    scale: np.ndarray,
    frames: CurveSamples,
    tol: Tolerance,
    where: str,
) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...], np.ndarray | None]:
    """The scaled local loops, their world rings and the seam permutation (None: no seam)."""
    _limit_rings(where, len(frames.matrices), points)
    local = tuple(p[None] * scale[:, None, :] for p in points)
    loops = tuple(place_rings(frames.matrices, p, np.ones_like(scale)) for p in local)
    if frames.seam_turn == 0.0:
        return local, loops, None
    # The last ring joins the first ring's section turned by the seam: the section (as the
    # first frame scales it) must land on itself, point for point.
    first = tuple(p[0] for p in local)
    seam = seam_permutation(first, frames.seam_turn, tol.chordal)
    if seam is None:
        symmetry = symmetry_turns(first, tol.chordal)
        turns = ", ".join(f"{a:.4g}" for a in symmetry)
        if len(symmetry) > 8:
            turns = f"multiples of {symmetry[1]:.4g}"
        raise GeometryError(
            f"{where} is closed with its end frame turned {math.degrees(frames.seam_turn):.4g} "
            f"degrees about its own Z axis from its start frame (a Möbius-like seam), but that "
            f"turn does not map the discretised section onto itself within "
            f"{tol.chordal:g} mm; this section maps onto itself only under turns of {turns} "
            f"degrees: end the path on the start frame turned by one of those (0 closes "
            f"exactly, 180 suits a rect, 120 an equilateral triangle), or use a section with "
            f"that symmetry"
        )
    return local, loops, seam


@dataclass(frozen=True, eq=False)
class Sweep(_Swept):
    """A profile swept through sampled frames (see :func:`sweep`, which builds and checks it).

    Parameters
    ----------
    profile : Profile or polygons
        The section, as given to :func:`sweep`.
    path : FrameCurve or ndarray
        The FrameCurve, or the frame batch (stored read-only).
    align : {"frame", "tangent"}
    closed : bool or None
    scale : float, array or callable, or None
    samples, segments : int or None
        The fixed counts asked for, if any.
    tolerance : Tolerance
    grid : SectionGrid
        The sampled sections.

    Raises
    ------
    InputError
        An unknown ``align``, a bad ``closed``, ``samples``, ``segments`` or ``tolerance``, or
        a ``grid`` that is not a SectionGrid.
    """

    profile: Any
    path: Any
    align: str
    closed: bool | None
    scale: Any
    samples: int | None
    segments: int | None
    tolerance: Tolerance
    grid: SectionGrid = field(repr=False)

    def __post_init__(self) -> None:
        _check_node(self, "sweep", path=_frozen_batch(self.path), scale=_frozen_batch(self.scale))

    def _sampled(self, tol: Tolerance, samples: int | None, own: Any) -> SectionGrid:
        return _sweep_grid(
            self.profile, self.path, self.align, self.closed, self.scale, samples,
            self.segments, tol, own,
        )  # fmt: skip

    @property
    def _given_frames(self) -> Any:
        return self.path

    @property
    def end_cap_shared(self) -> bool:
        """A sweep's end section is its start section scaled: one triangulation serves both."""
        return True

    def node_frames(self) -> NodeFrames:
        """The FrameCurve's control frames (none for a frame batch) and the sampled frames.

        Returns
        -------
        NodeFrames
        """
        curve = self.frame_curve
        control, shape = control_matrices(curve) if curve is not None else control_matrices(None)
        return NodeFrames(control, self.grid.matrices, self.grid.closed_path, shape)


def sweep(
    profile: Any,
    path: Any,
    align: Align = "frame",
    closed: bool | None = None,
    scale: Any = None,
    samples: int | None = None,
    segments: int | None = None,
    tolerance: float | Tolerance | None = None,
    chamfer: Any = 0.0,
    fillet: Any = 0.0,
) -> Sweep:
    """Sweep a profile through frames into a closed solid.

    The profile lies in each frame's XY plane and is carried along as the frames move (like
    BOSL2's ``sweep(shape, transforms)``). The surface is checked for folds here, so a bad sweep
    fails at this call with the path parameter range at fault.

    Parameters
    ----------
    profile : Profile, (n, 2) array_like or list of (n_i, 2) array_like
        The section: a dqcad profile (``circle``, ``rect``, ...) or raw polygons (outer loop
        first, then holes).
    path : FrameCurve, DualQuaternion (k,), (k, 8) or (k, 4, 4) array_like
        A FrameCurve is sampled adaptively by the tolerance (or ``samples``); a batch or matrices
        are used as given.
    align : {"frame", "tangent"}
        ``"frame"`` uses every frame as it is (the dual-quaternion orientation); ``"tangent"``
        turns each frame minimally so its Z follows the path tangent, keeping its roll.
    closed : bool, optional
        Join the last frame to the first (no caps); the default follows the FrameCurve
        (``False`` for batches). A repeated first frame at the end is dropped. An end frame
        that is the start frame turned about its own Z axis by an angle mapping the section
        onto itself (180 degrees for a rect, 120 for an equilateral triangle) is dropped too,
        and the last section joins the first with the matching shift of points: a Möbius band
        (``closed=None`` closes such a path as well). Its B-rep joins each edge's face to the
        face the turn carries it onto.
    scale : float, (2,), (k,), (k, 2) array_like or callable t -> values, optional
        Scale of the profile: one factor, ``(sx, sy)`` for every frame, or per frame (``(k,)``
        uniform, ``(k, 2)`` per axis; a callable gets the (k,) path parameters and answers per
        frame, and a FrameCurve is sampled more densely where its answer bulges). A ``(2,)``
        array always means ``(sx, sy)``. Default: the FrameCurve's ``scale`` (or
        ``scale_x``/``scale_y``) attribute, else 1. Must be positive.
    samples : int, optional
        Number of frames sampled from a FrameCurve (overrides the tolerance).
    segments : int, optional
        Segments per full turn of the profile's curved edges (overrides the tolerance).
    tolerance : float, optional
        Chordal tolerance in mm (default :data:`dqcad.tolerances.CHORDAL_TOLERANCE`), or a
        :class:`~dqcad.Tolerance` (chordal and angular).
    chamfer, fillet : float or (start, end), mm
        Bevel (45 degrees) or round the edges of the end faces: the sections near the ends are
        the profile offset inward (see :func:`dqcad.bodies.solids.end_treated_sweep`); the
        result is then a Loft along the sampled frames.

    Returns
    -------
    Sweep
        The body; ``samples_used`` / ``segments_used`` / ``info()`` report the counts.

    Notes
    -----
    A straight profile edge carried through twisting frames sweeps a saddle (a ruled surface):
    each straight edge is cut into as many equal pieces as the frames' twist needs to keep the
    split quads within the chordal tolerance (the same pieces in every section, corners kept);
    an edge that the frames do not twist stays one segment.

    Raises
    ------
    GeometryError
        Fewer than 2 frames, coincident consecutive frames, a degenerate profile, a surface
        that folds over itself (the message names the t range and the fix), or a closed path
        whose end frame is turned by an angle that does not map the section onto itself (the
        message names the angle and the turns that would).
    InputError
        Malformed arguments, NaN/inf, non-rigid matrices, non-positive scale.

    Examples
    --------
    A 20 x 10 mm bar, 40 mm long, turned a quarter turn along its length:

    >>> import dqcad
    >>> path = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 40), rotate=(0, 0, 90))])
    >>> bar = dqcad.sweep(dqcad.rect(20, 10), path)
    >>> round(bar.volume / (20 * 10 * 40), 2)  # the facets lie within the chordal tolerance
    1.0
    """
    if np.any(np.asarray(chamfer, dtype=object) != 0) or np.any(
        np.asarray(fillet, dtype=object) != 0
    ):
        if scale is not None or samples is not None or closed:
            raise InputError("chamfer= and fillet= apply to open sweeps without scale= or samples=")
        from dqcad.bodies.solids import end_treated_sweep

        return end_treated_sweep(profile, path, chamfer, fillet, align, segments, tolerance)
    align = _check_align(align)
    closed = _check_closed(closed, "sweep")
    segments = check_segments(segments, "sweep")
    tol = as_tolerance(tolerance)
    path, scale = _frozen_batch(path), _frozen_batch(scale)
    grid = _sweep_grid(profile, path, align, closed, scale, samples, segments, tol)
    return Sweep(profile, path, align, closed, scale, samples, segments, tol, grid)
