"""Whole-process start-up cost of `dqcad build` (small sweep to STL) against `import numpy`.

Run: python scripts/bench_cli.py [--repeat N]

Prints the median and minimum wall time of each command over N runs (interleaved, so machine
load affects all of them alike), and the difference and ratio of `dqcad build` to the floor
`python -c "import numpy"` measured in the same run. Target: within 0.25 s of the floor.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "tests" / "cli" / "models" / "bent.py"  # a 3-frame ScLERP sweep of a square


def wall_time(command: list[str]) -> tuple[float, float]:
    """Wall time and CPU time (user + system) of one run of ``command``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed ({done.returncode}):\n{done.stderr}")
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15, help="runs per command (default 15)")
    args = parser.parse_args()
    python = sys.executable
    load = f"{os.getloadavg()[0]:.2f}"
    with tempfile.TemporaryDirectory() as folder:
        out = str(Path(folder) / "bent.stl")
        png = str(Path(folder) / "bent.png")
        commands = {
            "python -c 'import numpy' (floor)": [python, "-c", "import numpy"],
            "python -c 'import dqcad'": [python, "-c", "import dqcad"],
            "dqcad --help": [python, "-m", "dqcad", "--help"],
            "dqcad params bent.py": [python, "-m", "dqcad", "params", str(MODEL)],
            "dqcad build bent.py -o bent.stl": [
                python,
                "-m",
                "dqcad",
                "build",
                str(MODEL),
                "-o",
                out,
            ],
            "dqcad render bent.py --frames (800x600)": [
                python,
                "-m",
                "dqcad",
                "render",
                str(MODEL),
                "--frames",
                "-o",
                png,
            ],
        }
        for command in commands.values():  # warm the file cache and .pyc files
            wall_time(command)
        times: dict[str, list[float]] = {name: [] for name in commands}
        cpu: dict[str, list[float]] = {name: [] for name in commands}
        for _ in range(args.repeat):
            for name, command in commands.items():
                wall, used = wall_time(command)
                times[name].append(wall)
                cpu[name].append(used)
    print(f"load average before/after: {load} / {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    header = f"{'command':40s} {'median s':>9s} {'min s':>7s} {'cpu s':>7s}"
    print(f"{header}   ({args.repeat} runs each; cpu = median user + system)")
    for name, values in times.items():
        median_cpu = statistics.median(cpu[name])
        print(f"{name:40s} {statistics.median(values):9.3f} {min(values):7.3f} {median_cpu:7.3f}")
    floor_name, build_name = "python -c 'import numpy' (floor)", "dqcad build bent.py -o bent.stl"
    for label, table in (("wall", times), ("cpu", cpu)):
        floor = statistics.median(table[floor_name])
        build = statistics.median(table[build_name])
        difference = build - floor
        verdict = "within" if difference <= 0.25 else "OVER"
        print(
            f"dqcad build to STL ({label}): {build:.3f} s = floor + {difference:.3f} s "
            f"(ratio {build / floor:.2f}x); target floor + 0.25 s: {verdict}"
        )


if __name__ == "__main__":
    main()
