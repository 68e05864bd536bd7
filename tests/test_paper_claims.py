"""The paper's claims, checked numerically on the gallery's figure nets and on random nets."""

from __future__ import annotations

import importlib.util
import sys
from math import comb
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import nnls
from scipy.spatial import Delaunay
from scipy.spatial.transform import Rotation, Slerp

import dqcad
from dqcad import DualQuaternion, bezier_curve, bezier_surface

GALLERY = Path(__file__).resolve().parents[1] / "gallery"
METHODS = ("lerp", "dlb", "sclerp")


def load_gallery(name: str):
    """Import a gallery script by file name (its folder on sys.path for the shared helpers)."""
    if str(GALLERY) not in sys.path:
        sys.path.insert(0, str(GALLERY))
    spec = importlib.util.spec_from_file_location(f"gallery_{name}", GALLERY / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def bernstein(points: np.ndarray, t: np.ndarray) -> np.ndarray:
    n = len(points) - 1
    basis = np.stack([comb(n, i) * t**i * (1 - t) ** (n - i) for i in range(n + 1)], axis=1)
    return basis @ points


def hull_distance(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Distance of each point (k, 3) to the convex hull of ``vertices`` (n, 3).

    Non-negative least squares over convex weights; the sum-to-one row is weighted heavily.
    Works for degenerate (coplanar, collinear) hulls where Delaunay does not.
    """
    weight = 1e4 * max(1.0, float(np.abs(vertices).max()))
    a = np.vstack([vertices.T, weight * np.ones(len(vertices))])
    out = []
    for p in points:
        lam, _ = nnls(a, np.r_[p, weight])
        out.append(np.linalg.norm(vertices.T @ lam - p))
    return np.array(out)


def origins(frames: DualQuaternion) -> np.ndarray:
    return np.asarray(frames.as_matrix())[..., :3, 3]


T = np.linspace(0.0, 1.0, 41)


# ---- figure 2: identical orientations ---------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=25, deadline=None)
@given(n=st.integers(2, 7), seed=st.integers(0, 2**32 - 1))
def test_identical_orientations_give_the_position_bezier_inside_the_hull(method, n, seed):
    rng = np.random.default_rng(seed)
    positions = rng.normal(size=(n, 3)) * 10.0
    shared = Rotation.random(random_state=rng)
    control = DualQuaternion.from_scipy(Rotation.concatenate([shared] * n), positions)
    curve = bezier_curve(control, T, method=method)
    path = origins(curve)
    np.testing.assert_allclose(path, bernstein(positions, T), atol=1e-9 * 10)
    assert hull_distance(path, positions).max() < 1e-6
    # and the orientation stays the shared one all along
    rotations = Rotation.from_matrix(np.asarray(curve.as_matrix())[:, :3, :3])
    assert (rotations * shared.inv()).magnitude().max() < 1e-9


@pytest.mark.parametrize("method", METHODS)
def test_figure2_frames_stay_in_the_hull(method):
    fig2 = load_gallery("paper_fig2_identical")
    for positions in (fig2.QUADRATIC_POSITIONS, fig2.CUBIC_POSITIONS):
        path = origins(bezier_curve(fig2.control_frames(positions), T, method=method))
        np.testing.assert_allclose(path, bernstein(positions, T), atol=1e-9)
        assert hull_distance(path, positions).max() < 1e-6
    tetra = Delaunay(fig2.CUBIC_POSITIONS)
    cubic = origins(bezier_curve(fig2.control_frames(fig2.CUBIC_POSITIONS), T[1:-1], method))
    assert (tetra.find_simplex(cubic, tol=1e-9) >= 0).all()


# ---- figure 3: rotated control frames ---------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_rotated_quadratic_leaves_the_plane_of_its_control_positions(method):
    fig3 = load_gallery("paper_fig3_rotated")
    positions = fig3.QUADRATIC_POSITIONS
    assert np.allclose(positions[:, 2], 0.0)  # the hull is a triangle in z = 0
    path = origins(bezier_curve(fig3.quadratic(), T, method=method))
    # endpoints interpolate, the middle lifts well out of the triangle
    np.testing.assert_allclose(path[[0, -1]], positions[[0, -1]], atol=1e-9)
    assert np.abs(path[:, 2]).max() > 0.5
    assert hull_distance(path, positions).max() > 0.5


@pytest.mark.parametrize("method", METHODS)
def test_rotated_cubic_leaves_the_hull_tetrahedron(method):
    fig3 = load_gallery("paper_fig3_rotated")
    positions = fig3.CUBIC_POSITIONS
    path = origins(bezier_curve(fig3.cubic(), T, method=method))
    outside = Delaunay(positions).find_simplex(path, tol=1e-9) < 0
    assert outside.sum() >= 5
    assert hull_distance(path, positions).max() > 0.5


def test_same_positions_different_orientations_move_the_curve():
    fig2 = load_gallery("paper_fig2_identical")
    fig3 = load_gallery("paper_fig3_rotated")
    assert np.array_equal(fig2.CUBIC_POSITIONS, fig3.CUBIC_POSITIONS)
    plain = origins(bezier_curve(fig2.control_frames(fig2.CUBIC_POSITIONS), T))
    turned = origins(bezier_curve(fig3.cubic(), T))
    assert np.linalg.norm(plain - turned, axis=1).max() > 1.0


# ---- figure 4: unified curve against position Bézier + orientation SLERP ---------------------


def slerp_de_casteljau(rotations: Rotation, t: float) -> Rotation:
    """SLERP De Casteljau with scipy's two-key Slerp at every step (an independent oracle)."""
    level = list(rotations)
    while len(level) > 1:
        level = [
            Slerp([0.0, 1.0], Rotation.concatenate([a, b]))(t)
            for a, b in zip(level[:-1], level[1:], strict=True)
        ]
    return level[0]


@pytest.mark.parametrize("which", ["control_frames", "two_frames"])
def test_unified_curve_has_the_slerp_orientations_but_not_the_bezier_positions(which):
    fig4 = load_gallery("paper_fig4_unified")
    control = getattr(fig4, which)()
    matrices = np.asarray(control.as_matrix())
    rotations = Rotation.from_matrix(matrices[:, :3, :3])
    curve = bezier_curve(control, T, method="sclerp")
    got = Rotation.from_matrix(np.asarray(curve.as_matrix())[:, :3, :3])
    expected = Rotation.concatenate([slerp_de_casteljau(rotations, float(t)) for t in T])
    assert (got * expected.inv()).magnitude().max() < 1e-9
    gap = np.linalg.norm(origins(curve) - bernstein(matrices[:, :3, 3], T), axis=1)
    assert gap[[0, -1]].max() < 1e-9
    assert gap.max() > 1.0
    # the figure's separate construction is what it claims to be
    positions, quaternions = fig4.separate_curve(control, T)
    np.testing.assert_allclose(positions, bernstein(matrices[:, :3, 3], T), atol=1e-12)
    separate = Rotation.from_quat(quaternions[:, [1, 2, 3, 0]])
    assert (separate * expected.inv()).magnitude().max() < 1e-9


def test_two_frame_unified_curve_is_the_circular_arc_a_line_cannot_follow():
    fig4 = load_gallery("paper_fig4_unified")
    chord = float(np.linalg.norm(np.diff(fig4.TWO_POSITIONS, axis=0)))
    angle = np.radians(fig4.TWO_EULER[1, 1])
    assert np.allclose(fig4.TWO_EULER[:, [0, 2]], 0.0)  # a turn about y, chord along x
    path = origins(bezier_curve(fig4.two_frames(), T))
    # rotation about y with a chord perpendicular to y: a planar arc of radius c / (2 sin(a/2))
    radius = chord / (2 * np.sin(angle / 2))
    sagitta = radius * (1 - np.cos(angle / 2))
    # the arc subtends the turn angle (< 180 degrees): the centre lies across the chord
    bulge = np.sign(path[len(T) // 2, 2])
    centre = np.array([chord / 2, 0.0, -bulge * radius * np.cos(angle / 2)])
    np.testing.assert_allclose(np.linalg.norm(path - centre, axis=1), radius, atol=1e-9)
    np.testing.assert_allclose(np.abs(path[:, 2]).max(), sagitta, atol=1e-3)
    # the separate construction's 2 position points only span the chord
    assert fig4.bezier_fit_error(path, T, 1) > 0.5 * sagitta
    assert fig4.bezier_fit_error(path, T, 8) < 1e-3
    # the README's figure: a position Bézier needs degree 5 to follow the arc within 0.01 mm
    assert fig4.bezier_fit_error(path, T, 4) > 0.01 > fig4.bezier_fit_error(path, T, 5)


# ---- figure 5: 3x3 nets -----------------------------------------------------------------------


def tensor_bernstein(net: np.ndarray, u: np.ndarray) -> np.ndarray:
    m = net.shape[0] - 1
    basis = np.stack([comb(m, i) * u**i * (1 - u) ** (m - i) for i in range(m + 1)], axis=1)
    return np.einsum("ai,bj,ijk->abk", basis, basis, net)


U = np.linspace(0.0, 1.0, 15)


@pytest.mark.parametrize("method", METHODS)
def test_flat_net_is_the_flat_square_and_moved_net_is_the_position_surface(method):
    fig5 = load_gallery("paper_fig5_net")
    nets = fig5.nets()
    flat = origins(bezier_surface(nets["flat"], U, U, method=method))
    assert np.abs(flat[..., 2]).max() < 1e-9
    square = fig5.flat_positions().reshape(-1, 3)
    assert hull_distance(flat.reshape(-1, 3), square).max() < 1e-6
    moved = origins(bezier_surface(nets["positions moved"], U, U, method=method))
    positions = origins(nets["positions moved"])
    np.testing.assert_allclose(moved, tensor_bernstein(positions, U), atol=1e-9)


@pytest.mark.parametrize("method", METHODS)
def test_turning_only_orientations_changes_the_surface(method):
    fig5 = load_gallery("paper_fig5_net")
    nets = fig5.nets()
    turned = nets["orientations turned"]
    np.testing.assert_allclose(origins(turned), fig5.flat_positions(), atol=1e-12)
    surface = origins(bezier_surface(turned, U, U, method=method))
    flat = origins(bezier_surface(nets["flat"], U, U, method=method))
    assert np.abs(surface[..., 2]).max() > 0.5  # the plane z = 0 holds every control position
    assert np.linalg.norm(surface - flat, axis=-1).max() > 0.5
    boundary = np.r_[surface[0], surface[-1], surface[:, 0], surface[:, -1]]
    assert hull_distance(boundary, fig5.flat_positions().reshape(-1, 3)).max() > 0.1


def _grid_area(points: np.ndarray) -> float:
    a = points[1:, 1:] - points[:-1, :-1]
    b = points[:-1, 1:] - points[1:, :-1]
    return 0.5 * float(np.linalg.norm(np.cross(a, b), axis=-1).sum())


@pytest.mark.parametrize("name", ["flat", "positions moved", "orientations turned"])
def test_thickened_nets_are_solid_plates_of_area_times_thickness(name):
    trimesh = pytest.importorskip("trimesh")
    fig5 = load_gallery("paper_fig5_net")
    net = fig5.nets()[name]
    body = fig5.solid(net)
    vertices, faces = body.triangles()
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    # independent estimate: mid-surface area from a much finer sampling times the thickness
    fine = origins(fig5.surface(net, samples=161))
    expected = _grid_area(fine) * fig5.THICKNESS
    if name == "flat":
        assert expected == pytest.approx((2 * fig5.SPACING) ** 2 * fig5.THICKNESS, rel=1e-9)
    assert mesh.volume == pytest.approx(expected, rel=0.01)
    assert body.volume == pytest.approx(mesh.volume, rel=1e-6)
    assert isinstance(body, dqcad.Body)
