"""Lofts: different profiles at frames, matched point to point, blended along a FrameCurve."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dqcad.dsl.framecurve import CurveSamples
from dqcad.errors import GeometryError, InputError
from dqcad.limits import per_sample, sample_budget
from dqcad.tolerances import Tolerance, as_tolerance, check_segments

from . import swept
from .fields import is_frame_curve
from .paths import align_to_tangent, check_folds, check_overlaps, path_samples, place_rings
from .sections import Section, is_profile, matched_sections, split_segments
from .swept import Align, SectionGrid, _Swept
from .tree import NodeFrames, control_matrices

__all__ = ["Loft", "loft"]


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
        swept._limit_rings(where, samples, sections[0].points)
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
    pieces = swept._line_pieces(loops, path, None, straight, tol)
    if samples is None:
        own_pieces = pieces
    elif is_frame_curve(frames) and any(f.any() for f in straight):
        # As for sweeps: the cuts follow the tolerance's own sampling, at the least.
        if own_pieces is None:
            _, own, _, own_loops = _loft_rings(
                profiles, frames, closed, None, segments, tol, where, align
            )
            own_pieces = swept._line_pieces(own_loops, own, None, straight, tol)
        pieces = tuple(np.maximum(a, b) for a, b in zip(pieces, own_pieces, strict=True))
    if any((p > 1).any() for p in pieces):
        local, index, parameter = split_segments(local, index, parameter, pieces)
        loops = tuple(place_rings(path.matrices, p, np.ones((len(path.t), 2))) for p in local)
    extent = max(float(np.linalg.norm(p, axis=-1).max()) for p in local)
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
        The sampled sections, the profiles blended between the frames.
    align : {"frame", "tangent"}

    Raises
    ------
    InputError
        An unknown ``align``; a bad ``closed``, ``samples``, ``segments`` or ``tolerance``; a
        ``grid`` that is not a SectionGrid.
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
        swept._check_node(self, "loft", profiles=profiles, frames=swept._frozen_batch(self.frames))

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
    closed = swept._check_closed(closed, "loft")
    segments = check_segments(segments, "loft")
    tol = as_tolerance(tolerance)
    frames = swept._frozen_batch(frames)
    align = swept._check_align(align)
    grid = _loft_grid(profiles, frames, closed, samples, segments, tol, None, align)
    return Loft(profiles, frames, closed, samples, segments, tol, grid, align)
