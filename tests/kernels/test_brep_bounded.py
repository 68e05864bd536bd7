"""Bounded B-rep faces of motions that are not rational: within the B-rep tolerance, measured.

The judge of every face is independent of the fitter: points of dqcad's own evaluation (the
FrameCurve's frames, the profile edges' own ``evaluate``, the scale callable) at parameters the
fitter never saw, projected onto the STEP faces by OCCT's ``GeomAPI_ProjectPointOnSurf``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad

pytest.importorskip("OCP")

from dqcad.kernels import brep, brep_occ  # noqa: E402

from .occ_checks import projection_gap  # noqa: E402

START = dqcad.frame()
MIDDLE = dqcad.frame((10, 0, 25), rotate=(0, 35, 60))
END = dqcad.frame((30, 10, 40), rotate=(20, 80, 100))
HELIX_START = dqcad.frame((8, 0, 0), rotate=(-90, 0, 0))


def grow(t):
    """A callable scale: the section grows by half along the path, unevenly in x and y."""
    t = np.asarray(t, dtype=float)
    return np.column_stack([1.0 + 0.5 * t, 1.0 + 0.3 * np.sin(math.pi * t)])


CASES = {
    "sclerp": lambda: dqcad.sweep(
        dqcad.rect(6, 4, radius=1), dqcad.FrameCurve([START, MIDDLE, END], method="sclerp")
    ),
    "dlb": lambda: dqcad.sweep(
        dqcad.circle(3), dqcad.FrameCurve([START, MIDDLE, END], method="dlb")
    ),
    "screw": lambda: dqcad.sweep(
        dqcad.rect(3, 2),
        dqcad.FrameCurve([HELIX_START, dqcad.screw(540, 12) * HELIX_START], method="sclerp"),
    ),
    "scale": lambda: dqcad.sweep(
        dqcad.annulus(3, 1.5), dqcad.FrameCurve([START, MIDDLE, END], method="sclerp"), scale=grow
    ),
    "tangent": lambda: dqcad.sweep(
        dqcad.circle(2), dqcad.FrameCurve([START, MIDDLE, END], method="lerp"), align="tangent"
    ),
}


def exact_points(body, rng, count: int) -> np.ndarray:
    """Points (count, 3) of the exact sweep at random (t, s): dqcad's own evaluation."""
    path = body.path
    edges = [e for loop in body.profile.loops for e in loop.edges]
    t = rng.uniform(0.0, 1.0, count)
    matrices = np.asarray(path.evaluate(t).as_matrix())
    if body.align == "tangent":
        from dqcad.bodies.paths import align_to_tangent
        from dqcad.dsl.framecurve import CurveSamples

        samples = CurveSamples(t, matrices, np.asarray(path.velocity(t)[0]), False)
        matrices = align_to_tangent(samples, "test").matrices
    scale = np.ones((count, 2)) if body.scale is None else np.asarray(body.scale(t))
    out = np.empty((count, 3))
    for i in range(count):
        edge = edges[rng.integers(len(edges))]
        local = np.asarray(edge.evaluate(rng.uniform(0.0, 1.0))) * scale[i]
        out[i] = matrices[i, :3, :2] @ local + matrices[i, :3, 3]
    return out


def pole_count(shape) -> int:
    """Total poles of the B-spline faces of a shape."""
    from OCP.BRep import BRep_Tool

    total = 0
    for face in brep_occ.subshapes(shape, "face"):
        surface = BRep_Tool.Surface_s(face)
        if hasattr(surface, "NbUPoles"):
            total += surface.NbUPoles() * surface.NbVPoles()
    return total


ALL_CHECKS = ("SelfInterMode", "SmallEdgeMode", "ContinuityMode", "CurveOnSurfaceMode")


def analyzer_faults(shape, modes=ALL_CHECKS) -> list[str]:
    """The checks of OCCT's argument analyzer (FreeCAD's ``check(True)``) that fail."""
    from OCP.BOPAlgo import BOPAlgo_ArgumentAnalyzer

    faults = []
    for mode in modes:
        analyzer = BOPAlgo_ArgumentAnalyzer()
        analyzer.SetShape1(shape)
        setattr(analyzer, mode, True)
        analyzer.Perform()
        if analyzer.HasFaulty():
            faults.append(mode)
    return faults


@pytest.mark.parametrize("case", sorted(CASES))
def test_bounded_faces_lie_within_the_tolerance_of_the_exact_sweep(case, rng, solid_checks):
    tolerance = 0.01
    body = CASES[case]()
    shape = brep.shape_of(body, tolerance)
    solid_checks.check_solid(shape)
    assert analyzer_faults(shape) == []
    report = brep.face_report(body, tolerance)
    assert report["nodes"]["Sweep"]["fitted_faces"] > 0
    gap = projection_gap(shape, exact_points(body, rng, 80))
    assert gap <= tolerance
    assert gap > 1e-6  # an approximation, not an exact face by accident
    # The reported deviation is a measurement of the same quantity: within the tolerance, not
    # zero, and of the order of what the independent projection finds.
    assert 0.0 < report["max_deviation_mm"] <= tolerance
    assert report["max_deviation_mm"] >= 0.3 * gap


def test_the_measured_deviation_shrinks_with_the_tolerance():
    body = CASES["sclerp"]()
    deviations, poles = [], []
    for tolerance in (0.05, 0.01, 0.002):
        shape = brep.shape_of(body, tolerance)
        deviations.append(brep.face_report(body, tolerance)["max_deviation_mm"])
        poles.append(pole_count(shape))
        assert 0.0 < deviations[-1] <= tolerance
    assert deviations[0] > deviations[1] > deviations[2]
    assert poles[0] < poles[1] < poles[2]


