"""Chamfered and filleted extrusions as B-reps sewn from their offset sections.

Judged by re-reading the STEP through OCP (BRepCheck_Analyzer, BOPAlgo_ArgumentAnalyzer, one
closed solid), by volumes in closed form (box arithmetic, frustums, Pappus for fillets round a
circle) or, where the profile has no closed form, by Cavalieri's integral of the exact offset
areas, and by FreeCAD where it is installed.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import dqcad

pytest.importorskip("OCP")

from dqcad.kernels import brep_occ as occ  # noqa: E402

from .occ_checks import argument_faults  # noqa: E402

SPANDREL = 1.0 - math.pi / 4.0  # area of the corner a fillet of radius 1 removes
#: Distance of that corner's centroid from each of its straight sides, per unit radius.
SPANDREL_CENTROID = (10.0 - 3.0 * math.pi) / (12.0 - 3.0 * math.pi)


def clip_section() -> dqcad.Profile:
    """The gallery cable clip's section: a ring open at the top on a tab (line-arc corners)."""
    r = 6.0
    ring = (
        dqcad.circle(r) - dqcad.circle(4) - dqcad.rect(6, r).transformed([[1, 0], [0, 1]], (0, r))
    )
    plate = dqcad.rect(r + 12, 2).transformed([[1, 0], [0, 1]], ((r + 12) / 2, -r + 1))
    return ring + plate


PROFILES = {
    "rect": lambda: dqcad.rect(20, 10),
    "rounded": lambda: dqcad.rect(20, 10, radius=2),
    "circle": lambda: dqcad.circle(5),
    "holed": lambda: dqcad.rect(20, 10) - dqcad.circle(2.5),
    "ell": lambda: dqcad.polygon([(0, 0), (20, 0), (20, 4), (4, 4), (4, 15), (0, 15)]),
    "clip": clip_section,
}

#: (chamfer, fillet) pairs as (bottom, top): one end, the other end, both ends mixed.
ENDS = {
    "chamfer_bottom": ((1.0, 0.0), (0.0, 0.0)),
    "fillet_top": ((0.0, 0.0), (0.0, 1.0)),
    "chamfer_and_fillet": ((0.5, 0.0), (0.0, 0.75)),
}
HEIGHT = 10.0


def treated(profile: str, ends: str) -> dqcad.Body:
    chamfer, fillet = ENDS[ends]
    if profile == "clip":  # its ring wall is 2 mm: keep the insets well inside it
        chamfer, fillet = tuple(0.5 * c for c in chamfer), tuple(0.5 * f for f in fillet)
    return dqcad.extrude(PROFILES[profile](), HEIGHT, chamfer=chamfer, fillet=fillet)


def inset_profile(kind: str, size: float, s: np.ndarray) -> np.ndarray:
    """The inset (mm) at heights ``s`` from a treated end face."""
    if kind == "chamfer":
        return size - s
    return size - np.sqrt(np.maximum(size * size - (size - s) ** 2, 0.0))


def cavalieri(profile: dqcad.Profile, chamfer, fillet, height: float) -> float:
    """The volume as the integral of the exact offset areas over the height (Gauss-Legendre
    on many small intervals: the area is smooth between the insets where edges vanish)."""
    x, w = np.polynomial.legendre.leggauss(10)
    total = profile.area * height
    for end in range(2):
        kind, size = ("chamfer", chamfer[end]) if chamfer[end] else ("fillet", fillet[end])
        if size <= 0.0:
            continue
        edges = np.linspace(0.0, size, 17)
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            s = 0.5 * (a + b) + 0.5 * (b - a) * x
            d = inset_profile(kind, size, s)
            areas = np.array(
                [profile.offset(-float(di)).area if di > 0 else profile.area for di in d]
            )
            total -= 0.5 * (b - a) * float(w @ (profile.area - areas))
    return total


def closed_form(profile: str, chamfer, fillet, height: float) -> float | None:
    """Volumes by arithmetic: the box, the cylinder (frustum, Pappus) and the holed plate."""
    removed = 0.0
    for end in range(2):
        c, f = chamfer[end], fillet[end]
        if profile in ("rect", "holed"):
            a, b = 20.0, 10.0
            removed += (a + b) * c**2 - 4.0 / 3.0 * c**3
            removed += 2 * (a + b) * SPANDREL * f**2 - 4 * (5 / 3 - math.pi / 2) * f**3
        if profile == "holed":  # the hole grows near the ends
            rho = 2.5
            removed += math.pi * (rho * c**2 + c**3 / 3.0)
            removed += 2 * math.pi * (rho + SPANDREL_CENTROID * f) * SPANDREL * f**2
        if profile == "circle":
            big = 5.0
            removed += math.pi * (big * c**2 - c**3 / 3.0)
            removed += 2 * math.pi * (big - SPANDREL_CENTROID * f) * SPANDREL * f**2
    if profile == "rect":
        return 20.0 * 10.0 * height - removed
    if profile == "holed":
        return (200.0 - math.pi * 2.5**2) * height - removed
    if profile == "circle":
        return math.pi * 25.0 * height - removed
    return None


def reread(body: dqcad.Body, path: Path):
    body.export(path)
    return occ.read_step_file(path)


@pytest.mark.parametrize("ends", sorted(ENDS))
@pytest.mark.parametrize("profile", sorted(PROFILES))
def test_a_treated_extrusion_is_one_clean_solid_of_the_right_volume(tmp_path, profile, ends):
    from OCP.BRepCheck import BRepCheck_Analyzer

    body = treated(profile, ends)
    shape = reread(body, tmp_path / "treated.step")
    assert BRepCheck_Analyzer(shape).IsValid()
    assert occ.argument_fault(shape) is None
    assert not argument_faults(shape)  # every mode FreeCAD's check(True) runs, at once
    assert len(occ.subshapes(shape, "solid")) == 1 and occ.is_closed(shape)
    volume = occ.volume_of(shape, 1e-12)  # adaptive integration tight enough for 1e-9
    chamfer, fillet = ENDS[ends]
    if profile == "clip":
        chamfer, fillet = tuple(0.5 * c for c in chamfer), tuple(0.5 * f for f in fillet)
    exact = closed_form(profile, chamfer, fillet, HEIGHT)
    if exact is not None:
        assert volume == pytest.approx(exact, rel=1e-9)
    else:
        # the clip's line-arc corners are fitted within the B-rep tolerance (0.01 mm)
        reference = cavalieri(PROFILES[profile](), chamfer, fillet, HEIGHT)
        assert volume == pytest.approx(reference, rel=1e-6 if profile == "ell" else 2e-5)
    # and the mesh of the same body agrees within its chordal tolerance
    assert volume == pytest.approx(body.volume, rel=5e-3)


def test_the_closed_forms_are_not_vacuous():
    # the treatment removes what the arithmetic says, and the Cavalieri judge agrees with it
    chamfer, fillet = (0.5, 0.0), (0.0, 0.75)
    for name in ("rect", "holed", "circle"):
        exact = closed_form(name, chamfer, fillet, HEIGHT)
        assert exact == pytest.approx(
            cavalieri(PROFILES[name](), chamfer, fillet, HEIGHT), rel=1e-7
        )
        assert exact < PROFILES[name]().area * HEIGHT - 1.0


