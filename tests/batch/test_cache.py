"""The model's sources and the content-addressed build cache (local route, no cluster)."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import warnings

import jsonschema
import pytest

from dqcad.batch.cache import BuildCache, CacheWarning, default_cache_dir
from dqcad.batch.runner import build_batch
from dqcad.batch.sources import ModelSources
from dqcad.models import load_model, load_parameter_sets

from .conftest import SCHEMA, SPRING, run_cli, spring_sets, write_sets

MAIN = '''"""A model that imports a sibling module and a sibling package."""

import dqcad
import sizes
from shapes.blocks import block


def build(n: int = 1):
    return block(sizes.EDGE * n)
'''


@pytest.fixture
def project(tmp_path):
    folder = tmp_path / "project"
    (folder / "shapes").mkdir(parents=True)
    (folder / "model.py").write_text(MAIN)
    (folder / "sizes.py").write_text("EDGE = 3.0\n")
    (folder / "shapes" / "__init__.py").write_text("")
    (folder / "shapes" / "blocks.py").write_text(
        "import dqcad\n\n\ndef block(edge):\n    return dqcad.box(edge)\n"
    )
    (folder / "unrelated.py").write_text("X = 1\n")
    return folder


def test_sources_are_the_model_and_its_local_imports(project):
    sources = ModelSources.of(project / "model.py")
    assert sources.names == ["model.py", "shapes/__init__.py", "shapes/blocks.py", "sizes.py"]
    before = sources.digest
    (project / "unrelated.py").write_text("X = 2\n")
    assert ModelSources.of(project / "model.py").digest == before
    (project / "sizes.py").write_text("EDGE = 4.0\n")
    assert ModelSources.of(project / "model.py").digest != before


def test_sources_load_from_a_private_copy(project, tmp_path):
    sources = ModelSources.of(project / "model.py")
    (project / "sizes.py").unlink()  # the copy, not the original folder, is what loads
    model, folder = sources.load()
    assert folder != project and (folder / "sizes.py").read_text() == "EDGE = 3.0\n"
    assert model.build({"n": 2}).parts["model"].volume == pytest.approx(6.0**3)


def test_key_covers_parameters_tolerance_sources_and_names(project):
    sources = ModelSources.of(project / "model.py")
    key = BuildCache.key(sources, {"n": 1}, ["out/a.stl"], tolerance=(0.01, 5.0))
    assert key == BuildCache.key(sources, {"n": 1}, ["elsewhere/a.stl"], tolerance=(0.01, 5.0))
    others = [
        BuildCache.key(sources, {"n": 2}, ["out/a.stl"], tolerance=(0.01, 5.0)),
        BuildCache.key(sources, {"n": 1}, ["out/a.3mf"], tolerance=(0.01, 5.0)),
        BuildCache.key(sources, {"n": 1}, ["out/a.stl"], tolerance=(0.02, 5.0)),
        BuildCache.key(sources, {"n": 1}, ["out/a.stl"], tolerance=(0.01, 5.0), parts=["x"]),
    ]
    (project / "shapes" / "blocks.py").write_text("import dqcad\ndef block(e): return 0\n")
    changed = ModelSources.of(project / "model.py")
    others.append(BuildCache.key(changed, {"n": 1}, ["out/a.stl"], tolerance=(0.01, 5.0)))
    assert len({key, *others}) == 6


def test_second_batch_is_all_hits_with_identical_files(tmp_path):
    model = load_model(SPRING)
    sets = spring_sets(12)
    cache = BuildCache(tmp_path / "cache")
    first = build_batch(model, sets, [str(tmp_path / "a" / "{set}.stl")], cache=cache)
    assert not any(r.cache_hit for r in first) and all(r.record.ok for r in first)
    second = build_batch(model, sets, [str(tmp_path / "b" / "{set}.stl")], cache=cache)
    assert all(r.cache_hit for r in second)
    for name in sets:
        assert (tmp_path / "a" / f"{name}.stl").read_bytes() == (
            tmp_path / "b" / f"{name}.stl"
        ).read_bytes()
    assert [r.record.outputs[0].volume for r in first] == [
        r.record.outputs[0].volume for r in second
    ]
    # one changed set is the only one rebuilt
    sets["s0003"] = {**sets["s0003"], "turns": 2.75}
    third = build_batch(model, sets, [str(tmp_path / "b" / "{set}.stl")], cache=cache)
    assert [n for n, r in zip(sets, third, strict=True) if not r.cache_hit] == ["s0003"]


@pytest.fixture(autouse=True)
def _outs(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()


def test_a_damaged_entry_is_a_miss_and_failures_are_not_stored(tmp_path):
    model = load_model(SPRING)
    sets = {"good": {"per_turn": 12, "turns": 1}, "bad": {"wire": 7.0}}
    cache = BuildCache(tmp_path / "cache")
    first = build_batch(model, sets, [str(tmp_path / "a" / "{set}.stl")], cache=cache)
    assert [r.record.ok for r in first] == [True, False]
    (stored,) = (tmp_path / "cache").rglob("0.stl")
    stored.write_bytes(stored.read_bytes()[:-10])
    with pytest.warns(CacheWarning, match="its file 0.stl was changed"):
        again = build_batch(model, sets, [str(tmp_path / "a" / "{set}.stl")], cache=cache)
    assert [r.cache_hit for r in again] == [False, False]
    assert not list((tmp_path / "cache").rglob("*dqcad-tmp*"))
    record = json.loads(next((tmp_path / "cache").rglob("record.json")).read_text())
    data = (stored.parent / "0.stl").read_bytes()
    assert record["outputs"][0]["sha256"] == hashlib.sha256(data).hexdigest()


def test_an_edited_record_is_a_miss_with_a_warning_and_the_true_volume_returns(tmp_path):
    model = load_model(SPRING)
    sets = {"good": {"per_turn": 12, "turns": 1}}
    cache = BuildCache(tmp_path / "cache")
    (first,) = build_batch(model, sets, [str(tmp_path / "a" / "{set}.stl")], cache=cache)
    true_volume = first.record.outputs[0].volume
    (path,) = (tmp_path / "cache").rglob("record.json")
    record = json.loads(path.read_text())
    record["outputs"][0]["volume"] = 12345.0  # a hand edit that keeps the files' hashes
    path.write_text(json.dumps(record))
    with pytest.warns(CacheWarning, match="record.json was changed after it was stored"):
        (again,) = build_batch(model, sets, [str(tmp_path / "b" / "{set}.stl")], cache=cache)
    assert not again.cache_hit and again.record.outputs[0].volume == true_volume
    # The rebuilt entry is sealed again and hits without a warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (third,) = build_batch(model, sets, [str(tmp_path / "b" / "{set}.stl")], cache=cache)
    assert third.cache_hit and third.record.outputs[0].volume == true_volume
    # A record that is no JSON at all is a miss with a warning too, not an error.
    path.write_text("{not json")
    with pytest.warns(CacheWarning, match="cannot be read"):
        (fourth,) = build_batch(model, sets, [str(tmp_path / "b" / "{set}.stl")], cache=cache)
    assert not fourth.cache_hit and fourth.record.ok


def test_default_folder_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("DQCAD_CACHE_DIR", str(tmp_path / "x"))
    assert default_cache_dir() == tmp_path / "x"
    monkeypatch.delenv("DQCAD_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_dir() == tmp_path / "xdg" / "dqcad"


def test_cli_rerun_is_cached_and_no_cache_rebuilds(tmp_path):
    params = write_sets(tmp_path / "sets.json", spring_sets(4))
    manifest = tmp_path / "m.jsonl"
    args = ["build", SPRING, "--params", params, "-o", tmp_path / "a" / "{set}.stl", "-j", "1"]
    first = run_cli(*args, "--manifest", manifest)
    assert first.returncode == 0, first.stderr
    assert "4 built, 0 from the cache" in first.stderr
    second = run_cli(*args, "--manifest", manifest)
    assert "0 built, 4 from the cache" in second.stderr
    lines = [json.loads(line) for line in manifest.read_text().splitlines()]
    schema = json.loads(SCHEMA.read_text())
    for line in lines:
        jsonschema.validate(line, schema)
    assert [line["cache_hit"] for line in lines] == [True] * 4
    third = run_cli(*args, "--no-cache")
    assert third.returncode == 0 and "from the cache" not in third.stderr
    # all hits: the cluster is never contacted (nothing listens on port 9)
    fourth = run_cli(*args, "--scheduler", "tcp://127.0.0.1:9")
    assert fourth.returncode == 0, fourth.stderr
    assert "0 built, 4 from the cache" in fourth.stderr


def test_plain_build_does_not_import_dask(tmp_path):
    params = write_sets(tmp_path / "sets.json", spring_sets(2))
    code = (
        "import sys\nfrom dqcad.cli import main\n"
        f"status = main(['build', {str(SPRING)!r}, '--params', {str(params)!r}, '-o', "
        f"{str(tmp_path / 'a' / '{set}.stl')!r}, '-j', '1', '--manifest', "
        f"{str(tmp_path / 'm.jsonl')!r}])\n"
        "loaded = sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed'))\n"
        "print(status, loaded)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.stdout.strip() == "0 []", result.stderr
    assert len(list((tmp_path / "a").glob("*.stl"))) == 2


def test_readme_sample_command_makes_eight_sets(tmp_path):
    out = tmp_path / "sets.json"
    result = run_cli("sample", SPRING, "--grid", "turns=2:8:4", "--grid", "wire=1,1.5", "-o", out)
    assert result.returncode == 0, result.stderr
    sets = load_parameter_sets(out)
    assert [(float(s["turns"]), float(s["wire"])) for s in sets.values()] == [
        (t, w) for t in (2.0, 4.0, 6.0, 8.0) for w in (1.0, 1.5)
    ]


def test_contact_sheet_without_pillow_names_the_extra_before_building(tmp_path):
    params = write_sets(tmp_path / "sets.json", spring_sets(2))
    code = (
        "import sys\nsys.modules['PIL'] = None  # as if Pillow were not installed\n"
        "from dqcad.cli import main\n"
        f"sys.exit(main(['build', {str(SPRING)!r}, '--params', {str(params)!r}, '-o', "
        f"{str(tmp_path / 'a' / '{set}.stl')!r}, '--contact-sheet', "
        f"{str(tmp_path / 'sheet.png')!r}]))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 2, result.stderr
    assert "--contact-sheet needs Pillow" in result.stderr
    assert "pip install 'dqcad[dask]'" in result.stderr
    assert not list((tmp_path / "a").iterdir())


def test_progress_bar_on_a_terminal(tmp_path):
    params = write_sets(tmp_path / "sets.json", {**spring_sets(5), "bad": {"wire": 9.0}})
    status, stderr = _on_terminal(
        "build", SPRING, "--params", params, "-o", tmp_path / "a" / "{set}.stl", "-j", "1"
    )
    assert status == 1
    assert "[####################] 6/6 done, 1 failed" in stderr
    assert "sets/s" not in stderr and "/s, ETA " in stderr
    assert "(cached)" not in stderr and "wrote " in stderr


def _on_terminal(*args):
    import os
    import pty

    leader, follower = pty.openpty()
    process = subprocess.Popen(
        [sys.executable, "-m", "dqcad", *map(str, args)], stdout=subprocess.DEVNULL,
        stderr=follower,
    )  # fmt: skip
    os.close(follower)
    chunks = []
    while True:
        try:
            data = os.read(leader, 4096)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    status = process.wait(timeout=120)
    os.close(leader)
    return status, b"".join(chunks).decode("utf-8", "replace")


def test_the_docs_manifest_example_fits_the_schema():
    import re

    text = (SCHEMA.parent / "batch.md").read_text()
    (example,) = re.findall(r"```json\n(.*?)```", text, flags=re.S)
    jsonschema.validate(json.loads(example), json.loads(SCHEMA.read_text()))
    jsonschema.Draft202012Validator.check_schema(json.loads(SCHEMA.read_text()))


def test_a_url_output_without_a_cluster_says_to_add_one(tmp_path):
    result = run_cli("build", SPRING, "-o", f"file://{tmp_path}/spring.stl")
    assert result.returncode == 2
    assert "output URLs are written by the workers of a Dask cluster" in result.stderr
    assert "--scheduler" in result.stderr and not (tmp_path / "spring.stl").exists()
