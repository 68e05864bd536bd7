"""dqcad.parts against the ISO tables, measured on the meshes (values typed from the standards)."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
import trimesh

import dqcad
import dqcad.parts.iso
import dqcad.parts.springs
import dqcad.parts.threads

# ISO 724 basic dimensions (mm): d, P, d2 (pitch), d1 (minor), as printed in the standard.
ISO_724 = [
    ("M3", 3.0, 0.5, 2.675, 2.459),
    ("M4", 4.0, 0.7, 3.545, 3.242),
    ("M5", 5.0, 0.8, 4.480, 4.134),
    ("M6", 6.0, 1.0, 5.350, 4.917),
    ("M8", 8.0, 1.25, 7.188, 6.647),
    ("M8x1", 8.0, 1.0, 7.350, 6.917),
    ("M10", 10.0, 1.5, 9.026, 8.376),
    ("M12", 12.0, 1.75, 10.863, 10.106),
    ("M16", 16.0, 2.0, 14.701, 13.835),
    ("M20", 20.0, 2.5, 18.376, 17.294),
    ("M24", 24.0, 3.0, 22.051, 20.752),
]

# ISO 4017 (s, k) and ISO 4032 (s, m), nominal, mm.
ISO_4017 = {
    "M3": (5.5, 2.0),
    "M5": (8.0, 3.5),
    "M8": (13.0, 5.3),
    "M12": (18.0, 7.5),
    "M16": (24.0, 10.0),
    "M24": (36.0, 15.0),
}
ISO_4032 = {
    "M3": (5.5, 2.4),
    "M5": (8.0, 4.7),
    "M8": (13.0, 6.8),
    "M12": (18.0, 10.8),
    "M16": (24.0, 14.8),
    "M24": (36.0, 21.5),
}


def _watertight(body):
    v, f = body.triangles()
    mesh = trimesh.Trimesh(v, f, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    return mesh


def _crossings(mesh, radius, z_range):
    """z where the half-plane y = 0, x > 0 meets the surface at distance ``radius`` from the
    axis (the thread's axial profile, cut by trimesh)."""
    segs = trimesh.intersections.mesh_plane(mesh, [0, 1, 0], [0, 0, 0])
    segs = segs[(segs[:, :, 0] > 0).all(axis=1)]
    x0, x1 = segs[:, 0, 0], segs[:, 1, 0]
    hit = (x0 - radius) * (x1 - radius) < 0
    s = (radius - x0[hit]) / (x1[hit] - x0[hit])
    z = segs[hit, 0, 2] + s * (segs[hit, 1, 2] - segs[hit, 0, 2])
    z = np.sort(z[(z > z_range[0]) & (z < z_range[1])])
    return z


@pytest.mark.parametrize(("name", "d", "p", "d2", "d1"), ISO_724)
def test_thread_diameters_match_iso_724(name, d, p, d2, d1):
    length = 6 * p
    rod = dqcad.parts.thread(name, length=length, tolerance=0.002)
    mesh = _watertight(rod)
    v = np.asarray(mesh.vertices)
    middle = v[(v[:, 2] > 1.5 * p) & (v[:, 2] < length - 1.5 * p)]
    rho = np.hypot(middle[:, 0], middle[:, 1])
    assert 2 * rho.max() == pytest.approx(d, abs=2e-3)  # crest on the major diameter
    assert 2 * rho.min() == pytest.approx(d1, abs=2e-3)  # root on the minor diameter
    # At the pitch diameter ridge and groove are equally wide: every crossing P/2 apart.
    z = _crossings(mesh, d2 / 2, (1.5 * p, length - 1.5 * p))
    assert len(z) >= 6
    np.testing.assert_allclose(np.diff(z), p / 2, atol=0.01 * p)
    # Crest flat P/8 and root flat P/4 (ISO 68-1), cut a little inside the major diameter and
    # outside the minor one (beyond the chords' sag), where 30-degree flanks widen them by
    # 2 eps tan 30.
    eps = 0.01
    widen = 2 * eps * math.tan(math.radians(30))
    crest = np.diff(_crossings(mesh, d / 2 - eps, (1.5 * p, length - 1.5 * p)))
    root = np.diff(_crossings(mesh, d1 / 2 + eps, (1.5 * p, length - 1.5 * p)))
    np.testing.assert_allclose(
        crest[::2] if crest[0] < crest[1] else crest[1::2], p / 8 + widen, atol=0.01 * p
    )
    gaps = root[::2] if root[0] > root[1] else root[1::2]  # material across the root flat
    np.testing.assert_allclose(gaps, p - (p / 4 + widen), atol=0.01 * p)


def test_thread_runout_clearance_and_internal():
    p = 1.25
    rod = dqcad.parts.thread("M8", length=10, clearance=0.1)
    v = rod.triangles()[0]
    rho = np.hypot(v[:, 0], v[:, 1])
    assert 2 * rho.max() == pytest.approx(8 - 0.2, abs=2e-3)
    ends = rho[(v[:, 2] < 1e-9) | (v[:, 2] > 10 - 1e-9)]
    assert ends.max() == pytest.approx(6.647 / 2 - 0.1, abs=2e-3)  # run-out to the minor circle
    tap = dqcad.parts.thread("M8", length=10, clearance=0.1, internal=True)
    v = tap.triangles()[0]
    rho = np.hypot(v[:, 0], v[:, 1])
    assert 2 * rho.max() == pytest.approx(8 + 0.2, abs=2e-3)
    top = rho[v[:, 2] > 10 - 1e-9]
    assert top.max() == pytest.approx(4.1, abs=2e-3)  # no run-out on a tapped hole
    assert rod.volume < tap.volume
    assert p == dqcad.parts.thread_spec("M8").pitch


@pytest.mark.parametrize("name", sorted(ISO_4017))
def test_bolt_head_matches_iso_4017(name):
    s, k = ISO_4017[name]
    bolt = dqcad.parts.bolt(name, length=12)
    _watertight(bolt)
    lo, hi = bolt.bounding_box
    assert hi[1] - lo[1] == pytest.approx(s, abs=1e-9)  # across flats
    assert hi[0] - lo[0] == pytest.approx(2 * s / math.sqrt(3), abs=1e-9)  # across corners
    assert hi[2] == pytest.approx(k, abs=1e-9)
    assert lo[2] == pytest.approx(-12, abs=1e-9)


@pytest.mark.parametrize("name", sorted(ISO_4032))
def test_nut_matches_iso_4032(name):
    s, m = ISO_4032[name]
    nut = dqcad.parts.nut(name, tolerance=0.002)
    mesh = _watertight(nut)
    lo, hi = nut.bounding_box
    assert hi[1] - lo[1] == pytest.approx(s, abs=1e-9)
    assert hi[2] - lo[2] == pytest.approx(m, abs=1e-9)
    d = dqcad.parts.thread_spec(name)
    v = np.asarray(mesh.vertices)
    inside = v[(v[:, 2] > 0.25 * m) & (v[:, 2] < 0.75 * m)]  # away from the cut end faces
    rho = np.hypot(inside[:, 0], inside[:, 1])
    assert 2 * rho.min() == pytest.approx(d.d1, abs=2e-3)  # the tapped hole's minor diameter
    assert 2 * rho.max() == pytest.approx(d.d, abs=2e-3)  # its root on the major diameter


def test_bolt_and_nut_fit_in_phase_and_collide_out_of_phase():
    clearance = 0.1
    bolt = dqcad.parts.bolt("M8", length=20, clearance=clearance)
    # The bolt's thread starts at z = -20, the nut's tapped hole one pitch below the nut: a nut
    # raised by a whole number of pitches from -20 + 1.25 meets the thread in phase.
    fit = dqcad.parts.nut("M8", clearance=clearance).moved(dqcad.translate(0, 0, -20 + 1.25 * 6))
    with pytest.raises(dqcad.GeometryError, match="empty"):
        (bolt & fit).mesh()  # they do not overlap at all
    off = dqcad.parts.nut("M8", clearance=clearance).moved(dqcad.translate(0, 0, -20 + 1.25 * 6.5))
    assert (bolt & off).volume > 10.0


def _helix_length(radius, pitches):
    """Centre-line length of helix pieces: (turns, pitch) each, sqrt((2 pi R)^2 + p^2) per turn."""
    return sum(t * math.hypot(2 * math.pi * radius, p) for t, p in pitches)


def test_open_spring_volume_and_size():
    wire, od, turns, pitch = 1.0, 12.0, 6, 3.0
    s = dqcad.parts.spring(wire, od, turns, ends="open", pitch=pitch, tolerance=0.002)
    _watertight(s)
    length = _helix_length((od - wire) / 2, [(turns, pitch)])
    assert s.volume == pytest.approx(math.pi * wire**2 / 4 * length, rel=2e-3)
    lo, hi = s.bounding_box
    assert hi[0] - lo[0] == pytest.approx(od, abs=5e-3)


def test_closed_and_ground_springs_stand_on_their_ends():
    wire, od, turns, pitch = 1.0, 12.0, 5, 3.0
    closed = dqcad.parts.spring(wire, od, turns, ends="closed", pitch=pitch)
    ground = dqcad.parts.spring(wire, od, turns, ends="ground", pitch=pitch)
    _watertight(closed)
    mesh = _watertight(ground)
    # ground ends are flat: a wide patch of the mesh lies in z = 0 and in the top plane
    v = np.asarray(mesh.vertices)
    lo, hi = ground.bounding_box
    assert lo[2] == pytest.approx(0, abs=1e-9)
    bottom = v[np.abs(v[:, 2]) < 1e-9]
    angles = np.unwrap(np.sort(np.arctan2(bottom[:, 1], bottom[:, 0])))
    assert np.ptp(angles) > math.radians(60)
    # closed end coils nearly touch (pitch 1.05 wire): the spring is shorter than an open one
    # with as many coils at the working pitch
    free = closed.bounding_box[1][2] - closed.bounding_box[0][2]
    assert free < (turns + 2) * pitch
    assert ground.volume < closed.volume


@pytest.mark.parametrize(
    ("call", "kind", "match"),
    [
        (lambda: dqcad.parts.thread("M9"), dqcad.InputError, "ISO metric size"),
        (lambda: dqcad.parts.thread("M8x0.5"), dqcad.InputError, "pitch"),
        (lambda: dqcad.parts.thread("8mm"), dqcad.InputError, "M8"),
        (lambda: dqcad.parts.thread("M8", length=-1), dqcad.InputError, "length"),
        (lambda: dqcad.parts.thread("M8", clearance=1), dqcad.InputError, "clearance"),
        (lambda: dqcad.parts.thread("M8", length=2, runout=2), dqcad.GeometryError, "run-outs"),
        (lambda: dqcad.parts.bolt("M7"), dqcad.InputError, "ISO 4017"),
        (lambda: dqcad.parts.bolt("M8", head="socket"), dqcad.InputError, "hex"),
        (lambda: dqcad.parts.nut("M7"), dqcad.InputError, "ISO 4032"),
        (lambda: dqcad.parts.spring(1, 12, 5, ends="square"), dqcad.InputError, "ends"),
        (lambda: dqcad.parts.spring(1, 12, 5, pitch=0.9), dqcad.GeometryError, "pitch"),
        (lambda: dqcad.parts.spring(2, 5, 5), dqcad.GeometryError, "3 wire"),
        (lambda: dqcad.parts.spring(0, 5, 5), dqcad.InputError, "wire"),
    ],
)
def test_bad_input_is_refused(call, kind, match):
    with pytest.raises(kind, match=match):
        call()


def test_thread_step_is_valid_and_matches_the_mesh(tmp_path):
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    from OCP.STEPControl import STEPControl_Reader

    rod = dqcad.parts.thread("M3", length=3)
    rod.export(tmp_path / "m3.step")
    reader = STEPControl_Reader()
    reader.ReadFile(str(tmp_path / "m3.step"))
    reader.TransferRoots()
    shape = reader.OneShape()
    assert BRepCheck_Analyzer(shape).IsValid()
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    assert props.Mass() == pytest.approx(rod.volume, rel=1e-2)


@pytest.mark.parametrize("module", [dqcad.parts.iso, dqcad.parts.threads, dqcad.parts.springs])
def test_doctests(module):
    assert doctest.testmod(module).failed == 0


@pytest.mark.parametrize("text", ["m8", " M8x1.25 ", "m8X1.25", "M 8 x 1.25", "\tm8 × 1.25\n"])
def test_designations_in_either_case_and_with_spaces(text):
    assert dqcad.parts.thread_spec(text) == dqcad.parts.ThreadSpec(8.0, 1.25)
    lo, hi = dqcad.parts.bolt(text, length=6).bounding_box
    assert hi[1] - lo[1] == pytest.approx(13.0)  # ISO 4017 M8 across flats


@pytest.mark.parametrize("text", ["mm8", "M8x", "x1.25", "M8 1.25", "M8x1.25x1"])
def test_malformed_designations_are_refused(text):
    with pytest.raises(dqcad.InputError, match="M8"):
        dqcad.parts.thread_spec(text)
