"""Sweeps through given frames (batches and matrices): closed-form volumes, validity, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad.bodies import Sweep
from dqcad.errors import GeometryError, InputError

DQ = dqcad.DualQuaternion
TOL = dqcad.get_tolerance().chordal


def straight(length: float, k: int = 2) -> np.ndarray:
    m = np.tile(np.eye(4), (k, 1, 1))
    m[:, 2, 3] = np.linspace(0.0, length, k)
    return m


def ring_frames(radius: float, k: int) -> np.ndarray:
    """k frames around the Z axis at ``radius``, X radial, Z along the circle's tangent."""
    phi = np.linspace(0.0, 2 * np.pi, k, endpoint=False)
    c, s = np.cos(phi), np.sin(phi)
    m = np.zeros((k, 4, 4))
    m[:, :3, 0] = np.column_stack([c, s, 0 * c])
    m[:, :3, 1] = (0.0, 0.0, -1.0)
    m[:, :3, 2] = np.column_stack([-s, c, 0 * c])
    m[:, :3, 3] = np.column_stack([radius * c, radius * s, 0 * c])
    m[:, 3, 3] = 1.0
    return m


def square(half: float) -> np.ndarray:
    return np.array([[-half, -half], [half, -half], [half, half], [-half, half]])


def test_straight_sweep_of_circle(valid_solid, ngon_area):
    r, length = 2.0, 10.0
    body = dqcad.sweep(dqcad.circle(r), straight(length))
    valid_solid(body)
    n = body.segments_used[0]
    assert body.volume == pytest.approx(ngon_area(n, r) * length, rel=1e-9)
    assert 0 < math.pi * r * r * length - body.volume <= 2 * math.pi * r * TOL * length
    assert isinstance(body, Sweep)
    assert body.samples_used == 2
    assert "grid" not in repr(body) and len(repr(body)) < 2000
    info = body.info()
    assert info["samples"] == 2 and info["segments"] == [n]


@pytest.mark.parametrize("kind", ["matrices", "dq", "dq_array"])
def test_path_kinds_agree(kind, valid_solid):
    m = straight(5.0, 4)
    path = {"matrices": m, "dq": DQ.from_matrix(m), "dq_array": np.asarray(DQ.from_matrix(m))}[kind]
    body = dqcad.sweep(square(1.0), path)
    valid_solid(body)
    assert body.volume == pytest.approx(4.0 * 5.0, rel=1e-12)


def test_profile_with_hole_and_clockwise_input(valid_solid):
    outer = square(2.0)[::-1]  # clockwise on purpose: orientation is fixed on input
    hole = square(1.0)
    body = dqcad.sweep([outer, hole], straight(3.0))
    valid_solid(body)
    assert body.volume == pytest.approx((16 - 4) * 3.0, rel=1e-12)
    ann = dqcad.sweep(dqcad.annulus(3, 2), straight(4.0))
    valid_solid(ann)
    assert ann.volume == pytest.approx(math.pi * (9 - 4) * 4.0, rel=2 * TOL / 2)


def test_closed_ring_is_a_torus(valid_solid):
    big, r, k = 10.0, 1.5, 400
    body = dqcad.sweep(dqcad.circle(r), ring_frames(big, k), closed=True)
    mesh = valid_solid(body)
    assert mesh.euler_number == 0  # a torus: genus 1, no caps, no seam
    exact = 2 * math.pi**2 * big * r * r
    bound = 2 * TOL / r + (2 * math.pi / k) ** 2
    assert abs(body.volume - exact) / exact <= bound
    # Repeating the first frame at the end changes nothing: the join has no seam.
    m = ring_frames(big, k)
    again = dqcad.sweep(dqcad.circle(r), np.concatenate([m, m[:1]]), closed=True)
    assert again.samples_used == k
    assert again.volume == pytest.approx(body.volume, rel=1e-12)


