"""Batches of spring variants: sequential, `-j 2` worker processes and a 2-worker Dask cluster.

Run: python scripts/bench_batch.py [--sets 1000] [--workers 2]

Builds the same N parameter sets of gallery/spring.py (measured, written to STL, no cache)
three ways in one run: in this process (`build_sets(jobs=1)`), in local worker processes
(`build_sets(jobs=W)`, what `dqcad build -j W` runs) and as one Dask task per set on a
`distributed.LocalCluster` of W worker processes (`build_on_cluster`, what `dqcad build
--scheduler` runs; the cluster is started and warmed up before the clock starts). For each route
it prints the wall time, the sets per second, the speed-up over sequential, the time inside
the tasks, the wall overhead per set ((wall time x workers - the sum of the sets' own times) / N,
which on a loaded machine mostly measures the wait for a core) and the CPU time per set of this
process and of its workers (and nannies), with the total's excess over the sequential run: the
CPU a route spends per set beyond building it, which machine load barely changes. It then
measures the scheduler alone: N tasks that sleep a fixed 20 ms (no CPU, so machine load
matters little) give the dispatch overhead per task, and N no-op tasks give the scheduler's task
throughput. From these it projects what 100 workers would give.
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


def cpu_seconds() -> tuple[float, float]:
    """CPU time (user + system) of this process, and of all its live and reaped children."""
    import resource

    import psutil

    me = psutil.Process()
    children = 0.0
    for child in me.children(recursive=True):
        try:
            children += sum(child.cpu_times()[:2])
        except psutil.Error:
            pass
    reaped = resource.getrusage(resource.RUSAGE_CHILDREN)
    return sum(me.cpu_times()[:2]), children + reaped.ru_utime + reaped.ru_stime


class Route:
    """Times one route: wall clock and the CPU of this process and of its children."""

    def __enter__(self) -> Route:
        self.cpu = cpu_seconds()
        self.started = time.perf_counter()
        return self

    def __exit__(self, *exc: object) -> None:
        self.wall = time.perf_counter() - self.started
        after = cpu_seconds()
        self.own, self.children = after[0] - self.cpu[0], after[1] - self.cpu[1]


def report(name: str, route: Route, busy: float, n: int, workers: int, base: Route) -> None:
    """Print one route's line."""
    wall = route.wall
    overhead = (wall * workers - busy) / n
    extra = (route.own + route.children - base.own) / n
    print(
        f"{name:<36} {wall:6.2f} s {n / wall:6.1f} sets/s x{base.wall / wall:4.2f} | in-task "
        f"{busy / n * 1e3:5.1f} | wall overhead {overhead * 1e3:5.1f} | CPU: this process "
        f"{route.own / n * 1e3:5.1f}, workers {route.children / n * 1e3:5.1f}, total "
        f"+{extra * 1e3:4.1f} over sequential  (ms/set)"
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
        with Route() as base:
            records = build_sets(model, sets, out, measure=True, jobs=1)
        report("sequential (one process)", base, sum(r.time for r in records), n, 1, base)

        with Route() as local:
            records = build_sets(model, sets, out, measure=True, jobs=w)
        busy = sum(r.time for r in records)
        report(f"-j {w} (local worker processes)", local, busy, n, w, base)

        begun = time.perf_counter()
        with open_client("local", workers=w, dashboard=False) as client:
            client.wait_for_workers(w)
            start_up = time.perf_counter() - begun
            build_on_cluster(client, model, dict(list(sets.items())[: 4 * w]), out)  # warm-up
            with Route() as dask:
                records = build_on_cluster(client, model, sets, out)
            assert all(r.ok for r in records)
            busy = sum(r.time for r in records)
            report(f"--scheduler ({w}-worker LocalCluster)", dask, busy, n, w, base)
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
    build = base.own / n  # CPU of one set's build
    worker_cpu = dask.children / n  # per set on a worker: build + task handling
    client_cpu = dask.own / n  # per set in the client + scheduler process: the serial part
    print(
        f"Dask route: {(worker_cpu - build) * 1e3:.1f} ms/set of worker CPU beyond the build, "
        f"{client_cpu * 1e3:.1f} ms/set in the client + scheduler (writing the files included)"
    )
    ideal = workers / worker_cpu
    cap = min(1 / client_cpu, rate)
    print(
        f"100 workers, projected: {ideal:.0f} sets/s from the workers "
        f"({worker_cpu * 1e3:.1f} ms CPU per set each), capped by one client + scheduler at "
        f"{1 / client_cpu:.0f} sets/s ({client_cpu * 1e3:.1f} ms per set) and by the no-op "
        f"dispatch rate {rate:.0f} tasks/s -> about {min(ideal, cap):.0f} sets/s, "
        f"{min(ideal, cap) * build:.1f}x one process"
    )


if __name__ == "__main__":
    main()
