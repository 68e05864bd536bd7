"""Benchmark: sweep a 64-segment circle through 128 and 2048 frames of a cubic ScLERP curve.

Every figure is a whole process (interpreter start, ``import dqcad``, sweep, manifold check,
binary STL write), timed from outside with ``subprocess``; the best of ``--repeat`` runs is
reported (rounds interleave all jobs) next to a baseline measured in the same run
(``python -c "import numpy"``) and the
targets from the issue (OpenSCAD + BOSL2 ``sweep()`` measured on the same shape: 0.40 s with 128
frames, 4.8 s with 2048).

Usage: python scripts/bench_sweep.py [--repeat N] [--frames 128 2048]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

TARGET = {128: 0.3, 2048: 0.6}
BOSL2 = {128: 0.40, 2048: 4.8}

SWEEP = textwrap.dedent(
    """
    import sys
    import dqcad
    control = [
        dqcad.frame((0, 0, 0)),
        dqcad.frame((0, 10, 30), rotate=(-20, 0, 0)),
        dqcad.frame((30, 10, 50), rotate=(-20, 40, 30)),
        dqcad.frame((40, 40, 70), rotate=(-40, 30, 90)),
    ]
    curve = dqcad.FrameCurve(control, method="sclerp")
    body = dqcad.sweep(dqcad.circle(3), curve, samples=int(sys.argv[1]), segments=64)
    body.export(sys.argv[2])
    print(body.triangle_count)
    """
)


def run_once(args: list[str]) -> tuple[float, str]:
    """Wall time of one whole subprocess run, and its stdout."""
    start = time.perf_counter()
    proc = subprocess.run(args, capture_output=True, text=True, check=False)
    elapsed = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"benchmark process failed:\n{proc.stderr}")
    return elapsed, proc.stdout.strip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="rounds (the best run is kept)")
    parser.add_argument("--frames", type=int, nargs="+", default=[128, 2048])
    options = parser.parse_args()
    python = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        jobs = {
            "numpy": [python, "-c", "import numpy"],
            "dqcad": [python, "-c", "import dqcad"],
        }
        for frames in options.frames:
            out = str(Path(tmp) / f"sweep_{frames}.stl")
            jobs[frames] = [python, "-c", SWEEP, str(frames), out]
        # Rounds interleave every job, so a burst of load on a shared machine hits all alike.
        best: dict[object, float] = {}
        text: dict[object, str] = {}
        for _ in range(options.repeat):
            for key, args in jobs.items():
                seconds, text[key] = run_once(args)
                best[key] = min(best.get(key, float("inf")), seconds)
        for frames in options.frames:
            size = (Path(tmp) / f"sweep_{frames}.stl").stat().st_size
            assert size == 84 + 50 * int(text[frames].splitlines()[-1])
    numpy_s, import_s = best["numpy"], best["dqcad"]
    print(f"python {sys.version.split()[0]}, best of {options.repeat} whole-process runs")
    print(f"baseline  python -c 'import numpy'  {numpy_s:6.3f} s")
    print(
        f"          python -c 'import dqcad'  {import_s:6.3f} s  ({import_s / numpy_s:.2f}x numpy)"
    )
    print(
        f"{'frames':>6} {'triangles':>9} {'time s':>7} {'target':>6} {'vs target':>9} "
        f"{'BOSL2 s':>7} {'vs BOSL2':>8} {'x numpy':>7} {'us/tri past import':>18}"
    )
    rows = []
    nan = float("nan")
    for frames in options.frames:
        seconds = best[frames]
        triangles = int(text[frames].splitlines()[-1])
        target, bosl = TARGET.get(frames, nan), BOSL2.get(frames, nan)
        per_tri = (seconds - import_s) / triangles * 1e6
        rows.append((triangles, seconds - import_s))
        print(
            f"{frames:>6} {triangles:>9} {seconds:>7.3f} {target:>6.2f} {seconds / target:>8.2f}x "
            f"{bosl:>7.2f} {seconds / bosl:>7.2f}x {seconds / numpy_s:>6.1f}x {per_tri:>18.3f}"
        )
    if len(rows) >= 2:
        (t0, s0), (t1, s1) = rows[0], rows[-1]
        print(
            f"marginal cost {(s1 - s0) / (t1 - t0) * 1e6:.3f} us per triangle (first to last size)"
        )
        per = [s / t * 1e6 for t, s in rows]
        print(f"median cost past import {statistics.median(per):.3f} us per triangle")


if __name__ == "__main__":
    main()
