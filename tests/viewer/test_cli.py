"""`dqcad view` as users run it: a real subprocess, the loopback rule and lazy imports."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest


def dqcad(*args: str, timeout: float = 120, **kwargs):  # type: ignore[no-untyped-def]
    return subprocess.run(
        [sys.executable, "-m", "dqcad", *map(str, args)],
        capture_output=True, text=True, timeout=timeout, **kwargs,
    )  # fmt: skip


def test_view_serves_until_interrupted(model_dir):
    import socket

    with socket.socket() as probe:  # a free port to ask for
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    proc = subprocess.Popen(
        [sys.executable, "-m", "dqcad", "view", str(model_dir / "box.py"), "--no-browser",
         "-P", "size=7", "--port", str(port)],
        stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        line = proc.stderr.readline()
        match = re.search(r"at (http://127\.0\.0\.1:(\d+)/)", line)
        assert match and int(match.group(2)) == port, line
        url = match.group(1)
        deadline = time.monotonic() + 120
        while True:
            with urllib.request.urlopen(url + "api/state", timeout=30) as r:
                state = json.loads(r.read())
            if state["status"] != "building" or time.monotonic() > deadline:
                break
            time.sleep(0.2)
        assert state["status"] == "ready" and state["values"] == {"size": 7.0}
        built = proc.stderr.readline()
        assert built.startswith("built box.py: 12 triangles")
    finally:
        proc.send_signal(signal.SIGINT)
        _, rest = proc.communicate(timeout=30)
    assert proc.returncode == 0
    assert "stopped" in rest


def test_view_refuses_a_non_loopback_host(model_dir):
    run = dqcad("view", model_dir / "box.py", "--no-browser", "--host", "0.0.0.0")
    assert run.returncode == 2
    assert "expected a loopback address" in run.stderr and "'0.0.0.0'" in run.stderr


HUNGRY = """import numpy as np
import dqcad


def build(size: float = 10.0):
    block = np.ones(int(size * 2**30 / 8))  # size GiB
    return dqcad.box((size, size, float(block[0])))
"""


def test_view_memory_limit_reaches_the_build(tmp_path):
    (tmp_path / "hungry.py").write_text(HUNGRY)
    proc = subprocess.Popen(
        [sys.executable, "-m", "dqcad", "view", str(tmp_path / "hungry.py"), "--no-browser",
         "--memory-limit", "1024", "-P", "size=3"],
        stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        url = re.search(r"(http://127\.0\.0\.1:\d+/)", proc.stderr.readline()).group(1)
        deadline = time.monotonic() + 180
        while True:
            with urllib.request.urlopen(url + "api/state", timeout=30) as r:
                state = json.loads(r.read())
            if state["status"] != "building":
                break
            assert time.monotonic() < deadline, state
            time.sleep(0.2)
        assert state["status"] == "error", state
        assert "MemoryError" in state["error"]["error"]
        assert "memory limit of 1,024 MB" in state["error"]["error"]
    finally:
        proc.send_signal(signal.SIGINT)
        _, rest = proc.communicate(timeout=30)
    assert proc.returncode == 0 and "build failed" in rest


def test_view_usage_errors(model_dir, tmp_path):
    run = dqcad("view", tmp_path / "missing.py", "--no-browser")
    assert run.returncode == 2 and "model file not found" in run.stderr
    run = dqcad("view", model_dir / "box.py", "--html", tmp_path / "no" / "dir" / "x.html")
    assert run.returncode == 2 and "output directory does not exist" in run.stderr
    run = dqcad("view", model_dir / "box.py", "--memory-limit", "0", "--no-browser")
    assert run.returncode == 2 and "--memory-limit" in run.stderr


def test_html_export(model_dir, tmp_path):
    out = tmp_path / "box.html"
    run = dqcad("view", model_dir / "box.py", "--html", out, "-P", "size=12")
    assert run.returncode == 0, run.stderr
    page = out.read_text()
    data = json.loads(re.search(r"window\.DQCAD_EMBED = (\{.*?\});</script>", page).group(1))
    assert data["title"] == "box.py"
    assert data["scene"]["bounds"] == [[-6.0, -6.0, -5.0], [6.0, 6.0, 5.0]]
    assert 'id="dqcad-modules"' in page and "importmap" in page
    # a failing model leaves no file and says where
    (model_dir / "box.py").write_text((model_dir / "box.py").read_text().replace(
        "    return", "    raise ValueError('nope')\n    return"))  # fmt: skip
    failed = tmp_path / "failed.html"
    run = dqcad("view", model_dir / "box.py", "--html", failed)
    assert run.returncode == 1 and "box.py:11 in build()" in run.stderr
    assert not failed.exists()


def test_viewer_stays_off_the_import_path():
    code = (
        "import sys, dqcad, dqcad.cli; dqcad.cli.make_parser();"
        "import dqcad.cli.build, dqcad.cli.view;"
        "print(','.join(m for m in sys.modules if m.startswith('dqcad.viewer') or "
        "m in ('watchfiles', 'http.server', 'webbrowser')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_vendored_three_is_pinned_with_its_license():
    static = Path(__file__).resolve().parents[2] / "dqcad" / "viewer" / "static" / "vendor"
    three = static / "three"
    assert "The MIT License" in (three / "LICENSE").read_text()
    version = re.search(r"REVISION = '(\d+)'", (three / "build" / "three.core.js").read_text())
    assert version and f"three 0.{version.group(1)}.0" in (three / "VERSION.txt").read_text()
    # every relative import of a vendored module resolves to a vendored file
    for path in three.rglob("*.js"):
        for target in re.findall(r"""from\s*['"](\.{1,2}/[^'"]+)['"]""", path.read_text()):
            assert (path.parent / target).resolve().is_file(), (path, target)


@pytest.mark.skipif(os.name != "posix", reason="signals")
def test_worker_crash_location_parsing():
    from dqcad.viewer.builds import crash_location

    fault = (
        "Fatal Python error: Segmentation fault\n\nCurrent thread 0x01 (most recent call first):\n"
        '  File "/x/lib.py", line 3 in inner\n  File "/m/model.py", line 9 in build\n'
        '  File "/m/model.py", line 20 in <module>\n'
    )
    assert crash_location(fault, ["/m/model.py", "/x/lib.py"]) == ("/m/model.py", 9, "build")
    stack = (
        "dqcad-view: the model called os._exit (3)\n"
        '  File "/m/model.py", line 20, in <module>\n  File "/m/model.py", line 9, in build\n'
    )
    assert crash_location(stack, ["/m/model.py"]) == ("/m/model.py", 9, "build")
    assert crash_location("no traceback", ["/m/model.py"]) == (None, None, None)


def test_readme_view_section_is_true(tmp_path):
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    section = readme.split("## View in the browser", 1)[1].split("\n## ", 1)[0]
    assert "127.0.0.1 only" in section and "exactly as `dqcad build` does" in section
    from dqcad.viewer.server import MAX_STREAMS

    assert f"At most {MAX_STREAMS} pages listen" in section.replace("\n", " ")
    assert (Path(__file__).resolve().parents[2] / "docs" / "viewer.png").is_file()
    model = next(
        b for b in re.findall(r"```python\n(.*?)```", readme, flags=re.S) if "def build(" in b
    )
    (tmp_path / "handle.py").write_text(model)
    command = next(line for line in section.splitlines() if "--html handle.html" in line)
    args = command.split("#")[0].split()[2:]  # after "dqcad view"
    run = dqcad("view", *args, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "handle.html").stat().st_size > 100_000
