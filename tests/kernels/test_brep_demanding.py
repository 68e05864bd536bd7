"""Demanding B-rep cases, each judged by what dqcad does not compute itself.

Each STEP file is read back through OCP: ``BRepCheck_Analyzer`` and OCCT's
``BOPAlgo_ArgumentAnalyzer`` (the analysis behind FreeCAD's check) clean, one closed solid,
and the volume against an independent reference (a closed form or a quadrature of the part's
definition, never the mesh of the same samples).  FreeCAD itself judges the file where it is
installed.  A case that cannot pass must be refused by the build, naming the node and the fix.
"""

from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest

import dqcad
from tests.kernels.test_brep_freecad import JUDGE, SYSTEM_PYTHON, freecad_library

pytest.importorskip("OCP")

#: Every mode of the argument analyzer, self-interference included.
ALL_CHECKS = (
    "ArgumentTypeMode",
    "SelfInterMode",
    "SmallEdgeMode",
    "CurveOnSurfaceMode",
    "ContinuityMode",
)


#: OCCT's self-interference check of a long thread costs minutes of CPU: FreeCAD's check(True)
#: runs the same analysis on threads where it is installed.
THREAD_CHECKS = tuple(c for c in ALL_CHECKS if c != "SelfInterMode")


def reread(path):
    """The shape of a STEP file, read by OCP's own reader (not dqcad's)."""
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader

    reader = STEPControl_Reader()
    assert reader.ReadFile(str(path)) == IFSelect_RetDone
    reader.TransferRoots()
    return reader.OneShape()


def judge(shape, checks=ALL_CHECKS):
    """(solids, closed, volume) of a shape that must pass both OCCT analyzers."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    from OCP.TopAbs import TopAbs_SHELL, TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer

    from dqcad.kernels import brep_occ as occ

    assert BRepCheck_Analyzer(shape).IsValid()
    assert occ.argument_fault(shape, checks) is None
    solids = 0
    explorer = TopExp_Explorer(shape, TopAbs_SOLID)
    while explorer.More():
        solids += 1
        explorer.Next()
    shells = TopExp_Explorer(shape, TopAbs_SHELL)
    closed = True
    while shells.More():
        closed = closed and BRep_Tool.IsClosed_s(shells.Current())
        shells.Next()
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props, 1e-9, False)  # adaptive, to 1e-9
    return solids, closed, props.Mass()


def freecad_judges(path):
    """FreeCAD's record of a STEP file, or None without FreeCAD."""
    import json

    library = freecad_library()
    if library is None:
        return None
    done = subprocess.run(
        [SYSTEM_PYTHON, "-c", JUDGE, library, str(path)],
        capture_output=True,
        text=True,
        timeout=600,
        env={"PATH": "/usr/bin:/bin", "HOME": str(path.parent)},
    )
    return json.loads(done.stdout.splitlines()[-1])


def iso_section_area(d: float, p: float, depth: float = 1.0) -> float:
    """Area of an ISO 68-1 thread's section across the axis, by a 200 000 point quadrature of
    the basic profile (crest P/8 at d/2, root P/4 at d1/2, straight flanks) at axial offset
    P a / 2 pi; ``depth`` scales the ridge above the minor radius."""
    h = math.sqrt(3) / 2 * p
    r_min = d / 2 - 5 / 8 * h
    r_max = r_min + depth * 5 / 8 * h
    u = (np.arange(200_000) + 0.5) / 200_000 * p
    w = np.abs(u - p / 2)
    r = np.where(
        w <= p / 8,
        r_min,
        np.where(w >= p / 2 - p / 16, r_max, r_min + (w - p / 8) / (5 * p / 16) * (r_max - r_min)),
    )
    return float(np.pi * np.mean(r * r))


def _accepted_everywhere(body, path, checks=ALL_CHECKS):
    body.export(path)
    solids, closed, volume = judge(reread(path), checks)
    assert solids == 1 and closed
    record = freecad_judges(path)
    if record is not None:
        assert record.get("bop") == "ok" and record["solids"] == 1 and record["valid"], record
        assert record["faceted"] == 0, record
    return volume


