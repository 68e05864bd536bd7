"""Offsets of profiles: exact, edge by edge, where the result stays local; else polygonal.

:meth:`dqcad.dsl.profiles.Profile.offset` calls `_offset_exact` and falls back to
`_offset_polygonal` (manifold3d's CrossSection offset of the discretised loops).
"""

from __future__ import annotations

import importlib
import math
from typing import Literal

import numpy as np

from dqcad.dsl.edges import TAU, ArcEdge, Edge, LineEdge, Loop
from dqcad.dsl.planar import carrier_crossing, signed_area
from dqcad.dsl.profile_checks import _validate_loops
from dqcad.dsl.profiles import Join, Profile, _unit
from dqcad.errors import GeometryError
from dqcad.tolerances import Tolerance


def _offset_loop(loop: Loop, d: float, join: Join) -> list[Edge] | None | Literal["vanished"]:
    """Offset one loop edge by edge (material on the left); None when not possible exactly."""
    edges = loop.edges
    if len(edges) == 1 and isinstance(edges[0], ArcEdge) and edges[0].is_circular:
        e = edges[0]
        r = e.radius
        new_r = r + d if e.sweep > 0 else r - d
        if new_r <= 1e-12 * r:
            return "vanished"
        return [ArcEdge(e.center, np.array(e.axes) * (new_r / r), e.start_angle, e.sweep)]
    moved: list[list] = []
    collapsed_first = False
    for e in edges:
        if isinstance(e, LineEdge):
            t = _unit(np.subtract(e.p1, e.p0))
            n = np.array([t[1], -t[0]])
            moved.append(["line", np.add(e.p0, d * n), np.add(e.p1, d * n), e])
        elif isinstance(e, ArcEdge) and e.is_circular:
            r = e.radius
            new_r = r + d if e.sweep > 0 else r - d
            if new_r <= 1e-9 * r:
                # A fillet smaller than the offset collapses: its neighbours meet at a corner.
                if moved:
                    moved[-1][4] = True
                else:
                    collapsed_first = True
                continue
            moved.append(
                [
                    "arc",
                    ArcEdge(e.center, np.array(e.axes) * (new_r / r), e.start_angle, e.sweep),
                    None,
                    e,
                    False,
                ]
            )
            continue
        else:
            return None
        moved[-1].append(False)  # whether a collapsed arc follows this edge
    if not moved:
        return "vanished"
    if collapsed_first:
        moved[-1][4] = True
    out: list[Edge] = []
    joins: list[Edge | None] = []
    m = len(moved)
    size = max(1.0, float(np.max(np.abs(np.concatenate(loop.bounds())))))
    for i in range(m):
        a, b = moved[i], moved[(i + 1) % m]
        if m == 1 and a[4]:
            return None
        vertex = a[3].end
        t1 = _unit(a[3].derivative(1.0))
        t2 = _unit(b[3].derivative(0.0))
        cross = float(t1[0] * t2[1] - t1[1] * t2[0])
        dot = float(t1 @ t2)
        end_a = a[2] if a[0] == "line" else a[1].end
        start_b = b[1] if b[0] == "line" else b[1].start
        joins.append(None)
        if abs(cross) < 1e-9 and dot > 0 and not a[4]:
            if np.linalg.norm(end_a - start_b) > 1e-9 * size:
                return None
            continue
        if abs(cross) < 1e-9:
            return None  # a cusp: the offset is not local
        gap = (cross > 0) == (d > 0)
        if gap and join == "miter" and a[0] == "line" and b[0] == "line":
            gap = False
        if gap and a[4]:
            return None
        if gap:
            u0, u1 = _unit(end_a - vertex), _unit(start_b - vertex)
            sweep = math.atan2(u0[0] * u1[1] - u0[1] * u1[0], float(u0 @ u1))
            joins[-1] = ArcEdge.circular(vertex, abs(d), math.atan2(u0[1], u0[0]), sweep)
            continue
        # The offset edges overlap (or meet beyond the corner): both end at their crossing.
        meet = _crossing(a, b, vertex)
        if meet is None:
            return None
        if not (_trim(a, meet, end=True) and _trim(b, meet, end=False)):
            return None
    for i, item in enumerate(moved):
        if item[0] == "line":
            orig = np.subtract(item[3].p1, item[3].p0)
            new = item[2] - item[1]
            if float(new @ orig) <= 1e-9 * float(orig @ orig):
                return None  # the edge vanished or turned round: not a local offset
            out.append(LineEdge(item[1], item[2]))
        else:
            out.append(item[1])
        if joins[i] is not None:
            out.append(joins[i])
    return out


