"""The viewer server: each endpoint, what it refuses, and builds that fail in every way."""

from __future__ import annotations

import io
import json
import os
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
import zipfile
from xml.etree import ElementTree

import numpy as np
import pytest
import trimesh

from dqcad.errors import InputError
from dqcad.viewer.server import STATIC, ViewerServer, check_loopback, static_files


def _mesh(data: bytes, kind: str) -> trimesh.Trimesh:
    if kind == "3mf":  # read with the standard library (trimesh's 3MF reader needs networkx)
        ns = "{http://schemas.microsoft.com/3dmanufacturing/core/2015/02}"
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            root = ElementTree.fromstring(archive.read("3D/3dmodel.model"))
        assert root.get("unit") == "millimeter"
        vertices = [[float(v.get(k)) for k in "xyz"] for v in root.iter(f"{ns}vertex")]
        faces = [[int(t.get(k)) for k in ("v1", "v2", "v3")] for t in root.iter(f"{ns}triangle")]
        return trimesh.Trimesh(vertices, faces, process=False)
    return trimesh.load(io.BytesIO(data), file_type=kind, force="mesh")


def test_page_and_assets(viewer, http):
    status, headers, body = http(viewer, "GET", "/")
    assert status == 200 and headers["Content-Type"].startswith("text/html")
    assert b'type="importmap"' in body and b"/static/viewer.js" in body
    for path, kind in [
        ("/static/viewer.js", "text/javascript"),
        ("/static/viewer.css", "text/css"),
        ("/static/vendor/three/build/three.module.js", "text/javascript"),
        ("/static/vendor/three/addons/loaders/GLTFLoader.js", "text/javascript"),
    ]:
        status, headers, body = http(viewer, "GET", path)
        assert status == 200, path
        assert headers["Content-Type"].startswith(kind)
        assert body == (STATIC / path.removeprefix("/static/")).read_bytes()
    status, _, body = http(viewer, "GET", "/static/vendor/three/LICENSE")
    assert status == 200 and b"MIT" in body


def test_state_glb_and_scene(viewer, http):
    status, _, body = http(viewer, "GET", "/api/state")
    state = json.loads(body)
    assert status == 200 and state["status"] == "ready" and state["version"] == 1
    assert state["values"] == {"size": 10.0}
    assert state["schema"]["parameters"][0]["unit"] == "mm"
    status, headers, glb = http(viewer, "GET", "/api/model.glb?v=1")
    assert status == 200 and headers["Content-Type"] == "model/gltf-binary"
    mesh = _mesh(glb, "glb")
    # the GLB node converts mm -> m; trimesh applies it
    assert mesh.volume == pytest.approx(1000.0 * 1e-9, rel=1e-6)
    status, _, body = http(viewer, "GET", "/api/scene.json")
    scene = json.loads(body)
    assert scene["triangleCount"] == len(mesh.faces)
    assert np.allclose(scene["bounds"], [[-5, -5, -5], [5, 5, 5]])
    assert scene["frameSets"] == [] and scene["fields"] == {}


def test_downloads_are_what_is_shown(viewer, http):
    status, headers, stl = http(viewer, "GET", "/api/download/box.stl")
    assert status == 200 and 'filename="box.stl"' in headers["Content-Disposition"]
    assert _mesh(stl, "stl").volume == pytest.approx(1000.0, rel=1e-9)
    status, _, three_mf = http(viewer, "GET", "/api/download/box.3mf")
    assert status == 200 and _mesh(three_mf, "3mf").volume == pytest.approx(1000.0, rel=1e-9)
    status, _, _ = http(viewer, "GET", "/api/download/other.stl")
    assert status == 404
    status, _, _ = http(viewer, "GET", "/api/download/box.obj")
    assert status == 404


