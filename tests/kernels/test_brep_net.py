"""Exact rational faces of LERP frame nets thickened along the frames' Z: numbers, faces, STEP.

Judges: dqcad's own evaluation of the net (normalised frames, not the rational form), a volume
by Gauss quadrature of that evaluation, OCCT's checks on the STEP read back, and FreeCAD's.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import dqcad
from dqcad.kernels import brep_net
from dqcad.kernels import brep_rational as rational

WALL = 1.2


def vase_grid(rows: int = 14, columns: int = 24, twist: float = 0.6, base: int = 4) -> list:
    """A hexagonal vase 100 mm tall whose rows turn by ``twist`` degrees per mm of height.

    The first ``base`` rows share their frames but for their height, so the first span of the
    cubic net is a vertical prism on row 0 (the floor's volume then has a closed form); above
    it each row is a hexagon (corners 30-38 mm out) turned with the height.
    """
    grid = []
    for i in range(rows):
        h = 100.0 * i / (rows - 1)
        shape_h = 0.0 if i < base else h
        radius = 30.0 + 8.0 * math.sin(math.pi * shape_h / 100.0)
        row = []
        for j in range(columns):
            theta = 360.0 * j / columns
            sector = math.radians((theta % 60.0) - 30.0)
            rho = radius * math.cos(math.radians(30.0)) / math.cos(sector)
            frame = dqcad.frame((rho, 0.0, h), rotate=(90.0, 0.0, 90.0))
            row.append(dqcad.rotate_z(theta + twist * shape_h) * frame)
        grid.append(row)
    return grid


def vase_net(**options) -> dqcad.FrameNet:
    return dqcad.FrameNet(vase_grid(**options), method="lerp", kind="bspline", closed=(False, True))


def plate_net() -> dqcad.FrameNet:
    """An open 4 x 5 Bézier net, bent and twisted (frames turned about X and Y)."""
    grid = [
        [
            dqcad.frame((12.0 * i, 10.0 * j, 3.0 * math.sin(i + j)), rotate=(6.0 * j, -5.0 * i, 0))
            for j in range(5)
        ]
        for i in range(4)
    ]
    return dqcad.FrameNet(grid, method="lerp")


def torus_net() -> dqcad.FrameNet:
    """A net closed both ways: a torus of radii 30 and 8, frames' Z along the tube's normal."""
    grid = []
    for i in range(8):
        a = 360.0 * i / 8
        row = []
        for j in range(6):
            b = 360.0 * j / 6
            tube = dqcad.frame((0.0, 0.0, 0.0), rotate=(0.0, -b, 0.0))
            local = dqcad.frame((30.0, 0.0, 0.0)) * tube * dqcad.frame((0.0, 0.0, 8.0))
            row.append(dqcad.rotate_z(a) * local)
        grid.append(row)
    return dqcad.FrameNet(grid, method="lerp", kind="bspline", closed=(True, True), degree=2)


def expected_poles(net: dqcad.FrameNet) -> tuple[int, int]:
    """The formula: degree 2n; interior knots n + 1 (uniform B-spline); clamped or periodic."""
    counts = []
    for count, n, closed in zip(net.shape, net.degree, net.closed, strict=True):
        if net.kind == "bezier":
            counts.append(2 * n + 1)
        elif closed:
            counts.append(count * (n + 1))  # count spans, each knot of multiplicity n + 1
        else:
            spans = count - n
            counts.append(2 * n + 1 + (spans - 1) * (n + 1))
    return counts[0], counts[1]


NETS = {"vase": vase_net, "plate": plate_net, "torus": torus_net}


@pytest.mark.parametrize("name", sorted(NETS))
def test_rational_net_reproduces_the_net_with_the_formulas_poles(name):
    net = NETS[name]()
    form = brep_net.rational_net(net, WALL)
    assert form is not None
    assert form.weights.shape == expected_poles(net)
    assert form.u.degree == 2 * net.degree[0] and form.v.degree == 2 * net.degree[1]
    assert np.all(form.weights > 0.0)
    # Against dqcad's own (normalised) frames, at parameters the solve never saw.
    rng = np.random.default_rng(3)
    u, v = np.sort(rng.uniform(0, 1, 37)), np.sort(rng.uniform(0, 1, 41))
    frames = np.asarray(net.evaluate(u, v).as_matrix())
    for height in (0.0, -WALL, 2.5):
        exact = frames[..., :3, 3] + height * frames[..., :3, 2]
        assert np.abs(form.evaluate(u, v, height) - exact).max() < 1e-9


def test_sclerp_nets_are_not_called_rational():
    grid = vase_grid(rows=5, columns=8)
    assert brep_net.rational_net(dqcad.FrameNet(grid, kind="bspline", closed=(False, True))) is None


def test_a_wrong_sign_in_the_pose_map_is_refused_by_the_residual(monkeypatch):
    """Planted bug: the translation read with D P instead of D conj(P); the check catches it."""
    real = rational.homogeneous_pose

    def planted(q):
        matrix, weight = real(q)
        p, d = q[..., :4], q[..., 4:]
        matrix = matrix.copy()
        matrix[..., :, 3] = 2.0 * rational._qmul(d, p)[..., 1:]
        return matrix, weight

    monkeypatch.setattr(rational, "homogeneous_pose", planted)
    assert brep_net.rational_net(vase_net(rows=6, columns=12), WALL) is None


# -- the solid and its STEP ------------------------------------------------------------------
def gauss(breaks: np.ndarray, order: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on every span between ``breaks``."""
    x, w = np.polynomial.legendre.leggauss(order)
    a, b = breaks[:-1, None], breaks[1:, None]
    return (0.5 * (a + b) + 0.5 * (b - a) * x).ravel(), (0.5 * (b - a) * w).ravel()


def net_breaks(count: int, degree: int, kind: str, closed: bool) -> np.ndarray:
    """The distinct knots of one direction of a net with uniform knots, on [0, 1]."""
    if kind == "bezier":
        return np.array([0.0, 1.0])
    return np.linspace(0.0, 1.0, (count if closed else count - degree) + 1)


def quadrature_volume(net: dqcad.FrameNet, low: float, high: float, floor: bool = True) -> float:
    """Volume of the wall {origin + h Z : low <= h <= high} plus the floor, by quadrature.

    The map (u, v, h) -> o + h z has Jacobian ((o_u + h z_u) x (o_v + h z_v)) . z, quadratic in
    h, integrated exactly in h and by Gauss-Legendre per knot span in u and v; derivatives are
    central differences of dqcad's normalised frames.  The floor (the vase's first span is a
    vertical prism) adds ``WALL`` times the area inside the inside sheet's start ring.
    """
    (m, n), (du, dv), (cu, cv) = net.shape, net.degree, net.closed
    u, wu = gauss(net_breaks(m, du, net.kind, cu))
    v, wv = gauss(net_breaks(n, dv, net.kind, cv))
    step = 1e-6

    def frames(uu, vv):
        matrices = np.asarray(net.evaluate(uu, vv).as_matrix())
        return matrices[..., :3, 3], matrices[..., :3, 2]

    o, z = frames(u, v)
    o_u = (frames(u + step, v)[0] - frames(u - step, v)[0]) / (2 * step)
    z_u = (frames(u + step, v)[1] - frames(u - step, v)[1]) / (2 * step)
    o_v = (frames(u, v + step)[0] - frames(u, v - step)[0]) / (2 * step)
    z_v = (frames(u, v + step)[1] - frames(u, v - step)[1]) / (2 * step)

    def dot(a, b):
        return np.einsum("...i,...i->...", a, b)

    c0 = dot(np.cross(o_u, o_v), z)
    c1 = dot(np.cross(o_u, z_v) + np.cross(z_u, o_v), z)
    c2 = dot(np.cross(z_u, z_v), z)
    per_h = c0 * (high - low) + c1 * (high**2 - low**2) / 2 + c2 * (high**3 - low**3) / 3
    wall = abs(float(wu @ per_h @ wv))
    if not floor:
        return wall
    # The inside sheet's start ring (h = low for side="in"): area by the shoelace integral.
    o0, z0 = frames(np.array([0.0]), v)
    o0_v = (frames(np.array([0.0]), v + step)[0] - frames(np.array([0.0]), v - step)[0]) / (
        2 * step
    )
    z0_v = (frames(np.array([0.0]), v + step)[1] - frames(np.array([0.0]), v - step)[1]) / (
        2 * step
    )
    ring, tangent = (o0 + low * z0)[0], (o0_v + low * z0_v)[0]
    area = abs(0.5 * float(wv @ (ring[:, 0] * tangent[:, 1] - ring[:, 1] * tangent[:, 0])))
    return wall + WALL * area


@pytest.fixture(scope="module")
def vase_step(tmp_path_factory):
    pytest.importorskip("OCP")
    net = vase_net()
    body = dqcad.thicken(net, WALL, side="in", bottom=True, along="z")
    path = tmp_path_factory.mktemp("exact_vase") / "vase.step"
    body.export(path)
    return net, body, path


def test_exact_vase_is_one_valid_closed_solid_of_exact_faces(vase_step):
    from dqcad.kernels import brep_occ

    from .occ_checks import precise_volume, read_one_solid

    net, body, path = vase_step
    shape, solid = read_one_solid(path)
    assert brep_occ.is_closed(solid)
    # Outside sheet, inside sheet (bounded by its cut), rim, two floor planes: 5 faces.
    assert len(brep_occ.subshapes(shape, "face")) == 5
    expected = quadrature_volume(net, -WALL, 0.0)
    assert precise_volume(solid) == pytest.approx(expected, rel=1e-7)
    # The mesh of the same node agrees within its chordal tolerance.
    assert body.volume == pytest.approx(expected, rel=2e-3)


def test_exact_vase_faces_hold_dqcads_points_and_the_formulas_poles(vase_step):
    from OCP.BRep import BRep_Tool
    from OCP.GeomAbs import GeomAbs_SurfaceType

    from dqcad.kernels import brep_occ

    from .occ_checks import projection_gap

    net, _, path = vase_step
    shape = brep_occ.read_step_file(path)
    rng = np.random.default_rng(5)
    # Above the floor (u > first span) both sheets are there; below it only the outside.
    u, v = rng.uniform(0.1, 1.0, 12), rng.uniform(0.0, 1.0, 12)
    frames = np.asarray(net.evaluate(u, v).as_matrix())
    picks = frames[np.arange(12), np.arange(12)]
    points = np.concatenate([picks[:, :3, 3], picks[:, :3, 3] - WALL * picks[:, :3, 2]])
    assert projection_gap(shape, points) < 1e-7
    rows, columns = expected_poles(net)
    splines = []
    for face in brep_occ.subshapes(shape, "face"):
        surface = BRep_Tool.Surface_s(face)
        if surface.DynamicType().Name() == "Geom_BSplineSurface":
            splines.append(surface)
    sheets = [s for s in splines if s.UDegree() == 6 and s.VDegree() == 6]
    assert len(sheets) == 2
    for sheet in sheets:
        assert (sheet.NbUPoles(), sheet.NbVPoles()) == (rows, columns)
        assert sheet.IsVPeriodic() and sheet.IsURational()
    del GeomAbs_SurfaceType


def test_wrong_weights_put_the_face_off_dqcads_points():
    """Planted bug for the judge: the same poles with unit weights miss the points by far."""
    pytest.importorskip("OCP")
    from dqcad.kernels import brep_occ

    from .occ_checks import projection_gap

    net = vase_net(rows=6, columns=12)
    form = brep_net.rational_net(net, WALL)
    poles, weights = form.sheet(0.0)
    u = v = np.array([0.3, 0.55, 0.8])
    frames = np.asarray(net.evaluate(u, v).as_matrix())[..., :3, 3].reshape(-1, 3)
    right = brep_occ.face_of_surface(brep_occ.rational_surface(poles, weights, form.u, form.v))
    wrong = brep_occ.face_of_surface(
        brep_occ.rational_surface(poles, np.ones_like(weights), form.u, form.v)
    )
    assert projection_gap(right, frames) < 1e-7
    assert projection_gap(wrong, frames) > 1e-3


@pytest.mark.parametrize("name", ["plate", "torus"])
def test_exact_plates_and_closed_shells_are_valid(tmp_path, name):
    pytest.importorskip("OCP")
    from .occ_checks import precise_volume, read_one_solid

    net = NETS[name]()
    body = dqcad.thicken(net, 1.0, along="z")
    path = tmp_path / f"{name}.step"
    body.export(path)
    shape, _ = read_one_solid(path)
    expected = quadrature_volume(net, -0.5, 0.5, floor=False)
    assert precise_volume(shape) == pytest.approx(expected, rel=1e-7)
    assert body.sampled is None  # the exact STEP did not sample the net for a mesh
    assert body.volume == pytest.approx(expected, rel=5e-3)
    assert body.sampled is body.grid


def test_the_step_header_and_info_call_every_face_exact(vase_step, capsys):
    from dqcad.cli import main

    _, body, path = vase_step
    text = path.read_text(encoding="utf-8", errors="replace")[:4000]
    assert "exact_faces=5 fitted_faces=0" in text
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert re.search(r"faces exact\s+5, fitted 0 \(max deviation", out), out


def test_along_z_changes_the_mesh_offset_and_is_refused_when_misspelled():
    net = vase_net(rows=6, columns=12)
    normal = dqcad.thicken(net, WALL, side="in")
    along = dqcad.thicken(net, WALL, side="in", along="z")
    frames = along.grid.matrices
    assert np.allclose(along.grid.inner, along.grid.points - WALL * frames[..., :3, 2])
    assert not np.allclose(normal.grid.inner, along.grid.inner)
    with pytest.raises(dqcad.InputError, match="along='normal' or 'z'"):
        dqcad.thicken(net, WALL, along="Z")


@pytest.mark.parametrize(("degree", "mult"), [(3, 1), (3, 3), (6, 4), (4, 2), (6, 6)])
def test_periodic_knot_axis_numbers_its_poles_as_occt_does(degree, mult):
    """Each basis function of a periodic axis against OCCT's curve with that one pole set."""
    pytest.importorskip("OCP")
    from OCP.Geom import Geom_BSplineCurve
    from OCP.gp import gp_Pnt

    from dqcad.kernels import brep_occ

    spans = 5
    axis = rational.KnotAxis(
        degree, np.linspace(0, 1, spans + 1), np.full(spans + 1, mult), periodic=True
    )
    count = axis.pole_count
    assert count == mult * spans
    x = np.linspace(0.0, 1.0, 23)
    ours = axis.basis(x)
    for j in range(count):
        poles = brep_occ.collections().Array1_gp_Pnt(1, count)
        for i in range(count):
            poles.SetValue(i + 1, gp_Pnt(float(i == j), 0.0, 0.0))
        curve = Geom_BSplineCurve(
            poles,
            brep_occ._real_array(axis.knots),
            brep_occ._int_array(axis.multiplicities),
            degree,
            True,
        )
        theirs = [curve.Value(float(t)).X() for t in x]
        assert np.abs(ours[:, j] - theirs).max() < 1e-12


def test_a_floor_on_a_tilted_start_is_refused_naming_the_node_and_the_fix():
    """A start ring 3 mm out of plane (0.12 mm allowed): a clear error and no file."""
    pytest.importorskip("OCP")
    grid = vase_grid(rows=6, columns=12)
    grid[0] = [dqcad.frame((0.0, 0.0, 3.0 * (j % 2))) * f for j, f in enumerate(grid[0])]
    net = dqcad.FrameNet(grid, method="lerp", kind="bspline", closed=(False, True))
    body = dqcad.thicken(net, WALL, side="in", bottom=True, along="z")
    from dqcad.kernels import brep

    with pytest.raises(dqcad.GeometryError, match="planar rim.*start the net on a plane"):
        brep.shape_of(body)


def test_a_start_slightly_out_of_plane_is_cut_just_above_its_highest_point(tmp_path):
    """0.05 mm up and down (0.12 mm allowed): both sheets cut by planes, all faces exact."""
    pytest.importorskip("OCP")
    from dqcad.kernels import brep_occ

    from .occ_checks import read_one_solid

    grid = vase_grid(rows=8, columns=12)
    grid[0] = [dqcad.frame((0.0, 0.0, 0.05 * (j % 2))) * f for j, f in enumerate(grid[0])]
    net = dqcad.FrameNet(grid, method="lerp", kind="bspline", closed=(False, True))
    body = dqcad.thicken(net, WALL, side="in", bottom=True, along="z")
    path = tmp_path / "tilted.step"
    body.export(path)
    shape, _ = read_one_solid(path)
    assert brep_occ.volume_of(shape) == pytest.approx(body.volume, rel=2e-3)
    header = path.read_text(encoding="utf-8", errors="replace")[:4000]
    assert "exact_faces=5 fitted_faces=0 max_deviation_mm=0.0012" in header


def test_a_varying_wall_along_z_is_exact_of_degree_3n(tmp_path):
    """Thickness blended like the frames: sheets of bidegree (3 n_u, 3 n_v); quadrature volume."""
    pytest.importorskip("OCP")
    from OCP.BRep import BRep_Tool
    from OCP.BRepCheck import BRepCheck_Analyzer

    from dqcad.kernels import brep_occ

    from .occ_checks import argument_faults, precise_volume

    base = plate_net()
    thickness = [[0.6 + 0.2 * i + 0.1 * j for j in range(5)] for i in range(4)]
    net = dqcad.FrameNet(base.control, method="lerp", attributes={"thickness": thickness})
    body = dqcad.thicken(net, None, along="z")
    path = tmp_path / "varying.step"
    body.export(path)
    shape = brep_occ.read_step_file(path)
    assert BRepCheck_Analyzer(shape).IsValid() and not argument_faults(shape)
    degrees = {
        (BRep_Tool.Surface_s(f).UDegree(), BRep_Tool.Surface_s(f).VDegree())
        for f in brep_occ.subshapes(shape, "face")
    }
    assert (9, 12) in degrees  # 3 x (3, 4) for the 4 x 5 Bezier net
    # Quadrature of |det(X_u, X_v, X_f)| for X = o + f h z, f in [-1/2, 1/2], on dqcad's frames.
    u, wu = gauss(np.array([0.0, 1.0]), 12)
    v, wv = gauss(np.array([0.0, 1.0]), 12)
    f, wf = gauss(np.array([-0.5, 0.5]), 3)
    step = 1e-6

    def points(uu, vv, ff):
        m = np.asarray(net.evaluate(uu, vv).as_matrix())
        h = np.asarray(net.attribute("thickness", uu, vv))
        return (
            m[..., None, :3, 3]
            + (ff[None, None, :, None] * h[..., None, None]) * m[..., None, :3, 2]
        )

    x_u = (points(u + step, v, f) - points(u - step, v, f)) / (2 * step)
    x_v = (points(u, v + step, f) - points(u, v - step, f)) / (2 * step)
    x_f = (points(u, v, f + step) - points(u, v, f - step)) / (2 * step)
    det = np.abs(np.einsum("...i,...i->...", np.cross(x_u, x_v), x_f))
    expected = float(np.einsum("u,v,f,uvf->", wu, wv, wf, det))
    assert precise_volume(shape) == pytest.approx(expected, rel=1e-7)
    assert body.volume == pytest.approx(expected, rel=5e-3)


def test_a_degree_one_net_is_left_to_the_fit_instead_of_c0_faces():
    """Degree 1 across: the exact sheets would be C0 inside, so the fitted path takes it."""
    grid = vase_grid(rows=6, columns=12)
    net = dqcad.FrameNet(grid, method="lerp", kind="bspline", closed=(False, True), degree=(1, 3))
    form = brep_net.rational_net(net, WALL)
    assert form is not None and form.u.degree == 2
    assert brep_net._has_c0_knots(form.u) and not brep_net._has_c0_knots(form.v)
    assert brep_net.exact_thicken(dqcad.thicken(net, WALL, side="in", along="z")) is None


@pytest.mark.parametrize(("side", "low", "high"), [("in", -1.0, 0.0), ("out", 0.0, 1.0)])
def test_open_tubes_of_each_side_are_exact_solids(side, low, high):
    pytest.importorskip("OCP")
    from OCP.BRepCheck import BRepCheck_Analyzer

    from .occ_checks import argument_faults, precise_volume

    net = vase_net(rows=6, columns=12)
    exact = brep_net.exact_thicken(dqcad.thicken(net, 1.0, side=side, along="z"))
    assert exact is not None and exact.faces == 4  # two sheets, two rims
    assert BRepCheck_Analyzer(exact.shape).IsValid() and not argument_faults(exact.shape)
    expected = quadrature_volume(net, low, high, floor=False)
    assert precise_volume(exact.shape) == pytest.approx(expected, rel=1e-7)


@pytest.mark.parametrize(("method", "along"), [("lerp", "z"), ("sclerp", "normal")])
def test_a_wall_that_folds_is_refused_without_a_mesh_and_leaves_no_file(tmp_path, method, along):
    """Exact and fitted sheets are checked for folds by the B-rep (no mesh samples are made)."""
    pytest.importorskip("OCP")
    phi = np.linspace(0.0, 360.0, 24, endpoint=False)
    rows = [
        [dqcad.rotate_z(a) * dqcad.frame((2.0, 0.0, h), rotate=(0, 90, 0)) for a in phi]
        for h in (0.0, 2.5, 5.0)
    ]
    net = dqcad.FrameNet(rows, method=method, kind="bspline", closed=(False, True))
    body = dqcad.thicken(net, 3.0, side="in", along=along)  # 3 mm inwards on a 2 mm radius
    assert body.sampled is None
    path = tmp_path / "folded.step"
    with pytest.raises(dqcad.GeometryError, match=r"folds over itself for u in \["):
        body.export(path)
    assert not path.exists() and body.sampled is None
    with pytest.raises(dqcad.GeometryError, match="folds over itself"):
        body.mesh()