def helix_frames(radius, turns, rise):
    """Start frame on the helix with Z along its tangent, and the screwed end frame."""
    theta = 2 * np.pi * turns
    tangent = np.array([0.0, radius * theta, rise])
    tangent /= np.linalg.norm(tangent)
    a = np.eye(4)
    a[:3, 0] = (1, 0, 0)
    a[:3, 2] = tangent
    a[:3, 1] = np.cross(tangent, (1, 0, 0))
    a[:3, 3] = (radius, 0, 0)
    start = DQ.from_matrix(a)
    screw = DQ.from_translation((0, 0, rise)) * DQ.from_axis_angle((0, 0, 1), theta)
    return start, screw * start


def test_two_frame_sclerp_helix_volume(valid_solid, ngon_area):
    # ScLERP takes the shorter screw, so two frames span less than half a turn.
    radius, turns, rise, r = 10.0, 0.4, 8.0, 1.0
    a, b = helix_frames(radius, turns, rise)
    frames = dqcad.sclerp(a, b, np.linspace(0, 1, 600))
    body = dqcad.sweep(dqcad.circle(r), frames)
    valid_solid(body)
    length = math.hypot(2 * math.pi * radius * turns, rise)
    n = body.segments_used[0]
    # The polygonal path is a chord of the helix: its length deficit is tiny with 600 frames.
    assert body.volume == pytest.approx(ngon_area(n, r) * length, rel=1e-4)
    assert abs(body.volume - math.pi * r * r * length) <= 2 * math.pi * r * TOL * length * 1.01


def test_general_sweep_volume_is_area_times_flux(valid_solid):
    # Frames whose Z does not follow the path: V = A * integral of c'(t) . z(t) dt.
    a = DQ.identity()
    b = DQ.from_translation((3.0, 1.0, 12.0)) * DQ.from_axis_angle((1, 1, 0), 0.5)
    t = np.linspace(0, 1, 400)
    body = dqcad.sweep(square(1.0), dqcad.sclerp(a, b, t))
    valid_solid(body)
    dense = np.linspace(0, 1, 20001)
    f = dqcad.sclerp(a, b, dense)
    c = f.translation
    z = f.as_rotation_matrix()[:, :, 2]
    dc = np.gradient(c, dense, axis=0)
    integrand = np.einsum("ki,ki->k", dc, z)
    flux = float(np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(dense)))
    assert body.volume == pytest.approx(4.0 * flux, rel=1e-4)


def test_frames_pointing_backwards_still_make_a_solid(valid_solid):
    m = straight(-6.0, 3)
    body = dqcad.sweep(square(1.0), m)
    valid_solid(body)
    assert body.volume == pytest.approx(24.0, rel=1e-12)
    assert body.section_grid().orientation == -1


def test_align_tangent_turns_frames_onto_the_path(valid_solid):
    m = np.tile(np.eye(4), (5, 1, 1))
    m[:, 0, 3] = np.linspace(0, 8, 5)  # identity frames moving along X: Z is not the tangent
    with pytest.raises(GeometryError, match="do not move the section out of its plane"):
        dqcad.sweep(square(1.0), m)
    body = dqcad.sweep(square(1.0), m, align="tangent")
    valid_solid(body)
    assert body.volume == pytest.approx(4.0 * 8.0, rel=1e-12)
    z = body.section_grid().matrices[:, :3, 2]
    np.testing.assert_allclose(z, np.tile([1.0, 0, 0], (5, 1)), atol=1e-12)
    # Backwards Z: the half turn is about the frame's own X axis.
    back = straight(-4.0, 3)
    flipped = dqcad.sweep(square(1.0), back, align="tangent").section_grid()
    np.testing.assert_allclose(flipped.matrices[:, :3, 2], np.tile([0, 0, -1.0], (3, 1)))
    np.testing.assert_allclose(flipped.matrices[:, :3, 0], np.tile([1.0, 0, 0], (3, 1)))


