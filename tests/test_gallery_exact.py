"""Gallery models against exact solids computed here from their definitions, not from dqcad.

The vase without lobes or spiral is a solid of revolution: its control frames in one column
differ by translations only and across a row by turns about Z, so the net's surface is the
revolution of the clamped cubic B-spline through the rows' (radius, height), written here with
scipy. The wall is that surface offset inward along its normal by the wall thickness; the
bottom plate is the disc of the mid-wall rim at the start, extruded up by the same thickness.
The volume is Pappus' 2 pi * integral of rho over the meridian region.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import manifold3d
import numpy as np
import pytest
from scipy.interpolate import BSpline

import dqcad

GALLERY = Path(__file__).resolve().parent.parent / "gallery"


def load(name: str):
    if str(GALLERY) not in sys.path:
        sys.path.insert(0, str(GALLERY))
    spec = importlib.util.spec_from_file_location(f"gallery_exact_{name}", GALLERY / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def revolved_volume(polygons) -> float:
    """2 pi * integral of rho dA over (rho, z) polygons (counter-clockwise outer loops)."""
    total = 0.0
    for p in polygons:
        x, y = p[:, 0], p[:, 1]
        xn, yn = np.roll(x, -1), np.roll(y, -1)
        total += np.sum((x + xn) * (x * yn - xn * y)) / 6.0
    return 2.0 * np.pi * total


def vase_meridian(height: float, radius: float, wall: float, rows, radii):
    """The wall's and the bottom plate's (rho, z) polygons, from the exact meridian."""
    control = np.column_stack([radius * np.asarray(radii), height * np.asarray(rows)])
    # Five control points, degree 3, clamped uniform: one interior knot at 1/2.
    curve = BSpline([0, 0, 0, 0, 0.5, 1, 1, 1, 1], control, 3)
    u = np.linspace(0.0, 1.0, 20001)  # chords of ~7 um: their sagitta is ~1e-10 mm
    c, d = curve(u), curve.derivative(1)(u)
    normal = np.column_stack([d[:, 1], -d[:, 0]]) / np.linalg.norm(d, axis=1)[:, None]
    inner = c - wall * normal  # outward normal (+rho where the wall is vertical)
    wall_polygon = np.vstack([c, inner[::-1]])
    rho, z = c[0] - 0.5 * wall * normal[0]  # the mid-wall rim at the start
    plate = np.array([[0.0, z], [rho, z], [rho, z + wall], [0.0, z + wall]])
    if revolved_volume([wall_polygon]) < 0:
        wall_polygon = wall_polygon[::-1]
    return wall_polygon, plate


def test_gallery_vase_of_revolution_has_the_exact_volume():
    vase = load("vase")
    height, radius, wall = 120.0, 40.0, 1.6
    body = vase.build(height=height, radius=radius, wall=wall, lobes=0, lobe_depth=0.0, spiral=0)
    wall_polygon, plate = vase_meridian(height, radius, wall, vase.ROW_HEIGHTS, vase.ROW_RADII)
    union = manifold3d.CrossSection([wall_polygon]) + manifold3d.CrossSection([plate])
    exact = revolved_volume(union.to_polygons())
    exact_wall = revolved_volume([wall_polygon])
    # The bound: the mesh's vertices lie on the exact surfaces and its faces within the chordal
    # tolerance eps of them, so mesh and exact solid differ by a layer at most eps thick over
    # the boundary: |dV| <= eps * area (about 2.6 % here, for a 1.6 mm wall; the error measured
    # is 0.02 %, because the two sheets' chord errors nearly cancel).
    eps = dqcad.get_tolerance().chordal
    assert abs(body.volume - exact) <= eps * body.area
    tube = dqcad.thicken(vase.net(height, radius, 0, 0.0, 0.0), wall, side="in")
    assert abs(tube.volume - exact_wall) <= eps * tube.area
    # The plate adds ~7 % of the volume: a missing or half-thick plate falls outside the bound.
    assert exact - exact_wall > 2 * eps * body.area
    # The belly and the ends: bounds of the exact meridian, within the tolerance.
    lo, hi = (np.asarray(b) for b in body.bounding_box)
    assert hi[0] == pytest.approx(wall_polygon[:, 0].max(), abs=eps)
    assert lo[2] == pytest.approx(min(wall_polygon[:, 1].min(), plate[:, 1].min()), abs=eps)
    assert hi[2] == pytest.approx(wall_polygon[:, 1].max(), abs=eps)