def test_a_metric_thread_at_its_defaults(tmp_path):
    rod = dqcad.parts.thread()  # M8 coarse, 20 mm, one-pitch run-out at both ends
    d, p, length = 8.0, 1.25, 20.0
    volume = _accepted_everywhere(rod, tmp_path / "m8.step", THREAD_CHECKS)
    # over each run-out the section area is quadratic in the ridge depth: Simpson is exact
    core = np.pi * (d / 2 - 5 / 8 * math.sqrt(3) / 2 * p) ** 2
    full = iso_section_area(d, p)
    runout = p * (core + 4 * iso_section_area(d, p, 0.5) + full) / 6
    from dqcad.kernels import brep, brep_occ

    report = brep.read_face_report(tmp_path / "m8.step")
    assert report["fitted_faces"] == 4 * 16 and report["max_deviation_mm"] <= 0.01
    # the faces stray from the screw surface by at most the reported deviation
    area = brep_occ.area_of(reread(tmp_path / "m8.step"))
    expected = full * (length - 2 * p) + 2 * runout
    assert abs(volume - expected) <= area * report["max_deviation_mm"]
    assert volume == pytest.approx(expected, rel=1e-3)


def test_a_spring_with_closed_ends(tmp_path):
    wire, outer, turns = 1.0, 10.0, 5
    spring = dqcad.parts.spring(wire, outer, turns, ends="closed")
    volume = _accepted_everywhere(spring, tmp_path / "spring.step")
    # a tube's volume is its section's area times the length of its centre line (no fold):
    # the centre line's pitch is 1.05 wire over the end coils, 2.5 wire between, blended
    # linearly over half a turn, as the parts library documents
    tau, rm = 2 * math.pi, (outer - wire) / 2
    total = turns + 2
    knots = [0.0, tau, 1.5 * tau, (total - 1.5) * tau, (total - 1) * tau, total * tau]
    values = [1.05 * wire, 1.05 * wire, 2.5 * wire, 2.5 * wire, 1.05 * wire, 1.05 * wire]
    phi = (np.arange(400_000) + 0.5) / 400_000 * knots[-1]
    slope = np.interp(phi, knots, values) / tau
    length = float(np.mean(np.sqrt(rm**2 + slope**2)) * knots[-1])
    assert volume == pytest.approx(np.pi * (wire / 2) ** 2 * length, rel=1e-3)


def test_a_bolt_and_its_nut_are_one_shell_each(tmp_path):
    bolt = dqcad.parts.bolt("M6", length=10)
    nut = dqcad.parts.nut("M6")
    # no Boolean: the faces are the head's, the thread's and the planar ring between them
    bolt_volume = _accepted_everywhere(bolt, tmp_path / "bolt.step", THREAD_CHECKS)
    nut_volume = _accepted_everywhere(nut, tmp_path / "nut.step", THREAD_CHECKS)
    s_bolt, k = 10.0, 4.0  # ISO 4017 M6
    head = 3 * math.sqrt(3) / 2 * (s_bolt / math.sqrt(3)) ** 2 * k
    top = min(0.1 * k, 0.05 * s_bolt)
    head -= 6 * (s_bolt / math.sqrt(3)) * top**2 / 2  # the top chamfer, to first order
    core = np.pi * (3 - 5 / 8 * math.sqrt(3) / 2) ** 2
    runout = (core + 4 * iso_section_area(6, 1, 0.5) + iso_section_area(6, 1)) / 6
    rod = iso_section_area(6, 1) * 9 + runout
    assert bolt_volume == pytest.approx(head + rod, rel=2e-3)
    s_nut, m = 10.0, 5.2  # ISO 4032 M6
    prism = 3 * math.sqrt(3) / 2 * (s_nut / math.sqrt(3)) ** 2 * m
    edge = min(0.1 * m, 0.05 * s_nut)
    prism -= 2 * 6 * (s_nut / math.sqrt(3)) * edge**2 / 2
    assert nut_volume == pytest.approx(prism - iso_section_area(6, 1) * m, rel=2e-3)


