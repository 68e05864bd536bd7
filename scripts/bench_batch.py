"""Batches of spring variants: sequential, `-j 2` worker processes and a 2-worker Dask cluster.

Run: /work/wt/NAME/.venv/bin/python scripts/bench_batch.py [--sets 1000] [--workers 2]

Builds the same N parameter sets of gallery/spring.py (measured, written to STL, no cache)
three ways in one run: in this process (`build_sets(jobs=1)`), in local worker processes
(`build_sets(jobs=W)`, what `dqcad build -j W` runs) and as one Dask task per set on a
`distributed.LocalCluster` of W worker processes (`build_on_cluster`, what `dqcad build
--scheduler` runs; the cluster is started and warmed up before the clock starts). For each route
it prints the wall time, the sets per second, the speed-up over sequential, and the per-set
overhead: (wall time x workers - the sum of the sets' own build times) / N, i.e. the time a
worker spends on a set beyond building it. It then measures the scheduler alone: N tasks that
sleep a fixed 20 ms (no CPU, so machine load matters little) give the dispatch overhead per
task, and N no-op tasks give the scheduler's task throughput. From these it projects what 100
workers would give.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SPRING = ROOT / "gallery" / "spring.py"


def spring_sets(count: int) -> dict[str, dict[str, float]]:
    """The same small springs as the batch tests (a few ms each)."""
    rng = np.random.default_rng(0)
    return {
        f"s{i:05d}": {
            "radius": float(rng.uniform(4, 8)),
            "wire": float(rng.uniform(0.5, 1.0)),
            "pitch": float(rng.uniform(2.0, 4.0)),
            "turns": float(rng.uniform(1.0, 2.0)),
            "per_turn": 8,
        }
        for i in range(count)
    }


def _sleep(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def _noop(x: int) -> int:
    return x


def report(name: str, wall: float, busy: float, n: int, workers: int, base: float) -> None:
    overhead = (wall * workers - busy) / n
    print(
        f"{name:<34} {wall:7.2f} s  {n / wall:7.1f} sets/s  x{base / wall:4.2f}  "
        f"build {busy / n * 1e3:5.1f} ms/set  overhead {overhead * 1e3:6.1f} ms/set"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", type=int, default=1000, help="parameter sets (default 1000)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    args = parser.parse_args()
    from dqcad.batch.dask import build_on_cluster, open_client
    from dqcad.models import load_model
    from dqcad.pipeline import build_sets

    n, w = args.sets, args.workers
    sets = spring_sets(n)
    model = load_model(SPRING)
    print(f"{n} sets of {SPRING.name}, {w} workers, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f} at the start")  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        out = [str(Path(folder) / "{set}.stl")]
        started = time.perf_counter()
        records = build_sets(model, sets, out, measure=True, jobs=1)
        sequential = time.perf_counter() - started
        report("sequential (one process)", sequential, sum(r.time for r in records), n, 1,
               sequential)  # fmt: skip

        started = time.perf_counter()
        records = build_sets(model, sets, out, measure=True, jobs=w)
        wall = time.perf_counter() - started
        report(f"-j {w} (local worker processes)", wall, sum(r.time for r in records), n, w,
               sequential)  # fmt: skip

        begun = time.perf_counter()
        with open_client("local", workers=w, dashboard=False) as client:
            client.wait_for_workers(w)
            start_up = time.perf_counter() - begun
            build_on_cluster(client, model, dict(list(sets.items())[: 4 * w]), out)  # warm-up
            started = time.perf_counter()
            records = build_on_cluster(client, model, sets, out)
            wall = time.perf_counter() - started
            assert all(r.ok for r in records)
            report(f"--scheduler ({w}-worker LocalCluster)", wall, sum(r.time for r in records),
                   n, w, sequential)  # fmt: skip
            dask_overhead = (wall * w - sum(r.time for r in records)) / n
            build = sum(r.time for r in records) / n
            print(f"  (cluster start-up, not counted above: {start_up:.1f} s)")

            task = 0.020
            started = time.perf_counter()
            client.gather(client.map(_sleep, [task] * n, pure=False))
            wall = time.perf_counter() - started
            dispatch = wall * w / n - task
            print(f"{n} tasks sleeping {task * 1e3:.0f} ms: {wall:.2f} s, dispatch overhead "
                  f"{dispatch * 1e3:.1f} ms/task")  # fmt: skip
            started = time.perf_counter()
            client.gather(client.map(_noop, range(n), pure=False))
            wall = time.perf_counter() - started
            rate = n / wall
            print(f"{n} no-op tasks: {wall:.2f} s, scheduler throughput {rate:.0f} tasks/s")
    workers = 100
    per_worker = 1 / (build + dispatch)
    ideal = workers * per_worker
    print(
        f"100 workers, projected: each {per_worker:.1f} sets/s (build {build * 1e3:.1f} ms + "
        f"dispatch {dispatch * 1e3:.1f} ms), {ideal:.0f} sets/s wanted, scheduler caps at "
        f"{rate:.0f} tasks/s -> {min(ideal, rate):.0f} sets/s; with the measured spring "
        f"overhead {dask_overhead * 1e3:.1f} ms: {min(workers / (build + dask_overhead), rate):.0f}"
        " sets/s"
    )


if __name__ == "__main__":
    main()