def test_scale_tapers_to_an_exact_frustum(valid_solid):
    s0, s1, length = 1.0, 0.5, 6.0
    body = dqcad.sweep(square(1.0), straight(length, 7), scale=np.linspace(s0, s1, 7))
    valid_solid(body)
    assert body.volume == pytest.approx(4.0 * length * (s0 * s0 + s0 * s1 + s1 * s1) / 3, rel=1e-12)
    two = dqcad.sweep(square(1.0), straight(length), scale=(2.0, 0.5))
    assert two.volume == pytest.approx(4.0 * length, rel=1e-12)
    fn = dqcad.sweep(square(1.0), straight(length, 7), scale=lambda t: 1.0 - 0.5 * t)
    assert fn.volume == pytest.approx(body.volume, rel=1e-12)


def test_segments_override_and_section_grid():
    body = dqcad.sweep(dqcad.circle(3.0), straight(2.0), segments=17)
    assert body.segments_used == (17,)
    g = body.section_grid()
    assert g.loops[0].shape == (2, 17, 3)
    assert g.local[0].shape == (2, 17, 2)
    assert g.edge_index[0].shape == (17,)
    assert not g.closed_path
    np.testing.assert_allclose(g.start_frame, np.eye(4))
    np.testing.assert_allclose(g.end_frame, straight(2.0)[1])
    assert g.frames.shape == (2,)
    rect = dqcad.sweep(dqcad.rect(4, 2), straight(1.0)).section_grid()
    assert sorted(set(rect.edge_index[0].tolist())) == [0, 1, 2, 3]
    # A finer tolerance resamples the profile.
    fine = body.section_grid(0.001)
    assert fine.loops[0].shape[1] == 17  # segments= is kept
    coarse = dqcad.sweep(dqcad.circle(3.0), straight(2.0))
    assert coarse.section_grid(0.001).loops[0].shape[1] > coarse.segments_used[0]


def test_fold_is_caught_with_the_parameter_range():
    # A quarter bend of radius 2 with a section of radius 5: the inside of the bend folds.
    a = DQ.identity()
    pivot = np.array([0.0, 2.0, 0.0])
    b = (
        DQ.from_translation(pivot)
        * DQ.from_axis_angle((1, 0, 0), -math.pi / 2)
        * DQ.from_translation(-pivot)
    )
    frames = dqcad.sclerp(a, b, np.linspace(0, 1, 30))
    with pytest.raises(GeometryError, match=r"folds over itself for path parameter t in \[") as e:
        dqcad.sweep(dqcad.circle(5.0), frames)
    assert "smaller section" in str(e.value)
    assert "radius of 2" in str(e.value)
    # The same bend with a section smaller than the radius is fine.
    dqcad.sweep(dqcad.circle(1.5), frames).mesh()


@pytest.mark.parametrize(
    ("profile", "path", "kwargs", "error", "match"),
    [
        (square(1), straight(1)[:1], {}, GeometryError, "at least 2 frames"),
        (square(1), straight(0.0), {}, GeometryError, "zero-length path"),
        (square(1), straight(1, 3)[[0, 0, 1, 2]], {}, GeometryError, "coincident consecutive"),
        ([[0, 0], [1, 0]], straight(1), {}, GeometryError, "at least 3 points"),
        ([[0, 0], [1, 0], [2, 0]], straight(1), {}, GeometryError, "zero area"),
        ([[0, 0], [1, np.nan], [2, 0]], straight(1), {}, InputError, "finite"),
        (square(1), np.where(straight(1) == 1, np.nan, straight(1)), {}, InputError, "finite"),
        (square(1), straight(1) * 2, {}, InputError, "rigid"),
        (square(1), np.zeros((3, 3)), {}, InputError, "shape"),
        (square(1), "path", {}, InputError, "FrameCurve"),
        ("square", straight(1), {}, InputError, "Profile"),
        (square(1), straight(1), {"samples": 10}, InputError, "samples= applies"),
        (square(1), straight(1), {"align": "normal"}, InputError, "align="),
        (square(1), straight(1), {"segments": 2}, InputError, "segments"),
        (square(1), straight(1), {"scale": -1.0}, InputError, "positive finite scale"),
        (square(1), straight(1), {"scale": [1, 2, 3]}, InputError, "scale as"),
        (square(1), straight(1), {"closed": True}, GeometryError, "at least 3"),
        (square(1), straight(1), {"closed": "yes"}, InputError, "closed=True, False or None"),
        (square(1), straight(1), {"tolerance": 0}, InputError, "tolerance"),
    ],
)
def test_bad_sweeps(profile, path, kwargs, error, match):
    with pytest.raises(error, match=match):
        dqcad.sweep(profile, path, **kwargs)