def test_a_chamfer_that_folds_is_refused_naming_the_node(tmp_path):
    # a 0.5 mm chamfer on a *twisted* clip is not a straight prism: it takes the fitted loft of
    # its offset sections, whose edges change where the short inner edge vanishes; that folds
    r = 6.0
    ring = (
        dqcad.circle(r) - dqcad.circle(4) - dqcad.rect(6, r).transformed([[1, 0], [0, 1]], (0, r))
    )
    plate = dqcad.rect(r + 12, 2).transformed([[1, 0], [0, 1]], ((r + 12) / 2, -r + 1))
    clip = dqcad.extrude(ring + plate, 10, twist=1, chamfer=0.5)
    target = tmp_path / "clip.step"
    with pytest.raises(dqcad.GeometryError, match="chamfered or filleted extrusion.*stl"):
        clip.export(target)
    assert not target.exists()


def swept_volume(curve, area, count: int = 20_000) -> float:
    """Volume of a section of ``area(t)`` mm^2 (centroid on the frame's origin) carried by a
    frame curve, by the midpoint rule on t in [0, 1]: dV = area * (dp/dt . Z) dt, the turn of
    a section about its own centroid adding nothing.  dp/dt by central differences of the
    curve's frames."""
    t = (np.arange(count) + 0.5) / count
    h = 1e-6
    ahead = curve.evaluate(t + h).as_matrix()[:, :3, 3]
    behind = curve.evaluate(t - h).as_matrix()[:, :3, 3]
    z_axis = curve.evaluate(t).as_matrix()[:, :3, 2]
    speed = np.einsum("ij,ij->i", (ahead - behind) / (2 * h), z_axis)
    return float(np.mean(area(t) * speed))


def loop_by_arc_length(pieces, count: int) -> np.ndarray:
    """``count`` points (count, 2) equally spaced in arc length around a closed loop given as
    dense point pieces, starting at the first point."""
    points = np.concatenate(pieces)
    closed = np.vstack([points, points[:1]])
    run = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(closed, axis=0).T))])
    s = np.arange(count) / count * run[-1]
    return np.stack([np.interp(s, run, closed[:, 0]), np.interp(s, run, closed[:, 1])], axis=1)


def circle_loop(r: float, count: int) -> np.ndarray:
    a = 2 * np.pi * np.arange(count) / count
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def rounded_rect_loop(w: float, h: float, rho: float, count: int) -> np.ndarray:
    """A w x h rectangle with corner radius rho, anticlockwise from (w/2, 0) (where the ray
    from its centre along +X leaves it), equally spaced in arc length."""
    line = np.linspace(0.0, 1.0, 2000, endpoint=False)[:, None]
    turn = np.linspace(0.0, np.pi / 2, 2000, endpoint=False)
    x, y = w / 2 - rho, h / 2 - rho
    pieces = []
    corners = [(x, y), (-x, y), (-x, -y), (x, -y)]
    starts = [(w / 2, 0.0), (x, h / 2), (-w / 2, y), (-x, -h / 2)]
    for k, ((cx, cy), start) in enumerate(zip(corners, starts, strict=True)):
        a = np.array(start)
        b = np.array([cx + rho * np.cos(k * np.pi / 2), cy + rho * np.sin(k * np.pi / 2)])
        pieces.append(a + line * (b - a))
        angle = k * np.pi / 2 + turn
        pieces.append(np.stack([cx + rho * np.cos(angle), cy + rho * np.sin(angle)], axis=1))
    a = np.array([w / 2, -y])
    pieces.append(a + line * (np.array([w / 2, 0.0]) - a))
    return loop_by_arc_length(pieces, count)


def blended_area(loops, weights):
    """area(t) of sections blended point by point from matched loops with weights(t) (k, n).

    The shoelace area of a blend is a quadratic form in the weights: ``w M w`` with ``M`` the
    symmetrised mixed shoelace areas of every pair of loops."""
    x = np.stack([loop[:, 0] for loop in loops])  # (n, count)
    y = np.stack([loop[:, 1] for loop in loops])
    mixed = 0.5 * (x @ np.roll(y, -1, axis=1).T - y @ np.roll(x, -1, axis=1).T)
    mixed = 0.5 * (mixed + mixed.T)

    def area(t):
        w = weights(t)
        return np.einsum("kn,nm,km->k", w, mixed, w)

    return area