def test_step_download_is_built_in_the_worker(viewer, http, tmp_path):
    pytest.importorskip("build123d")
    status, headers, step = http(viewer, "GET", "/api/download/box.step")
    assert status == 200, step
    assert step.startswith(b"ISO-10303-21;")
    # re-read it with the B-rep kernel: a 10 mm cube
    path = tmp_path / "box.step"
    path.write_bytes(step)
    code = "import sys, build123d as b; print(b.import_step(sys.argv[1]).volume)"
    out = subprocess.run(
        [sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True
    )
    assert float(out.stdout.split()[-1]) == pytest.approx(1000.0, rel=1e-6)


def test_params_rebuild(viewer, http):
    status, _, _ = http(viewer, "POST", "/api/params", {"values": {"size": 20}})
    assert status == 202
    state = viewer.wait_for(lambda s: s["version"] >= 2 and s["status"] != "building", 60)
    assert state["status"] == "ready" and state["values"] == {"size": 20.0}
    _, _, stl = http(viewer, "GET", "/api/download/box.stl")
    assert _mesh(stl, "stl").volume == pytest.approx(20 * 20 * 10, rel=1e-9)
    # out of bounds: the model's own check, reported; the last good model stays
    http(viewer, "POST", "/api/params", {"values": {"size": 99}})
    state = viewer.wait_for(lambda s: s["status"] == "error", 60)
    assert "size" in state["error"]["error"] and "50" in state["error"]["error"]
    assert state["version"] == 2
    status, _, glb = http(viewer, "GET", "/api/model.glb")
    assert status == 200 and _mesh(glb, "glb").volume == pytest.approx(4000e-9, rel=1e-6)


def test_page_values_override_the_command_line_start(model_dir, http):
    with ViewerServer(model_dir / "box.py", ["size=7"], timeout=5.0) as server:
        assert server.wait_for(lambda s: s["version"] == 1, 120)["values"] == {"size": 7.0}
        http(server, "POST", "/api/params", {"values": {"size": 20}})
        state = server.wait_for(lambda s: s["version"] == 2, 60)
        assert state["values"] == {"size": 20.0}
        # a save rebuilds with the page's values, not the command line's
        model = model_dir / "box.py"
        model.write_text(model.read_text() + "\n")
        assert server.wait_for(lambda s: s["version"] == 3, 60)["values"] == {"size": 20.0}


def test_post_refusals(viewer, http):
    body = json.dumps({"values": {"size": 12}}).encode()
    assert http(viewer, "POST", "/api/params", body, {"Content-Type": "text/plain"})[0] == 415
    headers = {"Content-Type": "application/json", "Origin": "http://evil.example"}
    assert http(viewer, "POST", "/api/params", body, headers)[0] == 403
    assert http(viewer, "POST", "/api/params", {"values": 3})[0] == 400
    assert http(viewer, "POST", "/api/other", {"values": {}})[0] == 404
    assert viewer.state.version == 1  # nothing was rebuilt


def _raw(viewer, request: bytes) -> bytes:
    with socket.create_connection(("127.0.0.1", viewer.port), timeout=20) as conn:
        conn.sendall(request)
        out = b""
        while chunk := conn.recv(65536):
            out += chunk
    return out


def test_post_deep_json_and_a_short_body_get_an_answer(viewer):
    # JSON nested past Python's recursion limit: a 400, not a dropped connection
    body = b"[" * 200_000 + b"]" * 200_000
    head = f"POST /api/params HTTP/1.1\r\nHost: 127.0.0.1:{viewer.port}\r\n"
    head += "Content-Type: application/json\r\nConnection: close\r\n"
    reply = _raw(viewer, (head + f"Content-Length: {len(body)}\r\n\r\n").encode() + body)
    assert reply.startswith(b"HTTP/1.1 400"), reply[:200]
    assert b"nested" in reply
    # a body shorter than its Content-Length: the thread gives up instead of waiting forever
    viewer.httpd.RequestHandlerClass.timeout = 1.0
    reply = _raw(viewer, (head + "Content-Length: 500\r\n\r\n").encode() + b'{"values": {}}')
    assert reply.startswith(b"HTTP/1.1 408"), reply[:200]
    assert viewer.state.version == 1  # nothing was rebuilt


def test_host_header_must_be_the_loopback(viewer, http):
    # a page on another name resolving to 127.0.0.1 (DNS rebinding) gets nothing
    status, _, _ = http(viewer, "GET", "/api/state", headers={"Host": "evil.example"})
    assert status == 403
    assert http(viewer, "GET", "/", headers={"Host": f"localhost:{viewer.port}"})[0] == 200


@pytest.mark.parametrize(
    "path",
    [
        "/static/../server.py",
        "/static/../../viewer/server.py",
        "/static/%2e%2e/server.py",
        "/static/%2E%2E%2Fserver.py",
        "/static/vendor/../../server.py",
        "/static/..%2fserver.py",
        "/static//etc/passwd",
        "/static/%2fetc%2fpasswd",
        "/../../../../etc/passwd",
        "/etc/passwd",
        "/static/vendor/three/../../../worker.py",
        "/api/download/../server.py",
        "/api/download/..%2f..%2fetc%2fpasswd.stl",
        "/static/vendor",
        "/static/",
        "/api/model.glb/../../server.py",
    ],
)
def test_no_path_traversal(viewer, http, path):
    status, _, body = http(viewer, "GET", path)
    assert status == 404, (path, body[:200])


def test_symlinks_in_the_assets_are_not_served(tmp_path):
    root = tmp_path / "static"
    (root / "sub").mkdir(parents=True)
    (root / "page.js").write_text("ok")
    secret = tmp_path / "secret.txt"
    secret.write_text("secret")
    os.symlink(secret, root / "link.txt")
    os.symlink(tmp_path, root / "sub" / "up")
    files = static_files(root)
    assert set(files) == {"page.js"}
    # the real asset folder has no links and no files outside it
    for name, path in static_files().items():
        assert not path.is_symlink() and path.resolve().is_relative_to(STATIC), name


def test_non_loopback_binding_is_refused(model_dir):
    for host in ("0.0.0.0", "192.168.1.10", "::", "example.com", ""):
        with pytest.raises(InputError, match="loopback"):
            ViewerServer(model_dir / "box.py", host=host)
    assert check_loopback("localhost") == "127.0.0.1"
    assert check_loopback("::1") == "::1"


def test_the_server_listens_on_the_loopback_only(viewer):
    assert viewer.httpd.server_address[0] == "127.0.0.1"
    addresses = {a[4][0] for a in socket.getaddrinfo(socket.gethostname(), None)}
    outside = [a for a in addresses if not a.startswith("127.") and a != "::1"]
    for address in outside[:1]:
        with pytest.raises(OSError):
            socket.create_connection((address, viewer.port), timeout=2).close()


def test_events_stream_the_state(viewer):
    url = viewer.url + "api/events"
    with urllib.request.urlopen(url, timeout=30) as stream:
        assert stream.headers["Content-Type"] == "text/event-stream"
        lines = []
        while not lines or lines[-1] != b"\n":
            lines.append(stream.readline())
    assert lines[0] == b"event: state\n"
    state = json.loads(lines[1].removeprefix(b"data: "))
    assert state["status"] == "ready" and state["version"] == 1


def _shows(server: ViewerServer, extent: list[float]):  # type: ignore[no-untyped-def]
    """A wait_for predicate: the shown build is ready and its mesh spans ``extent`` (mm)."""

    def predicate(state: dict) -> bool:
        folder = server.state.build_dir
        if state["status"] != "ready" or folder is None:
            return False
        try:
            vertices = np.load(folder / "vertices.npy")
        except OSError:  # replaced by a newer build meanwhile: the next change wakes us
            return False
        return bool(np.allclose(np.ptp(vertices, axis=0), extent))

    return predicate


# Under load a save can reach the watcher as two changes (the truncation, then the text), so
# these tests wait for what the page must end up showing, not for a count of versions; the
# deadlines are generous because a loaded machine may take a minute to build.


def test_live_reload_of_model_and_helper(viewer, model_dir):
    model = model_dir / "box.py"
    assert str((model_dir / "box_helper.py").resolve()) in viewer.watch_files
    model.write_text(model.read_text().replace("= 10.0):", "= 12.0):"))
    state = viewer.wait_for(_shows(viewer, [12, 12, 10]), 180)
    assert state["values"] == {"size": 12.0} and state["version"] >= 2
    (model_dir / "box_helper.py").write_text("HEIGHT = 30.0\n")
    viewer.wait_for(_shows(viewer, [12, 12, 30]), 180)


def test_polling_fallback(model_dir):
    with ViewerServer(model_dir / "box.py", timeout=60.0, polling=True) as server:
        server.wait_for(_shows(server, [10, 10, 10]), 180)
        # no pause: a save straight after the build is caught (the poll compares with what
        # the build saw, also for the helper it found)
        (model_dir / "box_helper.py").write_text("HEIGHT = 25.0\n")
        server.wait_for(_shows(server, [10, 10, 25]), 180)
        (model_dir / "box.py").write_text(
            (model_dir / "box.py").read_text().replace("= 10.0)", "= 4.0)")
        )
        server.wait_for(_shows(server, [4, 4, 25]), 180)


def test_a_save_before_the_watcher_watches_is_not_lost(model_dir):
    # the helper changes after the first build saw it but before a (re)started watcher
    # watches: the watcher's first look compares with what the build saw
    with ViewerServer(model_dir / "box.py", timeout=60.0, watch=False) as server:
        server.wait_for(_shows(server, [10, 10, 10]), 180)
        (model_dir / "box_helper.py").write_text("HEIGHT = 20.0\n")
        thread = threading.Thread(target=server._watch_loop, daemon=True)
        server._threads.append(thread)
        thread.start()
        server.wait_for(_shows(server, [10, 10, 20]), 180)


BREAKS = {
    "exception": ("    x = 1 / 0\n", "ZeroDivisionError"),
    "endless loop": ("    while True:\n        pass\n", "did not finish within 3 s"),
    "segfault": ("    import ctypes\n    ctypes.string_at(0)\n", "crashed (SIGSEGV"),
    "os._exit": ("    import os\n    os._exit(3)\n", "os._exit(3)"),
}


def test_failures_show_file_and_line_and_keep_the_last_model(model_dir):
    model = model_dir / "box.py"
    good = model.read_text()
    ret = "    return dqcad.box((size, size, box_helper.HEIGHT), center=True)"
    line = good.splitlines().index(ret) + 1  # 1-based
    with ViewerServer(model, timeout=3.0) as server:
        server.wait_for(lambda s: s["version"] == 1, 120)
        for name, (code, message) in BREAKS.items():
            good_version = server.state.version
            model.write_text(good.replace("    return dqcad.box", code + "    return dqcad.box"))
            state = server.wait_for(lambda s: s["status"] == "error", 60)
            error = state["error"]
            assert message in error["error"], (name, error)
            assert error["file"] == str(model.resolve()), (name, error)
            # the inserted code occupies lines line .. line + n - 1
            assert line <= error["line"] < line + code.count("\n"), (name, error)
            assert f"box.py:{error['line']}" in error["error"].splitlines()[0], name
            assert state["version"] == good_version  # the last good model is still served
            assert (server.state.build_dir / "model.glb").is_file()
            model.write_text(good)
            server.wait_for(lambda s: s["status"] == "ready", 60)
        model.write_text(good.replace("center=True)", "center=True"))
        error = server.wait_for(lambda s: s["status"] == "error", 60)["error"]
        assert "SyntaxError" in error["error"] and error["line"] == line


HOSTILE = """import os, sys, time
import dqcad


def build(size: float = 10.0):
    sys.stderr.write("x" * 30_000_000)  # floods stderr: the server keeps only the end
    os.write(1, b"not a reply, and no newline")  # C-level writes to fd 1
    if os.fork() == 0:  # a child that would outlive the worker
        with open(os.environ["PIDFILE"], "w") as f:
            f.write(str(os.getpid()))
        time.sleep(300)
        os._exit(0)
    if os.environ.get("EXIT"):
        sys.exit(3)
    return dqcad.box((size, size, size))
"""


@pytest.mark.parametrize("exits", [False, True])
def test_hostile_model_output_forks_and_exit(tmp_path, monkeypatch, exits):
    from dqcad.viewer.builds import WorkerPool

    model = tmp_path / "hostile.py"
    model.write_text(HOSTILE)
    pidfile = tmp_path / "child.pid"
    monkeypatch.setenv("PIDFILE", str(pidfile))
    monkeypatch.setenv("EXIT", "1" if exits else "")
    pool = WorkerPool(30.0)
    try:
        out = tmp_path / "out"
        out.mkdir()
        job = {
            "job": "build",
            "model": str(model),
            "values": {},
            "assignments": [],
            "out": str(out),
        }
        reply = pool.run(job, [str(model)])
        if exits:  # sys.exit() is the model's error, with its line
            assert not reply["ok"] and "sys.exit() with 3" in reply["error"]
            line = HOSTILE.splitlines().index("        sys.exit(3)") + 1
            assert f"hostile.py:{line}" in reply["error"]
        else:
            assert reply["ok"], reply
            assert np.load(out / "faces.npy").shape[0] == 12
        child = int(pidfile.read_text())
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:  # the worker's process group goes when it exits
            try:
                os.kill(child, 0)
            except ProcessLookupError:
                break
            time.sleep(0.1)
        else:
            os.kill(child, 9)
            pytest.fail("a process the model forked outlived its worker")
    finally:
        pool.close()


def test_step_download_refused_when_the_model_changed_since_it_was_shown(model_dir, http):
    # the STEP file is built from the model's source on demand: once the source moved on it
    # would be another solid than the one shown (and than the STL download)
    model = model_dir / "box.py"
    server = ViewerServer(model, timeout=30.0, watch=False).start()
    try:
        server.wait_for(lambda s: s["status"] != "building", 120)
        model.write_text(model.read_text().replace("box_helper.HEIGHT)", "3 * box_helper.HEIGHT)"))
        status, _, body = http(server, "GET", "/api/download/box.step")
        assert status == 409, body[:200]
        assert b"changed since the shown build" in body
        server.request_build()
        server.wait_for(lambda s: s["version"] >= 2, 120)
        assert http(server, "GET", "/api/download/box.step")[0] == 200
    finally:
        server.close()


def _open_stream(server: ViewerServer):  # type: ignore[no-untyped-def]
    """An event stream of ``server`` with its first event read, or the HTTPError refusing it."""
    try:
        stream = urllib.request.urlopen(server.url + "api/events", timeout=60)
    except urllib.error.HTTPError as exc:
        return exc
    assert stream.readline() == b"event: state\n"
    return stream


def test_event_streams_are_capped_with_a_reason(model_dir):
    with ViewerServer(model_dir / "box.py", timeout=60.0, watch=False, max_streams=2) as server:
        server.wait_for(lambda s: s["status"] != "building", 180)
        first, second = _open_stream(server), _open_stream(server)
        refused = _open_stream(server)
        assert isinstance(refused, urllib.error.HTTPError) and refused.code == 503
        reason = refused.read().decode()
        assert "too many pages" in reason and "limit is 2 event streams" in reason
        # the state and the model are still served to everyone
        assert urllib.request.urlopen(server.url + "api/state", timeout=60).status == 200
        first.close()  # a closed page frees its slot: within a bounded time a new one gets in
        deadline = time.monotonic() + 120
        while isinstance(again := _open_stream(server), urllib.error.HTTPError):
            assert time.monotonic() < deadline, "the closed stream's slot was never freed"
            time.sleep(0.2)
        again.close()
        second.close()


def test_stream_and_memory_limits_are_checked():
    with pytest.raises(InputError, match="positive number of event streams"):
        ViewerServer("box.py", max_streams=0)
    with pytest.raises(InputError, match="memory limit in bytes"):
        ViewerServer("box.py", memory_limit=-5)
    from dqcad.viewer.server import default_memory_limit

    total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    assert default_memory_limit() == max(total // 2, 2**30)


HUNGRY = """import numpy as np
import dqcad


def build(size: float = 10.0):
    if size > 10.0:
        block = np.ones(int(3 * 2**30 / 8))  # 3 GiB
        size += float(block[0])
    return dqcad.box((size, size, size))
"""


def test_a_model_over_the_memory_limit_fails_and_the_last_model_stays(tmp_path, http):
    model = tmp_path / "hungry.py"
    model.write_text(HUNGRY)
    line = HUNGRY.splitlines().index("        block = np.ones(int(3 * 2**30 / 8))  # 3 GiB") + 1
    with ViewerServer(model, timeout=60.0, watch=False, memory_limit=2**30) as server:
        server.wait_for(lambda s: s["status"] != "building", 180)
        assert server.state.version == 1
        glb = http(server, "GET", "/api/model.glb")[2]
        server.request_build({"size": 20.0})
        state = server.wait_for(lambda s: s["status"] == "error", 180)
        error = state["error"]
        assert "MemoryError" in error["error"], error
        assert "memory limit of 1,024 MB" in error["error"] and "--memory-limit" in error["error"]
        assert error["file"] == str(model.resolve()) and error["line"] == line
        # the last good model is still what is served
        assert state["version"] == 1
        status, _, body = http(server, "GET", "/api/model.glb")
        assert status == 200 and body == glb
        server.request_build({"size": 8.0})
        server.wait_for(lambda s: s["status"] == "ready" and s["version"] == 2, 180)


HELD = """from pathlib import Path
import time

import dqcad


def build(size: float = 10.0):
    here = Path(__file__).parent
    if size == 10.0 and (here / "hold").exists():  # the STEP export waits for the test
        (here / "held").write_text("")
        deadline = time.monotonic() + 300
        while (here / "hold").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
    return dqcad.box((size, size, size), center=True)
"""


def test_step_download_survives_a_rebuild_that_replaces_the_shown_model(tmp_path):
    # the page asked for the STEP of the 10 mm cube; while it is exported a slider makes the
    # 30 mm one, which replaces the shown build: the answer is still the 10 mm cube's STEP
    import re
    import threading

    model = tmp_path / "held.py"
    model.write_text(HELD)
    with ViewerServer(model, timeout=300.0, watch=False) as server:
        server.wait_for(lambda s: s["status"] == "ready", 180)
        (tmp_path / "hold").write_text("")
        answer: list = []
        url = server.url + "api/download/held.step"
        fetch = threading.Thread(
            target=lambda: answer.append(urllib.request.urlopen(url, timeout=600))
        )
        fetch.start()
        deadline = time.monotonic() + 300
        while not (tmp_path / "held").exists():  # the export's build is running
            assert time.monotonic() < deadline and fetch.is_alive()
            time.sleep(0.05)
        server.request_build({"size": 30.0})
        server.wait_for(lambda s: s["version"] == 2, 300)
        (tmp_path / "hold").unlink()
        fetch.join(600)
        response = answer[0]
        assert response.status == 200
        points = re.findall(rb"CARTESIAN_POINT\('[^']*',\(([^)]*)\)\)", response.read())
        coords = np.array([[float(x) for x in p.split(b",")] for p in points if p.count(b",") == 2])
        assert np.abs(coords).max() == pytest.approx(5.0)  # the 10 mm cube, centred
