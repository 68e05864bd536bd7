"""Benchmark: ScLERP throughput and the 256x256 bicubic ScLERP surface, against pytransform3d.

Measured in one run, best of ``--repeat`` timings each:

* ``dqcad.sclerp`` on 1e6 random pairs (random ``t``), on the numpy path and, when numba is
  installed, on the compiled two-thread path, and their ratio; the generic log/exp formulation
  it replaced; the default "auto" path over successive calls in a fresh process (numpy until
  the background load of the compiled kernels completes);
* a 4x4 ScLERP ``bezier_surface`` at 256x256 on both paths;
* a LERP Bézier ``FrameCurve`` of 1,000 frames: adaptive sampling, and 2,000 samples in
  Bernstein form against the level-by-level De Casteljau (on a subset, scaled);
* the same work through a per-sample loop over pytransform3d's ``dual_quaternion_sclerp``
  (on a subset, scaled up), and the ratios;
* peak memory beyond the output (tracemalloc) and the first-use cost of the compiled path
  (numba import and cached-kernel load, each in a fresh process).

    python scripts/bench_eval.py [--repeat N] [--pairs N] [--subset N]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
import tracemalloc

import numpy as np

import dqcad
from dqcad import _compiled as fp
from dqcad.algebra._kernels import _dqconj, _dqmul, _exp, _log, _normalize


def best_of(repeat, fn):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def random_frames(rng, n):
    return dqcad.DualQuaternion.from_quaternion(
        rng.normal(size=(n, 4)), rng.normal(size=(n, 3)) * 10.0
    )._data


def generic_sclerp(a, b, t):
    """The implementation the fused kernel replaced: generic log and exp on (..., 8) stacks."""
    rel = _dqmul(_dqconj(a), b)
    return _normalize(_dqmul(a, _exp(t[..., None] * _log(rel))))


def pt_surface_parts(net, u, v, rows):
    """The surface by De Casteljau over pytransform3d's ScLERP, one call per sample and level.

    Returns the time of the whole row stage (4 x kv samples) and of ``rows`` of the ku rows of
    the column stage, which dominates.
    """
    import pytransform3d.transformations as pt

    def sclerp(a, b, t):
        return pt.dual_quaternion_sclerp(a, b if a[:4] @ b[:4] >= 0.0 else -b, t)

    def reduce(points, t):
        level = list(points)
        while len(level) > 1:
            level = [sclerp(level[i], level[i + 1], t) for i in range(len(level) - 1)]
        return level[0]

    start = time.perf_counter()
    columns = [[reduce(net[i], vj) for i in range(len(net))] for vj in v]
    row_stage = time.perf_counter() - start
    start = time.perf_counter()
    [[reduce(columns[j], ui) for j in range(len(v))] for ui in u[:rows]]
    return row_stage, time.perf_counter() - start


def fresh_process(code):
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300
    )
    return result.stdout.strip()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--pairs", type=int, default=1_000_000)
    parser.add_argument("--subset", type=int, default=20_000, help="pairs for pytransform3d")
    args = parser.parse_args()

    import pytransform3d
    import pytransform3d.transformations as pt

    rng = np.random.default_rng(0)
    n = args.pairs
    a, b, t = random_frames(rng, n), random_frames(rng, n), rng.random(n)
    net = random_frames(rng, 16).reshape(4, 4, 8)
    u = np.linspace(0.0, 1.0, 256)
    paths = ["numpy"] + (["numba"] if fp.numba_available() else [])
    if "numba" in paths:
        with fp.accel("numba"):  # load (or compile) outside the timings
            dqcad.sclerp(a[:2], b[:2], t[:2])
            dqcad.bezier_surface(net, u[:2], u[:2])

    print(
        f"dqcad evaluator benchmark: numpy {np.__version__}, {os.cpu_count()} cores, "
        f"pytransform3d {pytransform3d.__version__}, best of {args.repeat}; load average "
        f"{os.getloadavg()[0]:.2f} (timings on a shared machine vary with it)"
    )
    print(
        f"  paths: {', '.join(paths)}; auto loads numba in the background after "
        f"{fp.LOAD_AFTER} s of numpy evaluation, then uses it from its measured break-even"
    )

    # pytransform3d: one call per ScLERP on a subset, scaled to the full work.
    m = min(args.subset, n)
    pt_pairs = best_of(1, lambda: [pt.dual_quaternion_sclerp(a[i], b[i], t[i]) for i in range(m)])
    pt_rate = m / pt_pairs
    rows = 4
    row_stage, some_rows = pt_surface_parts(net, u, u, rows)
    pt_surface = row_stage + some_rows * len(u) / rows

    print(f"\nScLERP on {n:,} random pairs (target >= 5 M/s)")
    print(f"  pytransform3d per call  {pt_rate / 1e6:8.4f} M/s   (on {m:,}, scaled)")
    rg = best_of(1, lambda: generic_sclerp(a, b, t))
    print(
        f"  generic log/exp numpy   {n / rg / 1e6:8.3f} M/s   {n / rg / pt_rate:7.0f}x "
        "pytransform3d (the implementation replaced)"
    )
    rates = {}
    for _ in range(2):  # alternate the paths: a shared machine's load drifts
        for path in paths:
            with fp.accel(path):
                s = best_of(args.repeat, lambda: dqcad.sclerp(a, b, t))
            rates[path] = max(rates.get(path, 0.0), n / s)
    for path in paths:
        print(
            f"  dqcad.sclerp [{path:5}]   {rates[path] / 1e6:8.3f} M/s   "
            f"{rates[path] / pt_rate:7.0f}x pytransform3d, {rates[path] * rg / n:5.1f}x generic"
        )
    if "numba" in rates:
        print(
            f"  numpy / numba ratio     {rates['numpy'] / rates['numba']:8.2f}     "
            "(target >= 0.5, or auto engages numba)"
        )

    print(
        f"\nbezier_surface 4x4 ScLERP at {len(u)}x{len(u)} ({len(u) ** 2 * 6:,} ScLERPs; "
        "target <= 0.1 s)"
    )
    print(
        f"  pytransform3d per call  {pt_surface:8.3f} s     "
        f"(row stage + {rows} of {len(u)} rows, scaled)"
    )
    for path in paths:
        with fp.accel(path):
            s = best_of(args.repeat, lambda: dqcad.bezier_surface(net, u, u))
        print(f"  dqcad [{path:5}]           {s:8.4f} s     {pt_surface / s:7.0f}x pytransform3d")

    print("\nBézier FrameCurve of 1,000 LERP frames (Bernstein form; target well under 1 s)")
    k = 1000
    angles = np.cumsum(rng.normal(size=k) * 0.05)
    frames = dqcad.DualQuaternion.from_axis_angle(
        [0.0, 0.0, 1.0],
        angles,
        translation=np.c_[50 * np.cos(angles), 50 * np.sin(angles), 0.5 * np.arange(k)],
    )
    curve = dqcad.FrameCurve(frames, method="lerp")
    start = time.perf_counter()
    count = len(curve.sample().t)
    adaptive = time.perf_counter() - start  # the first call, lazy imports included
    warm = best_of(args.repeat, curve.sample)
    ts = np.linspace(0.0, 1.0, 2000)
    bern = best_of(args.repeat, lambda: dqcad.bezier_curve(frames, ts, method="lerp"))
    control = np.asarray(frames)
    with fp.accel("numpy"):  # level-by-level De Casteljau, O(n^2) per sample, on 20 samples
        casteljau = best_of(1, lambda: fp.de_casteljau(control, ts[:20], "lerp")) * 100
    print(
        f"  FrameCurve.sample()     {warm:8.3f} s     ({count} adaptive samples; "
        f"first call {adaptive:.3f} s)"
    )
    print(
        f"  bezier_curve, 2,000 t   {bern:8.4f} s     De Casteljau {casteljau:7.2f} s "
        f"(20 samples, scaled): {casteljau / bern:5.0f}x"
    )

    with fp.accel("numpy"):
        tracemalloc.start()
        dqcad.sclerp(a, b, t)
        peak_pairs = tracemalloc.get_traced_memory()[1]
        tracemalloc.reset_peak()
        dqcad.bezier_surface(net, u, u)
        peak_grid = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    # the public value keeps a second (read-only, contiguous) copy of the output array
    print("\npeak memory beyond the output, numpy path (bytes per sample; target <= ~200)")
    print(f"  sclerp 1e6 pairs        {(peak_pairs - 64 * n) / n:8.1f}  (the result counted once)")
    k = len(u) ** 2
    print(f"  surface 256x256         {(peak_grid - 64 * k) / k:8.1f}  (result counted once)")

    print("\nfirst use, each in a fresh process")
    print(
        "  import dqcad            "
        + fresh_process(
            "import time; s = time.perf_counter(); import dqcad; "
            "print(f'{time.perf_counter() - s:8.3f} s')"
        )
    )
    print(
        "  small model, auto path  "
        + fresh_process(
            "import sys, time, numpy as np, dqcad; "
            "c = dqcad.DualQuaternion.from_quaternion(np.eye(4), np.eye(4)[:, :3] * 10); "
            "s = time.perf_counter(); dqcad.bezier_curve(c, np.linspace(0, 1, 200)); "
            "e = time.perf_counter() - s; "
            "print(f'{e * 1e3:8.3f} ms    (cubic, 200 samples; numba imported: '"
            "      f\"{'numba' in sys.modules})\")"
        )
    )
    if "numba" in paths:
        print(
            "  auto path, 12 calls     "
            + fresh_process(
                "import time, numpy as np, dqcad; "
                "from dqcad import _compiled as fp; "
                "r = np.random.default_rng(0); "
                f"n = {n}; "
                "a, b = (dqcad.DualQuaternion.from_quaternion(r.normal(size=(n, 4)), "
                "r.normal(size=(n, 3)) * 10) for _ in range(2)); t = r.random(n); "
                "rates = []\n"
                "for _ in range(12):\n"
                "    s = time.perf_counter(); dqcad.sclerp(a, b, t); "
                "rates.append(n / (time.perf_counter() - s) / 1e6)\n"
                "print(' '.join(f'{x:.1f}' for x in rates), 'M/s; break-even', "
                "f'{fp._break_even:,.0f} interpolations per call')"
            )
        )
        print(
            "  import numba            "
            + fresh_process(
                "import time; s = time.perf_counter(); import numba; "
                "print(f'{time.perf_counter() - s:8.3f} s')"
            )
        )
        print(
            "  load kernels, 1st call  "
            + fresh_process(
                "import time, numba, dqcad; s = time.perf_counter(); "
                "import dqcad._compiled._numba as c; c.warm_up(); "
                "print(f'{time.perf_counter() - s:8.3f} s    (from the numba cache)')"
            )
        )


if __name__ == "__main__":
    main()
