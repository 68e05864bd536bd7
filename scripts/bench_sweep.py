"""Benchmark: ``dqcad build`` of a 64-gon swept through 128 and 2048 ScLERP frames to STL.

Every figure is a whole process timed from outside: ``dqcad build scripts/sweep_model.py -P
frames=N -o out.stl`` (interpreter start, imports, model, sweep, the export judgement, binary STL)
against, in the same run,

* the floor ``python -c "import numpy"`` (and ``python -c "import dqcad"``);
* OpenSCAD + BOSL2: BOSL2's ``sweep()`` of the 64-gon ``circle(r=3, $fn=64)`` through the
  identical 4x4 frames (written into a ``.scad`` file), exported as STL by ``openscad``. BOSL2 is
  found through ``--bosl2 DIR`` or the ``OPENSCADPATH`` entries (a directory holding
  ``BOSL2/std.scad``); without it, or without ``openscad``, the column is skipped;
* with ``--polyhedron``, also plain OpenSCAD building the same sweep as one ``polyhedron()`` of
  the transformed rings and the caps (what ``sweep()`` reduces to, without BOSL2's checks).

Runs alternate between the commands (so a burst of load on the shared machine hits all alike);
the medians of CPU time (user + system of the child, ``resource.getrusage``) and of wall time
are printed with the ratios. Python runs without ``PYTHONDONTWRITEBYTECODE`` (as an installed
package has its ``.pyc`` files); the first round only warms the caches and is not counted.

Usage: python scripts/bench_sweep.py [--repeat N] [--frames 128 2048] [--bosl2 DIR] [--polyhedron]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "scripts" / "sweep_model.py"


def frame_matrices(frames: int) -> str:
    """The model's ``frames`` sweep frames as an OpenSCAD list of 4x4 matrices."""
    sys.path.insert(0, str(ROOT))
    import numpy as np

    import dqcad
    from scripts.sweep_model import CONTROL

    curve = dqcad.FrameCurve([dqcad.frame(p, rotate=r) for p, r in CONTROL], method="sclerp")
    matrices = curve.sample(samples=frames).matrices
    rows = ",\n".join(
        "[" + ",".join("[" + ",".join(f"{x:.12g}" for x in row) + "]" for row in m) + "]"
        for m in np.asarray(matrices)
    )
    return f"[{rows}]"


def bosl2_source(frames: int) -> str:
    """An OpenSCAD file of BOSL2's ``sweep()`` of the 64-gon through the model's frames."""
    return f"""include <BOSL2/std.scad>
sweep(circle(r=3, $fn=64), {frame_matrices(frames)});
"""


def polyhedron_source(frames: int) -> str:
    """An OpenSCAD file of the same sweep as one ``polyhedron()`` of the rings and caps."""
    return f"""
n = 64; r = 3;
frames = {frame_matrices(frames)};
k = len(frames);
section = [for (i = [0:n-1]) [r * cos(360 * i / n), r * sin(360 * i / n), 0, 1]];
points = [for (m = frames) for (p = section) let (q = m * p) [q[0], q[1], q[2]]];
sides = [for (j = [0:k-2]) for (i = [0:n-1])
    [j * n + i, j * n + (i + 1) % n, (j + 1) * n + (i + 1) % n, (j + 1) * n + i]];
caps = [[for (i = [n-1:-1:0]) i], [for (i = [0:n-1]) (k - 1) * n + i]];
polyhedron(points, concat(sides, caps));
"""


def find_bosl2(given: str | None) -> str | None:
    """The directory holding ``BOSL2/std.scad``: ``given``, else the first OPENSCADPATH entry."""
    candidates = [given] if given else os.environ.get("OPENSCADPATH", "").split(os.pathsep)
    for entry in filter(None, candidates):
        base = Path(entry).expanduser()
        for root in (base, base.parent):  # DIR, or DIR/BOSL2 itself
            if (root / "BOSL2" / "std.scad").is_file():
                return str(root.resolve())
    if given:
        raise SystemExit(f"--bosl2 {given}: no BOSL2/std.scad there or in its parent")
    return None


def run(command: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Wall and CPU seconds (user + system) of one whole run of ``command``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env=env, check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed ({done.returncode}):\n{done.stderr}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="counted rounds (default 7)")
    parser.add_argument("--frames", type=int, nargs="+", default=[128, 2048])
    parser.add_argument("--bosl2", metavar="DIR", help="directory holding BOSL2/std.scad")
    parser.add_argument(
        "--polyhedron", action="store_true", help="also time plain OpenSCAD's polyhedron()"
    )
    options = parser.parse_args()
    python = sys.executable
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    openscad = shutil.which("openscad")
    bosl2 = find_bosl2(options.bosl2) if openscad else None
    if not openscad:
        print("openscad not found: OpenSCAD columns skipped")
    elif not bosl2:
        print("BOSL2 not found (--bosl2 DIR or OPENSCADPATH): the BOSL2 column is skipped")
    else:
        env["OPENSCADPATH"] = bosl2
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        jobs: dict[str, list[str]] = {
            "floor": [python, "-c", "import numpy"],
            "import dqcad": [python, "-c", "import dqcad"],
        }
        baselines = []
        if bosl2:
            baselines.append(("BOSL2 sweep()", "bosl2", bosl2_source))
        if openscad and options.polyhedron:
            baselines.append(("OpenSCAD polyhedron()", "polyhedron", polyhedron_source))
        for frames in options.frames:
            out = str(Path(tmp) / f"sweep_{frames}.stl")
            jobs[f"dqcad {frames}"] = [
                python, "-m", "dqcad", "build", str(MODEL), "-P", f"frames={frames}", "-o", out,
            ]  # fmt: skip
            for _, key, source in baselines:
                scad = Path(tmp) / f"{key}_{frames}.scad"
                scad.write_text(source(frames))
                jobs[f"{key} {frames}"] = [
                    openscad, "-o", str(Path(tmp) / f"{key}_{frames}.stl"), str(scad),
                ]  # fmt: skip
        wall: dict[str, list[float]] = {key: [] for key in jobs}
        cpu: dict[str, list[float]] = {key: [] for key in jobs}
        for round_ in range(options.repeat + 1):
            for key, command in jobs.items():
                w, c = run(command, env)
                if round_:
                    wall[key].append(w)
                    cpu[key].append(c)
        facets = {
            key: stl_triangles(Path(tmp) / f"{key.replace(' ', '_')}.stl")
            for key in jobs
            if key.split()[0] in ("bosl2", "polyhedron")
        }
        for frames in options.frames:
            facets[f"dqcad {frames}"] = stl_triangles(Path(tmp) / f"sweep_{frames}.stl")
    med = {key: (statistics.median(wall[key]), statistics.median(cpu[key])) for key in jobs}
    print(
        f"python {sys.version.split()[0]}; medians of {options.repeat} alternating runs; "
        f"load average {load:.1f} -> {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    )
    print(f"{'command':22s} {'wall s':>7s} {'cpu s':>7s} {'triangles':>10s}")
    for key, (w, c) in med.items():
        count = f"{facets[key]:10d}" if key in facets else ""
        print(f"{key:22s} {w:7.3f} {c:7.3f} {count}")
    floor_w, floor_c = med["floor"]
    for frames in options.frames:
        w, c = med[f"dqcad {frames}"]
        print(
            f"{frames} frames: dqcad = floor + {w - floor_w:.3f} s wall, + {c - floor_c:.3f} s cpu"
        )
        for name, key, _ in baselines:
            sw, sc = med[f"{key} {frames}"]
            print(f"  vs {name} (same frames): {sc / c:.1f}x by cpu, {sw / w:.1f}x by wall")


def stl_triangles(path: Path) -> int:
    """Facets of a binary STL (dqcad's) or an ASCII one (OpenSCAD 2021's)."""
    data = path.read_bytes()
    if len(data) >= 84 and len(data) == 84 + 50 * int.from_bytes(data[80:84], "little"):
        return (len(data) - 84) // 50
    return data.count(b"endfacet")


if __name__ == "__main__":
    main()
