"""Every gallery model builds at its defaults into a valid solid of the expected volume."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dqcad
from dqcad.models import load_model

ROOT = Path(__file__).resolve().parents[1]
GALLERY = ROOT / "gallery"
MODELS = sorted(p.stem for p in GALLERY.glob("*.py") if not p.name.startswith(("_", "paper_")))
PAPER = sorted(p.stem for p in GALLERY.glob("paper_*.py"))

trimesh = pytest.importorskip("trimesh")


def load(name: str):
    """The gallery script as a module (gallery/ on sys.path for its helpers)."""
    if str(GALLERY) not in sys.path:
        sys.path.insert(0, str(GALLERY))
    spec = importlib.util.spec_from_file_location(f"gallery_test_{name}", GALLERY / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_BUILT: dict[str, dqcad.Body] = {}


def built(name: str) -> dqcad.Body:
    """The model built once per session at its defaults, through dqcad.build_model like the CLI."""
    if name not in _BUILT:
        record = dqcad.build_model(GALLERY / f"{name}.py")
        assert record.ok and list(record.bodies) == [name]
        (_BUILT[name],) = record.bodies.values()
    return _BUILT[name]


def judged(body: dqcad.Body):
    """trimesh as an independent judge of the body's mesh."""
    vertices, faces = body.triangles()
    return trimesh.Trimesh(vertices, faces, process=True)


def polygon_area(n: int, r: float) -> float:
    """Area of a regular n-gon inscribed in radius r (how the mesh kernels discretise circles)."""
    return 0.5 * n * r * r * np.sin(2 * np.pi / n)


def swept_volume(area: float, frames: np.ndarray) -> float:
    """Volume a section of ``area`` (centroid at the frame origin) sweeps along (k, 4, 4) frames.

    A rigid motion sweeps ``area * (v . n)`` per unit time (v the centroid's velocity, n the
    section normal = frame Z), independent of the mesh; midpoint rule over the given frames.
    """
    p = frames[:, :3, 3]
    z = frames[:, :3, 2]
    mid = 0.5 * (z[1:] + z[:-1])
    mid /= np.linalg.norm(mid, axis=1, keepdims=True)
    return area * float(np.einsum("ij,ij->", np.diff(p, axis=0), mid))


def read_3mf(path: Path):
    """Vertices and triangles of every mesh in a 3MF file, read with zipfile and ElementTree
    (trimesh's 3MF reader needs networkx, which is not a dependency)."""
    import xml.etree.ElementTree as ET
    import zipfile

    with zipfile.ZipFile(path) as archive:
        name = next(n for n in archive.namelist() if n.lower().endswith(".model"))
        root = ET.fromstring(archive.read(name))
    ns = {"m": root.tag[1 : root.tag.index("}")]} if root.tag.startswith("{") else {"m": ""}
    vertices = [
        [float(v.get(k)) for k in "xyz"] for v in root.iterfind(".//m:vertices/m:vertex", ns)
    ]
    faces = [
        [int(t.get(k)) for k in ("v1", "v2", "v3")]
        for t in root.iterfind(".//m:triangles/m:triangle", ns)
    ]
    return trimesh.Trimesh(np.array(vertices), np.array(faces), process=True)


def rounded_rect_area(w: float, h: float, r: float) -> float:
    return w * h - (4 - np.pi) * r * r


# ---- discovery and validity -------------------------------------------------------------------


def test_the_gallery_has_at_least_eight_models_and_the_paper_figures():
    assert len(MODELS) >= 8
    assert {"paper_fig2_identical", "paper_fig3_rotated", "paper_fig4_unified"} <= set(PAPER)
    assert "paper_fig5_net" in PAPER


@pytest.mark.parametrize("name", MODELS)
def test_model_is_a_valid_solid(name):
    body = built(name)
    mesh = judged(body)
    assert mesh.is_watertight, f"{name} is not watertight"
    assert mesh.is_winding_consistent
    assert mesh.volume > 0
    assert body.volume == pytest.approx(mesh.volume, rel=1e-6)
    assert body.mesh().genus() >= 0
    assert len(mesh.split(only_watertight=False)) == 1, f"{name} falls apart into pieces"