def _carrier(item: list) -> tuple[str, np.ndarray, np.ndarray | float]:
    """The line (point, direction) or circle (centre, radius) an offset edge lies on."""
    if item[0] == "line":
        return "line", np.asarray(item[1], dtype=float), np.subtract(item[2], item[1])
    arc = item[1]
    return "circle", np.asarray(arc.center, dtype=float), arc.radius


def _crossing(a: list, b: list, vertex: np.ndarray) -> np.ndarray | None:
    """Where the carriers of two offset edges cross nearest the original corner, or None.

    None when they do not cross (the offset is then not local and the caller falls back to
    the polygonal offset).
    """
    return carrier_crossing(_carrier(a), _carrier(b), vertex)


def _trim(item: list, point: np.ndarray, end: bool) -> bool:
    """Move the end (or start) of an offset edge to ``point`` on its carrier.

    An arc keeps its direction of travel; False when the trimmed arc would vanish or turn
    round (the offset is not local there).
    """
    if item[0] == "line":
        item[2 if end else 1] = point
        return True
    arc = item[1]
    local = np.linalg.solve(np.asarray(arc.axes, dtype=float), point - np.asarray(arc.center))
    angle = math.atan2(local[1], local[0])
    if end:
        start = arc.start_angle
        sweep = (angle - start) % TAU if arc.sweep > 0 else -((start - angle) % TAU)
    else:
        stop = arc.start_angle + arc.sweep
        start = angle
        sweep = (stop - angle) % TAU if arc.sweep > 0 else -((angle - stop) % TAU)
    if sweep == 0.0 or abs(sweep) > abs(arc.sweep) * (1.0 + 1e-9) + 1e-12:
        return False
    item[1] = ArcEdge(arc.center, arc.axes, start, sweep)
    return True


def _offset_exact(profile: Profile, d: float, join: Join) -> Profile | None:
    loops = []
    for k, lp in enumerate(profile.loops):
        edges = _offset_loop(lp, d, join)
        if edges == "vanished":
            if k == 0:
                raise GeometryError(
                    f"offset by {d} mm consumes the whole profile (a circle of radius "
                    f"{lp.edges[0].radius} mm)"
                )
            continue
        if edges is None:
            return None
        try:
            loops.append(Loop(tuple(edges)))
        except GeometryError:
            return None
    try:
        oriented = _validate_loops(tuple(loops))
    except GeometryError:
        return None
    if [lp.signed_area > 0 for lp in oriented] != [lp.signed_area > 0 for lp in loops]:
        return None
    return Profile._trusted(oriented, profile.segments)


def _offset_polygonal(profile: Profile, d: float, join: Join, tol: Tolerance) -> Profile:
    manifold3d = importlib.import_module("manifold3d")
    polys = profile.polygons(tol)
    section = manifold3d.CrossSection([np.asarray(p) for p in polys])
    step = min(2.0 * math.acos(max(-1.0, 1.0 - tol.chordal / abs(d))), math.radians(tol.angular))
    join_type = manifold3d.JoinType.Round if join == "round" else manifold3d.JoinType.Miter
    result = section.offset(d, join_type, 2.0, max(12, math.ceil(TAU / step)))
    contours = [np.asarray(c, dtype=float) for c in result.to_polygons()]
    contours = [c for c in contours if len(c) >= 3]
    areas = [signed_area(c) for c in contours]
    # Slivers thinner than the chordal tolerance are discretisation noise, not material.
    perimeters = [float(np.linalg.norm(c - np.roll(c, 1, axis=0), axis=1).sum()) for c in contours]
    kept = [
        k
        for k, (a, p) in enumerate(zip(areas, perimeters, strict=True))
        if abs(a) > tol.chordal * p
    ]
    contours = [contours[k] for k in kept]
    areas = [areas[k] for k in kept]
    if not any(a > 0 for a in areas):
        raise GeometryError(f"offset by {d} mm consumes the whole profile")
    outers = [c for c, a in zip(contours, areas, strict=True) if a > 0]
    holes = [c for c, a in zip(contours, areas, strict=True) if a <= 0]
    if len(outers) != 1:
        raise GeometryError(
            f"offset by {d} mm splits the profile into {len(outers)} separate pieces; "
            "a profile has one outer loop"
        )
    return Profile(outers[0], holes, segments=profile.segments)
