"""Headless rendering: z-buffer coverage against closed-form projections, triads, PNG output."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from PIL import Image

import dqcad
from dqcad.errors import InputError
from dqcad.render import (
    VIEWS,
    FrameSet,
    collect_frame_sets,
    render,
    render_body,
    save_png,
    view_basis,
)


def background_mask(image: np.ndarray) -> np.ndarray:
    """Pixels that still show the light grey-blue background gradient."""
    img = image.astype(int)
    grey = (np.abs(img[..., 0] - img[..., 1]) < 12) & (np.abs(img[..., 1] - img[..., 2]) < 20)
    return grey & (img.min(axis=-1) > 205)


def coloured(image: np.ndarray, channel: int) -> int:
    """Number of pixels where one channel clearly dominates (a triad axis colour)."""
    img = image.astype(int)
    others = [c for c in range(3) if c != channel]
    return int(((img[..., channel] - img[..., others].max(axis=-1)) > 60).sum())


@pytest.mark.parametrize("view", sorted(VIEWS))
def test_view_bases_are_right_handed_orthonormal(view):
    right, up, forward = view_basis(view)
    basis = np.stack([right, up, -forward])
    assert np.allclose(basis @ basis.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(basis) == pytest.approx(1.0)


def test_named_views_look_from_where_their_name_says():
    assert np.allclose(view_basis("top")[2], [0, 0, -1])
    assert np.allclose(view_basis("front")[2], [0, 1, 0])
    assert np.allclose(view_basis("right")[2], [-1, 0, 0])
    assert np.allclose(view_basis("front")[0], [1, 0, 0])  # x to the right, z up
    assert np.allclose(view_basis("front")[1], [0, 0, 1])
    az_el = view_basis("-90,0")[2]  # azimuth -90 deg: from -Y, i.e. the front view
    assert np.allclose(az_el, view_basis("front")[2], atol=1e-12)
    assert np.allclose(view_basis("0,90")[2], [0, 0, -1], atol=1e-12)


def test_top_view_of_a_box_covers_its_projected_area():
    box = trimesh.creation.box((20.0, 10.0, 5.0))
    image = render(box.vertices, box.faces, size=(400, 400), view="top", edges=False)
    assert image.shape == (400, 400, 3) and image.dtype == np.uint8
    covered = ~background_mask(image)
    # the fit maps the larger extent (20 mm) to 90 % of 400 px: 360 x 180 px
    assert covered.sum() == pytest.approx(360 * 180, rel=0.02)
    rows, cols = np.nonzero(covered)
    assert cols.max() - cols.min() + 1 == pytest.approx(360, abs=2)
    assert rows.max() - rows.min() + 1 == pytest.approx(180, abs=2)


def test_sphere_silhouette_is_a_disc():
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=5.0)
    image = render(sphere.vertices, sphere.faces, size=(300, 300), view="30,20")
    covered = ~background_mask(image)
    radius_px = 0.45 * 300
    assert covered.sum() == pytest.approx(np.pi * radius_px**2, rel=0.03)
    # shading varies across the sphere (not a flat fill)
    assert image[covered].std(axis=0).max() > 10


def test_nearer_surface_wins_the_depth_test():
    near = trimesh.creation.box((4.0, 4.0, 1.0))
    near.apply_translation((0, 0, 3))
    far = trimesh.creation.box((10.0, 10.0, 1.0))
    mesh = trimesh.util.concatenate([far, near])
    # mesh colour only depends on the normal, so tell the boxes apart by flipping the far
    # box's faces: back faces render in the warning red of open meshes
    faces = mesh.faces.copy()
    faces[: len(far.faces)] = faces[: len(far.faces)][:, ::-1]
    image = render(mesh.vertices, faces, size=(200, 200), view="top", edges=False)
    centre = image[100, 100].astype(int)
    corner = image[30, 30].astype(int)
    assert corner[0] - corner[2] > 60  # the reversed far box shows red
    assert centre[2] > centre[0]  # the near box on top is the blue-grey solid colour


def test_frames_draw_red_green_blue_triads():
    box = trimesh.creation.box((10.0, 10.0, 10.0))
    plain = render(box.vertices, box.faces, size=(300, 300))
    control = np.tile(np.eye(4), (3, 1, 1))
    control[:, :3, 3] = [[8, 0, 8], [0, 8, 8], [-8, -8, 8]]
    samples = np.tile(np.eye(4), (20, 1, 1))
    samples[:, 0, 3] = np.linspace(-8, 8, 20)
    drawn = render(
        box.vertices, box.faces, size=(300, 300), frame_sets=[FrameSet(control, samples)]
    )
    for channel in range(3):
        assert coloured(drawn, channel) > coloured(plain, channel) + 50


def test_frames_alone_render_without_a_mesh():
    control = np.tile(np.eye(4), (2, 1, 1))
    control[1, :3, 3] = (10, 0, 0)
    image = render(np.zeros((0, 3)), np.zeros((0, 3), int), frame_sets=[FrameSet(control, control)])
    assert coloured(image, 0) > 50


def test_png_round_trip_through_pillow(tmp_path):
    box = trimesh.creation.box((3.0, 4.0, 5.0))
    image = render(box.vertices, box.faces, size="320x200")
    save_png(image, tmp_path / "box.png")
    with Image.open(tmp_path / "box.png") as png:
        assert png.size == (320, 200) and png.mode == "RGB"
        assert np.array_equal(np.asarray(png), image)
    assert not list(tmp_path.glob(".*"))  # no temporary file left behind


def test_save_png_refuses_a_missing_directory(tmp_path):
    with pytest.raises(dqcad.ExportError, match="does not exist"):
        save_png(np.zeros((4, 4, 3), np.uint8), tmp_path / "nowhere" / "x.png")


@pytest.mark.parametrize(
    ("kwargs", "expected"),
    [
        ({"size": "big"}, "expected an image size like 800x600"),
        ({"size": (10, 10)}, "within 16..8192"),
        ({"size": (100,)}, "expected an image size"),
        ({"view": "sideways"}, "expected a view among iso"),
        ({"view": "10,95"}, "elevation within"),
        ({"supersample": 9}, "supersample within 1..4"),
    ],
)
def test_bad_render_arguments(kwargs, expected):
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    with pytest.raises(InputError, match=expected):
        render(box.vertices, box.faces, **kwargs)


def test_bad_meshes_are_refused():
    with pytest.raises(InputError, match=r"vertices with shape \(n, 3\)"):
        render(np.zeros((4, 2)), np.zeros((1, 3), int))
    with pytest.raises(InputError, match=r"faces with shape \(m, 3\)"):
        render(np.zeros((4, 3)), np.zeros((1, 4), int))
    with pytest.raises(InputError, match="face indices"):
        render(np.zeros((4, 3)), np.array([[0, 1, 7]]))
    with pytest.raises(InputError, match="finite"):
        render(np.full((3, 3), np.nan), np.array([[0, 1, 2]]))
    with pytest.raises(InputError, match="nothing to render"):
        render(np.zeros((0, 3)), np.zeros((0, 3), int))


def _curve():
    return dqcad.FrameCurve(
        [
            dqcad.frame((0, 0, 0)),
            dqcad.frame((0, 0, 10), rotate=(0, 45, 0)),
            dqcad.frame((10, 0, 20), rotate=(0, 90, 0)),
        ]
    )


def test_collect_frame_sets_finds_the_sweep_path_and_its_samples():
    curve = _curve()
    body = dqcad.sweep(dqcad.circle(1.0), curve)
    (found,) = collect_frame_sets(body)
    assert np.allclose(found.control, curve.control.as_matrix())
    assert len(found.samples) == body.samples_used >= 3
    # the sampled frames lie on the curve: they are the curve's own evaluation at their t
    assert np.allclose(found.samples, curve.evaluate(body.grid.t).as_matrix(), atol=1e-9)


def test_collect_frame_sets_composes_placements_and_walks_csg():
    curve = _curve()
    swept = dqcad.sweep(dqcad.circle(1.0), curve)
    shift = np.eye(4)
    shift[:3, 3] = (100, 0, 0)
    body = swept.moved(shift) + dqcad.box(3) - swept
    sets = collect_frame_sets(body)
    assert len(sets) == 2
    expected = curve.control.as_matrix()
    assert np.allclose(sets[0].control, shift @ expected)
    assert np.allclose(sets[1].control, expected)
    assert collect_frame_sets(dqcad.box(2)) == []


def test_render_body_with_frames_shows_triads():
    body = dqcad.sweep(dqcad.rect(2.0, 2.0), _curve())
    plain = render_body(body, size=(240, 240), view="front")
    framed = render_body(body, frames=True, size=(240, 240), view="front")
    assert coloured(framed, 0) > coloured(plain, 0) + 30
    assert (~background_mask(plain)).sum() > 0.03 * 240 * 240


def test_collect_frame_sets_of_a_loft_and_a_thickened_net():
    frames = dqcad.frames([dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, 8), rotate=(0, 0, 30))])
    lofted = dqcad.loft([dqcad.rect(4.0, 4.0), dqcad.circle(2.0)], frames)
    (found,) = collect_frame_sets(lofted)
    assert np.allclose(found.control, frames.as_matrix())

    rows = []
    for z in (0.0, 5.0, 10.0):
        rows.append([dqcad.frame((x, 0.0, z), rotate=(90.0, 0.0, 0.0)) for x in (0.0, 5.0, 10.0)])
    net = dqcad.FrameNet(rows)
    sheet = dqcad.thicken(net, 1.0)
    (found,) = collect_frame_sets(sheet)
    assert found.shape == (3, 3)
    assert np.allclose(found.control, net.control.as_matrix().reshape(-1, 4, 4))
    assert 0 < len(found.samples) <= 81  # an even sub-grid of the sampled net
    image = render_body(sheet, frames=True, size=(200, 200), view="front")
    assert coloured(image, 0) > 20  # x axes (red) lie in the picture plane of the front view


def test_a_sweep_along_a_frame_batch_has_samples_but_no_control_frames():
    batch = dqcad.frames([dqcad.frame((0, 0, z)) for z in np.linspace(0, 10, 30)])
    (found,) = collect_frame_sets(dqcad.sweep(dqcad.circle(1.0), batch))
    assert len(found.control) == 0
    assert np.allclose(found.samples, batch.as_matrix())


def test_frames_hidden_inside_the_solid_are_faint():
    box = trimesh.creation.box((10.0, 10.0, 10.0))
    inside = np.eye(4)[None]
    outside = inside.copy()
    outside[0, :3, 3] = (0, 0, 5.5)  # just above the top face
    empty = np.zeros((0, 4, 4))
    hidden = render(box.vertices, box.faces, size=(300, 300), frame_sets=[FrameSet(inside, empty)])
    shown = render(box.vertices, box.faces, size=(300, 300), frame_sets=[FrameSet(outside, empty)])

    def red_excess(image):
        img = image.astype(int)
        return img[..., 0] - img[..., 1:].max(axis=-1)

    assert red_excess(shown).max() > 150  # full colour
    assert 10 < red_excess(hidden).max() < 120  # faint, not gone
