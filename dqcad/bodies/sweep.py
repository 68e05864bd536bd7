"""Sweeps and lofts: profiles placed in sampled frames, tessellated in numpy into closed meshes."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from dqcad.dsl.framecurve import CurveSamples
from dqcad.errors import GeometryError, InputError
from dqcad.limits import per_sample, sample_budget
from dqcad.tolerances import Tolerance, as_tolerance, check_segments

from .paths import (
    align_to_tangent,
    check_folds,
    check_overlaps,
    check_pinches,
    following_rings,
    is_frame_curve,
    path_samples,
    place_rings,
    refine_for_scale,
    refine_for_tangent,
)
from .sections import (
    Section,
    is_profile,
    matched_sections,
    seam_permutation,
    section_of,
    split_segments,
    symmetry_turns,
    twist_pieces,
)
from .tree import Body, NodeFrames, control_matrices, frozen_array, read_only

__all__ = ["Align", "Loft", "SectionGrid", "Sweep", "loft", "sweep"]

Align = Literal["frame", "tangent"]


@dataclass(frozen=True, eq=False)
class SectionGrid:
    """The sampled frames of a sweep or loft and the world points of every section.

    Attributes
    ----------
    t : (k,) float
        Path parameter of each section.
    matrices : (k, 4, 4) float
        The frame of each section (after ``align``); the profile lies in its XY plane.
    loops : tuple of (k, n_i, 3) float
        World points of each profile loop (``loops[0]`` outer, then holes) in every section.
    local : tuple of (k, n_i, 2) float
        The same points in their frame's XY plane (scale applied).
    edge_index : tuple of (n_i,) int
        The profile edge each point of a loop starts (same for every section).
    edge_parameter : tuple of (n_i,) float
        The point's parameter in [0, 1) on that edge.
    closed_path : bool
        True when the last section joins the first (no caps).
    orientation : int
        +1 when the sections advance along their frames' +Z, -1 when against.
    seam : (sum n_i,) int or None
        For a closed path whose last section joins the first turned about its frame's Z (a
        Möbius band): over the stacked loops of one section, point ``p`` of the last section
        joins point ``seam[p]`` of the first. None when point ``p`` joins point ``p``.
    seam_turn : float
        That turn in radians (0 without a seam).
    pieces : tuple of (n_i,) int or None
        How many pieces each straight profile segment is cut into at the tolerance's own
        sampling (None when not known); a denser resampling of the same node reuses it
        instead of sampling the path a second time.
    """

    t: np.ndarray
    matrices: np.ndarray
    loops: tuple[np.ndarray, ...]
    local: tuple[np.ndarray, ...]
    edge_index: tuple[np.ndarray, ...]
    edge_parameter: tuple[np.ndarray, ...]
    closed_path: bool
    orientation: int
    seam: np.ndarray | None = None
    seam_turn: float = 0.0
    pieces: tuple[np.ndarray, ...] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        # The grid is what kernels evaluate: its arrays are read-only views (not copies: the
        # factories sample from frozen copies of what they were given).
        for name in ("t", "matrices", "seam"):
            object.__setattr__(self, name, read_only(getattr(self, name)))
        for name in ("loops", "local", "edge_index", "edge_parameter"):
            object.__setattr__(self, name, tuple(read_only(a) for a in getattr(self, name)))

    @property
    def frames(self) -> Any:
        """The section frames as a :class:`~dqcad.DualQuaternion` batch ``(k,)``."""
        from dqcad.algebra import DualQuaternion

        return DualQuaternion.from_matrix(self.matrices)

    @property
    def start_frame(self) -> np.ndarray:
        """(4, 4) frame of the first section (the start cap of an open sweep)."""
        return self.matrices[0]

    @property
    def end_frame(self) -> np.ndarray:
        """(4, 4) frame of the last section (the end cap of an open sweep)."""
        return self.matrices[-1]

    @property
    def sample_count(self) -> int:
        """Number of sections ``k``."""
        return len(self.t)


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


def _check_align(align: Any) -> str:
    if align not in ("frame", "tangent"):
        raise InputError(f"expected align='frame' or 'tangent', got {align!r}")
    return str(align)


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


def _limit_rings(where: str, sections: int, points: tuple[np.ndarray, ...]) -> None:
    """Refuse a grid of rings too large for memory before it is allocated (dqcad.limits)."""
    from dqcad.limits import check_limit

    around = sum(len(p) for p in points)
    check_limit(
        "triangles",
        2 * sections * around,
        f"{where} ({sections:,} sections of {around:,} points)",
        "use fewer samples, fewer segments or a coarser tolerance",
    )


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


def _line_pieces(
    loops: tuple[np.ndarray, ...],
    frames: CurveSamples,
    seam: np.ndarray | None,
    straight: tuple[np.ndarray, ...],
    tol: Tolerance,
) -> tuple[np.ndarray, ...]:
    """Pieces per straight segment for the twist (the same on segments the seam swaps)."""
    following = following_rings(list(loops), frames.closed, seam)
    pieces = twist_pieces(list(loops), following, straight, tol.chordal)
    if seam is None:
        return pieces
    stacked = np.concatenate(pieces)
    for _ in range(len(stacked)):
        # The seam carries segment p onto segment seam[p]: both need the same cuts.
        merged = np.maximum(stacked, stacked[seam])
        merged[seam] = np.maximum(merged[seam], merged)
        if np.array_equal(merged, stacked):
            break
        stacked = merged
    return tuple(np.split(stacked, np.cumsum([len(p) for p in pieces])[:-1]))


def _check_closed(closed: Any, where: str) -> bool | None:
    if closed is None or isinstance(closed, bool | np.bool_):
        return None if closed is None else bool(closed)
    raise InputError(f"expected closed=True, False or None for {where}, got {closed!r}")


def _check_node(node: Any, where: str, **frozen: Any) -> None:
    """Check the fields a sweep and a loft share (their ``__post_init__``); store ``frozen``."""
    object.__setattr__(node, "align", _check_align(node.align))
    for name, value in frozen.items():
        object.__setattr__(node, name, value)
    object.__setattr__(node, "closed", _check_closed(node.closed, where))
    object.__setattr__(node, "segments", check_segments(node.segments, where))
    if node.samples is not None and (
        isinstance(node.samples, bool) or not isinstance(node.samples, int | np.integer)
    ):
        raise InputError(f"expected an integer samples= for {where}, got {node.samples!r}")
    object.__setattr__(node, "tolerance", as_tolerance(node.tolerance))
    if not isinstance(node.grid, SectionGrid):
        raise InputError(
            f"expected a SectionGrid as the grid of {where}, got {type(node.grid).__name__}"
        )


def _frozen_batch(frames: Any) -> Any:
    """A frame batch given as an array is stored as a read-only copy; other values as they are."""
    if isinstance(frames, np.ndarray) and frames.flags.writeable:
        return frozen_array(frames)
    return frames


class _Swept(Body):
    """Shared behaviour of bodies built from a :class:`SectionGrid`."""

    grid: SectionGrid
    tolerance: Tolerance

    def section_grid(
        self, tolerance: float | Tolerance | None = None, samples: int | None = None
    ) -> SectionGrid:
        """The sampled frames and section points of this node, or of it resampled.

        Parameters
        ----------
        tolerance : float or Tolerance, optional
            Sample for this tolerance instead of the node's own.
        samples : int, optional
            Sample the FrameCurve at this many frames instead (the B-rep kernel asks for
            denser grids of the same node to check its fit).

        Returns
        -------
        SectionGrid
            The node's own :attr:`grid` when neither argument changes anything.

        Raises
        ------
        DqcadError
            When the node cannot be sampled so (a per-frame scale array fixes the count).
        """
        tol = self.tolerance if tolerance is None else as_tolerance(tolerance)
        if tol == self.tolerance and samples is None:
            return self.grid
        return self._resample(tol, self.samples if samples is None else samples)

    def _resample(self, tol: Tolerance, samples: int | None) -> SectionGrid:
        own = self.grid.pieces if tol == self.tolerance else None
        return self._sampled(tol, samples, own)

    def _sampled(self, tol: Tolerance, samples: int | None, own: Any) -> SectionGrid:
        raise NotImplementedError

    @property
    def _given_frames(self) -> Any:
        """The FrameCurve or frame batch the node was given."""
        raise NotImplementedError

    @property
    def frame_curve(self) -> Any:
        """The FrameCurve the node samples (its exact path), or None for a given frame batch."""
        return self._given_frames if is_frame_curve(self._given_frames) else None

    @property
    def end_cap_shared(self) -> bool:
        """True when the end section is the start section scaled (one cap triangulation)."""
        return False

    @property
    def samples_used(self) -> int:
        """Number of sections (sampled frames) in the mesh."""
        return self.grid.sample_count

    @property
    def segments_used(self) -> tuple[int, ...]:
        """Points per profile loop in the mesh."""
        return tuple(loop.shape[1] for loop in self.grid.loops)

    def _sampling_info(self) -> dict[str, Any]:
        tol = self.tolerance
        return {
            "samples": self.samples_used,
            "segments": list(self.segments_used),
            "closed_path": self.grid.closed_path,
            "seam_turn": round(math.degrees(self.grid.seam_turn), 9),
            "chordal_tolerance": tol.chordal,
            "angular_tolerance": tol.angular,
        }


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


def _loft_weights(curve: Any, t: np.ndarray) -> np.ndarray:
    """The curve's own blending weights ``(k, n)``, so the sections move with the frames."""
    return np.asarray(curve.basis(t), dtype=np.float64)


