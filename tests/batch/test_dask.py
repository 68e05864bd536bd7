"""The Dask route on a real ``distributed`` cluster of worker processes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import jsonschema
import numpy as np
import psutil
import pytest
from PIL import Image

from dqcad.batch.cache import BuildCache
from dqcad.batch.dask import build_on_cluster
from dqcad.batch.runner import build_batch
from dqcad.models import load_model

from .conftest import SCHEMA, SPRING, run_cli, spring_sets, write_sets


def _address(client) -> str:
    return client.scheduler.address


def test_cluster_is_two_local_worker_processes(client):
    workers = client.scheduler_info()["workers"]
    assert len(workers) == 2
    assert all(address.startswith("tcp://127.0.0.1:") for address in workers)
    pids = client.run(os.getpid)
    assert len(set(pids.values())) == 2 and os.getpid() not in pids.values()


def test_200_sets_match_the_local_workers_byte_for_byte(client, tmp_path):
    params = write_sets(tmp_path / "sets.json", spring_sets(200))
    (tmp_path / "local").mkdir()
    (tmp_path / "dask").mkdir()
    local = run_cli(
        "build", SPRING, "--params", params, "-o", tmp_path / "local" / "{set}.stl",
        "-j", "2", "--no-cache",
    )  # fmt: skip
    assert local.returncode == 0, local.stderr
    manifest = tmp_path / "dask" / "manifest.jsonl"
    dask = run_cli(
        "build", SPRING, "--params", params, "-o", tmp_path / "dask" / "{set}.stl",
        "--scheduler", _address(client), "--manifest", manifest,
    )  # fmt: skip
    assert dask.returncode == 0, dask.stderr
    assert "200 built, 0 from the cache, 0 failed" in dask.stderr
    assert (
        f"Dask dashboard: http://127.0.0.1:{client.scheduler_info()['services']['dashboard']}"
        in dask.stderr
    )
    names = sorted(p.name for p in (tmp_path / "local").glob("*.stl"))
    assert len(names) == 200
    assert names == sorted(p.name for p in (tmp_path / "dask").glob("*.stl"))
    for name in names:
        assert (tmp_path / "local" / name).read_bytes() == (tmp_path / "dask" / name).read_bytes()
    schema = json.loads(SCHEMA.read_text())
    lines = [json.loads(line) for line in manifest.read_text().splitlines()]
    assert [line["set"] for line in lines] == [f"s{i:04d}" for i in range(200)]
    for line in lines:
        jsonschema.validate(line, schema)
        assert line["ok"] and line["valid"] and not line["cache_hit"]
    # the measures are the mesh's: compare one with trimesh reading the written file
    import trimesh

    mesh = trimesh.load(tmp_path / "dask" / "s0007.stl")
    assert lines[7]["volume"] == pytest.approx(mesh.volume, rel=1e-6)
    assert lines[7]["bounding_box"]["min"] == pytest.approx(mesh.bounds[0], abs=1e-5)


def test_a_killed_worker_loses_no_set(client, slow_cube, tmp_path):
    model = load_model(slow_cube)
    sets = {f"c{i:02d}": {"size": 1.0 + i / 10, "delay": 0.1} for i in range(40)}
    pids = client.run(os.getpid)
    victim = next(iter(pids.values()))
    seen = []

    def kill_after_four(record):
        seen.append(record.set)
        if len(seen) == 4:
            os.kill(victim, signal.SIGKILL)

    records = build_on_cluster(
        client, model, sets, [str(tmp_path / "{set}.stl")], on_record=kill_after_four
    )
    assert len(seen) == 40 and all(r.ok for r in records), [r.error for r in records]
    assert not psutil.pid_exists(victim) or psutil.Process(victim).status() == "zombie"
    import trimesh

    for name, values in sets.items():  # every file is there, of the right cube
        mesh = trimesh.load(tmp_path / f"{name}.stl")
        assert mesh.volume == pytest.approx(values["size"] ** 3, rel=1e-6)  # float32 STL
    client.wait_for_workers(2, timeout=60)  # the nanny restarted the lost worker


def test_a_failing_set_is_recorded_and_the_others_finish(client, tmp_path):
    model = load_model(SPRING)
    sets = spring_sets(10)
    sets["s0004"] = {**sets["s0004"], "wire": 5.0, "pitch": 3.0}  # wire thicker than the pitch
    cache = BuildCache(tmp_path / "cache")
    results = build_batch(model, sets, [str(tmp_path / "{set}.stl")], client=client, cache=cache)
    failed = [r.record for r in results if not r.record.ok]
    assert [r.set for r in failed] == ["s0004"]
    assert failed[0].error_type == "ModelError"
    # the error names the user's model file, not the worker's private copy
    assert f"{SPRING}:" in failed[0].error and "dqcad-model-" not in failed[0].error
    assert "wire diameter below the pitch" in failed[0].error
    assert not (tmp_path / "s0004.stl").exists()
    assert len(list(tmp_path.glob("*.stl"))) == 9
    again = build_batch(model, sets, [str(tmp_path / "{set}.stl")], client=client, cache=cache)
    assert [r.cache_hit for r in again] == [name != "s0004" for name in sets]


def test_a_second_cluster_run_is_all_cache_hits(client, tmp_path):
    model = load_model(SPRING)
    sets = spring_sets(12, seed=5)
    cache = BuildCache(tmp_path / "cache")
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first = build_batch(model, sets, [str(tmp_path / "a" / "{set}.stl")], client=client,
                        cache=cache)  # fmt: skip
    assert all(r.record.ok and not r.cache_hit for r in first)

    def no_cluster():
        raise AssertionError("a run of cache hits must not need the cluster")

    second = build_batch(model, sets, [str(tmp_path / "b" / "{set}.stl")], connect=no_cluster,
                         cache=cache)  # fmt: skip
    assert all(r.cache_hit for r in second)
    for name in sets:
        a, b = (tmp_path / d / f"{name}.stl" for d in "ab")
        assert a.read_bytes() == b.read_bytes()
    assert [r.record.outputs[0].volume for r in first] == [
        r.record.outputs[0].volume for r in second
    ]


def test_url_outputs_are_written_by_the_workers(client, tmp_path):
    model = load_model(SPRING)
    sets = spring_sets(6)
    (tmp_path / "url").mkdir()
    (tmp_path / "file").mkdir()
    by_url = build_batch(
        model, sets, [f"file://{tmp_path}/url/{{set}}.stl"], client=client,
        cache=BuildCache(tmp_path / "cache"),
    )  # fmt: skip
    assert all(r.record.ok for r in by_url)
    assert not list((tmp_path / "cache").rglob("record.json"))  # the client never saw bytes
    build_batch(model, sets, [str(tmp_path / "file" / "{set}.stl")], client=client)
    for name in sets:
        assert (tmp_path / "url" / f"{name}.stl").read_bytes() == (
            tmp_path / "file" / f"{name}.stl"
        ).read_bytes()


HELPER_MODEL = '''"""A model that imports a module from its own folder."""

import dqcad
from dimensions import EDGE


def build(scale: float = 1.0):
    return dqcad.box(EDGE * scale)
'''


def test_model_and_its_sibling_module_travel_to_a_worker_elsewhere(tmp_path):
    """A `dask scheduler` and a `dask worker` whose folder is not the model's."""
    project = tmp_path / "project"
    project.mkdir()
    (project / "cube.py").write_text(HELPER_MODEL)
    (project / "dimensions.py").write_text("EDGE = 5.0\n")
    params = write_sets(tmp_path / "sets.json", {"a": {"scale": 1}, "b": {"scale": 2}})
    elsewhere = tmp_path / "worker-home"
    elsewhere.mkdir()
    scheduler_file = tmp_path / "scheduler.json"
    env = {**os.environ, "PYTHONPATH": ""}
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
         "--dashboard-address", "127.0.0.1:0", "--scheduler-file", str(scheduler_file)],
        cwd=elsewhere, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    worker = None
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        worker = subprocess.Popen(
            [sys.executable, "-m", "dask", "worker", address, "--nworkers", "1",
             "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"],
            cwd=elsewhere, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        out = tmp_path / "out"
        out.mkdir()
        result = run_cli(
            "build", project / "cube.py", "--params", params, "-o", out / "{set}.stl",
            "--scheduler", address, "--manifest", out / "m.jsonl", cwd=tmp_path,
        )  # fmt: skip
        assert result.returncode == 0, result.stderr
        lines = [json.loads(line) for line in (out / "m.jsonl").read_text().splitlines()]
        assert [line["volume"] for line in lines] == pytest.approx([125.0, 1000.0])
        assert not list(elsewhere.glob("*.stl"))  # the client wrote the files, in out/
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.terminate()
        for process in (worker, scheduler):
            if process is not None:
                try:
                    process.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()


def test_cli_local_cluster_with_contact_sheet(tmp_path):
    sets = spring_sets(6)
    sets["s0002"] = {"wire": 7.0}
    params = write_sets(tmp_path / "sets.json", sets)
    sheet = tmp_path / "sheet.png"
    manifest = tmp_path / "m.jsonl"
    result = run_cli(
        "build", SPRING, "--params", params, "-o", tmp_path / "{set}.stl", "-o",
        tmp_path / "{set}.3mf", "--scheduler", "local", "-j", "2", "--manifest", manifest,
        "--contact-sheet", sheet,
    )  # fmt: skip
    assert result.returncode == 1, result.stderr
    assert "1 of 6 parameter sets failed: s0002" in result.stderr
    assert "[set s0002]" in result.stderr
    schema = json.loads(SCHEMA.read_text())
    lines = [json.loads(line) for line in manifest.read_text().splitlines()]
    for line in lines:
        jsonschema.validate(line, schema)
    assert [line["ok"] for line in lines] == [True, True, False, True, True, True]
    # stl and 3mf of one part: the totals count the part once
    assert lines[0]["volume"] == pytest.approx(lines[0]["outputs"][0]["volume"])
    image = np.asarray(Image.open(sheet).convert("RGB"))
    assert image.shape == (2 * (160 + 18 + 4) + 4, 3 * (160 + 4) + 4, 3)
    tiles = [image[4 + r * 182 : 4 + r * 182 + 160, 4 + c * 164 : 4 + c * 164 + 160]
             for r in range(2) for c in range(3)]  # fmt: skip
    assert (tiles[2] == 200).all()  # the failed set's grey tile
    for tile in tiles[:2] + tiles[3:]:  # renders: the spring's blue-grey covers part of each
        bluish = (tile[..., 2].astype(int) - tile[..., 0]) > 25
        assert 0.02 < bluish.mean() < 0.9
    labels = image[4 + 160 : 4 + 178, 4 : 4 + 160]
    assert (labels.min(axis=2) < 128).any()  # text under the first tile


def test_ctrl_c_cancels_the_batch_and_leaves_no_process(slow_cube, tmp_path):
    sets = {f"c{i:03d}": {"size": 1.0 + i / 100, "delay": 0.3} for i in range(80)}
    params = write_sets(tmp_path / "sets.json", sets)
    out = tmp_path / "out"
    out.mkdir()
    process = subprocess.Popen(
        [sys.executable, "-m", "dqcad", "build", str(slow_cube), "--params", str(params),
         "-o", str(out / "{set}.stl"), "--scheduler", "local", "-j", "2",
         "--manifest", str(tmp_path / "m.jsonl")],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while len(list(out.glob("*.stl"))) < 3 and time.monotonic() < deadline:
            time.sleep(0.1)
        assert len(list(out.glob("*.stl"))) >= 3, "no sets finished"
        children = psutil.Process(process.pid).children(recursive=True)
        assert len(children) >= 2  # the workers (and their nannies)
        process.send_signal(signal.SIGINT)
        stderr = process.communicate(timeout=60)[1]
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert process.returncode == 130, stderr
    assert "interrupted" in stderr
    _, alive = psutil.wait_procs(children, timeout=30)
    assert not alive, f"left running: {alive}"
    written = list(out.glob("*.stl"))
    assert 0 < len(written) < len(sets)
    assert not list(out.glob(".*dqcad-tmp*"))
    for path in written:  # every file that is there is complete
        data = path.read_bytes()
        assert len(data) == 84 + 50 * int.from_bytes(data[80:84], "little")
    # the manifest lists sets finished before the interrupt (a set whose file had just been
    # written when the signal came may be missing: the client handles one at a time)
    lines = [json.loads(line) for line in (tmp_path / "m.jsonl").read_text().splitlines()]
    listed = {line["set"] for line in lines}
    assert listed <= {p.stem for p in written} and len(listed) >= len(written) - 1
    schema = json.loads(SCHEMA.read_text())
    for line in lines:
        jsonschema.validate(line, schema)


def test_workers_remove_their_private_model_copies_when_the_batch_ends(client, tmp_path):
    import tempfile
    from pathlib import Path

    from dqcad.batch.sources import ModelSources

    digest = ModelSources.of(load_model(SPRING).path).digest[:24]
    pids = set(client.run(os.getpid).values())

    def copies() -> list[Path]:
        return [p for p in Path(tempfile.gettempdir()).glob(f"dqcad-model-{digest}-*")]

    (tmp_path / "out").mkdir()
    records = build_on_cluster(
        client, load_model(SPRING), spring_sets(4), [str(tmp_path / "out" / "{set}.stl")]
    )
    assert all(r.ok for r in records)
    assert not [p for p in copies() if int(p.name.rsplit("-", 1)[1]) in pids]


def test_a_dead_process_copy_is_removed_by_the_next_load(tmp_path):
    import tempfile
    from pathlib import Path

    from dqcad.batch.sources import ModelSources, release

    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)  # fmt: skip
    stale = Path(tempfile.gettempdir()) / f"dqcad-model-{'0' * 24}-{gone.stdout.strip()}"
    (stale / "sub").mkdir(parents=True)
    (stale / "sub" / "model.py").write_text("x = 1\n")
    sources = ModelSources.of(load_model(SPRING).path)
    _, folder = sources.load()
    try:
        assert not stale.exists() and folder.name.endswith(f"-{os.getpid()}")
    finally:
        release(sources.digest)
    assert not folder.exists()