def test_exact_faces_report_zero():
    body = dqcad.sweep(dqcad.rect(6, 4), dqcad.FrameCurve([START, MIDDLE, END], method="lerp"))
    report = brep.face_report(body)
    assert report["fitted_faces"] == 0 and report["max_deviation_mm"] < 1e-9  # rounding only


def test_the_brep_never_samples_the_mesh(monkeypatch):
    # The faces come from the curve's structure and dqcad's exact evaluation: the same sweep
    # with an absurdly fine mesh tolerance has the very same poles, and the B-rep of either
    # never reaches the mesh sampler (which would raise here).
    path = dqcad.FrameCurve([START, MIDDLE, END], method="sclerp")
    coarse = dqcad.sweep(dqcad.rect(6, 4, radius=1), path, tolerance=0.5)
    fine = dqcad.sweep(dqcad.rect(6, 4, radius=1), path, tolerance=0.0005)
    assert fine.samples_used > 5 * coarse.samples_used

    import importlib

    sweeps = importlib.import_module("dqcad.bodies.sweep")

    def refuse(*args, **kwargs):
        raise AssertionError("the B-rep sampled the mesh")

    monkeypatch.setattr(sweeps, "_sweep_grid", refuse)
    monkeypatch.setattr(sweeps.Sweep, "section_grid", refuse)
    monkeypatch.setattr(dqcad.FrameCurve, "sample", refuse)
    shapes = [brep.shape_of(b, 0.01) for b in (coarse, fine)]
    assert pole_count(shapes[0]) == pole_count(shapes[1]) > 0
    assert brep.face_report(coarse, 0.01) == brep.face_report(fine, 0.01)


def test_a_c0_break_of_the_curve_cuts_the_faces():
    # A degree-1 ScLERP B-spline turns a corner at its middle frame: the faces are cut there
    # (no C0 face), and neighbouring pieces share their section curves.
    path = dqcad.FrameCurve([START, MIDDLE, END], method="sclerp", kind="bspline", degree=1)
    body = dqcad.sweep(dqcad.rect(6, 4), path)
    shape = brep.shape_of(body, 0.01)
    assert len(brep_occ.subshapes(shape, "face")) == 2 * 4 + 2
    assert analyzer_faults(shape) == []
    assert brep_occ.volume_of(shape) == pytest.approx(body.volume, rel=2e-3)


def test_sclerp_loft_of_equal_spans_is_bounded(rng):
    frames = dqcad.FrameCurve([START, MIDDLE, END], method="sclerp")
    profiles = [dqcad.circle(3), dqcad.circle(5), dqcad.circle(2)]
    body = dqcad.loft(profiles, frames)
    tolerance = 0.01
    shape = brep.shape_of(body, tolerance)
    assert analyzer_faults(shape) == []
    report = brep.face_report(body, tolerance)["nodes"]["Loft"]
    assert report["fitted_faces"] == 1 and 0.0 < report["max_deviation_mm"] <= tolerance
    # Independent points: the profiles blended with the curve's basis at the same edge
    # parameter, placed in the curve's frames.
    t = rng.uniform(0.0, 1.0, 60)
    s = rng.uniform(0.0, 1.0, 60)
    weights = np.asarray(frames.basis(t))
    local = sum(
        weights[:, i, None] * np.stack([p.outer.edges[0].evaluate(x) for x in s])
        for i, p in enumerate(profiles)
    )
    m = np.asarray(frames.evaluate(t).as_matrix())
    points = np.einsum("kij,kj->ki", m[:, :3, :2], local) + m[:, :3, 3]
    assert projection_gap(shape, points) <= tolerance


def test_a_spiral_edge_is_no_conic():
    from dqcad.kernels.brep_rational import edge_spans

    section = dqcad.parts.thread_section("M4")
    spans = [edge_spans(e) for e in section.outer.edges]
    assert [s is None for s in spans] == [False, True, False, True]


def test_a_piecewise_screw_is_one_face_per_edge(solid_checks):
    # ScLERP of degree 1 through frames of one screw motion is that screw: smooth at its knots
    # though they say C0, so the faces are not cut there (measured, not assumed).
    frames = [dqcad.screw(90.0 * i, 0.75 * i) * HELIX_START for i in range(9)]
    path = dqcad.FrameCurve(frames, method="sclerp", kind="bspline", degree=1)
    body = dqcad.sweep(dqcad.rect(3, 2), path)
    shape = brep.shape_of(body, 0.01)
    solid_checks.check_solid(shape, expect_faces=4 + 2)
    assert analyzer_faults(shape) == []


def test_thread_faces_lie_within_the_tolerance(rng):
    # The ISO thread: one section with spiral flanks along a screw (faces fitted per turn).
    tap = dqcad.parts.thread("M4", length=6)
    tolerance = 0.01
    shape = brep.shape_of(tap, tolerance)
    # Without the self-intersection check: it takes most of a minute on the helical faces.
    assert analyzer_faults(shape, ALL_CHECKS[1:]) == []
    report = brep.face_report(tap, tolerance)["nodes"]["Thread"]
    assert 0.0 < report["max_deviation_mm"] <= tolerance
    curve = tap.frames
    t = rng.uniform(0.0, 1.0, 50)
    weights = np.asarray(curve.basis(t))
    m = np.asarray(curve.evaluate(t).as_matrix())
    points = []
    for k in range(len(t)):
        edge = rng.integers(4)
        s = rng.uniform(0.0, 1.0)
        local = sum(
            w * np.asarray(p.outer.edges[edge].evaluate(s))
            for w, p in zip(weights[k], tap.profiles, strict=True)
            if w != 0.0
        )
        points.append(m[k, :3, :2] @ local + m[k, :3, 3])
    assert projection_gap(shape, np.array(points)) <= tolerance
