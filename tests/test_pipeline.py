"""The build pipeline as a library: dqcad.build_model, build_model_bytes, build_sets."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

import dqcad
from dqcad.errors import InputError, ModelError
from dqcad.models import load_model
from dqcad.pipeline import BuildRecord, build_model_bytes, build_sets, save_outputs

MODELS = Path(__file__).parent / "cli" / "models"
TUBE = MODELS / "tube.py"


def polygon_tube_volume(radius: float, length: float, sides: int) -> float:
    """Closed form: a regular n-gon of circumradius r has area (n/2) r^2 sin(2 pi / n)."""
    return sides / 2 * radius**2 * math.sin(2 * math.pi / sides) * length


def names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_build_model_writes_measures_and_records(tmp_path):
    params = {"radius": "3", "segments": 40}  # an OpenSCAD-style string is coerced too
    record = dqcad.build_model(TUBE, params, [tmp_path / "t.stl", tmp_path / "t.obj"])
    assert isinstance(record, BuildRecord) and record.ok and record.set is None
    assert record.parameters == {"radius": 3.0, "length": 10.0, "segments": 40, "label": "tube"}
    assert [o.format for o in record.outputs] == ["stl", "obj"]
    expected = polygon_tube_volume(3, 10, 40)
    for out in record.outputs:
        mesh = trimesh.load(out.path, force="mesh")  # an independent reader judges the file
        assert mesh.is_watertight and mesh.volume == pytest.approx(expected, rel=1e-6)
        assert out.volume == pytest.approx(expected, rel=1e-9)
        assert out.triangles == len(mesh.faces) and out.valid and out.watertight
        assert np.allclose([out.bounding_box["min"], out.bounding_box["max"]], mesh.bounds)
        assert out.part == "tube" and out.time >= 0
    assert list(record.bodies) == ["tube"]
    text = json.dumps(record.to_json())  # JSON-friendly, without the bodies
    assert "bodies" not in text and json.loads(text)["outputs"][0]["path"] == str(
        tmp_path / "t.stl"
    )
    assert names(tmp_path) == ["t.obj", "t.stl"]


def test_a_module_a_model_or_a_path(tmp_path):
    spec = importlib.util.spec_from_file_location("pipeline_tube", TUBE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    volumes = []
    for source in (module, load_model(TUBE), str(TUBE)):
        record = dqcad.build_model(source, {"segments": 16}, [tmp_path / "{part}.stl"])
        volumes.append(record.outputs[0].volume)
    assert volumes == pytest.approx([polygon_tube_volume(2, 10, 16)] * 3, rel=1e-9)
    with pytest.raises(ModelError, match="defines no build"):
        dqcad.build_model(json)


def test_bytes_variant_returns_what_the_file_variant_writes(tmp_path):
    (tmp_path / "files").mkdir()
    on_disk = dqcad.build_model(TUBE, {"segments": 16}, [tmp_path / "files" / "t.stl"])
    elsewhere = tmp_path / "later"  # need not exist while building
    encoded = build_model_bytes(TUBE, {"segments": 16}, [elsewhere / "t.stl", elsewhere / "t.glb"])
    assert not elsewhere.exists()
    stl = encoded.outputs[0]
    assert stl.data == (tmp_path / "files" / "t.stl").read_bytes()
    assert stl.volume == on_disk.outputs[0].volume and stl.path == str(elsewhere / "t.stl")
    assert encoded.outputs[1].data[:4] == b"glTF"
    elsewhere.mkdir()
    assert save_outputs(encoded) == [elsewhere / "t.stl", elsewhere / "t.glb"]
    assert trimesh.load(elsewhere / "t.stl").is_watertight
    assert names(elsewhere) == ["t.glb", "t.stl"]
    with pytest.raises(InputError, match="expected outputs with data"):
        save_outputs(on_disk)


def test_bad_calls_are_input_errors_checked_before_building(tmp_path):
    raises = (
        MODELS / "raises.py"
    )  # build() raises at its defaults: an InputError proves it never ran
    with pytest.raises(InputError, match="output directory does not exist"):
        dqcad.build_model(raises, None, [tmp_path / "missing" / "x.stl"])
    with pytest.raises(InputError, match="expected an output suffix among"):
        dqcad.build_model(raises, None, [tmp_path / "x.dxf"])
    with pytest.raises(InputError, match="(?s)parameter .radius.: expected.*parameters of tube.py"):
        dqcad.build_model(TUBE, {"radius": -1}, [tmp_path / "x.stl"])
    with pytest.raises(InputError, match="no part 'lid'; parts: block, peg"):
        dqcad.build_model(MODELS / "parts.py", outputs=[tmp_path / "x.stl"], parts=["lid"])
    with pytest.raises(InputError, match="two outputs would both be written"):
        dqcad.build_model(TUBE, outputs=[tmp_path / "x.stl", tmp_path / "x.stl"])
    with pytest.raises(ModelError, match=r"raises.py:7 in helper\(\)"):
        dqcad.build_model(raises, outputs=[tmp_path / "x.stl"])
    assert names(tmp_path) == []


def test_a_failing_output_writes_none_of_the_outputs(tmp_path):
    existing = tmp_path / "m.stl"
    existing.write_bytes(b"previous")
    # the STL is fine; the STEP of a mesh-only part fails after the STL was written
    with pytest.raises(ModelError, match="part 'meshonly' could not be written as .step"):
        dqcad.build_model(MODELS / "meshonly.py", outputs=[existing, tmp_path / "m.step"])
    assert existing.read_bytes() == b"previous"
    assert names(tmp_path) == ["m.stl"]


def test_parts_and_their_placeholder(tmp_path):
    record = dqcad.build_model(
        MODELS / "parts.py", {"size": 8}, [tmp_path / "{set}-{part}.stl"], set_name="big"
    )
    assert [o.part for o in record.outputs] == ["block", "peg"] and record.set == "big"
    assert names(tmp_path) == ["big-block.stl", "big-peg.stl"]
    assert record.outputs[0].volume == pytest.approx(512.0)
    only = dqcad.build_model(MODELS / "parts.py", parts=["peg"])
    assert list(only.bodies) == ["peg"] and only.outputs == ()


@pytest.mark.parametrize("jobs", [1, 2])
def test_build_sets_records_a_failing_set_and_builds_the_others(tmp_path, jobs):
    sets = {"good": {"radius": 1}, "broken": {}, "wide": {"radius": 2}}  # default radius -1
    seen = []
    records = build_sets(
        MODELS / "raises.py", sets, [tmp_path / "{set}.stl"], jobs=jobs, on_record=seen.append
    )
    assert [r.set for r in records] == ["good", "broken", "wide"]
    assert [r.ok for r in records] == [True, False, True]
    assert sorted(r.set for r in seen) == ["broken", "good", "wide"]
    broken = records[1]
    assert broken.error_type == "ModelError" and "raises.py:7 in helper()" in broken.error
    assert all(r.bodies == {} for r in records)  # plain data, also from workers
    assert names(tmp_path) == ["good.stl", "wide.stl"]
    json.dumps([r.to_json() for r in records])


def test_build_sets_checks_every_set_first(tmp_path):
    with pytest.raises(InputError, match="parameter set 'bad': parameter 'radius'"):
        build_sets(TUBE, {"ok": {}, "bad": {"radius": "x"}}, [tmp_path / "{set}.stl"])
    with pytest.raises(InputError, match="2 parameter sets would all write"):
        build_sets(TUBE, {"a": {}, "b": {}}, [tmp_path / "x.stl"])
    assert names(tmp_path) == []


def test_a_step_output_is_built_from_the_b_rep_without_a_mesh(tmp_path):
    """Only mesh outputs mesh: an exact LERP net to STEP neither samples nor meshes it."""
    pytest.importorskip("OCP")
    model = tmp_path / "plate.py"
    model.write_text(
        "import dqcad\n\n\n"
        "def build(wall: float = 1.0):\n"
        "    grid = [[dqcad.frame((12.0 * i, 10.0 * j, (i - 1) * j), rotate=(6 * j, -5 * i, 0))\n"
        "             for j in range(3)] for i in range(3)]\n"
        "    return dqcad.thicken(dqcad.FrameNet(grid, method='lerp'), wall, along='z')\n"
    )
    record = dqcad.build_model(model, outputs=[tmp_path / "plate.step"], measure=False)
    (body,) = record.bodies.values()
    assert (tmp_path / "plate.step").stat().st_size > 0
    assert body.sampled is None
    assert not any(key[0] == "mesh" for key in body.__dict__.get("_kernel_results", {}))
    assert record.outputs[0].brep["exact_faces"] == 6  # two sheets, four ruled walls
    # An STL of the same model meshes it, from the net's own samples.
    record = dqcad.build_model(model, outputs=[tmp_path / "plate.stl"], measure=False)
    assert next(iter(record.bodies.values())).sampled is not None