def _bounded_volume_check(path, volume, expected):
    """The B-rep's volume within the reported deviation of its faces (area times it) of the
    expected one, and within 0.1 %."""
    from dqcad.kernels import brep, brep_occ

    report = brep.read_face_report(path)
    area = brep_occ.area_of(reread(path))
    assert abs(volume - expected) <= area * report["max_deviation_mm"] + 1e-6 * expected
    assert volume == pytest.approx(expected, rel=1e-3)


def test_a_bent_duct_with_walls(tmp_path):
    # a hollow section along a LERP bend: its faces are exact rational B-splines
    bend = dqcad.FrameCurve(
        [
            dqcad.frame((0, 0, 0)),
            dqcad.frame((0, 0, 40)),
            dqcad.frame((40, 0, 40), rotate=(0, 90, 0)),
        ],
        method="lerp",
    )
    duct = dqcad.sweep(dqcad.annulus(8, 6.5), bend)
    path = tmp_path / "duct.step"
    volume = _accepted_everywhere(duct, path)
    expected = swept_volume(bend, lambda t: np.full_like(t, np.pi * (8**2 - 6.5**2)))
    _bounded_volume_check(path, volume, expected)


def test_a_rectangle_to_circle_duct_with_walls(tmp_path):
    # a loft of two hollow sections whose edges differ: matched by arc length from +X
    axis = dqcad.FrameCurve([dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, 40))], method="lerp")
    square = dqcad.rect(20, 20, radius=3) - dqcad.rect(17, 17, radius=1.5)
    duct = dqcad.loft([square, dqcad.annulus(10, 8.5)], axis)
    path = tmp_path / "transition.step"
    volume = _accepted_everywhere(duct, path)
    count = 20_000
    outer = blended_area(
        [rounded_rect_loop(20, 20, 3, count), circle_loop(10, count)],
        lambda t: np.stack([1 - t, t], axis=1),
    )
    inner = blended_area(
        [rounded_rect_loop(17, 17, 1.5, count), circle_loop(8.5, count)],
        lambda t: np.stack([1 - t, t], axis=1),
    )
    expected = swept_volume(axis, lambda t: outer(t) - inner(t), 2_000)
    _bounded_volume_check(path, volume, expected)


def test_a_duct_cut_from_two_lofts_keeps_its_cut_edges_on_their_faces(tmp_path):
    # outer - inner, the inner loft longer: each cap plane cuts the inner loft's side along one
    # edge that runs through two rounded corners (curvature jumps inside it), which a cubic
    # through too few intersection points left 3.4e-7 mm off its face after the STEP reader
    side, d, h, wall = 40.0, 30.0, 50.0, 1.6
    outer = dqcad.loft(
        [dqcad.rect(side, side, radius=3), dqcad.circle(d / 2)],
        dqcad.frames([dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, h))]),
    )
    inner = dqcad.loft(
        [dqcad.rect(side - 2 * wall, side - 2 * wall, radius=3 - wall), dqcad.circle(d / 2 - wall)],
        dqcad.frames([dqcad.frame((0, 0, -1)), dqcad.frame((0, 0, h + 1))]),
    )
    path = tmp_path / "cut_duct.step"
    volume = _accepted_everywhere(outer - inner, path)
    count = 20_000
    blend = lambda t: np.stack([1 - t, t], axis=1)  # noqa: E731
    outer_area = blended_area(
        [rounded_rect_loop(side, side, 3, count), circle_loop(d / 2, count)], blend
    )
    inner_area = blended_area(
        [
            rounded_rect_loop(side - 2 * wall, side - 2 * wall, 3 - wall, count),
            circle_loop(d / 2 - wall, count),
        ],
        blend,
    )
    z = (np.arange(2_000) + 0.5) / 2_000 * h  # midpoint rule along the straight axis
    expected = float(np.mean(outer_area(z / h) - inner_area((z + 1) / (h + 2))) * h)
    _bounded_volume_check(path, volume, expected)