def test_revolve_about_an_axis_in_the_profile_plane(valid_solid, ngon_area):
    # Profile points on the axis do not move (J = 0 there): allowed, it is a revolve.
    k = 96
    ang = np.linspace(0, 2 * np.pi, k, endpoint=False)
    m = np.zeros((k, 4, 4))
    m[:, 3, 3] = 1.0
    m[:, :3, 1] = (0.0, 0.0, 1.0)
    m[:, :3, 2] = np.column_stack([-np.sin(ang), np.cos(ang), 0 * ang])
    m[:, :3, 0] = np.cross(m[:, :3, 1], m[:, :3, 2])
    disc = dqcad.sweep([[0, 0], [5, 0], [5, 2], [0, 2]], m, closed=True)
    mesh = valid_solid(disc)
    assert mesh.euler_number == 2
    assert disc.volume == pytest.approx(ngon_area(k, 5.0) * 2.0, rel=1e-9)


def helix_path(pitch, turns=3, radius=10.0, k=600):
    """Sampled helix frames, Z along the tangent (a spring's centre line)."""
    t = np.linspace(0, 1, k)
    ang = 2 * np.pi * turns * t
    c, s = np.cos(ang), np.sin(ang)
    w = 2 * np.pi * turns
    tangent = np.column_stack([-radius * w * s, radius * w * c, np.full(k, pitch * turns)])
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    m = np.zeros((k, 4, 4))
    m[:, 3, 3] = 1.0
    m[:, :3, 0] = np.column_stack([c, s, 0 * c])
    m[:, :3, 2] = tangent
    m[:, :3, 1] = np.cross(tangent, m[:, :3, 0])
    m[:, :3, 3] = np.column_stack([radius * c, radius * s, pitch * turns * t])
    return m


def test_spring_coils_must_not_touch(valid_solid):
    valid_solid(dqcad.sweep(dqcad.circle(1.0), helix_path(2.3)))
    with pytest.raises(GeometryError, match="runs into itself") as e:
        dqcad.sweep(dqcad.circle(1.0), helix_path(1.8))
    assert "pitch larger" in str(e.value) and "t = " in str(e.value)


def test_self_crossing_closed_path_is_caught():
    # A figure eight in the XY plane, swept with a section thicker than nothing: it crosses.
    k = 400
    u = np.linspace(0, 2 * np.pi, k, endpoint=False)
    pos = np.column_stack([20 * np.sin(u), 10 * np.sin(2 * u), 0 * u])
    tangent = np.column_stack([20 * np.cos(u), 20 * np.cos(2 * u), 0 * u])
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    m = np.zeros((k, 4, 4))
    m[:, 3, 3] = 1.0
    m[:, :3, 2] = tangent
    m[:, :3, 1] = (0.0, 0.0, 1.0)
    m[:, :3, 0] = np.cross(m[:, :3, 1], tangent)
    m[:, :3, 3] = pos
    with pytest.raises(GeometryError, match="runs into itself"):
        dqcad.sweep(dqcad.circle(1.0), m, closed=True)


