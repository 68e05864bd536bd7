"""Helical compression springs: a circle swept along a screw motion of varying pitch."""

from __future__ import annotations

import math

import numpy as np

from dqcad.algebra import DualQuaternion
from dqcad.bodies.primitives import box
from dqcad.bodies.sweep import sweep
from dqcad.bodies.tree import Body, circle_segments
from dqcad.dsl.frames import translate
from dqcad.dsl.profiles import circle
from dqcad.errors import GeometryError, InputError
from dqcad.tolerances import Tolerance, as_tolerance, check_positive

#: Pitch of a closed end coil as a multiple of the wire diameter: the coils nearly touch; the
#: 5 % gap keeps the solid one valid manifold instead of coils fused along a line.
CLOSED_PITCH = 1.05


def spring(
    wire: float,
    outer_diameter: float,
    active_turns: float,
    ends: str = "closed",
    pitch: float | None = None,
    tolerance: float | Tolerance | None = None,
) -> Body:
    """A right-hand helical compression spring standing on z = 0, axis along +Z.

    Parameters
    ----------
    wire : float, mm
        Wire diameter.
    outer_diameter : float, mm
        Outside diameter of the coils (mean diameter ``outer_diameter - wire``).
    active_turns : float > 0
        Turns at the working ``pitch``.
    ends : {"closed", "ground", "open"}
        ``"open"``: the helix just stops. ``"closed"``: one extra end coil at each end at a
        pitch of 1.05 wire diameters (nearly touching), blended into the working pitch over
        half a turn. ``"ground"``: closed ends ground flat, removing half the wire's diameter
        at each end, so the spring stands upright.
    pitch : float, mm, optional
        Working pitch (default 2.5 wire diameters); must exceed the wire diameter.
    tolerance : float or Tolerance, optional

    Returns
    -------
    Body

    Raises
    ------
    InputError
        Non-positive sizes or an unknown ``ends``.
    GeometryError
        Coils that would touch (``pitch <= wire``) or a wire too thick for the diameter.

    Examples
    --------
    >>> import dqcad
    >>> pen = dqcad.parts.spring(0.5, 5.0, 8, ends="closed", pitch=1.6)
    >>> lo, hi = pen.bounding_box
    >>> round(float(hi[0] - lo[0]), 2) <= 5.0
    True
    """
    w = check_positive(wire, "wire diameter")
    od = check_positive(outer_diameter, "outer diameter")
    turns = check_positive(active_turns, "active turns")
    if ends not in ("closed", "ground", "open"):
        raise InputError(f"expected ends 'closed', 'ground' or 'open', got {ends!r}")
    p = 2.5 * w if pitch is None else check_positive(pitch, "pitch")
    rm = 0.5 * (od - w)
    if not rm > w:
        raise GeometryError(
            f"expected an outer diameter above 3 wire diameters ({3 * w:g} mm), got {od:g} mm: "
            "the coils would not leave the axis free"
        )
    if not p > w * (1 + 1e-9):
        raise GeometryError(f"expected a pitch above the wire diameter {w:g} mm, got {p:g} mm")
    tol = as_tolerance(tolerance)
    tau = 2.0 * math.pi
    if ends == "open":
        knots, values = [0.0, turns * tau], [p, p]
    else:
        pe = CLOSED_PITCH * w
        total = turns + 2.0
        knots = [0.0, tau, 1.5 * tau, (total - 1.5) * tau, (total - 1.0) * tau, total * tau]
        values = [pe, pe, p, p, pe, pe]
        if turns < 1.0:
            knots = [0.0, tau, (total - 1.0) * tau, total * tau]
            values = [pe, pe, pe, pe]
    per_turn = max(24, circle_segments(rm + 0.5 * w, tol))
    count = math.ceil(knots[-1] / tau * per_turn)
    phi = np.union1d(np.linspace(0.0, knots[-1], count + 1), knots)
    phi = phi[np.r_[True, np.diff(phi) > 1e-6 * knots[-1] / count]]
    pitch_at = np.interp(phi, knots, values)
    dz = pitch_at / tau
    z = 0.5 * w + np.concatenate(([0.0], np.cumsum(0.5 * (dz[1:] + dz[:-1]) * np.diff(phi))))
    c, s = np.cos(phi), np.sin(phi)
    tangent = np.stack([-rm * s, rm * c, dz], axis=1)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    radial = np.stack([c, s, np.zeros_like(c)], axis=1)
    m = np.zeros((len(phi), 4, 4))
    m[:, :3, 0], m[:, :3, 1], m[:, :3, 2] = radial, np.cross(tangent, radial), tangent
    m[:, :3, 3] = np.stack([rm * c, rm * s, z], axis=1)
    m[:, 3, 3] = 1.0
    body = sweep(circle(0.5 * w), DualQuaternion.from_matrix(m), tolerance=tol)
    if ends != "ground":
        return body
    top = float(z[-1])
    keep = box((od + 2 * w, od + 2 * w, top - 0.5 * w), center=True)
    cut = body & keep.moved(translate(0, 0, 0.5 * (top + 0.5 * w)))
    return cut.moved(translate(0, 0, -0.5 * w))
