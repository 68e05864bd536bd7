"""extrude, revolve, cone, torus, hole, polyhedron: closed forms, valid STL and STEP."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
import trimesh

import dqcad
import dqcad.bodies.solids as solids

FINE = dqcad.Tolerance(0.002, 2.0)


def valid_stl(body, path):
    """Write the STL, read it back with trimesh: closed, consistently wound, same volume."""
    body.export(path)
    mesh = trimesh.load(path)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    assert mesh.volume == pytest.approx(body.volume, rel=1e-6)
    return mesh


def valid_step(body, path):
    """Write the STEP, read it back with OCCT: BRepCheck_Analyzer clean; return its volume."""
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader

    body.export(path)
    reader = STEPControl_Reader()
    assert reader.ReadFile(str(path)) == IFSelect_RetDone
    reader.TransferRoots()
    shape = reader.OneShape()
    assert BRepCheck_Analyzer(shape).IsValid()
    props = GProp_GProps()
    # adaptive integration to 1e-12: OCCT's default fixed Gauss rule is off by up to 1 % on
    # B-spline faces, and 1e-9 leaves ~1e-8 on rational cones
    BRepGProp.VolumeProperties_s(shape, props, 1e-12, False)
    return props.Mass()


def test_extrude_is_area_times_height(tmp_path):
    prof = dqcad.rect(30, 20, radius=4) - dqcad.circle(5)
    body = dqcad.extrude(prof, 7, tolerance=FINE)
    assert body.volume == pytest.approx(7 * prof.area, rel=1e-3)
    lo, hi = body.bounding_box
    assert lo[2] == 0 and hi[2] == 7
    valid_stl(body, tmp_path / "e.stl")
    assert valid_step(body, tmp_path / "e.step") == pytest.approx(7 * prof.area, rel=1e-4)
    centred = dqcad.extrude(prof, 7, center=True)
    assert centred.bounding_box[0][2] == pytest.approx(-3.5)


def test_twisted_extrusion_keeps_the_volume_and_turns_the_top(tmp_path):
    body = dqcad.extrude(dqcad.rect(10, 4), 30, twist=90, tolerance=FINE)
    assert body.volume == pytest.approx(30 * 40, rel=2e-3)
    v, _ = body.triangles()
    top = v[np.abs(v[:, 2] - 30) < 1e-9]
    # the 10 mm side now runs along Y (turned 90 degrees counter-clockwise)
    assert np.ptp(top[:, 1]) == pytest.approx(10, abs=1e-6)
    assert np.ptp(top[:, 0]) == pytest.approx(4, abs=1e-6)
    valid_stl(body, tmp_path / "t.stl")


def test_scaled_extrusion_is_a_frustum():
    body = dqcad.extrude(dqcad.rect(10, 10), 6, scale=0.5)
    a1, a2 = 100.0, 25.0
    assert body.volume == pytest.approx(6 / 3 * (a1 + a2 + math.sqrt(a1 * a2)), rel=1e-12)
    body = dqcad.extrude(dqcad.rect(10, 10), 6, scale=(0.5, 1.0))
    assert body.volume == pytest.approx(6 * 0.75 * 100, rel=1e-12)


def test_chamfered_extrusion_matches_the_frustum_closed_form(tmp_path):
    body = dqcad.extrude(dqcad.rect(10, 10), 5, chamfer=1)
    end = 100 - (64 + 100 + 80) / 3  # one end: a 1 mm slab minus the 8x8 -> 10x10 frustum
    assert body.volume == pytest.approx(500 - 2 * end, rel=1e-12)
    one = dqcad.extrude(dqcad.rect(10, 10), 5, chamfer=(0, 1))
    assert one.volume == pytest.approx(500 - end, rel=1e-12)
    valid_stl(body, tmp_path / "c.stl")


def test_filleted_extrusion_matches_pappus_of_the_spandrel(tmp_path):
    r, h, f = 5.0, 5.0, 1.0
    body = dqcad.extrude(dqcad.circle(r), h, fillet=(f, 0), tolerance=FINE)
    spandrel = f * f * (1 - math.pi / 4)
    centroid = f * (10 - 3 * math.pi) / (3 * (4 - math.pi))  # from the corner, each axis
    removed = 2 * math.pi * (r - centroid) * spandrel
    assert body.volume == pytest.approx(math.pi * r * r * h - removed, rel=1e-3)
    valid_stl(body, tmp_path / "f.stl")


def test_revolve_follows_pappus_and_the_openscad_convention(tmp_path):
    section = dqcad.rect(2, 4).transformed(np.eye(2), (11, 1))  # x in [10, 12], y in [-1, 3]
    body = dqcad.revolve(section, tolerance=FINE)
    assert body.volume == pytest.approx(2 * math.pi * 11 * 8, rel=1e-3)
    lo, hi = body.bounding_box
    np.testing.assert_allclose([lo[2], hi[2]], [-1, 3], atol=1e-9)  # profile y is z
    assert hi[0] == pytest.approx(12, abs=1e-9)
    valid_stl(body, tmp_path / "r.stl")
    assert valid_step(body, tmp_path / "r.step") == pytest.approx(2 * math.pi * 11 * 8, rel=1e-3)
    quarter = dqcad.revolve(section, angle=90, tolerance=FINE)
    assert quarter.volume == pytest.approx(2 * math.pi * 11 * 8 / 4, rel=1e-3)
    lo, hi = quarter.bounding_box
    assert lo[0] > -1e-9 and lo[1] > -1e-9  # from angle 0 counter-clockwise to 90
    valid_stl(quarter, tmp_path / "q.stl")


def test_cone_and_frustum_volumes(tmp_path):
    cone = dqcad.cone(10, 0, 30, tolerance=FINE)
    assert cone.volume == pytest.approx(math.pi * 100 * 30 / 3, rel=1e-3)
    frustum = dqcad.cone(10, 5, 30, center=True, tolerance=FINE)
    assert frustum.volume == pytest.approx(math.pi * 30 / 3 * (100 + 50 + 25), rel=1e-3)
    assert frustum.bounding_box[0][2] == pytest.approx(-15)
    valid_stl(cone, tmp_path / "c.stl")
    assert valid_step(cone, tmp_path / "c.step") == pytest.approx(math.pi * 1000, rel=1e-3)


def test_torus_volume(tmp_path):
    body = dqcad.torus(20, 5, tolerance=FINE)
    assert body.volume == pytest.approx(2 * math.pi**2 * 20 * 25, rel=1e-3)
    valid_stl(body, tmp_path / "t.stl")
    assert valid_step(body, tmp_path / "t.step") == pytest.approx(
        2 * math.pi**2 * 20 * 25, rel=1e-3
    )


def test_countersunk_hole_is_a_cylinder_and_a_90_degree_cone(tmp_path):
    d, depth, dk, extra = 3.4, 6.0, 6.7, 1.0
    body = dqcad.hole(d, depth, countersink=dk, extra=extra, tolerance=FINE)
    sink = (dk - d) / 2  # 90 degrees: as deep as the radius grows
    r, rk = d / 2, dk / 2
    v = math.pi * (r * r * (depth - sink) + sink / 3 * (r * r + r * rk + rk * rk) + rk * rk * extra)
    assert body.volume == pytest.approx(v, rel=1e-3)
    plate = dqcad.box((20, 20, depth), center=True).moved(dqcad.translate(0, 0, -depth / 2))
    tab = plate - body
    assert tab.volume == pytest.approx(20 * 20 * depth - (v - math.pi * rk * rk * extra), rel=1e-3)
    valid_stl(tab, tmp_path / "tab.stl")
    assert valid_step(body, tmp_path / "h.step") == pytest.approx(v, rel=1e-3)
    bored = dqcad.hole(3.4, 6, counterbore=(6, 3), extra=0, tolerance=FINE)
    assert bored.volume == pytest.approx(math.pi * (1.7**2 * 3 + 9 * 3), rel=1e-3)


def test_polyhedron_in_either_winding(tmp_path):
    v = [[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0], [5, 5, 8]]
    faces = [[0, 1, 2, 3], [0, 4, 1], [1, 4, 2], [2, 4, 3], [3, 4, 0]]  # OpenSCAD: clockwise
    pyramid = dqcad.polyhedron(v, faces)
    assert pyramid.volume == pytest.approx(100 * 8 / 3, rel=1e-12)
    flipped = dqcad.polyhedron(v, [f[::-1] for f in faces])
    assert flipped.volume == pytest.approx(100 * 8 / 3, rel=1e-12)
    valid_stl(pyramid, tmp_path / "p.stl")
    assert valid_step(pyramid, tmp_path / "p.step") == pytest.approx(100 * 8 / 3, rel=1e-9)
    assert valid_step(flipped, tmp_path / "f.step") == pytest.approx(100 * 8 / 3, rel=1e-9)
    open_faces = faces[:4] + [[3, 4, 1]]
    with pytest.raises(dqcad.GeometryError, match="2-manifold"):
        dqcad.polyhedron(v, open_faces)


@pytest.mark.parametrize(
    ("call", "kind", "match"),
    [
        (lambda: dqcad.extrude(dqcad.rect(5, 5), 0), dqcad.InputError, "height"),
        (lambda: dqcad.extrude(dqcad.rect(5, 5), 5, twist="x"), dqcad.InputError, "twist"),
        (lambda: dqcad.extrude(dqcad.rect(5, 5), 5, scale=0), dqcad.InputError, "scale"),
        (
            lambda: dqcad.extrude(dqcad.rect(5, 5), 5, chamfer=3, fillet=1),
            dqcad.InputError,
            "or a fillet",
        ),
        (lambda: dqcad.extrude(dqcad.rect(5, 5), 5, chamfer=3), dqcad.GeometryError, "fit"),
        (lambda: dqcad.extrude(dqcad.rect(5, 5), 2, chamfer=1.5), dqcad.GeometryError, "fit"),
        (lambda: dqcad.extrude("square", 2), dqcad.InputError, "Profile"),
        (lambda: dqcad.revolve(dqcad.circle(2)), dqcad.GeometryError, "x >= 0"),
        (
            lambda: dqcad.revolve(dqcad.rect(1, 1).transformed(np.eye(2), (3, 0)), angle=400),
            dqcad.InputError,
            "360",
        ),
        # an angle's unit is degrees, not mm
        (
            lambda: dqcad.revolve(dqcad.rect(1, 1).transformed(np.eye(2), (3, 0)), angle=-90),
            dqcad.InputError,
            r"revolve angle > 0 \(degrees\)",
        ),
        (
            lambda: dqcad.hole(3, 5, countersink=6, angle=0),
            dqcad.InputError,
            r"countersink angle > 0 \(degrees\)",
        ),
        (lambda: dqcad.cone(0, 0, 3), dqcad.InputError, "non-zero"),
        (lambda: dqcad.cone(-1, 2, 3), dqcad.InputError, "r1"),
        (lambda: dqcad.torus(5, 5), dqcad.GeometryError, "r < R"),
        (lambda: dqcad.hole(3, 2, countersink=8), dqcad.GeometryError, "does not fit"),
        (lambda: dqcad.hole(3, 5, countersink=6, counterbore=(6, 2)), dqcad.InputError, "both"),
        (lambda: dqcad.hole(3, 5, countersink=2), dqcad.GeometryError, "above the hole"),
        (
            lambda: dqcad.polyhedron([[0, 0, 0]] * 4, [[0, 1, 2]] * 4),
            dqcad.GeometryError,
            "zero area",
        ),
        (lambda: dqcad.polyhedron(np.eye(4)[:, :3], [[0, 1, 7]] * 4), dqcad.InputError, "indices"),
    ],
)
def test_bad_input_is_refused(call, kind, match):
    with pytest.raises(kind, match=match):
        call()


def test_doctests():
    assert doctest.testmod(solids).failed == 0


def test_sweep_end_treatments_against_closed_forms(tmp_path):
    path = [dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, 10))]
    body = dqcad.sweep(dqcad.rect(10, 10), path, chamfer=1)
    end = 100 - (64 + 100 + 80) / 3
    assert body.volume == pytest.approx(1000 - 2 * end, rel=1e-12)
    curve = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((20, 0, 20), rotate=(0, 90, 0))])
    t = np.linspace(0, 1, 20001)
    p = np.asarray(curve.evaluate(t).translation)
    length = np.linalg.norm(np.diff(p, axis=0), axis=1).sum()
    r, f = 3.0, 1.0
    spandrel = f * f * (1 - math.pi / 4)
    removed = 2 * math.pi * (r - f * (10 - 3 * math.pi) / (3 * (4 - math.pi))) * spandrel
    rounded = dqcad.sweep(dqcad.circle(r), curve, align="tangent", fillet=f, tolerance=FINE)
    assert rounded.volume == pytest.approx(math.pi * r * r * length - 2 * removed, rel=1e-3)
    valid_stl(rounded, tmp_path / "rounded.stl")
    with pytest.raises(dqcad.InputError, match="open sweeps"):
        dqcad.sweep(dqcad.circle(1), path, chamfer=0.5, scale=2)


def _surface_types(body):
    from OCP.BRepAdaptor import BRepAdaptor_Surface

    from dqcad.kernels.brep_occ import subshapes

    shape = body.to_build123d().wrapped
    return {str(BRepAdaptor_Surface(face).GetType()) for face in subshapes(shape, "face")}


def test_prisms_and_revolutions_are_exact_in_the_brep(tmp_path):
    cone = dqcad.cone(10, 0, 30)
    assert any("Cone" in t for t in _surface_types(cone))
    assert valid_step(cone, tmp_path / "c.step") == pytest.approx(math.pi * 1000, rel=1e-9)
    torus = dqcad.torus(20, 5)
    assert any("Torus" in t for t in _surface_types(torus))
    assert valid_step(torus, tmp_path / "t.step") == pytest.approx(
        2 * math.pi**2 * 20 * 25, rel=1e-9
    )
    prof = dqcad.rect(30, 20, radius=4) - dqcad.circle(5)
    prism = dqcad.extrude(prof, 7)
    assert any("Cylinder" in t for t in _surface_types(prism))
    assert valid_step(prism, tmp_path / "p.step") == pytest.approx(7 * prof.area, rel=1e-9)
    ring = dqcad.revolve(dqcad.rect(2, 4).transformed(np.eye(2), (11, 1)), angle=90)
    assert valid_step(ring, tmp_path / "r.step") == pytest.approx(
        2 * math.pi * 11 * 8 / 4, rel=1e-9
    )


def test_chamfered_extrusion_brep_has_the_exact_volume(tmp_path):
    body = dqcad.extrude(dqcad.rect(10, 10), 5, chamfer=1)
    end = 100 - (64 + 100 + 80) / 3
    assert valid_step(body, tmp_path / "sq.step") == pytest.approx(500 - 2 * end, rel=1e-9)
    # rounded rectangle: an inward offset d has area A - P d + pi d^2 (P its perimeter)
    rounded = dqcad.rect(10, 10, radius=2)
    a, p = rounded.area, 4 * 6 + 2 * math.pi * 2
    chamfer_zone = a - p / 2 + math.pi / 3  # the mean of A(d) over d in [0, 1]
    exact = 2 * chamfer_zone + 3 * a
    body = dqcad.extrude(rounded, 5, chamfer=1)
    assert valid_step(body, tmp_path / "r.step") == pytest.approx(exact, rel=1e-9)


def test_polyhedron_of_two_overlapping_cubes_is_refused_not_miscounted():
    # One mesh holding two unit cubes, the second shifted by half an edge on every axis: the
    # union is 1.875, the signed volume 2; the one mesh predicate sees the crossing shells.
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    vertices = np.vstack([corners, corners + 0.5])
    faces = quads + [tuple(i + 8 for i in q) for q in quads]
    with pytest.raises(dqcad.GeometryError, match="overlapping or wrongly nested shell"):
        dqcad.polyhedron(vertices, faces)
    apart = np.vstack([corners, corners + 2.0])
    assert dqcad.polyhedron(apart, faces).volume == pytest.approx(2.0, abs=1e-12)


@pytest.mark.parametrize(
    "make",
    [
        lambda: dqcad.cone(5, 5, 5, segments=10**9),
        lambda: dqcad.revolve(
            dqcad.rect(1, 1).transformed([[1, 0], [0, 1]], (5, 0)), segments=10**9
        ),
    ],
)
def test_a_revolve_past_the_segment_limit_is_refused_before_allocating(make):
    with pytest.raises(dqcad.InputError, match=r"segments=1000000000"):
        make()