@pytest.mark.parametrize(
    ("name", "params"),
    [
        ("spring", {"turns": 1.0, "per_turn": 8}),
        ("thread", {"size": "M6x0.75", "length": 5.0}),
        ("twisted_handle", {"twist": -360.0, "corner": 0.0}),
        ("bracelet", {"twists": 6}),
        ("mobius", {"twists": 3, "shape": "triangle"}),
        ("vase", {"lobes": 0, "spiral": -360.0}),
        ("bent_tube", {"outer": 30.0}),
        ("loft_transition", {"lean": -30.0, "twist": -120.0}),
        ("staircase", {"steps": 2}),
        ("wall_hook", {"bar": 2.0, "hole": 10.0}),
        ("fastener", {"part": "nut", "size": "M6"}),
        ("cable_clip", {"cable": 5.0, "opening": 3.0}),
        ("morph_handle", {"span": 64.0, "grip": 14.0}),
        ("duct", {"bend": 20.0, "hose": 30.0}),
    ],
)
def test_model_builds_a_valid_solid_away_from_its_defaults(name, params):
    record = dqcad.build_model(GALLERY / f"{name}.py", params)
    (body,) = record.bodies.values()
    mesh = judged(body)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    assert len(mesh.split(only_watertight=False)) == 1


@pytest.mark.parametrize("name", MODELS)
def test_model_schema_has_defaults_help_and_no_import_side_effects(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    model = load_model(GALLERY / f"{name}.py")
    assert model.description
    assert model.parameters, f"{name} has no parameters"
    for param in model.parameters:
        assert param.default is not None
    assert list(tmp_path.iterdir()) == []  # importing wrote nothing


@pytest.mark.parametrize("name", MODELS)
def test_model_exports_stl_and_3mf_that_read_back(name, tmp_path):
    body = built(name)
    for suffix in (".stl", ".3mf"):
        path = tmp_path / f"{name}{suffix}"
        body.export(path)
        back = read_3mf(path) if suffix == ".3mf" else trimesh.load(path, force="mesh")
        assert back.is_watertight
        assert back.volume == pytest.approx(body.volume, rel=1e-4)


@pytest.mark.parametrize("name", MODELS)
def test_model_picture_is_committed_and_small(name):
    from PIL import Image

    pictures = [GALLERY / f"{name}.png"]
    if (GALLERY / f"{name}_frames.png").exists():
        pictures.append(GALLERY / f"{name}_frames.png")
    for png in pictures:
        assert png.is_file(), f"run scripts/render_gallery.py to draw {png.name}"
        assert png.stat().st_size <= 160_000
        with Image.open(png) as image:
            assert image.size == (800, 600)


# ---- golden volumes ---------------------------------------------------------------------------


def test_spring_volume_is_wire_area_times_helix_length():
    spring = load("spring")
    r, w, p, n = 10.0, 2.0, 6.0, 5.0  # the defaults, restated
    assert load_model(GALLERY / "spring.py").defaults()["radius"] == r
    expected = np.pi * (w / 2) ** 2 * n * np.hypot(2 * np.pi * r, p)
    assert built("spring").volume == pytest.approx(expected, rel=0.01)
    lo, hi = built("spring").bounding_box
    assert hi[2] - lo[2] == pytest.approx(n * p + w, rel=0.01)
    frames = np.asarray(spring.helix_frames(r, p, n, 8).as_matrix())
    # every frame on the helix, the last exactly n turns and n * p up
    np.testing.assert_allclose(np.hypot(frames[:, 0, 3], frames[:, 1, 3]), r, atol=1e-9)
    np.testing.assert_allclose(frames[-1, :3, 3], [r, 0.0, n * p], atol=1e-9)


@pytest.mark.parametrize(
    ("params", "match"), [({"wire": 7.0}, "pitch"), ({"radius": 0.9}, "coil diameter")]
)
def test_spring_rejects_touching_turns(params, match):
    with pytest.raises(dqcad.InputError, match=match):
        load("spring").build(**params)


def test_thread_volume_is_the_iso_section_times_length_less_the_runouts():
    d, p, length = 12.0, 1.75, 24.0  # the defaults, restated (M12 coarse)
    h = np.sqrt(3) / 2 * p
    r_min = d / 2 - 5 / 8 * h
    full = _iso_section_area(d, p)
    # over each one-pitch run-out the ridge depth falls linearly to 0: the section area is
    # quadratic in the depth, pi r_min^2 + 2 k A1 + k^2 A2; its mean over k in [0, 1] is exact
    # by Simpson's rule on k = 0, 1/2, 1
    half = _iso_section_area(d, p, depth=0.5)
    core = np.pi * r_min**2
    runout = p * (core + 4 * half + full) / 6
    expected = full * (length - 2 * p) + 2 * runout
    # the mesh's chords cut inside the surface (the B-rep's volume is checked to 1e-4 in
    # tests/kernels/test_brep_demanding.py)
    assert built("thread").volume == pytest.approx(expected, rel=5e-3)
    assert built("thread").volume < expected
    lo, hi = built("thread").bounding_box
    np.testing.assert_allclose(hi[:2], [d / 2, d / 2], rtol=2e-3)
    np.testing.assert_allclose([lo[2], hi[2]], [0.0, length], atol=1e-9)


@pytest.mark.parametrize(
    ("params", "match"), [({"size": "M13"}, "ISO metric size"), ({"length": -4.0}, "length")]
)
def test_thread_rejects_impossible_sizes(params, match):
    with pytest.raises(dqcad.InputError, match=match):
        load("thread").build(**params)


def test_twisted_handle_volume_is_section_times_length_and_twist_is_exact():
    handle = load("twisted_handle")
    expected = rounded_rect_area(22.0, 9.0, 3.0) * 90.0
    # the sweep cuts the twisted flat sides for the tolerance: no help from the script
    assert built("twisted_handle").volume == pytest.approx(expected, rel=0.003)
    curve = handle.path(90.0, 180.0, 4)
    end = np.asarray(curve.evaluate(1.0).as_matrix())
    np.testing.assert_allclose(end[:3, 0], [-1.0, 0.0, 0.0], atol=1e-12)  # turned 180 degrees
    mid = np.asarray(curve.evaluate(0.5).as_matrix())
    np.testing.assert_allclose(mid[:3, 0], [0.0, 1.0, 0.0], atol=1e-12)  # uniformly: 90 at half


def test_bracelet_closes_exactly_and_has_the_swept_volume():
    bracelet = load("bracelet")
    curve = bracelet.path(32.0, 1)
    np.testing.assert_allclose(
        np.asarray(curve.evaluate(0.0).as_matrix()),
        np.asarray(curve.evaluate(1.0).as_matrix()),
        atol=1e-12,
    )
    area = rounded_rect_area(2.4, 10.0, 0.45 * 2.4)
    fine = np.asarray(curve.evaluate(np.linspace(0.0, 1.0, 4001)).as_matrix())
    assert built("bracelet").volume == pytest.approx(swept_volume(area, fine), rel=0.005)


def test_untwisted_bracelet_is_a_pappus_ring():
    # frames that are rotations of one another about z: ScLERP keeps them on the exact circle
    body = load("bracelet").build(twists=0)
    area = rounded_rect_area(2.4, 10.0, 0.45 * 2.4)
    assert body.volume == pytest.approx(2 * np.pi * 32.0 * area, rel=0.01)
    assert judged(body).is_watertight


def test_bracelet_rejects_a_band_wider_than_its_radius():
    with pytest.raises(dqcad.InputError, match="width"):
        load("bracelet").build(width=40.0)


def test_mobius_band_is_one_torus_with_the_volume_of_pappus():
    mobius = load("mobius")
    r, w, h = 30.0, 10.0, 2.0  # the defaults, restated
    assert load_model(GALLERY / "mobius.py").defaults()["radius"] == r
    body = built("mobius")
    mesh = judged(body)
    # a half-twisted band is one solid whose surface is a single torus
    assert body.mesh().genus() == 1 and mesh.euler_number == 0
    assert np.degrees(body.grid.seam_turn) == pytest.approx(180.0)
    # twisting moves the section within its plane: the volume is area x centre-line length
    expected = w * h * 2 * np.pi * r
    assert abs(body.volume - expected) <= mesh.area * dqcad.tolerances.CHORDAL_TOLERANCE
    assert body.volume == pytest.approx(expected, rel=0.003)
    lo, hi = body.bounding_box
    # lying flat at the start, on edge a quarter of the way round: up to the diagonal tall
    np.testing.assert_allclose(hi[2] - lo[2], np.hypot(w, h), rtol=0.01)
    frames = np.asarray(mobius.frames(r, 180.0, 36).as_matrix())
    np.testing.assert_allclose(frames[-1, :3, 3], frames[0, :3, 3], atol=1e-9)
    np.testing.assert_allclose(frames[-1, :3, 2], frames[0, :3, 2], atol=1e-12)
    np.testing.assert_allclose(frames[-1, :3, 0], -frames[0, :3, 0], atol=1e-12)  # turned 180


def test_mobius_triangle_band_turns_a_third():
    body = load("mobius").build(shape="triangle")
    side = 10.0
    area = np.sqrt(3.0) / 4.0 * side**2
    assert np.degrees(body.grid.seam_turn) == pytest.approx(120.0)
    assert body.volume == pytest.approx(area * 2 * np.pi * 30.0, rel=0.003)
    assert judged(body).is_watertight


def test_mobius_band_step_is_one_valid_solid(tmp_path):
    pytest.importorskip("build123d")
    from dqcad.kernels import brep_occ

    path = tmp_path / "mobius.step"
    built("mobius").export(path)
    shape = brep_occ.read_step_file(path)
    assert len(brep_occ.subshapes(shape, "solid")) == 1
    brep_occ.check_solid(shape, "the Möbius band")
    # The band's faces join across the seam: 4 faces of a rect, no caps.
    assert len(brep_occ.subshapes(shape, "face")) == 4
    assert brep_occ.volume_of(shape) == pytest.approx(10.0 * 2.0 * 2 * np.pi * 30.0, rel=1e-3)


def test_mobius_rejects_a_section_wider_than_its_radius():
    with pytest.raises(dqcad.InputError, match="radius"):
        load("mobius").build(radius=6.0, width=20.0)


def test_bent_tube_volume_is_annulus_times_path_length():
    tube = load("bent_tube")
    points = np.asarray(tube.path(60.0).evaluate(np.linspace(0, 1, 4001)).as_matrix())[:, :3, 3]
    length = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
    expected = np.pi * (5.0**2 - 3.5**2) * length
    assert built("bent_tube").volume == pytest.approx(expected, rel=0.01)
    # a hollow tube open at both ends is a solid torus topologically: genus 1
    assert built("bent_tube").mesh().genus() == 1


@pytest.mark.parametrize(
    ("params", "match"), [({"wall": 5.0}, "wall"), ({"size": 14.0}, "bends are wider")]
)
def test_bent_tube_rejects_impossible_tubes(params, match):
    with pytest.raises(dqcad.InputError, match=match):
        load("bent_tube").build(**params)


def test_vase_volume_converges_under_finer_sampling():
    vase = load("vase")
    net = vase.net(120.0, 40.0, 4, 0.15, 90.0)
    fine = dqcad.thicken(net, 1.6, side="in", bottom=True, samples=(121, 257))
    assert built("vase").volume == pytest.approx(fine.volume, rel=0.01)
    # a thin wall: volume is about (outer area + bottom) x wall
    points = net.sample(samples=(121, 257)).positions
    ring = np.concatenate([points, points[:, :1]], axis=1)
    a = ring[1:, 1:] - ring[:-1, :-1]
    b = ring[:-1, 1:] - ring[1:, :-1]
    side = 0.5 * float(np.linalg.norm(np.cross(a, b), axis=-1).sum())
    base = points[0, :, :2]
    bottom = 0.5 * abs(
        float(np.sum(base[:, 0] * np.roll(base[:, 1], -1) - np.roll(base[:, 0], -1) * base[:, 1]))
    )
    assert built("vase").volume == pytest.approx((side + bottom) * 1.6, rel=0.05)


def test_loft_volume_converges_under_finer_sampling():
    loft = load("loft_transition")
    fine = dqcad.loft(loft.sections(30.0), loft.frames(60.0, 20.0, 60.0), samples=201, segments=256)
    assert built("loft_transition").volume == pytest.approx(fine.volume, rel=0.01)
    # the bottom cap is the rounded square, flat on z = 0 where the first frame puts it
    vertices, faces = built("loft_transition").triangles()
    tri = vertices[faces]
    cap = np.abs(tri[..., 2]).max(axis=1) < 1e-9
    cap_area = (
        0.5
        * np.linalg.norm(
            np.cross(tri[cap, 1] - tri[cap, 0], tri[cap, 2] - tri[cap, 0]), axis=1
        ).sum()
    )
    assert cap_area == pytest.approx(rounded_rect_area(30.0, 30.0, 4.5), rel=0.01)


def test_loft_mesh_volume_agrees_with_its_step_solid(tmp_path):
    build123d = pytest.importorskip("build123d")
    body = built("loft_transition")
    path = tmp_path / "loft_transition.step"
    body.export(path)
    solid = build123d.import_step(str(path))
    assert solid.is_valid
    # the B-rep kernel fits exact B-spline faces: an estimate independent of the triangle mesh
    assert body.volume == pytest.approx(solid.volume, rel=0.01)


def test_wall_hook_rejects_a_bar_too_thick_to_curl():
    with pytest.raises(dqcad.InputError, match="curl"):
        load("wall_hook").build(bar=20.0)


@pytest.mark.parametrize(
    ("name", "params"),
    [
        ("wall_hook", {"hole": 30.0}),  # the holes would cut the plate apart
        ("loft_transition", {"lean": 40.0}),  # the loft would fold at its top
        ("spring", {"turns": 500}),
        ("spring", {"wire": -1.0}),
    ],
)
def test_model_parameters_outside_their_bounds_are_refused(name, params):
    with pytest.raises(dqcad.InputError, match=next(iter(params))):
        load_model(GALLERY / f"{name}.py").resolve(params)


def test_model_parameters_enforce_their_bounds():
    model = load_model(GALLERY / "spring.py")
    with pytest.raises(dqcad.InputError, match="turns"):
        model.resolve({"turns": 500})
    with pytest.raises(dqcad.InputError, match="wire"):
        model.resolve({"wire": -1.0})
    assert model.resolve({"turns": 3})["turns"] == 3


def test_staircase_volume_is_column_plus_steps_minus_their_overlap():
    steps, rise, tread, width, thick, column = 12, 6.0, 30.0, 9.0, 3.0, 6.0
    height = steps * rise + thick
    half = width / 2
    # the part of a step's footprint inside the column: x >= 0, |y| < w/2, x^2 + y^2 < R^2
    inside = half * np.sqrt(column**2 - half**2) + column**2 * np.arcsin(half / column)
    expected = polygon_area(64, column) * height + steps * thick * (tread * width - inside)
    assert built("staircase").volume == pytest.approx(expected, rel=0.01)
    lo, hi = built("staircase").bounding_box
    assert hi[2] == pytest.approx(height)


@pytest.mark.parametrize(
    ("params", "match"),
    [({"thickness": 7.0}, "thickness"), ({"width": 13.0}, "narrower"), ({"tread": 5.0}, "longer")],
)
def test_staircase_rejects_touching_or_floating_steps(params, match):
    with pytest.raises(dqcad.InputError, match=match):
        load("staircase").build(**params)


def test_staircase_steps_sit_on_the_screw():
    frames = np.asarray(load("staircase").step_frames(12, 30.0, 6.0).as_matrix())
    np.testing.assert_allclose(frames[:, 2, 3], 6.0 * np.arange(12), atol=1e-9)
    angles = np.degrees(np.arctan2(frames[:, 1, 0], frames[:, 0, 0]))
    np.testing.assert_allclose(np.mod(angles - 30.0 * np.arange(12) + 180, 360) - 180, 0, atol=1e-9)


def test_wall_hook_volume_is_plate_minus_holes_plus_bar_minus_its_buried_stem():
    hook = load("wall_hook")
    bar, reach, rise, plate, hole = 8.0, 30.0, 12.0, 4.0, 4.5
    plate_volume = 24.0 * 60.0 * plate - 2 * polygon_area(48, hole / 2) * plate
    curve = np.asarray(hook.curl(reach, rise).evaluate(np.linspace(0, 1, 4001)).as_matrix())
    area = np.pi * (bar / 2) ** 2
    bar_above = area * rise + swept_volume(area, curve)  # the stem above the plate, then the J
    assert built("wall_hook").volume == pytest.approx(plate_volume + bar_above, rel=0.01)


def test_cli_builds_a_gallery_model_with_overridden_parameters(tmp_path):
    out = tmp_path / "spring3.stl"
    run = subprocess.run(
        [sys.executable, "-m", "dqcad", "build", str(GALLERY / "spring.py"), "-P", "turns=3"]
        + ["-P", "pitch=4", "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    mesh = trimesh.load(out, force="mesh")
    assert mesh.is_watertight
    expected = np.pi * 1.0**2 * 3 * np.hypot(2 * np.pi * 10.0, 4.0)
    assert mesh.volume == pytest.approx(expected, rel=0.01)
    assert mesh.bounds[1, 2] - mesh.bounds[0, 2] == pytest.approx(3 * 4.0 + 2.0, rel=0.01)


def readme_snippets() -> list[str]:
    import re

    text = (GALLERY / "README.md").read_text(encoding="utf-8")
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


@pytest.mark.parametrize("index", range(len(readme_snippets())))
def test_readme_snippet_runs_and_makes_a_solid(index):
    namespace = {"dqcad": dqcad, "np": np}
    exec(readme_snippets()[index], namespace)  # noqa: S102 - our own README
    bodies = [v for v in namespace.values() if isinstance(v, dqcad.Body)]
    assert bodies, "the snippet made no Body"
    mesh = judged(bodies[-1])
    assert mesh.is_watertight and mesh.volume > 0


# ---- the paper figures and the render script --------------------------------------------------


@pytest.mark.parametrize("name", PAPER)
def test_paper_figure_script_writes_a_small_png(name, tmp_path):
    from PIL import Image

    out = tmp_path / f"{name}.png"
    load(name).plot(out)
    with Image.open(out) as image:
        width, height = image.size
    assert 500 <= width <= 1200 and 250 <= height <= 1000
    assert out.stat().st_size <= 160_000
    assert (GALLERY / f"{name}.png").is_file()


def test_render_script_rebuilds_one_model_and_its_files(tmp_path):
    script = ROOT / "scripts" / "render_gallery.py"
    run = subprocess.run(
        [sys.executable, str(script), "--only", "staircase", "--out", str(tmp_path)]
        + ["--pictures", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    assert "staircase" in run.stdout
    back = trimesh.load(tmp_path / "staircase.stl", force="mesh")
    assert back.volume == pytest.approx(built("staircase").volume, rel=1e-4)
    assert (tmp_path / "staircase.3mf").stat().st_size > 0
    assert (tmp_path / "staircase.png").read_bytes()[:4] == b"\x89PNG"


def test_render_script_reports_a_broken_model(tmp_path):
    script = ROOT / "scripts" / "render_gallery.py"
    run = subprocess.run(
        [sys.executable, str(script), "--only", "no_such_model", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 2
    assert "no_such_model" in run.stderr


# ---- the everyday parts: fastener, cable clip, morphing handle, duct ---------------------------


def _iso_section_area(d: float, p: float, depth: float = 1.0) -> float:
    """Area of an ISO 68-1 external thread's section across the axis, by quadrature: the
    radius at angle a is the basic profile (crest P/8 at d/2, root P/4 at d1/2, straight
    flanks) at axial offset P a / 2 pi; ``depth`` scales the ridge above the minor radius."""
    h = np.sqrt(3) / 2 * p
    r_min = d / 2 - 5 / 8 * h
    r_max = r_min + depth * 5 / 8 * h
    u = (np.arange(200_000) + 0.5) / 200_000 * p  # axial offset over one pitch
    w = np.abs(u - p / 2)  # distance from the root middle
    r = np.where(
        w <= p / 8,
        r_min,
        np.where(w >= p / 2 - p / 16, r_max, r_min + (w - p / 8) / (5 * p / 16) * (r_max - r_min)),
    )
    return float(np.pi * np.mean(r * r))


def test_fastener_bolt_volume_is_head_plus_thread_and_the_nut_fits():
    d, p, length, c = 8.0, 1.25, 20.0, 0.1  # the defaults, restated
    s, k = 13.0, 5.3  # ISO 4017 M8
    bolt = built("fastener")
    head = 3 * np.sqrt(3) / 2 * (s / np.sqrt(3)) ** 2 * k
    rod = _iso_section_area(d - 2 * c, p) * length  # the run-out and the chamfer remove a little
    assert bolt.volume == pytest.approx(head + rod, rel=0.02)
    assert bolt.volume < head + rod
    nut = dqcad.build_model(GALLERY / "fastener.py", {"part": "nut"})
    (nut_body,) = nut.bodies.values()
    screwed = nut_body.moved(dqcad.translate(0, 0, -length + 8 * p))
    with pytest.raises(dqcad.GeometryError, match="empty"):
        (bolt & screwed).mesh()


def test_cable_clip_volume_against_a_rasterised_section():
    cable, wall, width, opening, tab = 8.0, 2.0, 10.0, 6.0, 12.0  # defaults
    r = cable / 2 + wall
    h = 0.01
    x, y = np.meshgrid(np.arange(-r, r + tab, h) + h / 2, np.arange(-r, r, h) + h / 2)
    rho = np.hypot(x, y)
    ring = (rho <= r) & (rho >= cable / 2) & ~((np.abs(x) < opening / 2) & (y > 0))
    plate = (x >= 0) & (x <= r + tab) & (y <= -r + wall)
    area = float(np.count_nonzero(ring | plate)) * h * h
    perimeter = 2 * np.pi * (r + cable / 2) + 2 * tab  # rough: for the 0.5 mm chamfers
    sink = (6.72 - 3.4) / 2
    hole = np.pi * ((1.7**2) * (wall - sink) + sink / 3 * (1.7**2 + 1.7 * 3.36 + 3.36**2))
    expected = area * width - 2 * perimeter * 0.5**2 / 2 - hole
    assert built("cable_clip").volume == pytest.approx(expected, rel=0.01)


def test_morph_handle_passes_through_its_feet_and_grip():
    span, height, grip = 96.0, 30.0, 20.0  # defaults
    body = built("morph_handle")
    lo, hi = body.bounding_box
    assert hi[1] - lo[1] == pytest.approx(grip, abs=1e-6)  # the flat section is reached
    v = body.triangles()[0]
    for x0 in (0.0, span):
        foot = v[(np.abs(v[:, 2]) < 1e-9) & (np.abs(v[:, 0] - x0) < 7)]
        rho = np.hypot(foot[:, 0] - x0, foot[:, 1])
        assert rho.max() == pytest.approx(6.0, abs=1e-6)  # the foot circle, centred on the pose
        assert rho.min() == pytest.approx((4 - 5 / 4 * np.sqrt(3) / 2 * 0.7) / 2 + 0.1, abs=1e-2)
    middle = v[np.abs(v[:, 0] - span / 2) < 0.3]
    assert middle[:, 2].max() == pytest.approx(height + 4, abs=0.02)


def test_duct_ends_are_its_profiles():
    width, depth, hose, wall = 60.0, 40.0, 40.0, 2.0  # defaults
    body = built("duct")
    v, f = body.triangles()
    tri = v[f]
    flat = np.all(np.abs(tri[:, :, 2]) < 1e-9, axis=1)
    cross = np.cross(tri[flat, 1] - tri[flat, 0], tri[flat, 2] - tri[flat, 0])
    outer = width * depth - (4 - np.pi) * 25
    inner = (width - 2 * wall) * (depth - 2 * wall) - (4 - np.pi) * 9
    assert 0.5 * np.linalg.norm(cross, axis=1).sum() == pytest.approx(outer - inner, rel=2e-3)
    lo, hi = body.bounding_box
    assert (lo[0], lo[1], lo[2]) == pytest.approx((-width / 2, -depth / 2, 0.0))
    # the far end: the 45-degree turn about the line y-parallel through (80, 0, 40), 30 mm on
    a = np.radians(45.0)
    normal = np.array([np.sin(a), 0.0, np.cos(a)])
    centre = (
        np.array([80.0, 0.0, 40.0]) + 30.0 * normal - 80.0 * np.array([np.cos(a), 0, -np.sin(a)])
    )
    far = np.all(np.abs((tri - centre) @ normal) < 1e-6, axis=1)
    cross = np.cross(tri[far, 1] - tri[far, 0], tri[far, 2] - tri[far, 0])
    ring = np.pi * ((hose / 2) ** 2 - (hose / 2 - wall) ** 2)
    assert 0.5 * np.linalg.norm(cross, axis=1).sum() == pytest.approx(ring, rel=5e-3)  # polygons
