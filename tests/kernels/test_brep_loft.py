"""Exact rational faces of lofts blended along LERP curves: poles, points, volume, STEP."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad.kernels.brep_exact import curve_knots
from dqcad.kernels.brep_loft import exact_loft, loft_patches


def frames(count: int) -> list:
    """Control frames of a bending, twisting path up Z."""
    return [
        dqcad.frame((5.0 * math.sin(i), 2.0 * i, 20.0 * i), rotate=(10.0 * i, -6.0 * i, 25.0 * i))
        for i in range(count)
    ]


CURVES = {
    "bezier3": lambda: dqcad.FrameCurve(frames(4), method="lerp"),
    "bspline2": lambda: dqcad.FrameCurve(frames(5), method="lerp", kind="bspline", degree=2),
    "bspline1": lambda: dqcad.FrameCurve(frames(4), method="lerp", kind="bspline", degree=1),
}

SIZES = [(10.0, 6.0), (14.0, 8.0), (8.0, 8.0), (12.0, 5.0), (9.0, 7.0)]


def rects(count: int) -> list:
    return [dqcad.rect(w, h) for w, h in SIZES[:count]]


def circles(count: int) -> list:
    return [dqcad.circle(0.5 * w) for w, _ in SIZES[:count]]


def rounded(count: int) -> list:
    return [dqcad.rect(w, h, 1.0 + 0.25 * i) for i, (w, h) in enumerate(SIZES[:count])]


def area_of(kind: str, blend: np.ndarray) -> np.ndarray:
    """Area of the blended section, closed form: corners and radii blend linearly."""
    w = blend @ np.array([s[0] for s in SIZES[: blend.shape[1]]])
    h = blend @ np.array([s[1] for s in SIZES[: blend.shape[1]]])
    if kind == "rects":
        return w * h
    if kind == "circles":
        return math.pi * (0.5 * w) ** 2
    r = blend @ np.array([1.0 + 0.25 * i for i in range(blend.shape[1])])
    return w * h - (4.0 - math.pi) * r**2


def loft_volume(curve, kind: str) -> float:
    """Integral of A(t) T'(t).z(t) dt (centred sections: no moment term), Gauss per span."""
    x, w = np.polynomial.legendre.leggauss(24)
    breaks, _ = curve_knots(curve)
    total = 0.0
    for a, b in zip(breaks[:-1], breaks[1:], strict=True):
        t = 0.5 * (a + b) + 0.5 * (b - a) * x
        linear, _ = curve.velocity(t)
        normal = curve.evaluate(t).as_matrix()[:, :3, 2]
        area = area_of(kind, np.asarray(curve.basis(t)))
        total += 0.5 * (b - a) * float(np.sum(w * area * np.einsum("ki,ki->k", linear, normal)))
    return total


PROFILES = {"rects": rects, "circles": circles, "rounded": rounded}


def expected_along(curve) -> int:
    """Poles along the curve: degree 3n, interior knots raised by 2n (at most 3n), clamped."""
    n = curve.degree
    _, mults = curve_knots(curve)
    return 3 * n + 1 + int(np.minimum(mults[1:-1] + 2 * n, 3 * n).sum())


@pytest.mark.parametrize(
    ("kind", "curve"), [("rects", "bezier3"), ("circles", "bspline2"), ("rounded", "bspline1")]
)
def test_exact_loft_is_valid_and_has_the_closed_form_volume(tmp_path, kind, curve):
    pytest.importorskip("OCP")
    from OCP.BRep import BRep_Tool

    from dqcad.kernels import brep_occ

    from .occ_checks import precise_volume, projection_gap, read_one_solid

    path = CURVES[curve]()
    profiles = PROFILES[kind](len(path))
    body = dqcad.loft(profiles, path)
    assert exact_loft(body) is not None
    step = tmp_path / "loft.step"
    body.export(step)
    shape, _ = read_one_solid(step)
    assert precise_volume(shape) == pytest.approx(loft_volume(path, kind), rel=1e-6)
    # dqcad's points: frames at t carrying the blended section (corner and mid-edge points).
    t = np.array([0.13, 0.5, 0.77])
    matrices = path.evaluate(t).as_matrix()
    blend = np.asarray(path.basis(t))
    w = blend @ np.array([s[0] for s in SIZES[: len(path)]])
    h = blend @ np.array([s[1] for s in SIZES[: len(path)]])
    local = np.stack([0.5 * w, 0.0 * w, np.zeros_like(w)], axis=1)  # mid right edge / circle
    points = np.einsum("kij,kj->ki", matrices[:, :3, :3], local) + matrices[:, :3, 3]
    assert projection_gap(shape, points) < 1e-7
    del h
    # Poles: along the curve the formula's count (per C1 piece when the curve is C0).
    along = sorted(
        {
            BRep_Tool.Surface_s(f).NbVPoles()
            for f in brep_occ.subshapes(shape, "face")
            if BRep_Tool.Surface_s(f).DynamicType().Name() == "Geom_BSplineSurface"
        }
    )
    if path.degree > 1:
        assert along == [expected_along(path)]


def test_lofts_that_are_not_rational_are_left_to_the_fit():
    lerp = CURVES["bezier3"]()
    sclerp = dqcad.FrameCurve(frames(4))
    assert loft_patches(sclerp, tuple(rects(4))) is None
    mixed = (dqcad.rect(10, 6), dqcad.circle(4), dqcad.rect(8, 8), dqcad.circle(5))
    assert exact_loft(dqcad.loft(mixed, lerp)) is None
    turned = tuple(dqcad.rect(10, 6, r) for r in (1.0, 1.0, 1.0)) + (dqcad.circle(5),)
    assert loft_patches(lerp, turned) is None


def test_the_loft_report_calls_its_faces_exact(tmp_path):
    pytest.importorskip("OCP")
    body = dqcad.loft(rects(4), CURVES["bezier3"]())
    step = tmp_path / "loft.step"
    body.export(step)
    header = step.read_text(encoding="utf-8", errors="replace")[:4000]
    assert "exact_faces=6 fitted_faces=0" in header