def _refine_loft(
    curve: Any,
    t: np.ndarray,
    matrices: np.ndarray,
    weights: np.ndarray,
    per_loop: list[np.ndarray],
    tol: Tolerance,
    closed: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bisect parameter steps until the blended sections are within the chordal tolerance.

    The curve's own sampling only sees the frames; a loft also changes shape between them, so a
    step is split while the world section at its midpoint is farther than the tolerance from
    the average of its ends.
    """

    def rings(tt: np.ndarray, mm: np.ndarray, ww: np.ndarray) -> np.ndarray:
        local = np.concatenate([np.einsum("ki,inj->knj", ww, p) for p in per_loop], axis=1)
        return place_rings(mm, local, np.ones((len(tt), 2)))

    _, refuse = sample_budget(
        f"refining the loft's sections to chordal tolerance {tol.chordal:g} mm",
        "use a coarser tolerance (dqcad.tolerance(chordal=...)) or give samples=",
    )
    for _ in range(12):
        ends = np.append(t, 1.0) if closed else t
        mids = 0.5 * (ends[1:] + ends[:-1])
        m_mid = np.asarray(curve.evaluate(mids).as_matrix())
        w_mid = _loft_weights(curve, mids)
        r = rings(t, matrices, weights)
        r_next = np.roll(r, -1, axis=0)[: len(mids)] if closed else r[1:]
        err = np.linalg.norm(rings(mids, m_mid, w_mid) - 0.5 * (r[: len(mids)] + r_next), axis=2)
        split = err.max(axis=1) > tol.chordal
        if not split.any():
            break
        refuse(len(t) + int(split.sum()))
        t = np.concatenate([t, mids[split]])
        order = np.argsort(t, kind="stable")
        t = t[order]
        matrices = np.concatenate([matrices, m_mid[split]])[order]
        weights = np.concatenate([weights, w_mid[split]])[order]
    return t, matrices, weights


def _loft_rings(
    profiles: tuple[Any, ...],
    frames: Any,
    closed: bool | None,
    samples: int | None,
    segments: int | None,
    tol: Tolerance,
    where: str,
    align: str = "frame",
) -> tuple[list[Section], CurveSamples, tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """The matched sections, the sampled path, and the blended local and world loops."""
    sections: list[Section] = matched_sections(list(profiles), tol, segments, where)
    n = len(sections)
    reach = max(s.extent for s in sections)
    around = sum(len(p) for p in sections[0].points)
    if isinstance(samples, int) and samples > 0:  # known before the path is sampled
        _limit_rings(where, samples, sections[0].points)
    with per_sample("triangles", 2 * around, f"{where} (sections of {around:,} points)"):
        path = path_samples(frames, closed, samples, tol, f"{where} frames", extent=reach)
    per_loop = [np.stack([s.points[li] for s in sections]) for li in range(len(sections[0].points))]
    if is_frame_curve(frames):
        count = len(frames)
        if count != n:
            raise InputError(
                f"expected one profile per control frame for {where}, got {n} profiles for "
                f"{count} control frames"
            )
        t = path.t
        weights = _loft_weights(frames, t)
        with per_sample("triangles", 2 * around, f"{where} (sections of {around:,} points)"):
            t, matrices, weights = _refine_loft(
                frames, t, path.matrices, weights, per_loop, tol, path.closed
            )
        linear = np.asarray(frames.velocity(t)[0]) if align == "tangent" else None
        path = CurveSamples(t, matrices, linear, path.closed, {}, path.kind)
        local = tuple(np.einsum("ki,inj->knj", weights, p) for p in per_loop)
    else:
        if len(path.matrices) != n:
            raise InputError(
                f"expected one profile per frame for {where}, got {n} profiles for "
                f"{len(path.matrices)} frames"
            )
        local = tuple(per_loop)
    if align == "tangent":
        path = align_to_tangent(path, where)
    loops = tuple(place_rings(path.matrices, p, np.ones((len(path.t), 2))) for p in local)
    return sections, path, local, loops


def _loft_grid(
    profiles: tuple[Any, ...],
    frames: Any,
    closed: bool | None,
    samples: int | None,
    segments: int | None,
    tol: Tolerance,
    own_pieces: tuple[np.ndarray, ...] | None = None,
    align: str = "frame",
) -> SectionGrid:
    where = "the loft"
    sections, path, local, loops = _loft_rings(
        profiles, frames, closed, samples, segments, tol, where, align
    )
    index, parameter = sections[0].edge_index, sections[0].edge_parameter
    # Straight in every profile: the blend of the profiles is straight there too, and cutting
    # the segment commutes with blending, so the cuts are exact.
    straight = sections[0].straight_segments()
    pieces = _line_pieces(loops, path, None, straight, tol)
    if samples is None:
        own_pieces = pieces
    elif is_frame_curve(frames) and any(f.any() for f in straight):
        # As for sweeps: the cuts follow the tolerance's own sampling, at the least.
        if own_pieces is None:
            _, own, _, own_loops = _loft_rings(
                profiles, frames, closed, None, segments, tol, where, align
            )
            own_pieces = _line_pieces(own_loops, own, None, straight, tol)
        pieces = tuple(np.maximum(a, b) for a, b in zip(pieces, own_pieces, strict=True))
    if any((p > 1).any() for p in pieces):
        local, index, parameter = split_segments(local, index, parameter, pieces)
        loops = tuple(place_rings(path.matrices, p, np.ones((len(path.t), 2))) for p in local)
    extent = max(float(np.linalg.norm(p, axis=-1).max()) for p in local)
    check_pinches(list(loops), path.t, path.closed, where)
    sign = check_folds(list(loops), path.matrices, path.t, path.closed, extent, where)
    check_overlaps(list(loops), list(local), path.matrices, path.t, path.closed, where)
    return SectionGrid(
        path.t, path.matrices, loops, local, index, parameter, path.closed, sign,
        pieces=own_pieces,
    )  # fmt: skip


@dataclass(frozen=True, eq=False)
class Loft(_Swept):
    """Different profiles at the frames, matched point to point (see :func:`loft`).

    Parameters
    ----------
    profiles : tuple of Profile or polygons
        One per frame (per control frame of a FrameCurve).
    frames : FrameCurve or ndarray
        The FrameCurve, or the frame batch (stored read-only).
    closed : bool or None
    samples, segments : int or None
    tolerance : Tolerance
    grid : SectionGrid
        The sampled sections.

    Raises
    ------
    InputError
        A bad ``closed``, ``samples``, ``segments`` or ``tolerance``, or a ``grid`` that is not
        a SectionGrid.
    """

    profiles: tuple[Any, ...]
    frames: Any
    closed: bool | None
    samples: int | None
    segments: int | None
    tolerance: Tolerance
    grid: SectionGrid = field(repr=False)
    align: str = "frame"

    def __post_init__(self) -> None:
        profiles = tuple(self.profiles)
        _check_node(self, "loft", profiles=profiles, frames=_frozen_batch(self.frames))

    def _sampled(self, tol: Tolerance, samples: int | None, own: Any) -> SectionGrid:
        return _loft_grid(
            self.profiles, self.frames, self.closed, samples, self.segments, tol, own, self.align
        )

    @property
    def _given_frames(self) -> Any:
        return self.frames

    @property
    def matched_by_resampling(self) -> bool:
        """True when the profiles differ in their edges, so each loop was resampled as one.

        Such loops are matched point to point by arc length, not edge by edge; the B-rep
        cuts them at their corners instead of giving each profile edge its own face.
        """
        layouts = {
            tuple(len(lp.edges) for lp in p.loops) if is_profile(p) else None for p in self.profiles
        }
        return len(layouts) != 1 or None in layouts

    def node_frames(self) -> NodeFrames:
        """The loft's frames (a FrameCurve's control frames, or the batch) and sampled frames.

        Returns
        -------
        NodeFrames
        """
        control, shape = control_matrices(self.frames)
        return NodeFrames(control, self.grid.matrices, self.grid.closed_path, shape)


def loft(
    profiles: Any,
    frames: Any,
    closed: bool | None = None,
    samples: int | None = None,
    segments: int | None = None,
    tolerance: float | Tolerance | None = None,
    align: Align = "frame",
) -> Loft:
    """Loft different profiles placed at frames into one closed solid.

    Point ``i`` of every profile loop joins point ``i`` of the next: profiles with the same edge
    structure are sampled edge by edge (edge starts meet edge starts); otherwise each loop starts
    where the ray from its centroid along +X leaves it and is resampled to a common count
    equally spaced in arc length, corners kept. Nothing is searched for: the rule fixes the
    correspondence.

    Parameters
    ----------
    profiles : sequence of Profile or (n, 2) array_like
        One profile per frame (per control frame of a FrameCurve), all with the same number of
        loops.
    frames : DualQuaternion (k,), (k, 4, 4) array_like or FrameCurve
        With a batch, section ``i`` is profile ``i`` at frame ``i`` (ruled between frames). With
        a FrameCurve the curve is sampled and the profiles are blended with the curve's own
        Bernstein weights (Bézier) or piecewise linearly (other kinds).
    closed, samples, segments, tolerance
        As for :func:`sweep`.
    align : {"frame", "tangent"}
        As for :func:`sweep`: ``"tangent"`` turns each sampled frame minimally so its Z follows
        the path's tangent, keeping its roll.

    Examples
    --------
    A square floor turning into a circle 20 mm up:

    >>> import dqcad
    >>> ends = dqcad.frames([dqcad.frame(), dqcad.frame((0, 0, 20))])
    >>> piece = dqcad.loft([dqcad.rect(20, 20), dqcad.circle(10)], ends)
    >>> [round(float(x), 6) for x in piece.bounding_box[1]]
    [10.0, 10.0, 20.0]
    """
    if isinstance(profiles, str | bytes) or not hasattr(profiles, "__len__"):
        raise InputError(f"expected a sequence of profiles for loft, got {type(profiles).__name__}")
    profiles = tuple(profiles)
    if len(profiles) < 2:
        raise GeometryError(f"expected at least 2 profiles for loft, got {len(profiles)}")
    closed = _check_closed(closed, "loft")
    segments = check_segments(segments, "loft")
    tol = as_tolerance(tolerance)
    frames = _frozen_batch(frames)
    align = _check_align(align)
    grid = _loft_grid(profiles, frames, closed, samples, segments, tol, None, align)
    return Loft(profiles, frames, closed, samples, segments, tol, grid, align)
