"""The B-rep kernel: fitted B-spline faces, valid closed solids, STEP round trips, interop."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

import dqcad
from dqcad.errors import ExportError, GeometryError, InputError, KernelError
from dqcad.kernels import brep, brep_occ
from dqcad.kernels.brep_build import LoopGrid, sweep_solid
from dqcad.kernels.brep_fit import fit_faces, fit_surface

RADIUS = 3.0
TURN = math.radians(150.0)
HELIX_R = 12.0
RISE = 20.0


def helix_sweep(profile, solid_checks, samples=48, tolerance=None):
    """A profile swept by a two-frame ScLERP screw (a helix), and its closed-form frames."""
    ends = solid_checks.helix_frames(np.array([0.0, 1.0]), HELIX_R, TURN, RISE)
    path = dqcad.FrameCurve(ends, method="sclerp")
    body = dqcad.sweep(profile, path, samples=samples, tolerance=tolerance)
    return body


def helix_length() -> float:
    return math.hypot(HELIX_R * TURN, RISE)


def straight_frames(length: float, count: int = 2) -> np.ndarray:
    frames = np.tile(np.eye(4), (count, 1, 1))
    frames[:, 2, 3] = np.linspace(0.0, length, count)
    return frames


# -- the geometric core ----------------------------------------------------------------------------
def ring_frames(count: int, radius: float) -> np.ndarray:
    """``count`` frames (count, 4, 4) evenly on a circle of ``radius`` about Z.

    Each frame sits on the circle with its Z along the circle's tangent (clockwise seen from +Z)
    and its Y along world Z, so a profile in its XY plane sweeps a torus-like ring.
    """
    angles = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
    frames = np.tile(np.eye(4), (count, 1, 1))
    c, s = np.cos(angles), np.sin(angles)
    frames[:, :3, 0] = np.stack([c, s, 0 * c], axis=1)
    frames[:, :3, 1] = [0.0, 0.0, 1.0]
    frames[:, :3, 2] = np.stack([s, -c, 0 * c], axis=1)
    frames[:, :3, 3] = radius * np.stack([c, s, 0 * c], axis=1)
    return frames


def ring_curve(count: int, radius: float):
    """The closed B-spline FrameCurve through :func:`ring_frames`."""
    return dqcad.FrameCurve(ring_frames(count, radius), kind="bspline", closed=True)


def test_circle_sweep_is_three_faces_of_the_right_kinds(solid_checks):
    body = helix_sweep(dqcad.circle(RADIUS), solid_checks)
    shape = brep.shape_of(body)
    solid_checks.check_solid(shape, expect_faces=3)
    kinds = solid_checks.surface_kinds(shape)
    assert kinds.count("GeomAbs_BSplineSurface") == 1
    assert kinds.count("GeomAbs_Plane") == 2


@pytest.mark.parametrize(
    ("profile", "faces"),
    [
        (dqcad.rect(4.0, 2.0), 6),
        (dqcad.rect(4.0, 3.0, radius=0.5), 10),
        (dqcad.annulus(RADIUS, 1.5), 4),
        (dqcad.regular_polygon(5, RADIUS), 7),
    ],
)
def test_one_face_per_profile_edge_plus_caps(solid_checks, profile, faces):
    body = helix_sweep(profile, solid_checks)
    shape = brep.shape_of(body)
    measured = solid_checks.check_solid(shape, expect_faces=faces)
    # Each section is exactly the profile, and the frames' Z follows the helix: the solid's
    # volume is the profile area times the helix length (Pappus for a helical sweep).
    assert measured["volume"] == pytest.approx(profile.area * helix_length(), rel=2e-3)


@pytest.mark.parametrize("samples", [4, 40])
def test_helix_tube_lies_within_tolerance_of_the_exact_sweep(solid_checks, rng, samples):
    # With 4 sections the body's own samples are far too sparse: the kernel checks its fit
    # against denser exact evaluations of the curve and refits on them.
    tolerance = 0.01
    body = helix_sweep(dqcad.circle(RADIUS), solid_checks, samples=samples)
    shape = brep.shape_of(body, tolerance)
    dense = solid_checks.helix_frames(np.linspace(0.0, 1.0, 6001), HELIX_R, TURN, RISE)
    side = [
        f
        for f in brep_occ.subshapes(shape, "face")
        if solid_checks.surface_kinds(f) == ["GeomAbs_BSplineSurface"]
    ]
    assert len(side) == 1
    points = solid_checks.face_points(side[0], 400, rng)
    distance = solid_checks.distance_to_circle_sweep(points, dense, RADIUS)
    assert distance.max() <= tolerance
    # The fit is not trivially exact either: it is a real approximation of the sweep.
    assert distance.max() > 1e-9


def test_straight_sweep_volume_and_ruled_faces(solid_checks):
    body = dqcad.sweep(dqcad.rect(4.0, 2.0), straight_frames(10.0))
    shape = brep.shape_of(body)
    measured = solid_checks.check_solid(shape, expect_faces=6)
    assert measured["volume"] == pytest.approx(80.0, rel=1e-9)


@pytest.mark.parametrize(("profile", "faces"), [(dqcad.circle(RADIUS), 1), (dqcad.rect(4, 2), 4)])
def test_closed_path_torus_has_no_seam_gap(solid_checks, profile, faces):
    path = ring_curve(8, 20.0)
    body = dqcad.sweep(profile, path)
    shape = brep.shape_of(body)
    measured = solid_checks.check_solid(shape, expect_faces=faces)
    from OCP.BRep import BRep_Tool

    for face in brep_occ.subshapes(shape, "face"):
        surface = BRep_Tool.Surface_s(face)
        assert surface.IsVPeriodic()  # along the path: no seam gap
        assert surface.IsUPeriodic() == (faces == 1)  # around: only a one-edge loop
    # The B-spline frames of a periodic curve through 8 frames on a circle are close to, but
    # not exactly, a circle: compare with the mesh of the same body rather than 2 pi^2 R r^2.
    area = brep_occ.area_of(shape)
    assert abs(measured["volume"] - body.volume) <= area * dqcad.get_tolerance().chordal


def test_closed_path_with_a_hole_bounds_a_void(solid_checks):
    path = ring_curve(6, 20.0)
    body = dqcad.sweep(dqcad.annulus(RADIUS, 1.5), path)
    shape = brep.shape_of(body)
    measured = solid_checks.check_solid(shape, expect_faces=2)
    assert len(brep_occ.subshapes(shape, "shell")) == 2
    assert measured["volume"] == pytest.approx(body.volume, rel=5e-3)


def test_brep_and_mesh_volumes_agree_within_the_tolerance(solid_checks):
    tolerance = 0.02
    body = helix_sweep(dqcad.rect(4.0, 3.0, radius=1.0), solid_checks, tolerance=tolerance)
    shape = brep.shape_of(body, tolerance)
    area = brep_occ.area_of(shape)
    assert abs(brep_occ.volume_of(shape) - body.volume) <= area * tolerance


def test_loft_between_different_profiles(solid_checks):
    frames = straight_frames(12.0, 3)
    body = dqcad.loft([dqcad.circle(3.0), dqcad.circle(2.0), dqcad.circle(3.0)], frames)
    shape = brep.shape_of(body)
    # Ruled between the frames: one face per strip (a ruled face across a section is C0).
    measured = solid_checks.check_solid(shape, expect_faces=4)
    assert measured["volume"] == pytest.approx(body.volume, rel=5e-3)


def test_thickened_plate_has_exact_volume(solid_checks):
    ku, kv = 6, 5
    frames = np.tile(np.eye(4), (ku, kv, 1, 1))
    frames[..., 0, 3] = np.linspace(0.0, 20.0, ku)[:, None]
    frames[..., 1, 3] = np.linspace(0.0, 10.0, kv)[None, :]
    body = dqcad.thicken(frames, 2.0)
    shape = brep.shape_of(body)
    measured = solid_checks.check_solid(shape, expect_faces=6)
    assert measured["volume"] == pytest.approx(400.0, rel=1e-9)


# -- primitives, CSG and placement -----------------------------------------------------------------
def test_primitives_are_exact(solid_checks):
    assert solid_checks.check_solid(brep.shape_of(dqcad.box((2, 3, 4))), 6)["volume"] == (
        pytest.approx(24.0)
    )
    cylinder = brep.shape_of(dqcad.cylinder(2.0, 5.0, center=True))
    assert solid_checks.check_solid(cylinder, 3)["volume"] == pytest.approx(math.pi * 20.0)
    sphere = brep.shape_of(dqcad.sphere(3.0))
    assert brep_occ.volume_of(sphere) == pytest.approx(4.0 / 3.0 * math.pi * 27.0)


def test_moved_body_is_placed_by_the_frame():
    frame = dqcad.DualQuaternion.from_axis_angle(
        [0, 0, 1], 90.0, degrees=True, translation=(5, 0, 0)
    )
    shape = brep.shape_of(dqcad.box((2, 1, 1)).moved(frame))
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    bounds = Bnd_Box()
    BRepBndLib.Add_s(shape, bounds)
    lo = np.array(bounds.CornerMin().Coord())
    hi = np.array(bounds.CornerMax().Coord())
    # The 2 x 1 x 1 box turned a quarter about Z spans x in [4, 5], y in [0, 2].
    assert np.allclose(lo, [4.0, 0.0, 0.0], atol=1e-6)
    assert np.allclose(hi, [5.0, 2.0, 1.0], atol=1e-6)


def test_csg_of_a_sweep_and_a_build123d_box_in_both_kernels(solid_checks):
    import build123d as bd

    length = 20.0
    tube = dqcad.sweep(dqcad.circle(RADIUS), straight_frames(length))
    block = dqcad.Body.from_build123d(bd.Box(10.0, 10.0, 5.0))  # centred: z in [-2.5, 2.5]
    overlap = math.pi * RADIUS**2 * 2.5
    tube_volume = math.pi * RADIUS**2 * length
    expected = {
        "union": 500.0 + tube_volume - overlap,
        "difference": tube_volume - overlap,
        "intersection": overlap,
    }
    bodies = {"union": tube + block, "difference": tube - block, "intersection": tube & block}
    for name, body in bodies.items():
        shape = brep.shape_of(body)
        solid_checks.check_solid(shape)
        # The fitted circle is within the tolerance of the true one: the volume error is at
        # most the side area times the tolerance.
        slack = 2 * math.pi * RADIUS * length * dqcad.get_tolerance().chordal
        assert brep_occ.volume_of(shape) == pytest.approx(expected[name], abs=slack), name
        assert body.volume == pytest.approx(expected[name], abs=slack * 2), name


def test_empty_boolean_is_an_error():
    a = dqcad.box(1.0)
    b = dqcad.box(1.0).moved(dqcad.DualQuaternion.from_translation([5.0, 0.0, 0.0]))
    with pytest.raises(GeometryError, match="empty result from the Intersection"):
        brep.shape_of(a & b)


def test_shape_is_cached_per_tolerance(solid_checks):
    body = helix_sweep(dqcad.circle(RADIUS), solid_checks)
    assert brep.shape_of(body) is brep.shape_of(body)
    assert brep.shape_of(body, 0.05) is not brep.shape_of(body, 0.01)


# -- files -----------------------------------------------------------------------------------------
def test_step_round_trip_keeps_volume_and_exact_surfaces(tmp_path, solid_checks):
    body = helix_sweep(dqcad.annulus(RADIUS, 1.5), solid_checks)
    path = tmp_path / "part.step"
    body.export(path)
    text = path.read_text()
    assert "B_SPLINE_SURFACE_WITH_KNOTS" in text
    assert text.count("ADVANCED_FACE") == 4
    assert "TRIANGULATED" not in text and "FACETED_BREP" not in text
    shape = brep.shape_of(body)
    again = brep_occ.read_step_file(path)
    solid_checks.check_solid(again, expect_faces=4)
    assert brep_occ.volume_of(again) == pytest.approx(brep_occ.volume_of(shape), rel=1e-6)
    leaf = brep.read_step(path)
    assert leaf.volume == pytest.approx(brep_occ.volume_of(shape), rel=5e-3)


def test_step_is_millimetres(tmp_path):
    path = tmp_path / "box.stp"
    dqcad.box(1.0).export(path)
    text = path.read_text()
    assert "SI_UNIT(.MILLI.,.METRE.)" in text.replace(" ", "")
    assert "PRODUCT('box" in text  # named after the file (OCCT numbers it)
    # Written like any new file (0o666 less the umask), not private like a mkstemp file.
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask


def test_brep_file_round_trip(tmp_path, solid_checks):
    body = helix_sweep(dqcad.rect(4.0, 2.0), solid_checks)
    path = tmp_path / "part.brep"
    body.export(path)
    again = brep_occ.read_brep_file(path)
    solid_checks.check_solid(again, expect_faces=6)
    assert brep_occ.volume_of(again) == pytest.approx(brep_occ.volume_of(brep.shape_of(body)))
    assert brep.read_step(path).volume > 0.0


def test_write_step_is_atomic_and_names_bad_places(tmp_path):
    target = tmp_path / "kept.step"
    target.write_text("old")
    leaf = dqcad.Body.from_mesh(*dqcad.box(1.0).triangles())
    with pytest.raises(InputError, match="mesh-only"):
        brep.write_step(leaf, target)
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept.step"]
    with pytest.raises(ExportError, match="existing directory"):
        brep.write_step(dqcad.box(1.0), tmp_path / "missing" / "part.step")


def test_mesh_only_leaf_refuses_step_anywhere_in_the_tree(tmp_path):
    leaf = dqcad.Body.from_mesh(*dqcad.box(1.0).triangles())
    body = dqcad.box(2.0) - leaf.moved(dqcad.DualQuaternion.from_translation([0.5, 0.5, 0.5]))
    with pytest.raises(InputError, match="mesh-only leaf.*export this body as .stl"):
        body.export(tmp_path / "part.step")
    with pytest.raises(InputError, match="mesh-only"):
        body.to_build123d()
    assert not (tmp_path / "part.step").exists()
    body.export(tmp_path / "part.stl")  # the mesh path still works


# -- build123d interop -----------------------------------------------------------------------------
def test_to_build123d_returns_a_solid_with_the_same_volume(solid_checks):
    import build123d as bd

    body = helix_sweep(dqcad.circle(RADIUS), solid_checks)
    part = body.to_build123d()
    assert isinstance(part, bd.Solid)
    assert part.is_valid
    assert part.wrapped.IsSame(brep.shape_of(body))
    # build123d's own volume uses OCCT's default fixed-order integration, good to ~0.3 % here.
    assert part.volume == pytest.approx(brep_occ.volume_of(part.wrapped), rel=5e-3)
    # build123d can keep modelling with it: a ball on the start cap's centre takes out half
    # of itself (the tube is 3 mm thick and nearly straight over the ball's 2 mm).
    drilled = part - bd.Sphere(2.0).moved(bd.Location((HELIX_R, 0.0, 0.0)))
    assert part.volume - drilled.volume == pytest.approx(2.0 / 3.0 * math.pi * 8.0, rel=1e-2)


def test_build123d_leaf_meshes_watertight():
    import build123d as bd
    import trimesh

    vertices, faces = brep.mesh_of_shape(bd.Cylinder(2.0, 4.0), 0.01)
    assert vertices.dtype == np.float64 and faces.dtype == np.int64
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(math.pi * 16.0, rel=5e-3)


def test_from_build123d_checks_for_a_solid():
    import build123d as bd

    leaf = brep.from_build123d(bd.Box(1, 2, 3))
    assert leaf.volume == pytest.approx(6.0)
    with pytest.raises(GeometryError, match="at least one solid"):
        brep.from_build123d(bd.Face.make_rect(1.0, 1.0))
    with pytest.raises(InputError, match="expected a build123d shape"):
        brep.from_build123d("not a shape")
    # Body.from_build123d wraps without looking; the B-rep kernel checks on use.
    with pytest.raises(GeometryError, match="at least one solid"):
        brep.shape_of(dqcad.Body.from_build123d(bd.Face.make_rect(1.0, 1.0)))


def test_to_cadquery_without_cadquery_names_the_extra():
    pytest.importorskip("OCP")
    try:
        import cadquery  # noqa: F401
    except ImportError:
        pass
    else:
        pytest.skip("cadquery is installed here; tests/kernels/test_cadquery.py covers it")
    with pytest.raises(dqcad.MissingDependencyError, match=r"pip install dqcad\[cadquery\]"):
        dqcad.box(1.0).to_cadquery()


# -- the fitting core and bad input ----------------------------------------------------------------
def test_fit_surface_reproduces_a_cylinder_grid():
    s = np.linspace(0.0, 2.0 * np.pi, 40, endpoint=False)
    z = np.linspace(0.0, 5.0, 6)
    grid = np.stack(np.broadcast_arrays(np.cos(s)[None], np.sin(s)[None], z[:, None]), axis=-1)
    fitted = fit_surface(grid, 1e-3, periodic_u=True)
    assert fitted.max_error <= 1e-3
    assert fitted.v.degree == 1 and fitted.poles.shape[1] == 2  # straight along the path
    assert fitted.u.periodic and not fitted.v.periodic


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        (np.zeros((3, 4)), "shape \\(k, n, 3\\)"),
        (np.full((3, 4, 3), np.nan), "finite"),
        (np.zeros((1, 4, 3)), "at least 2 sections"),
    ],
)
def test_fit_surface_rejects_bad_grids(grid, message):
    with pytest.raises(InputError, match=message):
        fit_surface(grid, 0.01)


def test_fit_surface_rejects_repeated_points():
    grid = np.zeros((3, 4, 3))
    with pytest.raises(GeometryError, match="length 0"):
        fit_surface(grid, 0.01)


@pytest.mark.parametrize("tolerance", [0.0, -1.0, float("nan"), "fine"])
def test_bad_tolerance_is_an_input_error(tolerance):
    with pytest.raises(InputError, match="tolerance"):
        brep.shape_of(dqcad.box(1.0), tolerance)


def test_non_body_is_an_input_error():
    with pytest.raises(InputError, match="expected a dqcad Body"):
        brep.shape_of("box")
    with pytest.raises(InputError, match="expected a dqcad Body"):
        brep.write_step(42, "x.step")


def test_reading_missing_or_broken_files(tmp_path):
    with pytest.raises(InputError, match="existing STEP file"):
        brep.read_step(tmp_path / "none.step")
    broken = tmp_path / "broken.step"
    broken.write_text("not a step file")
    with pytest.raises(InputError, match="readable STEP"):
        brep.read_step(broken)
    with pytest.raises(InputError, match="existing BREP"):
        brep.read_step(tmp_path / "none.brep")


def test_unknown_node_is_a_kernel_error():
    class Strange(dqcad.Body):
        pass

    with pytest.raises(KernelError, match="cannot evaluate a Strange node"):
        brep.shape_of(Strange())


# -- lazy imports ----------------------------------------------------------------------------------
def test_step_export_does_not_import_build123d(tmp_path):
    code = (
        "import sys, numpy as np, dqcad\n"
        "import dqcad.kernels.brep\n"
        "assert 'OCP' not in sys.modules, 'importing the kernel pulled in OCP'\n"
        "f = np.tile(np.eye(4), (2, 1, 1)); f[1, 2, 3] = 5.0\n"
        f"dqcad.sweep(dqcad.circle(2.0), f).export({str(tmp_path / 'a.step')!r})\n"
        "print(','.join(m for m in ('build123d', 'cadquery') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
    assert (tmp_path / "a.step").stat().st_size > 0


def _ring_net(closed_v: bool) -> np.ndarray:
    """Control frames (8, n, 4, 4) around Z: a vase wall (open in v) or a torus (closed)."""
    m, n = 8, (6 if closed_v else 4)
    a = np.linspace(0.0, 2.0 * np.pi, m, endpoint=False)[:, None]
    b = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)[None, :]
    if closed_v:
        radial, height = 20.0 + 5.0 * np.cos(b), 5.0 * np.sin(b)
        normal = np.stack(
            np.broadcast_arrays(np.cos(b) * np.cos(a), np.cos(b) * np.sin(a), np.sin(b)), -1
        )
    else:
        j = np.arange(n)[None, :]
        radial, height = 10.0 + 2.0 * np.sin(j), 10.0 * j
        normal = np.stack(np.broadcast_arrays(np.cos(a), np.sin(a), 0.0 * j), -1)
    grid = np.tile(np.eye(4), (m, n, 1, 1))
    tangent = np.stack(np.broadcast_arrays(-np.sin(a), np.cos(a), 0.0 * b), -1)
    grid[..., :3, 0] = tangent
    grid[..., :3, 1] = np.cross(normal, tangent)
    grid[..., :3, 2] = normal
    grid[..., :3, 3] = np.stack(
        np.broadcast_arrays(radial * np.cos(a), radial * np.sin(a), height + 0.0 * a), -1
    )
    return grid


@pytest.mark.parametrize(
    ("closed", "bottom", "faces", "shells"),
    [((True, False), False, 4, 1), ((True, False), True, None, 1), ((True, True), False, 2, 2)],
)
def test_thickened_closed_nets(solid_checks, closed, bottom, faces, shells):
    net = dqcad.FrameNet(_ring_net(closed[1]), kind="bspline", closed=closed)
    body = dqcad.thicken(net, 1.5, bottom=bottom)
    shape = brep.shape_of(body)
    measured = solid_checks.check_solid(shape, expect_faces=faces)
    assert len(brep_occ.subshapes(shape, "shell")) == shells
    area = brep_occ.area_of(shape)
    assert abs(measured["volume"] - body.volume) <= area * body.tolerance.chordal


def _side_surface(shape):
    from OCP.BRep import BRep_Tool

    for face in brep_occ.subshapes(shape, "face"):
        surface = BRep_Tool.Surface_s(face)
        if type(surface).__name__ == "Geom_BSplineSurface":
            return surface
    raise AssertionError("no B-spline face")


def test_sweep_through_sparse_frames_is_ruled_like_its_mesh(solid_checks):
    # Three frames turning 40 degrees each: a smooth fit would bulge far from the mesh's
    # straight joins, so the B-rep joins them straight too.
    frames = solid_checks.helix_frames(np.linspace(0.0, 1.0, 3), HELIX_R, math.radians(80), 0.0)
    body = dqcad.sweep(dqcad.circle(RADIUS), frames)
    shape = brep.shape_of(body)
    # One flat strip per pair of frames, each its own face (a ruled face across a frame is C0).
    solid_checks.check_solid(shape, expect_faces=4)
    surface = _side_surface(shape)
    assert surface.VDegree() == 1 and surface.NbVKnots() == 2
    area = brep_occ.area_of(shape)
    assert abs(brep_occ.volume_of(shape) - body.volume) <= area * body.tolerance.chordal


def test_sweep_through_dense_frames_is_smooth(solid_checks):
    frames = solid_checks.helix_frames(np.linspace(0.0, 1.0, 200), HELIX_R, TURN, RISE)
    body = dqcad.sweep(dqcad.circle(RADIUS), frames)
    shape = brep.shape_of(body)
    surface = _side_surface(shape)
    assert surface.VDegree() == 3 and surface.NbVPoles() < 40
    assert brep_occ.volume_of(shape) == pytest.approx(
        math.pi * RADIUS**2 * helix_length(), rel=1e-4
    )


def test_pattern_of_sweeps_fuses_every_copy(solid_checks):
    rod = dqcad.sweep(dqcad.circle(1.0), straight_frames(5.0))
    places = np.tile(np.eye(4), (4, 1, 1))
    places[:, 0, 3] = np.arange(4) * 3.0
    body = dqcad.pattern(rod, places)
    shape = brep.shape_of(body)
    assert len(brep_occ.subshapes(shape, "solid")) == 4
    import build123d as bd

    part = body.to_build123d()  # four separate solids: a Compound
    assert isinstance(part, bd.Compound) and len(part.solids()) == 4
    side_area = 4 * 2 * math.pi * 5.0
    slack = side_area * dqcad.get_tolerance().chordal
    assert brep_occ.volume_of(shape) == pytest.approx(4 * math.pi * 5.0, abs=slack)


def test_tapered_sweep_caps_follow_the_scale(solid_checks):
    scale = np.linspace(1.0, 0.5, 7)
    body = dqcad.sweep(dqcad.rect(4.0, 4.0), straight_frames(6.0, 7), scale=scale)
    shape = brep.shape_of(body)
    measured = solid_checks.check_solid(shape, expect_faces=6)
    # A square frustum from side 4 to side 2 over 6 mm: h/3 (A1 + A2 + sqrt(A1 A2)).
    assert measured["volume"] == pytest.approx(6.0 / 3.0 * (16.0 + 4.0 + 8.0), rel=1e-6)


def test_stl_path_never_reaches_the_brep_kernel(tmp_path):
    code = (
        "import sys, numpy as np, dqcad\n"
        "f = np.tile(np.eye(4), (2, 1, 1)); f[1, 2, 3] = 5.0\n"
        "body = dqcad.sweep(dqcad.circle(2.0), f) - dqcad.box(1.0)\n"
        f"body.export({str(tmp_path / 'a.stl')!r})\n"
        "heavy = ('dqcad.kernels.brep', 'OCP', 'build123d')\n"
        "print(','.join(m for m in heavy if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
    assert (tmp_path / "a.stl").stat().st_size > 0


def test_closed_batch_of_dense_frames_is_one_smooth_periodic_face(solid_checks):
    big = 20.0
    frames = ring_frames(96, big)
    body = dqcad.sweep(dqcad.circle(RADIUS), frames, closed=True)
    shape = brep.shape_of(body)
    measured = solid_checks.check_solid(shape, expect_faces=1)
    surface = _side_surface(shape)
    assert surface.IsVPeriodic() and surface.VDegree() == 3
    torus = 2.0 * math.pi**2 * big * RADIUS**2
    area = brep_occ.area_of(shape)
    assert abs(measured["volume"] - torus) <= area * dqcad.get_tolerance().chordal


def _tube_loop(count: int = 3) -> np.ndarray:
    s = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
    ring = np.stack([np.cos(s), np.sin(s), 0.0 * s], axis=1)
    return np.stack([ring + [0.0, 0.0, z] for z in np.linspace(0.0, 5.0, count)])


@pytest.mark.parametrize(
    ("loops", "ends", "error", "message"),
    [
        ([], None, InputError, "at least one profile loop"),
        ([LoopGrid(_tube_loop()[..., :2], np.zeros(12, int))], None, InputError, r"\(k, n, 3\)"),
        ([LoopGrid(_tube_loop(), np.zeros(11, int))], None, InputError, "one edge index"),
        ([LoopGrid(_tube_loop(), np.arange(12) % 2)], None, InputError, "consecutive"),
        (
            [LoopGrid(_tube_loop(), np.zeros(12, int), np.zeros(5))],
            None,
            InputError,
            "one edge parameter",
        ),
        ([LoopGrid(_tube_loop(), np.zeros(12, int))], np.eye(4), InputError, "two finite"),
        (
            [LoopGrid(_tube_loop(), np.zeros(12, int))],
            np.zeros((2, 4, 4)),
            GeometryError,
            "non-zero Z axis",
        ),
    ],
)
def test_sweep_solid_rejects_bad_sections(loops, ends, error, message):
    with pytest.raises(error, match=message):
        sweep_solid(loops, 0.01, end_frames=ends)


def test_sweep_solid_from_raw_sections(solid_checks):
    result = sweep_solid([LoopGrid(_tube_loop(), np.zeros(12, int))], 0.001)
    measured = solid_checks.check_solid(result.shape, expect_faces=3)
    assert result.max_error <= 0.001
    # A cylinder through a 12-point circle of radius 1: the fitted circle is close to it.
    assert measured["volume"] == pytest.approx(math.pi * 5.0, rel=2e-3)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"v_params": np.array([0.0, 0.0, 1.0])}, "increasing path parameters"),
        ({"u_params": [np.linspace(0.0, 2.0, 12)]}, r"profile parameters in \[0, 1\]"),
        ({"u_params": [np.zeros(3)]}, "12 increasing profile parameters"),
    ],
)
def test_fit_faces_rejects_bad_parameters(kwargs, message):
    with pytest.raises(InputError, match=message):
        fit_faces([_tube_loop()], [True], 0.01, **kwargs)


def test_vase_with_a_warped_rim_has_no_planar_bottom():
    grid = _ring_net(False)
    a = np.linspace(0.0, 2.0 * np.pi, grid.shape[0], endpoint=False)
    grid[:, 0, 2, 3] += 2.0 * np.sin(2.0 * a)  # the rim at the start rises and falls
    net = dqcad.FrameNet(grid, kind="bspline", closed=(True, False))
    body = dqcad.thicken(net, 1.0, bottom=True)
    with pytest.raises(GeometryError, match="planar rim"):
        brep.shape_of(body)


@pytest.mark.parametrize("periodic_u", [False, True])
def test_fitted_surface_evaluates_like_occt(periodic_u, rng):
    # SplineSurface.evaluate is what the B-rep checks its fits with; OCCT is the judge here.
    s = np.linspace(0.0, 2.0 * np.pi, 30, endpoint=not periodic_u)
    z = np.linspace(0.0, 8.0, 9)
    radius = 5.0 + np.sin(z)[:, None]
    grid = np.stack(
        np.broadcast_arrays(radius * np.cos(s)[None], radius * np.sin(s)[None], z[:, None]),
        axis=-1,
    )
    fitted = fit_surface(grid, 1e-3, periodic_u=periodic_u)
    assert fitted.poles.shape[0] > 4 and fitted.poles.shape[1] > 4
    u = np.sort(rng.uniform(0.0, 1.0, 7))
    v = np.sort(rng.uniform(0.0, 1.0, 5))
    ours = fitted.evaluate(u, v)
    assert ours.shape == (5, 7, 3)
    surface = brep_occ.bspline_surface(fitted)
    for j, vj in enumerate(v):
        for i, ui in enumerate(u):
            point = surface.Value(float(ui), float(vj))
            assert np.allclose(ours[j, i], (point.X(), point.Y(), point.Z()), atol=1e-9)


def test_loft_from_a_square_keeps_its_corners_sharp(tmp_path, solid_checks):
    # A square lofted into a circle is one matched loop; a single smooth face through the
    # square's corners overshot them by 5 times the tolerance.  Exported, re-imported and
    # checked against the exact square and against a much finer mesh of the same loft.
    build123d = pytest.importorskip("build123d")
    frames = [dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, 30))]
    body = dqcad.loft([dqcad.rect(20, 20), dqcad.circle(8)], frames)
    path = tmp_path / "loft.step"
    body.export(path)
    shape = build123d.import_step(str(path))
    measured = solid_checks.check_solid(shape.wrapped, expect_faces=6)  # 4 sides + 2 caps
    bottom = [f for f in shape.faces() if f.geom_type.name == "PLANE" and f.center().Z < 1e-9]
    assert len(bottom) == 1 and bottom[0].area == pytest.approx(400.0, rel=1e-9)
    for edge in bottom[0].edges():
        points = np.array([tuple(edge.position_at(s)) for s in np.linspace(0, 1, 201)])
        assert np.abs(np.abs(points[:, :2]).max(axis=1) - 10.0).max() <= 0.02
    fine = dqcad.loft([dqcad.rect(20, 20), dqcad.circle(8)], frames, tolerance=0.002)
    assert measured["volume"] == pytest.approx(fine.volume, rel=5e-4)


def test_the_cable_clip_is_refused_at_its_folded_chamfer_not_written(tmp_path):
    # OCCT's difference for the gallery cable clip came back 6 % light because its chamfered
    # extrusion was already wrong: OCCT cannot chamfer the line-arc inner corner, and the fitted
    # loft of its offset sections folds (self-intersections).  That node is refused now, naming
    # the fix, before any Boolean; no file is written.
    from pathlib import Path

    from dqcad.models import load_model

    gallery = Path(__file__).resolve().parents[2] / "gallery"
    parts = load_model(gallery / "cable_clip.py").build().parts
    body = next(iter(parts.values())) if isinstance(parts, dict) else parts
    out = tmp_path / "cable_clip.step"
    with pytest.raises(GeometryError, match="chamfered or filleted extrusion.*stl"):
        body.export(out)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []
