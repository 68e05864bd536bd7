"""Honest failures of `dqcad build`: exits, recursion, timeouts, signals, workers, file names.

Every test runs the real command line in a subprocess and, where it matters, sends real signals.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import MODELS, run_cli

TUBE = MODELS / "tube.py"


def files_in(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def write_model(folder: Path, name: str, body: str) -> Path:
    path = folder / name
    path.write_text(body)
    return path


def no_temporaries(folder: Path) -> bool:
    return not [p for p in folder.rglob("*") if ".dqcad-tmp-" in p.name]


# -- models that exit, return nothing or recurse ------------------------------------------------
EXITS = {
    "exit0_in_build": "import sys\ndef build(size: float = 1.0):\n    sys.exit(0)\n",
    "exit_text_in_build": "import sys\ndef build(size: float = 1.0):\n    sys.exit('bye')\n",
    "raise_in_build": "def build(size: float = 1.0):\n    raise SystemExit\n",
    "exit0_at_top": "import sys\nsys.exit(0)\ndef build(size: float = 1.0):\n    pass\n",
    "raise_at_top": "raise SystemExit('bye')\ndef build():\n    pass\n",
}


@pytest.mark.parametrize("name", sorted(EXITS))
def test_a_model_that_exits_is_an_error_that_says_so(tmp_path, name):
    model = write_model(tmp_path, f"{name}.py", EXITS[name])
    done = run_cli("build", model, "-o", tmp_path / "out.stl")
    assert done.returncode == 1, done.stderr
    assert "sys.exit()" in done.stderr and "must not exit" in done.stderr
    assert f"{name}.py:" in done.stderr  # where
    assert files_in(tmp_path) == [f"{name}.py"]


def test_a_build_that_returns_nothing_is_an_error(tmp_path):
    model = write_model(tmp_path, "none.py", "def build(size: float = 1.0):\n    size + 1\n")
    done = run_cli("build", model, "-o", tmp_path / "out.stl")
    assert done.returncode == 1
    assert "build() returned None" in done.stderr and "return BODY" in done.stderr
    assert files_in(tmp_path) == ["none.py"]


def test_infinite_recursion_is_a_short_message(tmp_path):
    model = write_model(
        tmp_path,
        "recurse.py",
        "def grow(n):\n    return grow(n + 1)\n\n\ndef build(size: float = 1.0):\n"
        "    return grow(0)\n",
    )
    done = run_cli("build", model, "-o", tmp_path / "out.stl")
    assert done.returncode == 1
    assert "RecursionError" in done.stderr and "recurse.py:2 in grow()" in done.stderr
    assert "times)" in done.stderr  # the repeated caller folded into one line
    assert len(done.stderr.splitlines()) < 20
    assert files_in(tmp_path) == ["recurse.py"]


# -- --timeout ----------------------------------------------------------------------------------
LOOPS = {
    "python_loop": "def build(size: float = 1.0):\n    while True:\n        pass\n",
    # sum() over a range is one C call that holds the GIL: only the watchdog process stops it
    "compiled_loop": "def build(size: float = 1.0):\n    return sum(range(10**13))\n",
    "top_level_loop": "while True:\n    pass\ndef build(size: float = 1.0):\n    pass\n",
    # kernel objects alive in the interrupted frame: their bindings must not report leaks
    "loop_holding_kernel_objects": "import dqcad\ndef build(size: float = 1.0):\n"
    "    b = dqcad.box(3) + dqcad.cylinder(1, 5)\n    b.volume\n    while True:\n        pass\n",
}


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_timeout_stops_a_model_that_never_ends(tmp_path, name):
    model = write_model(tmp_path, f"{name}.py", LOOPS[name])
    done = run_cli("build", model, "-o", tmp_path / "out.stl", "--timeout", "1", timeout=60)
    assert done.returncode == 1  # the documented status, also when stuck in compiled code
    assert "did not finish within 1 s (--timeout)" in done.stderr
    # one line, ours: no bindings' leak report, no traceback dump of the timer thread
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert files_in(tmp_path) == [f"{name}.py"]


def test_timeout_must_be_positive(tmp_path):
    done = run_cli("build", TUBE, "-o", tmp_path / "out.stl", "--timeout", "0")
    assert done.returncode == 2 and "--timeout" in done.stderr


def test_a_timeout_in_time_changes_nothing(tmp_path):
    done = run_cli("build", TUBE, "-o", tmp_path / "out.stl", "--timeout", "100")
    assert done.returncode == 0, done.stderr
    assert files_in(tmp_path) == ["out.stl"]


# -- worker processes ---------------------------------------------------------------------------
WORKER_MODEL = """\
import os
import time
from pathlib import Path

import dqcad


def build(how: str = "ok"):
    Path(__file__).with_name(f"pid-{os.getpid()}").write_text(how)
    if how == "exit":
        os._exit(3)
    if how == "kill":
        os.kill(os.getpid(), 9)
    if how == "segv":
        import ctypes

        ctypes.string_at(0)
    if how == "sleep":
        time.sleep(120)
    return dqcad.box(2)
"""


def sets_file(folder: Path, sets: dict[str, str]) -> Path:
    path = folder / "sets.json"
    data = {"parameterSets": {k: {"how": v} for k, v in sets.items()}, "fileFormatVersion": "1"}
    path.write_text(json.dumps(data))
    return path


def test_a_dying_worker_fails_only_its_own_set(tmp_path):
    model = write_model(tmp_path, "worker.py", WORKER_MODEL)
    sets = sets_file(
        tmp_path, {"a": "ok", "b": "exit", "c": "kill", "d": "segv", "e": "ok", "f": "ok"}
    )
    out = tmp_path / "out"
    out.mkdir()
    done = run_cli("build", model, "--params", sets, "-o", out / "{set}.stl", "-j", "2")
    assert done.returncode == 1
    assert files_in(out) == ["a.stl", "e.stl", "f.stl"]
    # os._exit in a model is refused where it is called, naming it (the worker lives on)
    assert "the model called os._exit(3)" in done.stderr
    assert "parameter set 'c' was killed by SIGKILL" in done.stderr
    assert "parameter set 'd' was killed by SIGSEGV" in done.stderr
    assert "BrokenProcessPool" not in done.stderr
    assert "3 of 6 parameter sets failed: b, c, d" in done.stderr


def start_cli(*args, cwd=None) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "dqcad", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=cwd,
        start_new_session=True,  # its own process group, as a terminal's job would be
    )


def wait_for(condition, timeout=60.0) -> None:
    stop = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < stop, "timed out waiting"
        time.sleep(0.05)


def pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (not reaped yet) counts as gone
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_ctrl_c_stops_a_batch_and_its_workers(tmp_path):
    model = write_model(tmp_path, "worker.py", WORKER_MODEL)
    sets = sets_file(tmp_path, {"a": "sleep", "b": "sleep", "c": "ok", "d": "ok"})
    out = tmp_path / "out"
    out.mkdir()
    process = start_cli("build", model, "--params", sets, "-o", out / "{set}.stl", "-j", "2")
    wait_for(lambda: len(list(tmp_path.glob("pid-*"))) == 2)  # both workers inside build()
    workers = [int(p.name[4:]) for p in tmp_path.glob("pid-*")]
    os.killpg(process.pid, signal.SIGINT)  # Ctrl-C goes to the whole process group
    _, stderr = process.communicate(timeout=30)
    assert process.returncode == 130, stderr
    assert "interrupted" in stderr
    # the queued sets were not built: the workers did not catch the interrupt and go on
    assert files_in(out) == []
    wait_for(lambda: not any(pid_alive(pid) for pid in workers), timeout=10)
    assert len(list(tmp_path.glob("pid-*"))) == 2


def test_timeout_fails_only_the_slow_sets_of_a_batch(tmp_path):
    model = write_model(tmp_path, "worker.py", WORKER_MODEL)
    sets = sets_file(tmp_path, {"a": "sleep", "b": "ok", "c": "ok"})
    out = tmp_path / "out"
    out.mkdir()
    done = run_cli(
        "build", model, "--params", sets, "-o", out / "{set}.stl", "-j", "2", "--timeout", "3"
    )
    assert done.returncode == 1
    assert "parameter set 'a' did not finish within 3 s" in done.stderr
    assert files_in(out) == ["b.stl", "c.stl"]


# -- temporaries: SIGTERM, stale ones, long names -------------------------------------------------
WRITER = """\
import sys, time
from dqcad.files import atomic_paths
with atomic_paths([sys.argv[1], sys.argv[2]]) as temporaries:
    for temporary in temporaries:
        temporary.write_bytes(b"half")
    print("writing", flush=True)
    time.sleep(120)
"""


def test_sigterm_during_writes_removes_temporaries_and_exits_143(tmp_path):
    (tmp_path / "kept.stl").write_bytes(b"previous")
    process = subprocess.Popen(
        [sys.executable, "-c", WRITER, tmp_path / "kept.stl", tmp_path / "new.stl"],
        stdout=subprocess.PIPE,
        text=True,
    )
    assert process.stdout.readline() == "writing\n"
    assert len(files_in(tmp_path)) == 3  # the old file and two temporaries
    process.send_signal(signal.SIGTERM)
    assert process.wait(timeout=30) == 143
    assert files_in(tmp_path) == ["kept.stl"]
    assert (tmp_path / "kept.stl").read_bytes() == b"previous"


def test_sigterm_of_a_build_exits_143_without_a_file(tmp_path):
    model = write_model(
        tmp_path,
        "slow.py",
        "import time\nimport dqcad\nfrom pathlib import Path\n\n\ndef build(size: float = 1):\n"
        "    Path(__file__).with_name('started').write_text('')\n    time.sleep(120)\n"
        "    return dqcad.box(size)\n",
    )
    process = start_cli("build", model, "-o", tmp_path / "out.stl")
    wait_for(lambda: (tmp_path / "started").exists())
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=30)
    assert process.returncode in (143, -signal.SIGTERM), stderr
    assert files_in(tmp_path) == ["slow.py", "started"]


def test_a_later_run_removes_the_temporaries_a_killed_run_left(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)  # fmt: skip
    stale = tmp_path / f".out.stl.dqcad-tmp-{int(dead.stdout):x}-0badf00d"
    stale.write_bytes(b"left by a killed run")
    live = tmp_path / f".out.stl.dqcad-tmp-{os.getpid():x}-00c0ffee"  # a running writer's
    live.write_bytes(b"still being written")
    other = tmp_path / f".other.stl.dqcad-tmp-{int(dead.stdout):x}-0badf00d"
    other.write_bytes(b"another target's")
    done = run_cli("build", TUBE, "-o", tmp_path / "out.stl")
    assert done.returncode == 0, done.stderr
    assert files_in(tmp_path) == sorted([live.name, other.name, "out.stl"])


@pytest.mark.parametrize("length", [240, 251])
def test_a_long_output_name_works(tmp_path, length):
    name = "n" * (length - 4) + ".stl"
    done = run_cli("build", TUBE, "-o", tmp_path / name)
    assert done.returncode == 0, done.stderr
    assert files_in(tmp_path) == [name]


def test_a_name_past_255_bytes_is_a_usage_error(tmp_path):
    name = "é" * 130 + ".stl"  # 264 bytes in UTF-8
    done = run_cli("build", TUBE, "-o", tmp_path / name)
    assert done.returncode == 2
    assert "255" in done.stderr and files_in(tmp_path) == []


# -- names that would leave the output folder ---------------------------------------------------
@pytest.mark.parametrize("set_name", ["..", "."])
def test_a_set_named_dot_dot_cannot_write_outside(tmp_path, set_name):
    sets = tmp_path / "sets.json"
    sets.write_text(json.dumps({"parameterSets": {set_name: {}, "ok": {}}}))
    out = tmp_path / "out" / "deep"
    out.mkdir(parents=True)
    done = run_cli("build", TUBE, "--params", sets, "-o", out / "{set}" / "part.stl")
    assert done.returncode == 2
    assert f"parameter set name {set_name!r} cannot be used in the file name" in done.stderr
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["deep", "out", "sets.json"]


def test_a_part_named_dot_dot_is_refused(tmp_path):
    model = write_model(
        tmp_path,
        "parts.py",
        "import dqcad\ndef build(size: float = 1.0):\n"
        "    return {'..': dqcad.box(size), 'b': dqcad.box(size)}\n",
    )
    (tmp_path / "out").mkdir()
    done = run_cli("build", model, "-o", tmp_path / "out" / "{part}" / "x.stl")
    assert done.returncode == 1
    assert "'..'" in done.stderr and "part names" in done.stderr
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["out", "parts.py"]


# -- every destination checked before building --------------------------------------------------
SIDE_EFFECT = (
    "import dqcad\nfrom pathlib import Path\n\n\ndef build(size: float = 1.0):\n"
    "    Path(__file__).with_name('built').write_text('')\n    return dqcad.box(size)\n"
)


@pytest.mark.parametrize(
    "extra, expected",
    [
        (["--summary", "missing/summary.json"], "output directory does not exist"),
        (["--summary", "."], "got the directory"),
        (["--summary", "out.stl"], "is also an output"),
        (["--manifest", "missing/m.json"], "output directory does not exist"),
        (["--manifest", "out.stl"], "is also an output"),
        (["-o", "missing/second.stl"], "output directory does not exist"),
    ],
)
def test_every_destination_is_checked_before_the_build(tmp_path, extra, expected):
    model = write_model(tmp_path, "side.py", SIDE_EFFECT)
    done = run_cli("build", model, "-o", "out.stl", *extra, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert expected in done.stderr
    assert files_in(tmp_path) == ["side.py"]  # build() never ran


def test_every_sets_destination_is_checked_before_any_build(tmp_path):
    model = write_model(tmp_path, "side.py", SIDE_EFFECT)
    sets = tmp_path / "sets.json"
    sets.write_text(json.dumps({"parameterSets": {"a": {}, "b/c": {}}}))
    done = run_cli("build", model, "--params", sets, "-o", "{set}.stl", cwd=tmp_path)
    assert done.returncode == 2
    assert "'b/c'" in done.stderr
    assert files_in(tmp_path) == ["sets.json", "side.py"]


# -- parameter files and values -----------------------------------------------------------------
@pytest.mark.parametrize(
    "content, expected",
    [
        (b'{"parameterSets": {"a": {"size": "\xff\xfe"}}}', "expected UTF-8 text"),
        (b"[" * 100_000 + b"]" * 100_000, "nests 100000 levels deep"),
        (b'{"parameterSets": ' + b"[" * 5000 + b"]" * 5000 + b"}", "levels deep"),
        (b"", "not valid JSON"),
    ],
)
def test_a_hostile_parameter_file_is_a_usage_error(tmp_path, content, expected):
    sets = tmp_path / "sets.json"
    sets.write_bytes(content)
    done = run_cli("build", TUBE, "--params", sets, "-o", tmp_path / "out.stl")
    assert done.returncode == 2, done.stderr
    assert expected in done.stderr and "internal error" not in done.stderr
    assert files_in(tmp_path) == ["sets.json"]


def test_big_integers_reach_the_model_exactly(tmp_path):
    model = write_model(
        tmp_path,
        "exact.py",
        "import dqcad\ndef build(n: int = 1):\n    assert n == 9007199254740993, n\n"
        "    return dqcad.box(1)\n",
    )
    done = run_cli("build", model, "-P", "n=9007199254740993", "-o", tmp_path / "a.stl")
    assert done.returncode == 0, done.stderr
    sets = tmp_path / "sets.json"
    sets.write_text('{"parameterSets": {"x": {"n": 9007199254740993}}}')
    done = run_cli("build", model, "--params", sets, "-o", tmp_path / "b.stl")
    assert done.returncode == 0, done.stderr


# -- Ctrl-C while the B-rep kernel loads --------------------------------------------------------
@pytest.mark.parametrize("delay", [0.6, 1.0, 1.6])
def test_ctrl_c_while_the_brep_kernel_loads_is_an_interrupt(tmp_path, delay):
    process = start_cli("build", TUBE, "-o", tmp_path / "tube.step")
    time.sleep(delay)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert "pip install" not in stderr and "MissingDependencyError" not in stderr
    if process.returncode == 0:  # the build was already done
        assert files_in(tmp_path) == ["tube.step"]
    else:
        assert process.returncode in (130, -signal.SIGINT), stderr
        assert no_temporaries(tmp_path)
        if "tube.step" in files_in(tmp_path):  # interrupted after the rename: a whole file
            assert (tmp_path / "tube.step").read_text().rstrip().endswith("END-ISO-10303-21;")
