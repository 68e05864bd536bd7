"""A sewn shell that OCCT's classifier cannot orient is turned outward, not refused or inverted."""

from __future__ import annotations

import pytest

import dqcad

pytest.importorskip("OCP")


def test_filleted_sweep_is_an_outward_valid_solid_with_the_mesh_volume(tmp_path):
    from dqcad.kernels import brep, brep_occ

    path = dqcad.FrameCurve([dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, 20))])
    body = dqcad.sweep(dqcad.circle(5), path, fillet=1)
    out = tmp_path / "filleted.step"
    body.export(out)
    shape = brep_occ.read_step_file(out)
    assert brep_occ.argument_fault(shape) is None
    brep_occ.check_solid(shape, "the re-read filleted sweep")  # BRepCheck and positive volume
    # The mesh's chords lie inside the exact section: its volume is below the B-rep's by at
    # most area * chordal (the mesh tolerance); the B-rep fit adds at most area * brep.
    slack = body.area * (dqcad.get_tolerance().chordal + dqcad.get_brep_tolerance())
    assert 0.0 <= brep_occ.volume_of(shape) - body.volume <= slack
    assert brep.shape_of(body) is not None
