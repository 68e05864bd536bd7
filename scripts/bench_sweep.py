"""Benchmark: ``dqcad build`` of a 64-gon swept through 128 and 2048 ScLERP frames to STL.

Every figure is a whole process timed from outside: ``dqcad build scripts/sweep_model.py -P
frames=N -o out.stl`` (interpreter start, imports, model, sweep, closedness check, binary STL)
against, in the same run,

* the floor ``python -c "import numpy"``;
* OpenSCAD (``openscad``, when installed) building the same sweep from the identical 4x4 frames
  written into a ``.scad`` file: each frame applied to the 64-gon, ``polyhedron()`` of the rings
  and the two caps, exported as STL. This is what BOSL2's ``sweep()`` reduces to (BOSL2 adds its
  own argument checks on top), so it is a lower bound of OpenSCAD + BOSL2.

Runs alternate between the commands (so a burst of load on the shared machine hits all alike);
the medians of CPU time (user + system of the child, ``resource.getrusage``) and of wall time
are printed with the ratios. Python runs without ``PYTHONDONTWRITEBYTECODE`` (as an installed
package has its ``.pyc`` files); the first round only warms the caches and is not counted.

Usage: python scripts/bench_sweep.py [--repeat N] [--frames 128 2048]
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
# OpenSCAD 2021.01 + BOSL2 sweep() of the identical transforms, measured on this machine when
# BOSL2 could be fetched (whole process, seconds); BOSL2 is not packaged for Debian.
BOSL2_RECORDED = {128: 0.40, 2048: 4.8}


def scad_source(frames: int) -> str:
    """An OpenSCAD file sweeping the 64-gon through the model's own frames."""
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
    return f"""
n = 64; r = 3;
frames = [{rows}];
k = len(frames);
section = [for (i = [0:n-1]) [r * cos(360 * i / n), r * sin(360 * i / n), 0, 1]];
points = [for (m = frames) for (p = section) let (q = m * p) [q[0], q[1], q[2]]];
sides = [for (j = [0:k-2]) for (i = [0:n-1])
    [j * n + i, j * n + (i + 1) % n, (j + 1) * n + (i + 1) % n, (j + 1) * n + i]];
caps = [[for (i = [n-1:-1:0]) i], [for (i = [0:n-1]) (k - 1) * n + i]];
polyhedron(points, concat(sides, caps));
"""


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
    options = parser.parse_args()
    python = sys.executable
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    openscad = shutil.which("openscad")
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        jobs: dict[str, list[str]] = {
            "floor": [python, "-c", "import numpy"],
            "import dqcad": [python, "-c", "import dqcad"],
        }
        for frames in options.frames:
            out = str(Path(tmp) / f"sweep_{frames}.stl")
            jobs[f"dqcad {frames}"] = [
                python, "-m", "dqcad", "build", str(MODEL), "-P", f"frames={frames}", "-o", out,
            ]  # fmt: skip
            if openscad:
                scad = Path(tmp) / f"sweep_{frames}.scad"
                scad.write_text(scad_source(frames))
                jobs[f"openscad {frames}"] = [
                    openscad, "-o", str(Path(tmp) / f"scad_{frames}.stl"), str(scad),
                ]  # fmt: skip
        wall: dict[str, list[float]] = {key: [] for key in jobs}
        cpu: dict[str, list[float]] = {key: [] for key in jobs}
        for round_ in range(options.repeat + 1):
            for key, command in jobs.items():
                w, c = run(command, env)
                if round_:
                    wall[key].append(w)
                    cpu[key].append(c)
        sizes = {f: (Path(tmp) / f"sweep_{f}.stl").stat().st_size for f in options.frames}
    med = {key: (statistics.median(wall[key]), statistics.median(cpu[key])) for key in jobs}
    print(
        f"python {sys.version.split()[0]}; medians of {options.repeat} alternating runs; "
        f"load average {load:.1f} -> {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    )
    print(f"{'command':22s} {'wall s':>7s} {'cpu s':>7s}")
    for key, (w, c) in med.items():
        print(f"{key:22s} {w:7.3f} {c:7.3f}")
    floor_w, floor_c = med["floor"]
    for frames in options.frames:
        w, c = med[f"dqcad {frames}"]
        triangles = (sizes[frames] - 84) // 50
        print(
            f"{frames} frames, {triangles} triangles: dqcad = floor + {w - floor_w:.3f} s wall, "
            f"+ {c - floor_c:.3f} s cpu"
        )
        if openscad:
            sw, sc = med[f"openscad {frames}"]
            print(
                f"  vs OpenSCAD polyhedron sweep (same frames): {sw / w:.1f}x wall, "
                f"{sc / c:.1f}x cpu faster"
            )
        bosl = BOSL2_RECORDED.get(frames)
        if bosl:
            # OpenSCAD runs on one core, so its recorded wall time on a quiet machine is about
            # its CPU time; dqcad's CPU time is the figure that does not depend on the load.
            print(
                f"  vs OpenSCAD + BOSL2 sweep() as recorded ({bosl} s, quiet machine): "
                f"{bosl / c:.1f}x by dqcad's cpu time"
            )


if __name__ == "__main__":
    main()
