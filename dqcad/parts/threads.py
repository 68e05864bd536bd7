"""ISO metric threads, hexagon bolts and nuts, built as screw motions of one section."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.bodies.solids import extrude, station_samples
from dqcad.bodies.sweep import Loft, loft
from dqcad.bodies.tree import Body, Difference, Union
from dqcad.dsl.edges import TAU, ArcEdge, Loop
from dqcad.dsl.framecurve import FrameCurve
from dqcad.dsl.frames import screw, translate
from dqcad.dsl.profiles import Profile, regular_polygon
from dqcad.dsl.spiral import SpiralEdge
from dqcad.errors import GeometryError, InputError
from dqcad.limits import count, per_sample
from dqcad.parts.iso import HEX_HEAD, HEX_NUT, ThreadSpec, thread_spec
from dqcad.tolerances import Tolerance, as_tolerance

#: Fractions of a turn where the basic profile's flanks meet its crest and root flats, in the
#: section perpendicular to the axis at z = 0 (crest flat P/8 wide, root flat P/4, flanks
#: 5P/16 each): the crest is centred on angle 0.
_KINKS = (1.0 / 16.0, 6.0 / 16.0, 10.0 / 16.0, 15.0 / 16.0)


def thread_section(spec: str | ThreadSpec, depth: float = 1.0, offset: float = 0.0) -> Profile:
    """The section perpendicular to the axis of a right-hand thread at z = 0.

    Its radius at angle a is the ISO 68-1 basic profile at axial offset ``-P a / 2 pi``, so the
    thread is this section carried by the screw motion of one pitch per turn: a crest arc
    (P/8 of a turn at d/2), a flank spiral (5/16 of a turn, radius falling linearly to d1/2),
    the root arc (1/4 turn at d1/2) and the rising flank spiral. ``depth`` in [0, 1] scales
    the ridge above the minor radius (0 gives the minor circle: the run-out); ``offset`` (mm)
    is added to every radius (a printing clearance is negative for an external thread).

    Examples
    --------
    >>> from dqcad.parts import thread_section
    >>> sec = thread_section("M8x1.25")
    >>> [e.kind for e in sec.outer.edges]
    ['arc', 'smooth', 'arc', 'smooth']
    """
    s = thread_spec(spec)
    r_min = 0.5 * s.d1 + offset
    r_max = 0.5 * s.d1 + depth * (0.5 * s.d - 0.5 * s.d1) + offset
    k1, k6, k10, k15 = (TAU * x for x in _KINKS)
    edges = (
        ArcEdge.circular((0.0, 0.0), r_max, k15 - TAU, k1 - (k15 - TAU)),
        SpiralEdge((0.0, 0.0), ((1.0, 0.0), (0.0, 1.0)), r_max, r_min, k1, k6 - k1),
        ArcEdge.circular((0.0, 0.0), r_min, k6, k10 - k6),
        SpiralEdge((0.0, 0.0), ((1.0, 0.0), (0.0, 1.0)), r_min, r_max, k10, k15 - k10),
    )
    return Profile(Loop(edges))


@dataclass(frozen=True, eq=False)
class Thread(Loft):
    """An ISO thread: a Loft of its one section through screw frames (see :func:`thread`).

    The mesh kernel evaluates it as the loft it is; the B-rep kernel builds its faces from the
    exact screw surface instead (``dqcad.kernels.brep_screw``): one face per section edge and
    turn, few poles, no Boolean.

    Parameters
    ----------
    *fields
        Those of :class:`~dqcad.bodies.sweep.Loft`.
    d, d1, pitch : float, mm
        Major and minor diameter of the basic profile and the pitch.
    offset : float, mm
        Added to every radius (the printing clearance, negative for an external thread).
    stations : tuple of (z, depth)
        Ridge depth in [0, 1] at increasing heights, blended linearly (the run-outs).
    internal : bool
        The body of a tapped hole (to subtract): its B-rep stays the fitted loft, which OCCT's
        Booleans cut cleanly; a nut builds its hole from the screw surface itself.
    """

    d: float = 0.0
    d1: float = 0.0
    pitch: float = 0.0
    offset: float = 0.0
    stations: tuple[tuple[float, float], ...] = ()
    internal: bool = False


@dataclass(frozen=True, eq=False)
class Bolt(Union):
    """A hexagon bolt: the union of its head and its thread (see :func:`bolt`).

    The mesh kernel fuses the head with a thread that reaches into it; the B-rep kernel
    builds one shell instead (``dqcad.kernels.brep_screw``): the head's faces, its bottom
    face with the thread's section as a hole, and the thread's faces below the head, sharing
    their edges, so no Boolean is involved.

    Parameters
    ----------
    children : tuple of Body
        The head and the thread (placed), as for :class:`~dqcad.bodies.tree.Union`.
    head : Body
        The head, standing on z = 0.
    shank : Thread
        The thread below the head, from z = 0 to ``length`` before it is moved down by
        ``length`` (its top section lies in the head's bottom face).
    length : float, mm
    """

    head: Any = None
    shank: Any = None
    length: float = 0.0


@dataclass(frozen=True, eq=False)
class Nut(Difference):
    """A hexagon nut: its prism minus the internal thread (see :func:`nut`).

    The mesh kernel subtracts a thread longer than the nut; the B-rep kernel builds one shell
    instead (``dqcad.kernels.brep_screw``): the prism's faces, its end faces with the
    thread's sections as holes, and the thread's faces between them, with no Boolean.

    Parameters
    ----------
    children : tuple of Body
        The prism and the thread (placed), as for :class:`~dqcad.bodies.tree.Difference`.
    prism : Body
        The chamfered hexagon on z in [0, ``height``].
    bore : Thread
        The internal thread (its diameters, pitch and clearance are used from z = 0 to
        ``height``).
    height : float, mm
    """

    prism: Any = None
    bore: Any = None
    height: float = 0.0


def _runout(value: Any, pitch: float) -> tuple[float, float]:
    if value is None:
        return pitch, pitch
    if isinstance(value, Sequence) and not isinstance(value, str):
        if len(value) != 2:
            raise InputError(f"expected runout as one length or (bottom, top), got {value!r}")
        vals = value
    else:
        vals = (value, value)
    out = []
    for v in vals:
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise InputError(f"expected a run-out length in mm, got {v!r}") from None
        if not math.isfinite(f) or f < 0:
            raise InputError(f"expected a run-out length >= 0 mm, got {v!r}")
        out.append(f)
    return out[0], out[1]


def thread(
    spec: str = "M8",
    length: float = 20.0,
    clearance: float = 0.0,
    internal: bool = False,
    runout: Any = None,
    tolerance: float | Tolerance | None = None,
) -> Body:
    """An ISO metric thread (ISO 68-1 basic profile) along +Z from z = 0 to ``length``.

    Built as ONE section carried by the screw motion of one pitch per turn (a loft of that
    section through screw frames): ridge and core are one surface, no Boolean is involved.
    Its STEP faces are fitted to the exact screw surface, one per section edge and turn.

    Parameters
    ----------
    spec : str
        ``"M8"`` (coarse pitch) or ``"M8x1"`` (a fine pitch of ISO 261), M2 to M24.
    length : float, mm
    clearance : float >= 0, mm
        Radial printing clearance: an external thread shrinks by it, an internal one grows.
    internal : bool
        False: the threaded rod (external thread, a bolt's shank). True: the body to subtract
        for a tapped hole or a nut (the same profile, grown by ``clearance``), without run-out.
    runout : float or (bottom, top), mm, optional
        Length over which the ridge fades into the minor diameter at each end (default one
        pitch at both ends of an external thread, 0 for an internal one).
    tolerance : float or Tolerance, optional

    Returns
    -------
    Body
        Right-hand thread; its major diameter is ``d - 2 clearance`` (external), minor ``d1``.

    Raises
    ------
    InputError
        Unknown size or pitch, bad length, clearance or run-out.

    Examples
    --------
    >>> import dqcad
    >>> rod = dqcad.parts.thread("M8x1.25", length=10)
    >>> lo, hi = rod.bounding_box
    >>> bool(abs(hi[0] - 4.0) < 0.02 and abs(hi[2] - 10.0) < 1e-9)
    True
    """
    s = thread_spec(spec)
    try:
        L = float(length)
        c = float(clearance)
    except (TypeError, ValueError):
        raise InputError(
            f"expected length and clearance in mm, got {length!r}, {clearance!r}"
        ) from None
    if not math.isfinite(L) or L <= 0:
        raise InputError(f"expected a thread length > 0 mm, got {length!r}")
    if not math.isfinite(c) or c < 0 or c >= 0.25 * s.pitch:
        raise InputError(
            f"expected a clearance in [0, {0.25 * s.pitch:g}) mm for {s.name}, got {clearance!r}"
        )
    if not isinstance(internal, bool):
        raise InputError(f"expected internal to be True or False, got {internal!r}")
    lo_run, hi_run = _runout(0.0 if internal and runout is None else runout, s.pitch)
    if lo_run + hi_run > L:
        raise GeometryError(f"the run-outs ({lo_run:g} + {hi_run:g} mm) exceed the {L:g} mm length")
    tol = as_tolerance(tolerance)
    offset = c if internal else -c
    # Control frames every quarter turn: piecewise ScLERP between them is exactly the screw
    # motion, and the sections (the run-out depths) blend piecewise linearly between them.
    # Counted (and refused past dqcad.limits) before any frame or section is made.
    what, fix = f"thread({s.name!r}, length={L:g} mm)", "give a shorter length"
    around = sum(len(p) for p in thread_section(s, 1.0, offset).polygons(tol))
    with per_sample("triangles", 2 * around, f"the thread (a section of {around:,} points)"):
        n = count("samples", max(2.0, 4.0 * L / s.pitch), what, fix)
        count("samples", station_samples(n, 90.0, 0.5 * s.d, tol), what, fix)
    z = np.union1d(np.linspace(0.0, L, n + 1), [x for x in (lo_run, L - hi_run) if 0 < x < L])
    z = z[np.r_[True, np.diff(z) > 1e-9 * L]]
    depth = np.ones_like(z)
    if lo_run > 0:
        depth = np.minimum(depth, z / lo_run)
    if hi_run > 0:
        depth = np.minimum(depth, (L - z) / hi_run)
    depth = np.clip(depth, 0.0, 1.0)
    cache: dict[float, Profile] = {}
    sections = []
    for k in depth:
        key = round(float(k), 9)
        if key not in cache:
            cache[key] = thread_section(s, key, offset)
        sections.append(cache[key])
    frames = [screw(360.0 * float(x) / s.pitch, float(x)) for x in z]
    path = FrameCurve(frames, method="sclerp", kind="bspline", degree=1)
    samples = station_samples(len(frames), 90.0, 0.5 * s.d, tol)
    body = loft(sections, path, samples=samples, tolerance=tol)
    return Thread(
        body.profiles, body.frames, body.closed, body.samples, body.segments, body.tolerance,
        body.grid, body.align, d=s.d, d1=s.d1, pitch=s.pitch, offset=offset,
        stations=tuple((float(a), float(b)) for a, b in zip(z, depth, strict=True)),
        internal=internal,
    )  # fmt: skip


def _hex(s_flats: float, height: float, chamfer: Any, tol: Tolerance) -> Body:
    # regular_polygon puts a corner on +X, so the flats face +-Y: the width across them is
    # 2 r cos 30.
    return extrude(
        regular_polygon(6, s_flats / math.sqrt(3.0)), height, chamfer=chamfer, tolerance=tol
    )


def _hex_size(table: dict, s: ThreadSpec, what: str) -> tuple[float, float]:
    if s.d not in table:
        sizes = ", ".join(f"M{x:g}" for x in table)
        raise InputError(f"expected a {what} size among {sizes}, got M{s.d:g}")
    return table[s.d]


def bolt(
    spec: str = "M8",
    length: float = 20.0,
    head: str = "hex",
    clearance: float = 0.0,
    tolerance: float | Tolerance | None = None,
) -> Body:
    """A fully threaded hexagon head bolt (ISO 4017 head sizes), head on top of z = 0.

    The thread runs from z = -``length`` (its tip, with a one-pitch run-out) up into the
    head; the head, ``s`` across flats (flats facing +-Y) and ``k`` high, sits on z in [0, k]
    with a small chamfer on its top edges.

    Parameters
    ----------
    spec : str
        ``"M8"`` or ``"M8x1"``.
    length : float, mm
        Nominal length (under the head).
    head : {"hex"}
    clearance : float, mm
        Radial printing clearance of the thread.
    tolerance : float or Tolerance, optional

    Examples
    --------
    >>> import dqcad
    >>> b = dqcad.parts.bolt("M8x1.25", length=20)
    >>> lo, hi = b.bounding_box
    >>> round(float(hi[1] - lo[1]), 6), round(float(hi[2]), 6)   # across flats, head height
    (13.0, 5.3)
    """
    s = thread_spec(spec)
    if head != "hex":
        raise InputError(f"expected head='hex', got {head!r}")
    s_flats, k = _hex_size(HEX_HEAD, s, "hexagon head (ISO 4017)")
    tol = as_tolerance(tolerance)
    inside = 0.5 * k
    rod = thread(s, float(length) + inside, clearance, runout=(s.pitch, 0.0), tolerance=tol)
    shank = thread(s, float(length), clearance, runout=(s.pitch, 0.0), tolerance=tol)
    top = min(0.1 * k, 0.05 * s_flats)
    head = _hex(s_flats, k, (0.0, top), tol)
    placed = rod.moved(translate(0, 0, -float(length)))
    return Bolt((head, placed), head=head, shank=shank, length=float(length))


def nut(
    spec: str = "M8",
    clearance: float = 0.0,
    tolerance: float | Tolerance | None = None,
) -> Body:
    """A hexagon nut (ISO 4032 width across flats ``s`` and height ``m``) on z in [0, m].

    The tapped hole is the internal thread of the same basic profile grown by ``clearance``
    (radially), subtracted through the whole height. Flats face +-Y.

    Examples
    --------
    >>> import dqcad
    >>> n = dqcad.parts.nut("M8")
    >>> lo, hi = n.bounding_box
    >>> round(float(hi[1] - lo[1]), 6), round(float(hi[2] - lo[2]), 6)
    (13.0, 6.8)
    """
    s = thread_spec(spec)
    s_flats, m = _hex_size(HEX_NUT, s, "hexagon nut (ISO 4032)")
    tol = as_tolerance(tolerance)
    extra = s.pitch
    bore = thread(s, m + 2 * extra, clearance, internal=True, tolerance=tol)
    edge = min(0.1 * m, 0.05 * s_flats)
    prism = _hex(s_flats, m, edge, tol)
    placed = bore.moved(translate(0, 0, -extra))
    return Nut((prism, placed), prism=prism, bore=bore, height=float(m))