def test_a_circle_to_rounded_rectangle_handle(tmp_path):
    # a round grip flattening into a blade along a bent LERP Bezier of three frames
    path_curve = dqcad.FrameCurve(
        [
            dqcad.frame((0, 0, 0)),
            dqcad.frame((0, 0, 30), rotate=(0, 30, 0)),
            dqcad.frame((25, 0, 55), rotate=(0, 60, 0)),
        ],
        method="lerp",
    )
    sections = [dqcad.circle(6), dqcad.circle(6), dqcad.rect(16, 8, radius=2)]
    handle = dqcad.loft(sections, path_curve)
    path = tmp_path / "handle.step"
    volume = _accepted_everywhere(handle, path)
    count = 20_000
    area = blended_area(
        [circle_loop(6, count), circle_loop(6, count), rounded_rect_loop(16, 8, 2, count)],
        lambda t: np.stack([(1 - t) ** 2, 2 * t * (1 - t), t**2], axis=1),
    )
    # the loft matches the two edge structures by a resampling of the loops to a common count,
    # which this continuous arc-length model follows to within 0.1 % of the volume (the mesh
    # volume converges to within 0.02 % of the B-rep's as its tolerance shrinks)
    assert volume == pytest.approx(swept_volume(path_curve, area, 4_000), rel=2e-3)


@pytest.mark.parametrize(("size", "d", "p", "length"), [("M6", 6, 1.0, 10), ("M12", 12, 1.75, 15)])
def test_an_internal_thread_reads_back_outside_out(tmp_path, size, d, p, length):
    # OCCT's reader orients a read shell by classifying the point at infinity from the shell's
    # first face; from this thread's flank it read the solid inside out (negative volume).
    # M12's fit stalls just above the refinement's margin (half the tolerance) but within the
    # tolerance itself at points it never saw: it is written, not refused.
    tap = dqcad.parts.thread(size, length, internal=True)  # no run-out: the basic profile
    path = tmp_path / "tap.step"
    tap.export(path)
    solids, closed, volume = judge(reread(path), THREAD_CHECKS)
    assert solids == 1 and closed
    assert volume == pytest.approx(iso_section_area(d, p) * length, rel=2e-3)


def test_a_thick_saddle_panel_with_holes_cut(tmp_path):
    # a LERP frame net of translations (a saddle), thickened 2 mm along Z, drilled 4 times: the
    # Boolean's section edges must stay on the exact rational sheets after the round trip
    side, thickness, r = 60.0, 2.0, 4.0
    xy = np.linspace(-side / 2, side / 2, 4)
    rows = [[dqcad.frame((x, y, (x * x - y * y) / 80)) for y in xy] for x in xy]
    panel = dqcad.thicken(dqcad.FrameNet(rows, method="lerp"), thickness, along="z")
    for x, y in [(-15, -15), (15, 15), (-15, 15), (15, -15)]:
        panel = panel - dqcad.cylinder(r, 40, center=True).moved(dqcad.translate(x, y, 0))
    volume = _accepted_everywhere(panel, tmp_path / "panel.step")
    # the net's x and y are linear in (u, v) and the sheets are its points +-1 mm along Z:
    # every vertical line through the square crosses 2 mm of material, none in a hole
    assert volume == pytest.approx(thickness * (side**2 - 4 * np.pi * r**2), rel=1e-7)


def _cross_bore(big: float, small: float, count: int = 200_000) -> float:
    """Volume common to a solid cylinder of radius ``big`` and one of radius ``small`` whose
    axes cross at right angles: the integral over y of 4 sqrt(big^2 - y^2) sqrt(small^2 - y^2),
    by the midpoint rule."""
    y = ((np.arange(count) + 0.5) / count * 2 - 1) * small
    return float(np.mean(4 * np.sqrt(big**2 - y**2) * np.sqrt(small**2 - y**2)) * 2 * small)


def test_an_exact_sweep_cut_by_a_box_and_a_cylinder(tmp_path):
    # a twisted LERP sweep: exact rational faces of a straight tube, drilled across and notched
    outer, inner, drill = 8.0, 6.5, 3.0
    axis = dqcad.FrameCurve(
        [dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, 40), rotate=(0, 0, 90))], method="lerp"
    )
    tube = dqcad.sweep(dqcad.annulus(outer, inner), axis)
    bore = dqcad.cylinder(drill, 30, center=True).moved(
        dqcad.translate(0, 0, 20) * dqcad.rotate_y(90)
    )
    notch = dqcad.box((20, 20, 20)).moved(dqcad.translate(0, -10, 30))  # x > 0 above z = 30
    part = tube - bore - notch
    volume = _accepted_everywhere(part, tmp_path / "tube.step")
    ring = np.pi * (outer**2 - inner**2)
    expected = ring * (40 - 10 / 2) - (_cross_bore(outer, drill) - _cross_bore(inner, drill))
    assert volume == pytest.approx(expected, rel=1e-6)