def planes_of(shape) -> list:
    """The planar faces of a shape with their unit normals and the heights of their origins."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Plane

    out = []
    for face in occ.subshapes(shape, "face"):
        surface = BRepAdaptor_Surface(face)
        if surface.GetType() == GeomAbs_Plane:
            plane = surface.Plane()
            d = plane.Axis().Direction()
            out.append((face, np.array([d.X(), d.Y(), d.Z()]), plane.Location().Z()))
    return out


def test_the_chamfer_has_its_width_and_45_degrees(tmp_path):
    # a planted wrong width (the inset applied at the wrong end, half the size, the mesh's
    # stations mis-scaled) changes the end face's area and the bevels' slope
    c = 1.5
    shape = reread(dqcad.extrude(dqcad.rect(20, 10), HEIGHT, chamfer=(c, 0)), tmp_path / "c.step")
    planes = planes_of(shape)
    bottom = [f for f, n, z in planes if abs(abs(n[2]) - 1.0) < 1e-12 and abs(z) < 1e-9]
    assert len(bottom) == 1
    assert occ.area_of(bottom[0]) == pytest.approx((20 - 2 * c) * (10 - 2 * c), rel=1e-12)
    bevels = [n for _, n, _ in planes if 1e-6 < abs(n[2]) < 1 - 1e-6]
    assert len(bevels) == 4
    assert all(abs(abs(n[2]) - math.sqrt(0.5)) < 1e-12 for n in bevels)


def test_the_fillet_faces_are_the_exact_surfaces(tmp_path):
    # a fillet round a circle is a torus patch: its points are r from the tube's centre circle
    from OCP.BRep import BRep_Tool
    from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
    from OCP.gp import gp_Pnt

    r, big = 1.0, 5.0
    shape = reread(dqcad.extrude(dqcad.circle(big), HEIGHT, fillet=(r, 0)), tmp_path / "f.step")
    a = np.linspace(0.0, 0.5 * math.pi, 9)
    theta = np.linspace(0.0, 2.0 * math.pi, 13)[:-1]
    points = [
        ((big - r) + r * math.sin(x)) * np.array([math.cos(t), math.sin(t), 0.0])
        + np.array([0.0, 0.0, r - r * math.cos(x)])
        for x in a
        for t in theta
    ]
    surfaces = [BRep_Tool.Surface_s(f) for f in occ.subshapes(shape, "face")]
    for p in points:
        gap = min(
            GeomAPI_ProjectPointOnSurf(gp_Pnt(*map(float, p)), s).LowerDistance()
            for s in surfaces
            if GeomAPI_ProjectPointOnSurf(gp_Pnt(*map(float, p)), s).NbPoints()
        )
        assert gap <= 1e-9


def test_the_clip_reports_its_fitted_faces_and_their_deviation():
    from dqcad.kernels.brep_treated import treated_extrusion

    made = treated_extrusion(clip_section(), (("chamfer", 0.5), ("chamfer", 0.5)), 0, 10, 0.01, "x")
    assert made.fitted > 0 and made.exact > made.fitted
    assert 1e-9 < made.deviation <= 0.01
    tighter = treated_extrusion(
        clip_section(), (("chamfer", 0.5), ("chamfer", 0.0)), 0, 10, 1e-3, "x"
    )
    assert tighter.deviation <= 1e-3


def test_freecad_accepts_treated_extrusions(tmp_path):
    from .test_brep_freecad import judge_bodies

    bodies = {
        f"{p}_{e}": (lambda p=p, e=e: treated(p, e))
        for p, e in [
            ("clip", "chamfer_and_fillet"),
            ("ell", "fillet_top"),
            ("holed", "chamfer_bottom"),
        ]
    }
    judged = judge_bodies(bodies, tmp_path)
    assert set(judged) == set(bodies)
    for name, (record, mesh_volume) in judged.items():
        assert record["solids"] == 1 and record["closed"] and record["valid"], (name, record)
        assert record["bop"] == "ok", (name, record)
        assert record["volume"] == pytest.approx(mesh_volume, rel=0.01)


def test_treatments_that_span_the_whole_height(tmp_path):
    # a chamfer as tall as the plate (no wall, the bottom cap is the full section) and two
    # fillets that meet half way up (no wall between them)
    plate = reread(dqcad.extrude(dqcad.rect(10, 10), 1.0, chamfer=(0, 1.0)), tmp_path / "a.step")
    assert occ.volume_of(plate, 1e-12) == pytest.approx(100 - (20 - 4 / 3), rel=1e-12)
    pillow = reread(dqcad.extrude(dqcad.rect(10, 10), 2.0, fillet=1.0), tmp_path / "b.step")
    end = 2 * 20 * SPANDREL - 4 * (5 / 3 - math.pi / 2)
    assert occ.volume_of(pillow, 1e-12) == pytest.approx(200 - 2 * end, rel=1e-9)
    assert not argument_faults(plate) and not argument_faults(pillow)
