"""Every validity check fed an input that must fail it, and volumes against independent sums.

A check that is never fed a failing input can be switched off without a test noticing. Here:
an invalid OCP solid (BRepCheck_Analyzer), a non-manifold and an open mesh and B-rep
(``dqcad info``), a self-overlapping loft, a curve parameter just outside [0, 1], a thickened net
whose B-rep needs the re-fit on denser samples, and the B-rep volume of a tube against a
quadrature of its exact faces written here.
"""

from __future__ import annotations

import json
import math
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dqcad
from dqcad.errors import GeometryError, InputError

TET_V = np.array([[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, 10]], dtype=float)
TET_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def info(*paths) -> tuple[int, dict | list, str]:
    """Run ``dqcad info`` (a real subprocess) as JSON and as text; (status, JSON, text)."""
    done = subprocess.run(
        [sys.executable, "-m", "dqcad", "info", "--json", *map(str, paths)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    text = subprocess.run(
        [sys.executable, "-m", "dqcad", "info", *map(str, paths)],
        capture_output=True,
        text=True,
        timeout=300,
    ).stdout
    return done.returncode, json.loads(done.stdout), text


def write_binary_stl(path, vertices, faces):
    tri = np.asarray(vertices, dtype="<f4")[faces]
    with open(path, "wb") as f:
        f.write(b"test mesh".ljust(80, b" "))
        f.write(struct.pack("<I", len(faces)))
        for t in tri:
            f.write(struct.pack("<12fH", 0.0, 0.0, 0.0, *t.ravel(), 0))


def write_ascii_stl(path, vertices, faces):
    lines = ["solid test"]
    for t in np.asarray(vertices)[faces]:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {x:.9g} {y:.9g} {z:.9g}" for x, y, z in t]
        lines += ["endloop", "endfacet"]
    path.write_text("\n".join([*lines, "endsolid test"]) + "\n")


def two_tets_sharing_an_edge():
    """Two closed tetrahedra that share the edge (0, 1): that edge bounds 4 triangles."""
    second = TET_V * [1, -1, -1]  # turned half a turn about the x axis: keeps vertices 0 and 1
    vertices = np.vstack([TET_V, second[2:]])
    faces = np.vstack([TET_F, np.where(TET_F >= 2, TET_F + 2, TET_F)])
    return vertices, faces


# ---- dqcad info on meshes -------------------------------------------------------------------


@pytest.mark.parametrize("writer", [write_binary_stl, write_ascii_stl])
def test_info_refuses_a_non_manifold_mesh(writer, tmp_path):
    vertices, faces = two_tets_sharing_an_edge()
    path = tmp_path / "bowtie.stl"
    writer(path, vertices, faces)
    code, report, text = info(path)
    assert code == 1
    assert report["non_manifold_edges"] == 1
    assert report["boundary_edges"] == 0
    assert report["watertight"] is False and report["valid"] is False
    # Both tetrahedra are there, each of volume 10^3 / 6.
    assert report["volume"] == pytest.approx(2 * 1000 / 6, rel=1e-6)
    assert "1 non-manifold edges" in text and "watertight    no" in text


def test_info_refuses_an_open_mesh_and_names_its_boundary(tmp_path):
    path = tmp_path / "open.stl"
    write_ascii_stl(path, TET_V, TET_F[:3])
    code, report, text = info(path)
    assert code == 1
    assert report["boundary_edges"] == 3 and report["non_manifold_edges"] == 0
    assert report["watertight"] is False
    assert "3 open (boundary) edges" in text


def test_info_refuses_an_inside_out_mesh_as_inside_out(tmp_path):
    path = tmp_path / "inverted.stl"
    write_binary_stl(path, TET_V, TET_F[:, ::-1])
    code, report, text = info(path)
    assert code == 1
    assert report["watertight"] is True and report["misoriented_edges"] == 0
    assert report["volume"] == pytest.approx(-1000 / 6, rel=1e-6)
    assert "negative volume (inside out)" in text


def test_info_accepts_the_closed_tetrahedron(tmp_path):
    # The control: the same writer and the good mesh pass, so the refusals above are the
    # defects', not the writer's.
    path = tmp_path / "tet.stl"
    write_ascii_stl(path, TET_V, TET_F)
    code, report, _ = info(path)
    assert code == 0 and report["valid"] is True
    assert report["volume"] == pytest.approx(1000 / 6, rel=1e-6)


# ---- invalid B-rep solids ---------------------------------------------------------------------


def box_faces():
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    explorer = TopExp_Explorer(BRepPrimAPI_MakeBox(10.0, 20.0, 30.0).Shape(), TopAbs_FACE)
    faces = []
    while explorer.More():
        faces.append(TopoDS.Face(explorer.Current()))
        explorer.Next()
    return faces


def solid_of_faces(faces):
    """A TopoDS_Solid of one shell of the given faces, with no checks and no sewing."""
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Shell, TopoDS_Solid

    builder = BRep_Builder()
    shell = TopoDS_Shell()
    builder.MakeShell(shell)
    for face in faces:
        builder.Add(shell, face)
    solid = TopoDS_Solid()
    builder.MakeSolid(solid)
    builder.Add(solid, shell)
    return solid


def open_box():
    """A box solid missing its sixth face: open, yet of positive (wrong) volume 4800."""
    return solid_of_faces(box_faces()[:5])


def box_with_a_reversed_face():
    """A box whose shell has one face reversed: no free edge, but not a valid solid."""
    faces = box_faces()
    return solid_of_faces([faces[0].Reversed(), *faces[1:]])


def occt_default_volume(shape) -> float:
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    return props.Mass()


def test_the_invalid_solids_have_positive_volume_so_only_the_check_refuses_them():
    # Without the BRepCheck_Analyzer check, the positive-volume check alone passes both.
    assert occt_default_volume(open_box()) == pytest.approx(4800.0)
    assert occt_default_volume(box_with_a_reversed_face()) == pytest.approx(4000.0)


@pytest.mark.parametrize("make", [open_box, box_with_a_reversed_face])
def test_from_build123d_refuses_a_solid_brepcheck_rejects(make):
    with pytest.raises(GeometryError, match="valid B-rep solid.*BRepCheck_Analyzer failed"):
        dqcad.Body.from_build123d(make())


def write_brep(shape, path):
    from OCP.BRepTools import BRepTools

    assert BRepTools.Write_s(shape, str(path))
    return path


@pytest.fixture(scope="module")
def brep_reports(tmp_path_factory):
    """``dqcad info`` of an open box, a box with a reversed face and a good box (.brep files),
    in one run: (exit status, {name: JSON report}, {name: text report})."""
    folder = tmp_path_factory.mktemp("breps")
    paths = [
        write_brep(open_box(), folder / "open.brep"),
        write_brep(box_with_a_reversed_face(), folder / "flipped.brep"),
        write_brep(solid_of_faces(box_faces()), folder / "box.brep"),
    ]
    code, reports, text = info(*paths)
    by_name = {Path(r["file"]).stem: r for r in reports}
    # The text report is one block per file, each starting with the file's name.
    starts = sorted((text.index(str(p)), p.stem) for p in paths)
    ends = [s for s, _ in starts[1:]] + [len(text)]
    chunks = {stem: text[a:b] for (a, stem), b in zip(starts, ends, strict=True)}
    return code, by_name, chunks


def test_info_does_not_call_an_open_brep_solid_watertight(brep_reports):
    code, reports, texts = brep_reports
    assert code == 1  # any invalid file of several
    report = reports["open"]
    assert report["solids"] == 1 and report["faces"] == 5
    assert report["open_solids"] == 1
    assert report["watertight"] is False and report["valid"] is False
    assert "1 solids open or failing the B-rep check" in texts["open"]


def test_info_refuses_a_brep_solid_that_fails_brepcheck_without_free_edges(brep_reports):
    report = brep_reports[1]["flipped"]
    assert report["faces"] == 6 and report["open_solids"] == 1
    assert report["watertight"] is False and report["valid"] is False


def test_info_accepts_the_valid_box_brep(brep_reports):
    report = brep_reports[1]["box"]
    assert report["valid"] is True and report["watertight"] is True
    assert report["volume"] == pytest.approx(6000.0, rel=1e-9)
    assert "valid closed solid" in brep_reports[2]["box"]


# ---- B-rep volume: exact faces integrated here -------------------------------------------------


def gauss_volume_of_side_faces(shape, order: int = 12) -> float:
    """Volume of a solid whose non-planar faces are B-splines and whose planar faces are
    perpendicular to Z, by the divergence theorem with F = (x, y, 0) / 2.

    F . n vanishes on the caps (n = +-Z), so V = 1/2 * sum over the curved faces of
    integral (x, y, 0) . (S_u x S_v) du dv, summed per knot span with Gauss-Legendre of
    ``order`` points: exact up to rounding for the polynomial pieces of a B-spline of degree
    <= (2 order - 1) / 3 per direction, here cubic by cubic.
    """
    from OCP.BRep import BRep_Tool
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Plane
    from OCP.gp import gp_Pnt, gp_Vec
    from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    nodes, weights = np.polynomial.legendre.leggauss(order)
    total = 0.0
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        face = TopoDS.Face(explorer.Current())
        explorer.Next()
        if BRepAdaptor_Surface(face).GetType() == GeomAbs_Plane:
            continue
        surface = BRep_Tool.Surface_s(face)
        sign = -1.0 if face.Orientation() == TopAbs_REVERSED else 1.0
        uknots = [surface.UKnot(i) for i in range(1, surface.NbUKnots() + 1)]
        vknots = [surface.VKnot(i) for i in range(1, surface.NbVKnots() + 1)]
        p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
        for u0, u1 in zip(uknots[:-1], uknots[1:], strict=True):
            for v0, v1 in zip(vknots[:-1], vknots[1:], strict=True):
                us = (u1 - u0) / 2 * nodes + (u1 + u0) / 2
                vs = (v1 - v0) / 2 * nodes + (v1 + v0) / 2
                span = 0.0
                for u, wu in zip(us, weights, strict=True):
                    for v, wv in zip(vs, weights, strict=True):
                        surface.D1(u, v, p, du, dv)
                        n = du.Crossed(dv)
                        span += wu * wv * (p.X() * n.X() + p.Y() * n.Y())
                total += sign * span * (u1 - u0) * (v1 - v0) / 4
    return 0.5 * total


def test_a_plain_tube_step_volume_is_the_exact_faces_volume(tmp_path):
    # OCCT's default (fixed-order Gauss) volume of this tube is 0.27 % low; dqcad's is the
    # adaptive integration with relative accuracy INTEGRATION_EPS = 1e-9. Two independent
    # judges: (1) the quadrature of the STEP file's own faces above, exact up to rounding, so
    # agreement to 1e-8 leaves room for the 1e-9 adaptive error only; (2) pi r^2 L, which the
    # fitted B-spline circle meets to its fit error: the profile fit is within
    # PROFILE_SHARE * 0.02 mm of exact circle samples and measured ~1e-6 mm between them at
    # r = 3 mm, so the area error 2 dr / r stays below 1e-5 (a tenth of a per mille: 270 times
    # smaller than the default integration's error).
    r, length = 3.0, 20.0
    m = np.tile(np.eye(4), (2, 1, 1))
    m[1, 2, 3] = length
    path = dqcad.export(dqcad.sweep(dqcad.circle(r), m), tmp_path / "tube.step")
    code, report, _ = info(path)
    assert code == 0
    from dqcad.kernels import brep_occ

    shape = brep_occ.read_step_file(path)
    assert report["volume"] == pytest.approx(gauss_volume_of_side_faces(shape), rel=1e-8)
    assert report["volume"] == pytest.approx(math.pi * r * r * length, rel=1e-5)
    assert occt_default_volume(shape) != pytest.approx(report["volume"], rel=1e-3)


# ---- self-overlap, domain, re-fit ---------------------------------------------------------------


def helix_frames(radius, pitch, turns, k):
    phi = np.linspace(0.0, 2 * np.pi * turns, k)
    rise = pitch / (2 * np.pi)
    tangent = np.stack([-radius * np.sin(phi), radius * np.cos(phi), rise + 0 * phi], axis=1)
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    x = np.stack([np.cos(phi), np.sin(phi), 0 * phi], axis=1)
    m = np.zeros((k, 4, 4))
    m[:, :3, 0] = x
    m[:, :3, 1] = np.cross(tangent, x)
    m[:, :3, 2] = tangent
    m[:, :3, 3] = np.stack([radius * np.cos(phi), radius * np.sin(phi), rise * phi], axis=1)
    m[:, 3, 3] = 1.0
    return m


def test_a_loft_whose_coils_touch_is_refused():
    # Coils 2 mm apart, sections 6 mm across: the second coil runs through the first.
    frames = helix_frames(10.0, 2.0, 2.0, 61)
    profiles = [dqcad.circle(3.0) if i % 2 else dqcad.rect(5.0, 5.0) for i in range(61)]
    with pytest.raises(GeometryError, match="the loft runs into itself: the section at"):
        dqcad.loft(profiles, frames)
    # The control: coils 8 mm apart clear the 6 mm sections.
    dqcad.loft(profiles, helix_frames(10.0, 8.0, 2.0, 61))


def test_curve_parameters_just_outside_the_domain_are_refused():
    curve = dqcad.FrameCurve([dqcad.translate(0, 0, 0), dqcad.translate(0, 0, 10)])
    # The slack absorbs rounding of computed parameters (a few ulp of 1, ~1e-15); 1e-10
    # past the end is no rounding and must be refused, as must 5e-4.
    for t in (1.0005, 1.0 + 1e-10, -1e-10, -0.0005):
        with pytest.raises(InputError, match=r"expected curve parameters t in \[0, 1\], got"):
            curve.evaluate(t)
        with pytest.raises(InputError, match=r"expected curve parameters t in \[0, 1\], got"):
            dqcad.bezier_curve(curve.control, [0.5, t])
    end = dqcad.bezier_curve(curve.control, 1.0 + 1e-15)
    assert end.allclose(dqcad.bezier_curve(curve.control, 1.0), atol=0.0)
    with pytest.raises(InputError, match=r"expected break parameters in \[0, 1\], got 1.0005"):
        dqcad.curves.check_breaks([0.5, 1.0005], closed=False)


def vase_net():
    rows = []
    for z, r in [(0, 10), (10, 14), (20, 8), (30, 11)]:
        rows.append(
            [
                dqcad.rotate_z(45 * j) * dqcad.translate(r, 0, z) * dqcad.rotate_y(90)
                for j in range(8)
            ]
        )
    return dqcad.FrameNet(rows, kind="bspline", closed=(False, True))


def test_a_sparsely_sampled_thick_net_is_refitted_to_the_exact_surface():
    # With 4 x 6 samples, a fit through the body's own samples strays about 0.04 mm from the
    # exact sheets between them, twice the 0.02 mm tolerance (measured); the B-rep kernel then
    # refits on denser exact samples. The exact offset points halfway between the samples
    # of a twice-denser grid (where a fit strays most) must lie on the B-rep's sheets within
    # the tolerance; the closest-point distance is exact to ~1e-7 mm.
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape
    from OCP.gp import gp_Pnt

    from dqcad.kernels import brep_occ

    body = dqcad.thicken(vase_net(), 1.2, samples=(4, 6))
    shell = brep_occ.subshapes(body.to_build123d().wrapped, "shell")[0]
    dense = body.section_grid(samples=(9, 18))
    between = [np.asarray(sheet)[1::2, 1::2] for sheet in (dense.outer, dense.inner)]
    worst = 0.0
    for x, y, z in np.concatenate(between).reshape(-1, 3):
        vertex = BRepBuilderAPI_MakeVertex(gp_Pnt(float(x), float(y), float(z))).Vertex()
        worst = max(worst, BRepExtrema_DistShapeShape(vertex, shell).Value())
    assert worst <= dqcad.get_tolerance().chordal