def _offset_sheet(net, u, v):
    """Points P (ku, kv, 3) of a net's point surface, dP/du, dP/dv, its unit normal N and
    dN/du, dN/dv, by central differences of the net's frames' origins."""
    h = 1e-6

    def at(du, dv):
        return net.evaluate(np.clip(u + du, 0, 1), np.clip(v + dv, 0, 1)).as_matrix()[..., :3, 3]

    def normal(du, dv):
        pu = (at(du + h, dv) - at(du - h, dv)) / (2 * h)
        pv = (at(du, dv + h) - at(du, dv - h)) / (2 * h)
        n = np.cross(pu, pv)
        return pu, pv, n / np.linalg.norm(n, axis=-1, keepdims=True)

    pu, pv, n = normal(0, 0)
    nu = (normal(h, 0)[2] - normal(-h, 0)[2]) / (2 * h)
    nv = (normal(0, h)[2] - normal(0, -h)[2]) / (2 * h)
    return at(0, 0), pu, pv, n, nu, nv


def _offset_jacobian(sheet, w):
    """|det d(P + w N)/d(u, v, w)| (ku, kv) at offset w along the unit normal."""
    _, pu, pv, n, nu, nv = sheet
    return np.abs(np.einsum("...i,...i->...", np.cross(pu + w * nu, pv + w * nv), n))


def test_a_dome_sheet_thickened_along_its_normals_and_drilled(tmp_path):
    # a ScLERP net through a dome's points (fitted faces), 2 mm thick along its true normals,
    # with three vertical holes: the section edges cross fitted faces
    side, thickness, r = 50.0, 2.0, 3.0
    xy = np.linspace(-side / 2, side / 2, 4)
    grid = np.array([[(x, y, 12 - (x * x + y * y) / 60) for y in xy] for x in xy])
    net = dqcad.FrameNet.from_points(grid)
    dome = dqcad.thicken(net, thickness)
    holes = [(-10.0, -8.0), (9.0, -6.0), (0.0, 11.0)]
    for x, y in holes:
        dome = dome - dqcad.cylinder(r, 60, center=True).moved(dqcad.translate(x, y, 0))
    path = tmp_path / "dome.step"
    volume = _accepted_everywhere(dome, path)
    # the plate: Gauss-Legendre in u, v and w (the Jacobian is quadratic in w)
    nodes, weights = np.polynomial.legendre.leggauss(48)
    gu, gw = (nodes + 1) / 2, weights / 2
    sheet = _offset_sheet(net, gu, gu)
    wn, ww = np.polynomial.legendre.leggauss(2)
    plate = sum(
        c
        * thickness
        / 2
        * np.einsum("i,j,ij->", gw, gw, _offset_jacobian(sheet, thickness / 2 * s))
        for s, c in zip(wn, ww, strict=True)
    )
    # each hole: the midpoint rule over a patch of (u, v, w) around it, counting what lies in
    # it; derivatives by central differences on the patch's own grid
    removed = 0.0
    count, layers = 160, 16
    w = ((np.arange(layers) + 0.5) / layers - 0.5) * thickness
    step = 4 * r / side / count
    for x, y in holes:
        lo = (np.array([x, y]) - 2 * r + side / 2) / side
        u, v = lo[0] + step * (np.arange(count) + 0.5), lo[1] + step * (np.arange(count) + 0.5)
        p = net.evaluate(u, v).as_matrix()[..., :3, 3]
        pu, pv = np.gradient(p, u, v, axis=(0, 1))
        n = np.cross(pu, pv)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        nu, nv = np.gradient(n, u, v, axis=(0, 1))
        for offset in w:
            point = p + offset * n
            inside = np.hypot(point[..., 0] - x, point[..., 1] - y) < r
            assert not inside[[0, -1]].any() and not inside[:, [0, -1]].any()  # patch holds it
            jacobian = _offset_jacobian((p, pu, pv, n, nu, nv), offset)
            removed += np.sum(jacobian * inside) * step**2 * thickness / layers
    _bounded_volume_check(path, volume, plate - removed)
