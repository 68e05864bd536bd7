"""CadQuery interop through the shared OCP shape (the cadquery extra, run by .ci/cadquery.sh)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dqcad
from dqcad.errors import InputError
from dqcad.kernels import brep, brep_occ

cq = pytest.importorskip(
    "cadquery", reason="the cadquery extra is tested in its own environment (.ci/cadquery.sh)"
)

RADIUS = 3.0
LENGTH = 20.0


def straight_tube() -> dqcad.Body:
    frames = np.tile(np.eye(4), (2, 1, 1))
    frames[1, 2, 3] = LENGTH
    return dqcad.sweep(dqcad.circle(RADIUS), frames)


def test_to_cadquery_is_a_workplane_on_our_solid(solid_checks):
    body = straight_tube()
    workplane = body.to_cadquery()
    assert isinstance(workplane, cq.Workplane)
    solid = workplane.val()
    assert isinstance(solid, cq.Solid) and solid.isValid()
    assert solid.wrapped.IsSame(brep.shape_of(body))
    solid_checks.check_solid(solid.wrapped, expect_faces=3)


def test_cadquery_keeps_modelling_on_a_dqcad_solid():
    body = straight_tube()
    before = brep_occ.volume_of(brep.shape_of(body))
    drilled = body.to_cadquery().faces(">Z").workplane().hole(2.0, 5.0)
    after = brep_occ.volume_of(drilled.val().wrapped)
    assert before - after == pytest.approx(math.pi * 1.0**2 * 5.0, rel=1e-6)


def test_cadquery_box_enters_a_csg_tree_in_both_kernels(solid_checks):
    block = dqcad.Body.from_cadquery(cq.Workplane("XY").box(10.0, 10.0, 5.0))  # z in [-2.5, 2.5]
    body = straight_tube() - block
    expected = math.pi * RADIUS**2 * (LENGTH - 2.5)
    shape = brep.shape_of(body)
    solid_checks.check_solid(shape, expect_faces=3)
    assert brep_occ.volume_of(shape) == pytest.approx(expected, rel=1e-4)
    slack = 2 * math.pi * RADIUS * LENGTH * dqcad.get_tolerance().chordal
    assert body.volume == pytest.approx(expected, abs=slack)


def test_step_of_a_tree_with_a_cadquery_leaf_round_trips(tmp_path):
    block = dqcad.Body.from_cadquery(cq.Workplane("XY").box(4.0, 4.0, 4.0).val())  # a cq.Shape too
    body = straight_tube() + block
    path = tmp_path / "part.step"
    body.export(path)
    again = brep_occ.read_step_file(path)
    assert brep_occ.volume_of(again) == pytest.approx(
        brep_occ.volume_of(brep.shape_of(body)), rel=1e-6
    )
    # CadQuery reads our file back as well.
    imported = cq.importers.importStep(str(path))
    assert brep_occ.volume_of(imported.val().wrapped) == pytest.approx(
        brep_occ.volume_of(again), rel=1e-9
    )


def test_build123d_and_cadquery_share_one_ocp():
    import build123d as bd

    part = straight_tube().to_build123d()
    assert isinstance(part, bd.Solid)
    workplane = cq.Workplane("XY").newObject([cq.Solid(part.wrapped)])
    leaf = dqcad.Body.from_cadquery(workplane)
    assert leaf.volume == pytest.approx(brep_occ.volume_of(part.wrapped), rel=5e-3)


def test_bad_cadquery_inputs():
    with pytest.raises(InputError, match="Workplane holding shapes"):
        brep.from_cadquery(cq.Workplane("XY"))
    with pytest.raises(dqcad.GeometryError, match="at least one solid"):
        brep.from_cadquery(cq.Workplane("XY").rect(2.0, 2.0))
    with pytest.raises(InputError, match="mesh-only"):
        dqcad.Body.from_mesh(*dqcad.box(1.0).triangles()).to_cadquery()


def test_a_model_returning_a_cadquery_workplane_builds(tmp_path):
    # models route CadQuery results to Body.from_cadquery (build123d/OCP ones to from_build123d)
    model = tmp_path / "cqbox.py"
    model.write_text(
        "import cadquery as cq\n\n\ndef build(height: float = 5.0):\n"
        '    return cq.Workplane("XY").box(10.0, 10.0, height)\n'
    )
    record = dqcad.build_model(model, {"height": 4.0}, [tmp_path / "cqbox.stl"])
    (body,) = record.bodies.values()
    assert isinstance(body, dqcad.Body) and record.outputs[0].valid
    assert record.outputs[0].volume == pytest.approx(400.0, rel=1e-6)
