"""Exact rational B-rep faces of LERP sweeps: the numbers, the faces, the solids, the STEP."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad.kernels import brep_rational as rational
from dqcad.kernels.brep_exact import curve_knots, exact_sweep, motion_of

from .occ_checks import argument_faults, precise_volume, projection_gap, read_one_solid


def frames(count: int = 4) -> list:
    """Control frames of a gently bending, twisting path up Z (no fold for a 10 mm section)."""
    return [
        dqcad.frame((8.0 * math.sin(i), 3.0 * i, 25.0 * i), rotate=(12.0 * i, -8.0 * i, 30.0 * i))
        for i in range(count)
    ]


CURVES = {
    "bezier3": lambda: dqcad.FrameCurve(frames(4), method="lerp"),
    "bezier1": lambda: dqcad.FrameCurve(frames(2), method="lerp"),
    "bspline3": lambda: dqcad.FrameCurve(frames(6), method="lerp", kind="bspline"),
    "bspline2": lambda: dqcad.FrameCurve(frames(5), method="lerp", kind="bspline", degree=2),
    "bspline1": lambda: dqcad.FrameCurve(frames(4), method="lerp", kind="bspline", degree=1),
    "scaled": lambda: dqcad.FrameCurve(
        frames(4), method="lerp", attributes={"scale": [1.0, 1.6, 0.8, 1.2]}
    ),
}


def poles_along(curve) -> int:
    """The formula: degree 2n (3n with a blended scale), knots raised by n (2n), clamped."""
    n = curve.degree
    factor = 3 if "scale" in curve.attributes else 2
    degree = factor * n
    breaks, mults = curve_knots(curve)
    inner = np.minimum(mults[1:-1] + (factor - 1) * n, degree)
    return degree + 1 + int(inner.sum())


def pose_points(curve, t: np.ndarray, local: np.ndarray) -> np.ndarray:
    """dqcad's own exact evaluation: unit frames at t carrying local points (n, 2)."""
    matrices = curve.evaluate(t).as_matrix()
    scale = curve.attribute("scale", t) if "scale" in curve.attributes else np.ones(len(t))
    placed = local[None] * scale[:, None, None]
    return np.einsum("kij,knj->kni", matrices[:, :3, :2], placed) + matrices[:, None, :3, 3]


@pytest.mark.parametrize("name", sorted(CURVES))
def test_rational_motion_reproduces_the_curve(name):
    curve = CURVES[name]()
    motion = motion_of(curve, "scale" if curve.attributes else None, 6.0)
    assert motion is not None
    t = np.linspace(0.0, 1.0, 101)
    local = np.array([[6.0, 0.0], [0.0, 6.0], [-4.0, 3.0]])
    exact = pose_points(curve, t, local)
    size = float(np.abs(exact).max())
    assert np.abs(motion.evaluate(t, local) - exact).max() <= 1e-9 * size
    assert motion.axis.pole_count == poles_along(curve)
    assert np.all(motion.weights > 0.0)


def test_closed_curve_motion_is_exact_and_closes():
    curve = dqcad.FrameCurve(frames(5), method="lerp", kind="bspline", closed=True)
    motion = motion_of(curve, None, 5.0)
    t = np.r_[np.linspace(0.0, 1.0, 57)]
    local = np.array([[5.0, 0.0], [0.0, 5.0]])
    assert np.abs(motion.evaluate(t, local) - pose_points(curve, t % 1.0, local)).max() < 1e-9
    # 5 spans, clamped: 2n + 1 + 4 interior knots of multiplicity n + 1.
    assert motion.axis.pole_count == 7 + 4 * 4


def test_sclerp_and_tangent_sweeps_are_not_called_rational():
    profile = dqcad.circle(2.0)
    assert exact_sweep(dqcad.sweep(profile, dqcad.FrameCurve(frames(3))), "x") is None
    lerp = dqcad.FrameCurve(frames(3), method="lerp")
    assert exact_sweep(dqcad.sweep(profile, lerp, align="tangent"), "x") is None
    assert exact_sweep(dqcad.sweep(profile, lerp, scale=lambda t: 1.0 + 0.2 * t), "x") is None


def test_edge_spans_are_exact_arcs():
    edge = dqcad.ellipse(5.0, 3.0).outer.edges[0]
    spans = rational.edge_spans(edge)
    assert len(spans) == 3 and all(s.degree == 2 for s in spans)
    points = np.concatenate([s.evaluate(np.linspace(0.0, 1.0, 33)) for s in spans])
    assert np.abs((points[:, 0] / 5.0) ** 2 + (points[:, 1] / 3.0) ** 2 - 1.0).max() < 1e-13


# -- OCP: the faces, the solid, the STEP ---------------------------------------------------------
def swept_volume(curve, area: float, scale=None) -> float:
    """Closed form for a section centred on the frame origin: area * integral of T'.z dt.

    (The moment of a centred section vanishes, so only the origin's motion along the frame's
    normal sweeps volume; with a scale s(t) the area is s(t)^2 * area.)  Gauss-Legendre on
    dqcad's own frames and velocities, per span.
    """
    x, w = np.polynomial.legendre.leggauss(24)
    breaks = curve.breaks if curve.breaks is not None else np.array([0.0, 1.0])
    total = 0.0
    for a, b in zip(breaks[:-1], breaks[1:], strict=True):
        t = 0.5 * (a + b) + 0.5 * (b - a) * x
        linear, _ = curve.velocity(t)
        normal = curve.evaluate(t).as_matrix()[:, :3, 2]
        factor = np.ones_like(t) if scale is None else curve.attribute("scale", t) ** 2
        total += 0.5 * (b - a) * float(np.sum(w * factor * np.einsum("ki,ki->k", linear, normal)))
    return area * total


PROFILES = {
    "rect": (lambda: dqcad.rect(8.0, 5.0), 40.0),
    "circle": (lambda: dqcad.circle(3.0), math.pi * 9.0),
    "rounded": (lambda: dqcad.rect(8.0, 5.0, 1.5), 40.0 - (4.0 - math.pi) * 1.5**2),
    "annulus": (lambda: dqcad.annulus(4.0, 2.0), math.pi * 12.0),
}


@pytest.mark.parametrize(
    ("profile", "curve"),
    [("rect", "bezier3"), ("circle", "bspline3"), ("rounded", "bspline2"), ("annulus", "bspline1")]
    + [("circle", "scaled"), ("rect", "bezier1")],
)
def test_exact_sweep_solid_is_valid_exact_and_has_the_closed_form_volume(tmp_path, profile, curve):
    pytest.importorskip("OCP")
    from dqcad.kernels import brep_occ

    make, area = PROFILES[profile]
    path = CURVES[curve]()
    body = dqcad.sweep(make(), path)
    exact = exact_sweep(body, "the test sweep")
    assert exact is not None
    step = tmp_path / "exact.step"
    body.export(step)
    shape, solid = read_one_solid(step)
    assert brep_occ.is_closed(solid)
    scale = "scale" if path.attributes else None
    assert precise_volume(solid) == pytest.approx(swept_volume(path, area, scale), rel=1e-6)
    # The side faces: one per edge span and C1 piece of the motion, with the formula's poles.
    edges = sum(len(rational.edge_spans(e)) for lp in make().loops for e in lp.edges)
    pieces = len(rational.split_at_c0(motion_of(path, scale, 5.0)))
    assert exact.faces == edges * pieces
    assert len(brep_occ.subshapes(shape, "face")) == exact.faces + 2
    # dqcad's exact points (its own frames carrying its own profile points) lie on the faces.
    t = np.linspace(0.0, 1.0, 7)
    local = np.concatenate([lp.discretize(0.5, 0.3)[0] for lp in make().loops])
    points = pose_points(path, t, local).reshape(-1, 3)
    assert projection_gap(shape, points) <= 1e-7


def ring_matrices(count: int, radius: float) -> np.ndarray:
    """Frames (count, 4, 4) round a circle in XY with Z along the tangent, twisting about it."""
    out = np.zeros((count, 4, 4))
    for i, a in enumerate(np.linspace(0.0, 2.0 * math.pi, count, endpoint=False)):
        tangent = np.array([-math.sin(a), math.cos(a), 0.0])
        radial = np.array([math.cos(a), math.sin(a), 0.0])
        twist = 0.5 * a
        x = math.cos(twist) * radial + math.sin(twist) * np.array([0.0, 0.0, 1.0])
        out[i, :3, 0], out[i, :3, 2] = x, tangent
        out[i, :3, 1] = np.cross(tangent, x)
        out[i, :3, 3] = radius * radial
        out[i, 3, 3] = 1.0
    return out


def test_closed_lerp_sweep_is_a_valid_ring(solid_checks):
    curve = dqcad.FrameCurve(ring_matrices(8, 40.0), method="lerp", kind="bspline", closed=True)
    body = dqcad.sweep(dqcad.rect(6.0, 4.0, 1.0), curve)
    exact = exact_sweep(body, "the ring")
    assert exact is not None
    assert not argument_faults(exact.shape)
    measured = solid_checks.check_solid(exact.shape)
    assert measured["volume"] == pytest.approx(body.volume, rel=2e-3)


def test_step_header_and_info_say_which_faces_are_exact(tmp_path):
    import json
    import subprocess
    import sys

    exact = dqcad.sweep(dqcad.rect(8.0, 5.0), CURVES["bezier3"]())
    fitted = dqcad.sweep(dqcad.circle(3.0), dqcad.FrameCurve(frames(4)))  # ScLERP: fitted
    for name, body, expect in (("exact", exact, (6, 0)), ("fitted", fitted, (2, 1))):
        path = tmp_path / f"{name}.step"
        body.export(path)
        done = subprocess.run(
            [sys.executable, "-m", "dqcad", "info", "--json", str(path)],
            capture_output=True,
            text=True,
            check=True,
        )
        report = json.loads(done.stdout)
        report = report[0] if isinstance(report, list) else report
        faces = report["brep"]
        assert (faces["exact_faces"], faces["fitted_faces"]) == expect
        assert faces["brep_tolerance_mm"] == dqcad.get_brep_tolerance()
        if name == "exact":
            assert faces["max_deviation_mm"] < 1e-9
        else:
            assert 0.0 < faces["max_deviation_mm"] <= faces["brep_tolerance_mm"]


def test_brep_tolerance_is_its_own_and_scoped():
    assert dqcad.get_brep_tolerance() == 0.01
    with dqcad.tolerance(chordal=0.2, brep=0.05):
        assert dqcad.get_brep_tolerance() == 0.05
        assert dqcad.get_tolerance().chordal == 0.2
    assert dqcad.get_brep_tolerance() == 0.01
    with pytest.raises(dqcad.InputError, match="B-rep tolerance"):
        with dqcad.tolerance(brep=-1.0):
            pass