def test_u_turn_wider_than_the_section_is_fine(valid_solid):
    # Up a leg, half a turn of radius 3, back down: legs 6 apart, the section reaches 2.5.
    pivot = np.array([3.0, 0.0, 0.0])
    half_turn = (
        DQ.from_translation(pivot)
        * DQ.from_axis_angle((0, 1, 0), math.pi * 0.999)
        * DQ.from_translation(-pivot)
    )
    leg = straight(20.0, 3)
    leg[:, 2, 3] -= 20.0
    bend = dqcad.sclerp(DQ.identity(), half_turn, np.linspace(0, 1, 60)).as_matrix()
    back = bend[-1] @ straight(20.0, 3)
    path = np.concatenate([leg[:-1], bend, back[1:]])
    body = dqcad.sweep(dqcad.circle(2.5), path)
    valid_solid(body)
    assert body.bounding_box[1][0] == pytest.approx(8.5, abs=0.1)  # 0.1% short of a half turn


@pytest.mark.parametrize(
    ("profile", "match"),
    [
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "shape"),
        ([["a", "b"], ["c", "d"], ["e", "f"]], "profile points"),
        (42, "Profile"),
        ([square(1), [["a", "b"]]], "profile points"),
    ],
)
def test_bad_raw_profiles(profile, match):
    with pytest.raises(InputError, match=match):
        dqcad.sweep(profile, straight(1))


def test_bad_scale_and_tangent_inputs():
    with pytest.raises(InputError, match="numbers for the scale"):
        dqcad.sweep(square(1), straight(1), scale="big")
    spin = DQ.from_axis_angle((1, 0, 0), np.linspace(0, 1, 5)).as_matrix()
    with pytest.raises(GeometryError, match="needs the path to move"):
        dqcad.sweep(square(1), spin, align="tangent")


def test_bad_samples_for_a_curve():
    curve = dqcad.FrameCurve([DQ.identity(), DQ.from_translation((0, 0, 5))])
    for samples in (1, True, 2.5):
        with pytest.raises(InputError, match="samples >= 2"):
            dqcad.sweep(square(1), curve, samples=samples)


def test_tolerance_object_sets_both_tolerances():
    coarse = dqcad.sweep(dqcad.circle(3.0), straight(2.0), tolerance=dqcad.Tolerance(0.5, 30.0))
    assert coarse.tolerance == dqcad.Tolerance(0.5, 30.0)
    assert coarse.info()["angular_tolerance"] == 30.0
    assert coarse.segments_used[0] < dqcad.sweep(dqcad.circle(3.0), straight(2.0)).segments_used[0]


def test_a_batch_returning_to_its_first_frame_is_joined(valid_solid):
    m = ring_frames(10.0, 60)
    loop = np.concatenate([m, m[:1]])
    body = dqcad.sweep(dqcad.circle(1.0), loop)
    mesh = valid_solid(body)
    assert body.section_grid().closed_path and mesh.euler_number == 0
    # closed=False keeps it open on purpose: then its two caps meet, and that is caught.
    with pytest.raises(GeometryError, match="runs into itself"):
        dqcad.sweep(dqcad.circle(1.0), loop, closed=False)


def test_single_frame_path_is_a_clear_error():
    # One frame has no length: a DqcadError naming it, not an IndexError from inside.
    for one in (dqcad.frame((0, 0, 0)), np.eye(4), np.asarray(dqcad.frame((0, 0, 0)))):
        with pytest.raises(GeometryError, match="got a single frame"):
            dqcad.sweep(dqcad.circle(1), one)


def test_path_as_a_list_mixing_frames_and_matrices(valid_solid):
    # As FrameCurve and dqcad.frames take it: DualQuaternions and (4, 4) matrices in one list.
    path = [dqcad.frame((0, 0, 0)), straight(10.0)[1]]
    body = dqcad.sweep(square(1.0), path)
    valid_solid(body)
    assert body.volume == pytest.approx(4.0 * 10.0, rel=1e-12)
    with pytest.raises(InputError, match="control frame 1"):
        dqcad.sweep(square(1.0), [dqcad.frame((0, 0, 0)), "up"])
