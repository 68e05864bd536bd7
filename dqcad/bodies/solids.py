"""Everyday solids: extrude, revolve, cone, torus, polyhedron and hole, with end treatments.

Each is a frame construction over the sweep and loft of :mod:`dqcad.bodies.sweep`: an
extrusion is a profile carried by frames along Z (a screw motion when twisted), a revolution
is a profile carried by frames around Z. End treatments (``chamfer=``, ``fillet=``) are the
sections offset inward near the ends (as BOSL2's ``offset_sweep``), lofted between.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.algebra import DualQuaternion
from dqcad.bodies.sweep import Loft, Sweep, loft, sweep
from dqcad.bodies.tree import Body, circle_segments
from dqcad.dsl.framecurve import FrameCurve
from dqcad.dsl.profiles import Profile, polygon
from dqcad.errors import GeometryError, InputError
from dqcad.interpolation import sclerp
from dqcad.limits import count, per_sample
from dqcad.measures import measure_mesh
from dqcad.tolerances import Tolerance, as_tolerance, check_segments

__all__ = [
    "EndTreatedExtrusion",
    "Extrusion",
    "Polyhedron",
    "Revolution",
    "cone",
    "end_treated_sweep",
    "end_stations",
    "extrude",
    "hole",
    "polyhedron",
    "revolve",
    "station_samples",
    "torus",
]


def _number(
    value: Any, name: str, minimum: float = 0.0, strict: bool = True, unit: str = "mm"
) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"expected a number for {name}, got {value!r}") from None
    ok = v > minimum if strict else v >= minimum
    if not math.isfinite(v) or not ok:
        sign = ">" if strict else ">="
        raise InputError(f"expected a finite {name} {sign} {minimum:g} ({unit}), got {value!r}")
    return v


def _profile(profile: Any, where: str) -> Profile:
    if isinstance(profile, Profile):
        return profile
    try:
        if isinstance(profile, list | tuple) and profile and np.ndim(profile[0]) == 2:
            return Profile(profile[0], profile[1:])
        return Profile(profile)
    except InputError as exc:
        raise InputError(f"expected a Profile or polygon loops for {where}: {exc}") from None


def _pair(value: Any, name: str) -> tuple[float, float]:
    """One end size or ``(bottom, top)``, each >= 0 mm."""
    if isinstance(value, Sequence) and not isinstance(value, str):
        if len(value) != 2:
            raise InputError(f"expected {name} as one size or (bottom, top), got {value!r}")
        return (
            _number(value[0], f"{name} (bottom)", strict=False),
            _number(value[1], f"{name} (top)", strict=False),
        )
    v = _number(0.0 if value is None else value, name, strict=False)
    return v, v


def end_stations(
    length: float, chamfer: Any = 0.0, fillet: Any = 0.0, tolerance: Any = None
) -> list[tuple[float, float]]:
    """Stations ``(s, inset)`` of an end-treated solid of ``length`` mm along its path.

    At distance ``s`` from the start the section is the profile offset inward by ``inset``:
    a chamfer of size c runs from inset c at the end face to 0 at distance c (45 degrees), a
    fillet of radius r follows the quarter circle ``(r - r cos a, r - r sin a)`` with as many
    stations as the tolerance needs. Between the treated ends the inset is 0.

    Parameters
    ----------
    length : float, mm
    chamfer, fillet : float or (bottom, top), mm
        At most one of them may be non-zero at each end.
    tolerance : Tolerance, float (chordal mm) or None

    Returns
    -------
    list of (s, inset), s increasing from 0 to ``length``

    Examples
    --------
    >>> from dqcad.bodies.solids import end_stations
    >>> end_stations(10.0, chamfer=(1.0, 0.0))
    [(0.0, 1.0), (1.0, 0.0), (10.0, 0.0)]
    """
    tol = as_tolerance(tolerance)
    ch, fi = _pair(chamfer, "chamfer"), _pair(fillet, "fillet")
    ends = []
    for k, end in enumerate(("bottom", "top")):
        if ch[k] > 0.0 and fi[k] > 0.0:
            raise InputError(f"expected a chamfer or a fillet at the {end} end, got both")
        ends.append(("chamfer", ch[k]) if ch[k] > 0.0 else ("fillet", fi[k]))
    if ends[0][1] + ends[1][1] > length * (1.0 + 1e-12):
        raise GeometryError(
            f"the end treatments ({ends[0][1]:g} mm and {ends[1][1]:g} mm) do not fit on the "
            f"{length:g} mm length"
        )

    def ramp(kind: str, size: float) -> list[tuple[float, float]]:
        if size <= 0.0:
            return [(0.0, 0.0)]
        if kind == "chamfer":
            return [(0.0, size), (size, 0.0)]
        step = min(math.radians(tol.angular), 2.0 * math.acos(max(-1.0, 1.0 - tol.chordal / size)))
        n = max(2, math.ceil(0.5 * math.pi / step))
        a = np.linspace(0.0, 0.5 * math.pi, n + 1)
        return [(size * (1 - math.cos(x)), size * (1 - math.sin(x))) for x in a]

    bottom = ramp(*ends[0])
    top = [(length - s, d) for s, d in reversed(ramp(*ends[1]))]
    out = [(float(s), float(max(d, 0.0))) for s, d in bottom]
    for s, d in top:
        if s > out[-1][0] + 1e-12 * max(length, 1.0):
            out.append((float(s), float(max(d, 0.0))))
    if out[-1][0] < length:
        out.append((float(length), 0.0))
    return out


def _inset(profile: Profile, d: float, tol: Tolerance, where: str) -> Profile:
    if d <= 0.0:
        return profile
    try:
        return profile.offset(-d, tolerance=tol)
    except GeometryError as exc:
        raise GeometryError(
            f"the {d:g} mm end treatment of {where} does not fit in the profile: {exc}"
        ) from None


def _scale_pair(scale: Any) -> np.ndarray:
    s = np.asarray(scale, dtype=float) if not isinstance(scale, str) else None
    if s is None or s.shape not in ((), (2,)):
        raise InputError(f"expected scale as a number or (sx, sy), got {scale!r}")
    s = np.broadcast_to(s, (2,)).astype(float)
    if not np.isfinite(s).all() or (s <= 0).any():
        raise InputError(f"expected positive finite scale factors, got {scale!r}")
    return s


@dataclass(frozen=True, eq=False)
class Extrusion(Sweep):
    """A straight extrusion (no twist, no scale): a Sweep whose B-rep is OCCT's exact prism of
    the profile's face (lines, circles and ellipses exact) from z = ``z0`` by ``height``.

    Parameters
    ----------
    *fields
        Those of :class:`~dqcad.bodies.nodes.Sweep`.
    height : float, mm
    z0 : float, mm
        Height of the bottom face.
    """

    height: float = 0.0
    z0: float = 0.0


@dataclass(frozen=True, eq=False)
class EndTreatedExtrusion(Loft):
    """A chamfered or filleted straight extrusion: a Loft of inward-offset sections at heights
    ``z`` (one per profile). Without twist or scale (``straight``) its B-rep is sewn from the
    faces the offset sections trace (``dqcad.kernels.brep_treated``); otherwise the fitted loft.

    Parameters
    ----------
    *fields
        Those of :class:`~dqcad.bodies.nodes.Loft`.
    z : tuple of float, mm
        Height of each section.
    straight : bool
        No twist or scale: the B-rep is built from the offset sections of ``base``.
    ends : tuple of (kind, size)
        The treatment at the bottom and the top: ``("chamfer" | "fillet", mm)``, size 0 for none.
    base : Profile or None
        The untreated profile (the section between the treated ends).
    """

    z: tuple[float, ...] = ()
    straight: bool = False
    ends: tuple[tuple[str, float], ...] = ()
    base: Any = None


@dataclass(frozen=True, eq=False)
class Polyhedron(Body):
    """A closed polyhedron: ``vertices`` (n, 3) and planar convex ``faces`` (tuples of indices,
    wound outward). The mesh kernel triangulates the faces as fans (``triangles``); the B-rep
    kernel sews one planar face per polygon.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), mm
        Stored read-only.
    faces : sequence of sequence of int
        Planar convex polygons, counter-clockwise seen from outside.
    triangles : array_like, shape (m, 3), int
        The faces as fans, for the mesh kernel.
    """

    vertices: np.ndarray
    faces: tuple[tuple[int, ...], ...]
    triangles: np.ndarray

    def __post_init__(self) -> None:
        v = np.array(self.vertices, dtype=float)
        t = np.array(self.triangles, dtype=np.int64)
        v.flags.writeable = False
        t.flags.writeable = False
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "triangles", t)
        object.__setattr__(self, "faces", tuple(tuple(int(i) for i in f) for f in self.faces))


@dataclass(frozen=True, eq=False)
class Revolution(Sweep):
    """A profile revolved about Z (see :func:`revolve`): a Sweep whose B-rep is OCCT's exact
    revolution of the profile's face in the XZ plane by ``angle`` degrees.

    Parameters
    ----------
    *fields
        Those of :class:`~dqcad.bodies.nodes.Sweep`.
    angle : float, degrees
        How far the profile turns about Z.
    """

    angle: float = 360.0


def _as_node(kind: type, body: Sweep, **extra: Any) -> Any:
    return kind(
        body.profile, body.path, body.align, body.closed, body.scale, body.samples,
        body.segments, body.tolerance, body.grid, **extra,
    )  # fmt: skip


def extrude(
    profile: Any,
    height: float,
    twist: float = 0.0,
    scale: Any = 1.0,
    center: bool = False,
    chamfer: Any = 0.0,
    fillet: Any = 0.0,
    segments: int | None = None,
    tolerance: float | Tolerance | None = None,
) -> Body:
    """Extrude a profile along +Z (OpenSCAD's ``linear_extrude``), optionally twisted and scaled.

    Parameters
    ----------
    profile : Profile or polygon loops
        In the XY plane; holes become through-holes.
    height : float > 0, mm
    twist : float, degrees
        Total rotation of the section about Z over the height, counter-clockwise seen from +Z
        (a right-hand screw motion for positive values; OpenSCAD turns the other way).
    scale : float or (sx, sy)
        Scale of the top section; it varies linearly from 1 at the bottom.
    center : bool
        Centre the height on z = 0 instead of starting there.
    chamfer, fillet : float or (bottom, top), mm
        Round or bevel the edges of the end faces: the sections near the ends are the profile
        offset inward (45 degree chamfer, quarter-circle fillet). Holes get the same treatment.
    segments, tolerance
        As for :func:`dqcad.sweep`.

    Returns
    -------
    Body

    Raises
    ------
    InputError
        A bad profile, height, twist, scale or end size.
    GeometryError
        End treatments longer than the height, or too big for the profile.

    Examples
    --------
    >>> import dqcad
    >>> plate = dqcad.extrude(dqcad.rect(40, 20) - dqcad.circle(4), 5, chamfer=(0, 1))
    >>> round(dqcad.extrude(dqcad.rect(10, 10), 5).volume, 6)
    500.0
    """
    prof = _profile(profile, "extrude")
    h = _number(height, "extrude height")
    try:
        tw = float(twist)
    except (TypeError, ValueError):
        raise InputError(f"expected the twist in degrees, got {twist!r}") from None
    if not math.isfinite(tw):
        raise InputError(f"expected a finite twist in degrees, got {twist!r}")
    top = _scale_pair(scale)
    if not isinstance(center, bool):
        raise InputError(f"expected center to be True or False, got {center!r}")
    tol = as_tolerance(tolerance)
    stations = end_stations(h, chamfer, fillet, tol)
    z0 = -0.5 * h if center else 0.0
    # Twist: enough sections that the outermost point moves within the tolerance per step,
    # counted (and refused past the limits) before any frame is made.
    turns = abs(tw) / 360.0
    steps = 1
    if tw:
        around = sum(len(p) for p in prof.polygons(tol, segments))
        with per_sample("triangles", 2 * around, f"the extrusion (a section of {around:,} points)"):
            steps = count(
                "samples",
                max(1.0, turns * circle_segments(max(prof.extent, 1e-9), tol)),
                f"extrude(twist={tw:g} deg) at chordal tolerance {tol.chordal:g} mm",
                "give a smaller twist or a coarser tolerance",
            )
    z = np.union1d(np.linspace(0.0, h, steps + 1), [s for s, _ in stations])
    z = z[np.r_[True, np.diff(z) > 1e-9 * h]]
    inset = np.interp(z, [s for s, _ in stations], [d for _, d in stations])
    frames = _z_turns(tw * z / h, z0 + z)
    factors = 1.0 + np.outer(z / h, top - 1.0)
    if not (inset > 0).any():
        body = sweep(prof, frames, scale=factors, segments=segments, tolerance=tol)
        if tw == 0.0 and (top == 1.0).all():
            return _as_node(Extrusion, body, height=h, z0=z0)
        return body
    where = "the extrusion"
    cache: dict[float, Profile] = {}
    sections = []
    for d, f in zip(inset, factors, strict=True):
        key = round(float(d), 12)
        if key not in cache:
            cache[key] = _inset(prof, float(d), tol, where)
        sections.append(cache[key].scaled(tuple(f)) if (f != 1.0).any() else cache[key])
    # Piecewise ScLERP between the stations is exactly the (twisting) straight motion, and
    # the sections blend linearly between stations.
    path = FrameCurve(frames, method="sclerp", kind="bspline", degree=1)
    span_twist = float(np.abs(np.diff(z)).max()) / h * abs(tw)
    samples = station_samples(len(frames), span_twist, prof.extent, tol)
    body = loft(sections, path, samples=samples, segments=segments, tolerance=tol)
    return EndTreatedExtrusion(
        body.profiles, body.frames, body.closed, body.samples, body.segments, body.tolerance,
        body.grid, body.align, z=tuple(float(z0 + x) for x in z),
        straight=bool(tw == 0.0 and (top == 1.0).all()), ends=_ends(chamfer, fillet), base=prof,
    )  # fmt: skip


def _ends(chamfer: Any, fillet: Any) -> tuple[tuple[str, float], ...]:
    """The treatment ``(kind, size mm)`` at the bottom and the top (checked by end_stations)."""
    ch, fi = _pair(chamfer, "chamfer"), _pair(fillet, "fillet")
    return tuple(("chamfer", c) if c > 0.0 else ("fillet", f) for c, f in zip(ch, fi, strict=True))


def station_samples(n: int, span_degrees: float, extent: float, tol: Tolerance) -> int:
    """Uniform samples of a degree-1 FrameCurve through ``n`` stations that land on every
    station (its knots are uniform), with enough per span for a section ``extent`` mm from the
    axis turning ``span_degrees`` per span to stay within the tolerance.

    Parameters
    ----------
    n : int
        Stations (>= 2).
    span_degrees : float, degrees
        Turn of the section about the axis per span.
    extent : float, mm
        The section's largest distance from the axis.
    tol : Tolerance

    Returns
    -------
    int
        ``(n - 1) * per_span + 1``.
    """
    per_span = max(1, math.ceil(span_degrees / 360.0 * circle_segments(max(extent, 1e-9), tol)))
    return (n - 1) * per_span + 1


def _z_turns(degrees: np.ndarray, z: np.ndarray, upright: bool = False) -> DualQuaternion:
    """Frames turned ``degrees`` (k,) about Z at heights ``z`` (k,) mm, in one batch.

    ``upright`` first turns each frame 90 degrees about its X (its Y becomes world Z), as a
    revolution's frames are.
    """
    a = np.radians(np.asarray(degrees, dtype=np.float64))
    c, s = np.cos(a), np.sin(a)
    m = np.zeros((len(a), 4, 4))
    m[:, 0, 0], m[:, 1, 0], m[:, 2, 2], m[:, 3, 3] = c, s, 1.0, 1.0
    m[:, 0, 1], m[:, 1, 1] = -s, c
    if upright:  # Rz(a) @ Rx(90): Y -> Z, Z -> -Y
        m[:, :3, 1], m[:, :3, 2] = m[:, :3, 2].copy(), -m[:, :3, 1].copy()
    m[:, 2, 3] = z
    return DualQuaternion.from_matrix(m)


def revolve(
    profile: Any,
    angle: float = 360.0,
    segments: int | None = None,
    tolerance: float | Tolerance | None = None,
) -> Body:
    """Revolve a profile about the Z axis (OpenSCAD's ``rotate_extrude`` convention).

    The profile's x is the distance from the axis and its y becomes z: the point (x, y) of the
    profile sweeps the circle of radius x at height y, from angle 0 (the +X half of the XZ
    plane) counter-clockwise to ``angle``.

    Parameters
    ----------
    profile : Profile or polygon loops
        Entirely in x >= 0 (it may touch the axis, not cross it).
    angle : float, degrees, in (0, 360]
    segments : int, optional
        Steps per full turn (default from the tolerance at the profile's largest radius).
    tolerance : float or Tolerance, optional

    Returns
    -------
    Body

    Raises
    ------
    GeometryError
        A profile that reaches x < 0.
    InputError
        A bad angle, profile or segments.

    Examples
    --------
    >>> import dqcad
    >>> ring = dqcad.revolve(dqcad.rect(2, 4).transformed([[1, 0], [0, 1]], (10, 0)))
    >>> round(ring.volume / (2 * 3.141592653589793 * 10 * 8), 2)  # Pappus: 2 pi R A
    1.0
    """
    prof = _profile(profile, "revolve")
    a = _number(angle, "revolve angle", unit="degrees")
    if a > 360.0 * (1.0 + 1e-12):
        raise InputError(f"expected a revolve angle in (0, 360] degrees, got {angle!r}")
    lo, hi = prof.bounds
    size = float(np.max(hi - lo))
    if lo[0] < -1e-12 * size:
        raise GeometryError(
            f"expected a profile in x >= 0 to revolve about the axis (x is the radius), got one "
            f"reaching x = {lo[0]:.6g}; move it with profile.transformed(..., offset) or cut it"
        )
    tol = as_tolerance(tolerance)
    per_turn = check_segments(segments, "revolve")  # the one segment check, with its limit
    if per_turn is None:
        per_turn = circle_segments(float(hi[0]), tol)
    full = a >= 360.0 * (1.0 - 1e-12)
    around = sum(len(p) for p in prof.polygons(tol, segments))
    fix = "give segments= or a coarser tolerance"
    with per_sample("triangles", 2 * around, f"the revolution (a section of {around:,} points)"):
        k = count("samples", per_turn * a / 360.0, f"revolve({a:g} deg)", fix)
    k = max(3 if full else 1, k)
    # Frames turn clockwise from `angle` to 0 so that they travel along their own Z axis:
    # X radial, Y = world Z (the profile's y), Z = X x Y along the direction of travel.
    steps = np.arange(k) if full else np.arange(k + 1)
    frames = _z_turns(a - a * steps / k, np.zeros(len(steps)), upright=True)
    body = sweep(prof, frames, closed=full, segments=segments, tolerance=tol)
    return _as_node(Revolution, body, angle=360.0 if full else a)


def cone(
    r1: float,
    r2: float,
    h: float,
    center: bool = False,
    segments: int | None = None,
    tolerance: float | Tolerance | None = None,
) -> Body:
    """A cone or frustum along +Z: radius ``r1`` at the bottom, ``r2`` at the top, height ``h``.

    Either radius may be 0 (a pointed cone), not both. ``center`` centres the height on z = 0.

    Examples
    --------
    >>> import dqcad
    >>> round(dqcad.cone(10, 0, 30, segments=720).volume / (3.141592653589793 * 1000), 3)
    1.0
    """
    a = _number(r1, "cone r1", strict=False)
    b = _number(r2, "cone r2", strict=False)
    height = _number(h, "cone height h")
    if a == 0.0 and b == 0.0:
        raise InputError("expected at least one non-zero radius for a cone, got r1 = r2 = 0")
    z0 = -0.5 * height if center else 0.0
    return revolve(
        polygon([(0.0, z0), (a, z0), (b, z0 + height), (0.0, z0 + height)]),
        segments=segments,
        tolerance=tolerance,
    )


def torus(
    R: float, r: float, segments: int | None = None, tolerance: float | Tolerance | None = None
) -> Body:
    """A torus about Z: tube radius ``r`` mm at distance ``R`` mm from the axis (R > r).

    Examples
    --------
    >>> import dqcad
    >>> v = dqcad.torus(20, 5, tolerance=0.002).volume
    >>> abs(v / (2 * 3.141592653589793**2 * 20 * 25) - 1) < 1e-3  # 2 pi^2 R r^2
    True
    """
    big = _number(R, "torus R")
    small = _number(r, "torus r")
    if not small < big:
        raise GeometryError(f"expected a torus tube radius r < R, got r = {small:g}, R = {big:g}")
    from dqcad.dsl.profiles import circle

    section = circle(small).transformed(np.eye(2), (big, 0.0))
    return revolve(section, segments=segments, tolerance=tolerance)


def hole(
    d: float,
    depth: float,
    countersink: float | None = None,
    counterbore: tuple[float, float] | None = None,
    angle: float = 90.0,
    extra: float = 1.0,
    segments: int | None = None,
    tolerance: float | Tolerance | None = None,
) -> Body:
    """The body to subtract for a screw hole whose top is at z = 0, going down ``depth`` mm.

    Parameters
    ----------
    d : float, mm
        Hole diameter.
    depth : float, mm
        Depth below z = 0.
    countersink : float, mm, optional
        Head diameter of a countersunk screw: a cone of included ``angle`` (90 degrees, ISO
        10642) from this diameter at z = 0 down to ``d``.
    counterbore : (diameter, depth), mm, optional
        A cylindrical recess for a cap head.
    angle : float, degrees
        Included angle of the countersink.
    extra : float, mm
        How far the widest part continues above z = 0, so that the cut leaves no skin on the
        surface it is subtracted from.
    segments, tolerance
        As for :func:`revolve`.

    Returns
    -------
    Body
        A solid of revolution about Z.

    Examples
    --------
    >>> import dqcad
    >>> plate = dqcad.box((30, 30, 4), center=True).moved(dqcad.translate(0, 0, -2))
    >>> tab = plate - dqcad.hole(3.4, 4, countersink=6.7)
    """
    r = 0.5 * _number(d, "hole diameter d")
    deep = _number(depth, "hole depth")
    up = _number(extra, "hole extra", strict=False)
    if countersink is not None and counterbore is not None:
        raise InputError("expected a countersink or a counterbore, got both")
    pts = [(0.0, -deep), (r, -deep)]
    top = r
    if countersink is not None:
        rk = 0.5 * _number(countersink, "countersink diameter")
        a = _number(angle, "countersink angle", unit="degrees")
        if not a < 180.0:
            raise InputError(f"expected a countersink angle below 180 degrees, got {angle!r}")
        if not rk > r:
            raise GeometryError(
                f"expected a countersink diameter above the hole diameter {2 * r:g}, got {2 * rk:g}"
            )
        sink = (rk - r) / math.tan(math.radians(0.5 * a))
        if sink >= deep:
            raise GeometryError(
                f"the countersink ({sink:.4g} mm deep) does not fit in the {deep:g} mm hole"
            )
        pts += [(r, -sink), (rk, 0.0)]
        top = rk
    elif counterbore is not None:
        if not (isinstance(counterbore, Sequence) and len(counterbore) == 2):
            raise InputError(f"expected counterbore=(diameter, depth), got {counterbore!r}")
        rb = 0.5 * _number(counterbore[0], "counterbore diameter")
        db = _number(counterbore[1], "counterbore depth")
        if not rb > r or not db < deep:
            raise GeometryError(
                f"expected a counterbore wider than the hole and shallower than it, got "
                f"diameter {2 * rb:g} and depth {db:g} for a {2 * r:g} x {deep:g} mm hole"
            )
        pts += [(r, -db), (rb, -db)]
        top = rb
    pts += [(top, up), (0.0, up)] if up > 0 else [(top, 0.0), (0.0, 0.0)]
    return revolve(polygon(pts), segments=segments, tolerance=tolerance)


def polyhedron(vertices: Any, faces: Any) -> Body:
    """A closed polyhedron from vertices and polygon faces (OpenSCAD's ``polyhedron``).

    Parameters
    ----------
    vertices : (n, 3) array_like, mm
    faces : sequence of sequences of vertex indices
        Each face a planar convex polygon (3 or more indices), all wound the same way seen
        from outside (either way: clockwise as OpenSCAD asks, or counter-clockwise).

    Returns
    -------
    Body
        A :class:`Polyhedron` (checked closed and manifold here); its B-rep has one planar
        face per polygon.

    Raises
    ------
    InputError
        Malformed vertices or faces, indices out of range.
    GeometryError
        A non-planar or non-convex face, or a mesh that does not close.

    Examples
    --------
    >>> import dqcad
    >>> tet = dqcad.polyhedron([[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, 10]],
    ...                        [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    >>> round(tet.volume, 6)
    166.666667
    """
    try:
        v = np.asarray(vertices, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected (n, 3) polyhedron vertices, got {vertices!r}") from None
    if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4 or not np.isfinite(v).all():
        raise InputError(f"expected (n >= 4, 3) finite polyhedron vertices, got shape {v.shape}")
    if isinstance(faces, str) or not isinstance(faces, Sequence | np.ndarray) or len(faces) < 4:
        raise InputError("expected at least 4 polyhedron faces (sequences of vertex indices)")
    size = float(np.ptp(v, axis=0).max())
    tris: list[tuple[int, int, int]] = []
    polygons: list[tuple[int, ...]] = []
    for k, face in enumerate(faces):
        try:
            idx = [int(i) for i in face]
        except (TypeError, ValueError):
            raise InputError(f"expected vertex indices for face {k}, got {face!r}") from None
        if len(idx) < 3 or min(idx) < 0 or max(idx) >= len(v) or len(set(idx)) != len(idx):
            raise InputError(
                f"expected face {k} as 3 or more distinct indices in [0, {len(v) - 1}], got {idx}"
            )
        p = v[idx]
        normal = np.sum(np.cross(p - p.mean(0), np.roll(p, -1, 0) - p.mean(0)), axis=0)
        if not np.linalg.norm(normal) > 1e-12 * size * size:
            raise GeometryError(f"face {k} of the polyhedron has zero area")
        normal /= np.linalg.norm(normal)
        off = np.abs((p - p[0]) @ normal).max()
        if off > 1e-6 * size:
            raise GeometryError(f"face {k} of the polyhedron is not planar ({off:.3g} mm off)")
        turn = np.cross(np.roll(p, -1, 0) - p, np.roll(p, -2, 0) - np.roll(p, -1, 0)) @ normal
        if (turn < -1e-9 * size * size).any():
            raise GeometryError(
                f"face {k} of the polyhedron is not convex; split it into convex faces"
            )
        tris += [(idx[0], idx[i], idx[i + 1]) for i in range(1, len(idx) - 1)]
        polygons.append(tuple(idx))
    f = np.array(tris, dtype=np.int64)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    if float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) < 0.0:
        # clockwise faces (OpenSCAD's order): wind them outward
        f = f[:, ::-1].copy()
        polygons = [p[::-1] for p in polygons]
    body = Polyhedron(v, tuple(polygons), f)
    body.mesh()  # closed and manifold, or a clear error now
    measured = measure_mesh(v, f, self_check=True)
    crossing = measured["overlapping_shells"]
    if crossing:
        raise GeometryError(
            f"expected a polyhedron whose closed shells do not overlap, got {crossing} "
            "overlapping or wrongly nested shell(s); give each solid as its own polyhedron and "
            "join them with +"
        )
    if measured["self_intersections"]:
        raise GeometryError(
            f"expected a polyhedron whose surface does not pass through itself, got "
            f"{measured['self_intersections']} pair(s) of crossing triangles; move the vertices "
            "so no face cuts through another (faces may touch, not cross)"
        )
    return body


def end_treated_sweep(
    profile: Any,
    path: Any,
    chamfer: Any,
    fillet: Any,
    align: str = "frame",
    segments: int | None = None,
    tolerance: float | Tolerance | None = None,
) -> Body:
    """A sweep whose ends are chamfered or filleted (``dqcad.sweep(..., chamfer=, fillet=)``).

    The path is sampled as the plain sweep samples it; the end stations (:func:`end_stations`,
    by arc length along the path) are inserted by ScLERP between neighbouring frames, and the
    section at each frame is the profile offset inward by the station's inset. The frames
    become a degree-1 ScLERP FrameCurve (exactly the sampled motion) that the sections are
    lofted along.

    Parameters
    ----------
    profile : Profile
    path : FrameCurve or frames
    chamfer, fillet : float or (start, end), mm
    align : {"frame", "tangent"}
    segments : int, optional
    tolerance : float or Tolerance, optional

    Returns
    -------
    Body
        The lofted sweep.

    Raises
    ------
    InputError, GeometryError
        As :func:`dqcad.sweep` and :func:`end_stations` (end treatments longer than the path or
        too big for the profile).
    """
    prof = _profile(profile, "sweep")
    tol = as_tolerance(tolerance)
    plain = sweep(prof, path, align=align, segments=segments, tolerance=tol)
    grid = plain.grid
    if grid.closed_path:
        raise InputError("a closed sweep has no ends to chamfer or fillet")
    m = np.asarray(grid.matrices, dtype=float)
    p = m[:, :3, 3]
    s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))))
    stations = end_stations(float(s[-1]), chamfer, fillet, tol)
    at = np.array([x for x, _ in stations])
    dq = np.asarray(DualQuaternion.from_matrix(m))
    frames, where_s = [], []
    k = 0
    for i in range(len(s)):
        while k < len(at) and at[k] < s[i] - 1e-9 * s[-1]:
            # a station between samples i - 1 and i: ScLERP between them
            u = (at[k] - s[i - 1]) / (s[i] - s[i - 1])
            frames.append(np.asarray(sclerp(dq[i - 1], dq[i], u)))
            where_s.append(at[k])
            k += 1
        if k < len(at) and abs(at[k] - s[i]) <= 1e-9 * s[-1]:
            k += 1
        frames.append(dq[i])
        where_s.append(s[i])
    inset = np.interp(where_s, at, [d for _, d in stations])
    cache: dict[float, Profile] = {}
    sections = []
    for d in inset:
        key = round(float(d), 12)
        if key not in cache:
            cache[key] = _inset(prof, float(d), tol, "the sweep")
        sections.append(cache[key])
    curve = FrameCurve(np.array(frames), method="sclerp", kind="bspline", degree=1)
    return loft(sections, curve, samples=len(frames), segments=segments, tolerance=tol)
