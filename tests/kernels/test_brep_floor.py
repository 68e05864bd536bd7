"""Vases in the B-rep: one shell with its floor, from the CLI, never a tube without a bottom."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dqcad

pytest.importorskip("OCP")

from .occ_checks import read_one_solid  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def inside(shape, point) -> bool:
    from OCP.BRepClass3d import BRepClass3d_SolidClassifier
    from OCP.gp import gp_Pnt
    from OCP.TopAbs import TopAbs_IN

    classifier = BRepClass3d_SolidClassifier(shape, gp_Pnt(*map(float, point)), 1e-7)
    return classifier.State() == TopAbs_IN


def planes(shape) -> list:
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Plane

    from dqcad.kernels import brep_occ

    out = []
    for face in brep_occ.subshapes(shape, "face"):
        surface = BRepAdaptor_Surface(face)
        if surface.GetType() == GeomAbs_Plane:
            out.append(surface.Plane())
    return out


def check_vase(step: Path, wall: float, mesh_volume: float, rel: float) -> None:
    """One valid closed solid whose floor is there: two planes ``wall`` apart, material between."""
    from dqcad.kernels import brep_occ

    shape, solid = read_one_solid(step)
    assert brep_occ.is_closed(solid)
    floor = sorted(planes(shape), key=lambda p: p.Location().Z())
    assert len(floor) == 2
    gap = floor[1].Location().Z() - floor[0].Location().Z()
    assert gap == pytest.approx(wall, abs=1e-6)
    # Material in the middle of the floor, air just above it.
    assert inside(solid, (0.0, 0.0, floor[0].Location().Z() + 0.5 * wall))
    assert not inside(solid, (0.0, 0.0, floor[1].Location().Z() + 0.5 * wall))
    assert brep_occ.volume_of(solid) == pytest.approx(mesh_volume, rel=rel)


@pytest.mark.parametrize("tolerance", ["0.15"])
def test_cli_vase_step_has_its_floor_at_a_coarse_mesh_tolerance(tmp_path, tolerance):
    """Once written without its floor (a 4-face tube, 6.8 % light) and called valid."""
    step, stl = tmp_path / "v.step", tmp_path / "v.stl"
    subprocess.run(
        [sys.executable, "-m", "dqcad", "build", str(ROOT / "gallery" / "vase.py")]
        + ["--tolerance", tolerance, "-o", str(step), "-o", str(stl)],
        check=True,
        capture_output=True,
    )
    import trimesh

    mesh = trimesh.load(stl)
    # The mesh is within the coarse chordal tolerance of the same surfaces: ~1 % here.
    check_vase(step, 1.6, float(mesh.volume), 0.015)


def test_plain_round_vase_is_one_shell_without_a_union(tmp_path):
    """The case that failed as 'empty result from the Union node' (a union the user never wrote)."""
    step = tmp_path / "round.step"
    subprocess.run(
        [sys.executable, "-m", "dqcad", "build", str(ROOT / "gallery" / "vase.py")]
        + ["-P", "lobes=0", "-P", "spiral=0", "-o", str(step)],
        check=True,
        capture_output=True,
    )
    import runpy

    body = runpy.run_path(str(ROOT / "gallery" / "vase.py"))["build"](lobes=0, spiral=0)
    check_vase(step, 1.6, body.volume, 0.005)


def twisted_hexagon_net(rows: int = 14, columns: int = 24) -> dqcad.FrameNet:
    """A twisted hexagonal vase: rows up, columns round, frames' Z outwards."""
    grid = []
    for i in range(rows):
        h = 100.0 * i / (rows - 1)
        row = []
        for j in range(columns):
            theta = 2.0 * math.pi * j / columns
            # A rounded hexagon: radius modulated six times round.
            rho = 30.0 * (1.0 + 0.08 * math.cos(6.0 * theta)) * (0.8 + 0.3 * math.sin(h / 40.0))
            base = dqcad.frame((rho, 0.0, h), rotate=(90.0, 0.0, 90.0))
            row.append(dqcad.rotate_z(math.degrees(theta) + 0.6 * h) * base)
        grid.append(row)
    return dqcad.FrameNet(grid, kind="bspline", closed=(False, True))


def test_twisted_thickened_vase_with_a_floor(tmp_path):
    body = dqcad.thicken(twisted_hexagon_net(), 1.2, side="in", bottom=True)
    step = tmp_path / "hex.step"
    body.export(step)
    check_vase(step, 1.2, body.volume, 0.005)


def test_floor_sheets_follow_exact_offsets():
    """The fitted sheets against exact offsets of the net, between the samples too."""
    from dqcad.kernels.brep_sheets import exact_sheets, fit_net_sheets

    body = dqcad.thicken(twisted_hexagon_net(8, 16), 1.2, side="in")
    sheets, deviation = fit_net_sheets(body, 0.01, False)
    assert deviation <= 0.01
    u = np.linspace(0.0, 1.0, 37)
    v = np.linspace(0.0, 1.0, 53, endpoint=False)
    outer, inner = exact_sheets(body, u, v)
    for sheet, exact in zip(sheets, (outer, inner), strict=True):
        fitted = sheet.evaluate(v, u)  # fitted u runs round the net (its v)
        assert np.linalg.norm(fitted - exact, axis=2).max() <= 0.012
    # The inner offset is 1.2 mm from the net surface along its normal.
    assert np.linalg.norm(outer - inner, axis=2) == pytest.approx(1.2, abs=1e-6)
