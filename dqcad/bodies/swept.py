"""The shared base of sweeps and lofts: their section grid, the checks of their fields, `_Swept`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from dqcad.dsl.framecurve import CurveSamples
from dqcad.errors import InputError
from dqcad.tolerances import Tolerance, as_tolerance, check_segments

from .paths import (
    following_rings,
    is_frame_curve,
)
from .sections import (
    twist_pieces,
)
from .tree import Body, frozen_array, read_only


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


def _check_align(align: Any) -> str:
    if align not in ("frame", "tangent"):
        raise InputError(f"expected align='frame' or 'tangent', got {align!r}")
    return str(align)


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


Align = Literal["frame", "tangent"]
