"""Benchmark: the 128-frame tube to STEP with dqcad against build123d's own loft.

The tube is a 64-segment circle of radius 3 mm swept through 128 frames of a cubic ScLERP
curve.  dqcad writes it as one fitted B-spline side face plus two planar caps; build123d
lofts the same 128 circles with ``Solid.make_loft``.  Each side runs as a whole process
(interpreter start and imports included), one after the other, in this run.

    python scripts/bench_step.py [--repeat N] [--keep DIR]
                                 [--warm-only | --exact-vase-only | --gallery [--models a,b]]

Then, warm (one process, imports done, best of N): the same tube as an exact LERP sweep and as
the ScLERP fit against ``Solid.make_loft`` + ``export_step``; a twisted thickened hexagonal vase
from a 14 x 24 FrameNet with a 1.2 mm wall and a floor against build123d's loft of the same 14
sections, ``offset`` inwards with the top open, + STEP (time and peak memory in a child
process each), the fitted ScLERP net and the exact one (the same net blended by LERP and
thickened along the frames' Z); and the whole gallery to STEP at its defaults.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

RADIUS = 3.0
SEGMENTS = 64
FRAMES = 128

# The frames of the tube, shared by both sides: a cubic ScLERP Bezier through four control
# frames whose Z axes roughly follow the path.
FRAMES_CODE = f"""
import numpy as np
import dqcad
control = dqcad.DualQuaternion(np.stack([
    np.asarray(dqcad.DualQuaternion.from_axis_angle([0, 1, 0], a, degrees=True, translation=p))
    for a, p in [(0, (0, 0, 0)), (30, (0, 0, 20)), (60, (15, 5, 35)), (90, (35, 5, 40))]
]))
path = dqcad.FrameCurve(control, method="sclerp")
matrices = path.sample(samples={FRAMES}).matrices
"""

DQCAD_CODE = (
    FRAMES_CODE
    + f"""
import time, sys
start = time.perf_counter()
body = dqcad.sweep(dqcad.circle({RADIUS}, segments={SEGMENTS}), path, samples={FRAMES})
body.export(sys.argv[1])
done = time.time()
elapsed = time.perf_counter() - start
from dqcad.kernels import brep, brep_occ
shape = brep.shape_of(body)
print(json.dumps({{"build_s": elapsed, "done": done, "volume": brep_occ.volume_of(shape),
                  "faces": len(brep_occ.subshapes(shape, "face")),
                  "build123d_imported": "build123d" in sys.modules}}))
"""
).replace("import time, sys", "import time, sys, json")

LOFT_CODE = (
    FRAMES_CODE
    + f"""
import time, sys, json
import build123d as bd
start = time.perf_counter()
wires = []
polygon = sys.argv[2] == "polygon"
angles = np.linspace(0.0, 2.0 * np.pi, {SEGMENTS}, endpoint=False)
ring = {RADIUS} * np.stack([np.cos(angles), np.sin(angles), 0.0 * angles, 1.0 + 0.0 * angles])
for m in matrices:
    if polygon:
        wires.append(bd.Wire.make_polygon([tuple(p) for p in (m @ ring)[:3].T], close=True))
    else:
        plane = bd.Plane(origin=tuple(m[:3, 3]), x_dir=tuple(m[:3, 0]), z_dir=tuple(m[:3, 2]))
        wires.append(bd.Wire([bd.Edge.make_circle({RADIUS}, plane)]))
solid = bd.Solid.make_loft(wires)
loft_s = time.perf_counter() - start
bd.export_step(solid, sys.argv[1])
done = time.time()
elapsed = time.perf_counter() - start
from OCP.BRepGProp import BRepGProp
from OCP.GProp import GProp_GProps
props = GProp_GProps()
BRepGProp.VolumeProperties_s(solid.wrapped, props, 1e-9)
print(json.dumps({{"build_s": elapsed, "done": done, "loft_s": loft_s, "volume": props.Mass(),
                  "faces": len(solid.faces())}}))
"""
)


def run(code: str, path: str, *extra: str) -> dict:
    """Run one side as a fresh process; return its report plus the whole-process time.

    The process time runs from launch to the moment the STEP file is written (reported by
    the child), so the checks it prints afterwards are not counted.
    """
    start = time.time()
    out = subprocess.run(
        [sys.executable, "-c", code, path, *extra], capture_output=True, text=True, check=False
    )
    if out.returncode != 0:
        raise SystemExit(f"benchmark process failed:\n{out.stderr}")
    report = json.loads(out.stdout.strip().splitlines()[-1])
    report["process_s"] = report["done"] - start
    report["bytes"] = os.path.getsize(path)
    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per side (best is kept)")
    parser.add_argument("--keep", help="directory to keep the STEP files in")
    parser.add_argument("--warm-only", action="store_true", help="only the warm measurements")
    parser.add_argument(
        "--exact-vase-only",
        action="store_true",
        help="only the exact LERP vase against build123d's loft + offset",
    )
    parser.add_argument(
        "--gallery",
        action="store_true",
        help="only the whole gallery to STEP at defaults (and the build123d versions in "
        "gallery/compare)",
    )
    parser.add_argument("--models", default="", help="with --gallery: comma-separated names")
    args = parser.parse_args()
    directory = args.keep or tempfile.mkdtemp(prefix="bench-step-")
    os.makedirs(directory, exist_ok=True)
    if args.exact_vase_only:
        theirs = warm("vase_b123d", args.repeat, directory)
        print(f"warm, best of {args.repeat} (imports done):")
        exact_vase_report(warm("vase_lerp", args.repeat, directory), theirs)
        return
    if args.gallery:
        gallery_report(directory, args.models)
        return
    if args.warm_only:
        warm_report(args.repeat, directory)
        return
    ours_path = os.path.join(directory, "tube_dqcad.step")
    loft_path = os.path.join(directory, "tube_loft.step")
    baseline = min(run_baseline() for _ in range(args.repeat))
    ours = min(
        (run(DQCAD_CODE, ours_path) for _ in range(args.repeat)), key=lambda r: r["process_s"]
    )
    loft = min(
        (run(LOFT_CODE, loft_path, "circle") for _ in range(args.repeat)),
        key=lambda r: r["process_s"],
    )
    polygon_path = os.path.join(directory, "tube_loft_polygons.step")
    polygon = run(LOFT_CODE, polygon_path, "polygon")
    print(
        f"tube: circle r={RADIUS} mm, {SEGMENTS} segments, {FRAMES} ScLERP frames; "
        f"best of {args.repeat}"
    )
    print(f"python -c 'import numpy' baseline: {baseline:.2f} s")
    print(
        f"dqcad sweep -> STEP : {ours['process_s']:.2f} s whole process "
        f"({ours['build_s']:.2f} s build+write), {ours['bytes'] / 1024:.0f} KiB, "
        f"{ours['faces']} faces, volume {ours['volume']:.3f} mm^3, "
        f"build123d imported: {ours['build123d_imported']}"
    )
    print(
        f"build123d make_loft : {loft['process_s']:.2f} s whole process "
        f"({loft['loft_s']:.2f} s loft, {loft['build_s']:.2f} s loft+write), "
        f"{loft['bytes'] / 1024:.0f} KiB, {loft['faces']} faces, volume {loft['volume']:.3f} mm^3"
    )
    print(
        f"build123d make_loft through the {SEGMENTS}-gons themselves: "
        f"{polygon['process_s']:.2f} s whole process ({polygon['loft_s']:.2f} s loft), "
        f"{polygon['bytes'] / 1024:.0f} KiB, {polygon['faces']} faces (one run)"
    )
    print(
        f"ratios: time {ours['process_s'] / loft['process_s']:.2f}x of the loft process, "
        f"size {ours['bytes'] / loft['bytes']:.2f}x; target <= 2 s: "
        f"{'met' if ours['process_s'] <= 2.0 else 'missed'}"
    )
    warm_report(args.repeat, directory)
    print(f"files in {directory}")


WARM_CODE = (
    FRAMES_CODE
    + f"""
import json, math, sys, time, resource, glob, runpy, os
import build123d as bd
from dqcad.kernels import brep
repeat, folder, what = int(sys.argv[1]), sys.argv[2], sys.argv[3]

def best(fn):
    # CPU time of this process (all its threads): the machine is shared, wall time is not ours.
    times = []
    for _ in range(repeat):
        start = time.process_time()
        fn()
        times.append(time.process_time() - start)
    return min(times)

def best_both(fn):
    # Best wall time and best CPU time (all threads of this process) of `repeat` runs.
    walls, cpus = [], []
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return min(walls), min(cpus)

out = {{}}
if what == "tube":
    lerp = dqcad.FrameCurve(control, method="lerp")
    def ours_exact():
        body = dqcad.sweep(dqcad.circle({RADIUS}), lerp, samples={FRAMES})
        body.export(os.path.join(folder, "tube_lerp.step"))
    def ours_fit():
        body = dqcad.sweep(dqcad.circle({RADIUS}, segments={SEGMENTS}), path, samples={FRAMES})
        body.export(os.path.join(folder, "tube_sclerp.step"))
    lerp_matrices = lerp.sample(samples={FRAMES}).matrices
    def loft(ms, name):
        wires = []
        for m in ms:
            plane = bd.Plane(origin=tuple(m[:3, 3]), x_dir=tuple(m[:3, 0]), z_dir=tuple(m[:3, 2]))
            wires.append(bd.Wire([bd.Edge.make_circle({RADIUS}, plane)]))
        bd.export_step(bd.Solid.make_loft(wires), os.path.join(folder, name))
    out["exact_s"] = best(ours_exact)
    out["fit_s"] = best(ours_fit)
    out["loft_lerp_s"] = best(lambda: loft(lerp_matrices, "tube_loft_lerp.step"))
    out["loft_s"] = best(lambda: loft(matrices, "tube_loft.step"))
    for name in ("tube_lerp", "tube_sclerp", "tube_loft_lerp", "tube_loft"):
        out[name + "_bytes"] = os.path.getsize(os.path.join(folder, name + ".step"))
elif what in ("vase", "vase_lerp", "vase_b123d"):
    rows, columns, wall = 14, 24, 1.2
    def frame(i, j):
        h = 100.0 * i / (rows - 1)
        theta = 360.0 * j / columns
        lobes = 1.0 + 0.08 * math.cos(math.radians(6 * theta))
        rho = 30.0 * lobes * (0.8 + 0.3 * math.sin(h / 40.0))
        base = dqcad.frame((rho, 0.0, h), rotate=(90.0, 0.0, 90.0))
        return dqcad.rotate_z(theta + 0.6 * h) * base
    grid = [[frame(i, j) for j in range(columns)] for i in range(rows)]
    if what == "vase":
        net = dqcad.FrameNet(grid, kind="bspline", closed=(False, True))
        def ours():
            body = dqcad.thicken(net, wall, side="in", bottom=True)
            body.export(os.path.join(folder, "vase_dqcad.step"))
        out["s"] = best(ours)
        out["bytes"] = os.path.getsize(os.path.join(folder, "vase_dqcad.step"))
    elif what == "vase_lerp":
        # The same net blended by LERP and thickened along the frames' Z: exact faces.
        net = dqcad.FrameNet(grid, method="lerp", kind="bspline", closed=(False, True))
        def ours():
            body = dqcad.thicken(net, wall, side="in", bottom=True, along="z")
            body.export(os.path.join(folder, "vase_lerp.step"))
        out["s"], out["cpu_s"] = best_both(ours)
        out["bytes"] = os.path.getsize(os.path.join(folder, "vase_lerp.step"))
    else:
        def theirs():
            wires = []
            for row in grid:
                points = [tuple(np.asarray(f.translation)) for f in row]
                wires.append(bd.Wire([bd.Edge.make_spline(points, periodic=True)]))
            solid = bd.Solid.make_loft(wires)
            top = solid.faces().sort_by(bd.Axis.Z)[-1]
            shell = bd.offset(solid, amount=-wall, openings=[top])
            bd.export_step(shell, os.path.join(folder, "vase_b123d.step"))
        out["s"], out["cpu_s"] = best_both(theirs)
        out["bytes"] = os.path.getsize(os.path.join(folder, "vase_b123d.step"))
elif what == "gallery":
    # Every gallery model with a build() at its defaults, built and written to STEP; the
    # kernels are imported first (the tube above is swept to STEP once) so that no model
    # pays for them. `only` (argv[5], comma separated) picks models.
    only = set(filter(None, sys.argv[5].split(","))) if len(sys.argv) > 5 else set()
    dqcad.sweep(dqcad.circle(1.0), dqcad.FrameCurve(control, method="lerp")).export(
        os.path.join(folder, "warmup.step"))
    scripts = [p for p in sorted(glob.glob(os.path.join(sys.argv[4], "*.py")))
               if "\\ndef build(" in open(p).read()
               and (not only or os.path.splitext(os.path.basename(p))[0] in only)]
    start, cpu = time.perf_counter(), time.process_time()
    each, failed, theirs = {{}}, {{}}, {{}}
    for p in scripts:
        t0 = time.process_time()
        name = os.path.splitext(os.path.basename(p))[0]
        try:
            runpy.run_path(p)["build"]().export(os.path.join(folder, name + ".step"))
        except Exception as error:
            failed[name] = f"{{type(error).__name__}}: {{str(error)[:160]}}"
        each[name] = round(time.process_time() - t0, 3)
    out["s"] = time.perf_counter() - start
    out["cpu_s"] = time.process_time() - cpu
    # The same models in plain build123d (gallery/compare), built and written to STEP.
    for p in sorted(glob.glob(os.path.join(sys.argv[4], "compare", "*_build123d.py"))):
        name = os.path.basename(p)[: -len("_build123d.py")]
        if only and name not in only:
            continue
        t0 = time.process_time()
        space = runpy.run_path(p)
        part = [v for k, v in space.items() if isinstance(v, bd.BuildPart)]
        shape = part[-1].part if part else space.get("result")
        bd.export_step(shape, os.path.join(folder, name + "_build123d.step"))
        theirs[name] = round(time.process_time() - t0, 3)
    out["each"] = each
    out["failed"] = failed
    out["build123d"] = theirs
out["peak_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
"""
)


def warm(what: str, repeat: int, folder: str, *extra: str) -> dict:
    """Run one warm measurement in its own process (so peak memory is its own)."""
    gallery = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "gallery")
    done = subprocess.run(
        [sys.executable, "-c", WARM_CODE, str(repeat), folder, what, gallery, *extra],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise SystemExit(f"warm benchmark {what} failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def warm_report(repeat: int, folder: str) -> None:
    tube = warm("tube", repeat, folder)
    print(f"warm, best of {repeat} (imports done), CPU time of the process:")
    print(
        f"tube, exact LERP sweep -> STEP: {tube['exact_s']:.3f} s, "
        f"{tube['tube_lerp_bytes'] / 1024:.0f} KiB; build123d make_loft+export_step of the "
        f"same 128 circles: {tube['loft_lerp_s']:.3f} s, {tube['tube_loft_lerp_bytes'] / 1024:.0f} "
        f"KiB; ratio time {tube['exact_s'] / tube['loft_lerp_s']:.2f}x, size "
        f"{tube['tube_lerp_bytes'] / tube['tube_loft_lerp_bytes']:.2f}x"
    )
    print(
        f"tube, ScLERP fit -> STEP: {tube['fit_s']:.3f} s, {tube['tube_sclerp_bytes'] / 1024:.0f}"
        f" KiB; build123d: {tube['loft_s']:.3f} s, {tube['tube_loft_bytes'] / 1024:.0f} KiB; "
        f"ratio time {tube['fit_s'] / tube['loft_s']:.2f}x, size "
        f"{tube['tube_sclerp_bytes'] / tube['tube_loft_bytes']:.2f}x"
    )
    ours, theirs = warm("vase", repeat, folder), warm("vase_b123d", repeat, folder)
    print(
        f"twisted vase 14x24 net, 1.2 mm wall + floor -> STEP: dqcad {ours['s']:.2f} s "
        f"(peak {ours['peak_mib']:.0f} MiB, {ours['bytes'] / 1024:.0f} KiB); build123d loft + "
        f"offset + STEP {theirs['s']:.2f} s (peak {theirs['peak_mib']:.0f} MiB, "
        f"{theirs['bytes'] / 1024:.0f} KiB); ratio time {ours['s'] / theirs['s']:.2f}x"
    )
    exact_vase_report(warm("vase_lerp", repeat, folder), theirs)
    gallery_report(folder)


def gallery_report(folder: str, models: str = "") -> None:
    """Print every gallery model's CPU time to STEP, the total, and build123d's where it has one.

    One process, kernels imported before the first model; each model built at its defaults and
    written to STEP once (CPU time of the process: the machine is shared).
    """
    gallery = warm("gallery", 1, folder, models)
    print("whole gallery to STEP at defaults, CPU s per model (one process, kernels imported):")
    for name, cpu in gallery["each"].items():
        line = f"  {name:16s} {cpu:7.2f} s"
        if name in gallery["build123d"]:
            theirs = gallery["build123d"][name]
            line += f"   build123d (gallery/compare) {theirs:.2f} s, ratio {cpu / theirs:.2f}x"
        if name in gallery["failed"]:
            line += f"   FAILED: {gallery['failed'][name]}"
        print(line)
    print(
        f"  total {gallery['cpu_s']:.1f} s CPU, {gallery['s']:.1f} s wall (target <= 30 s: "
        f"{'met' if gallery['cpu_s'] <= 30.0 else 'missed'}); peak {gallery['peak_mib']:.0f} MiB;"
        f" failed: {', '.join(gallery['failed']) or 'none'}"
    )


def exact_vase_report(exact: dict, theirs: dict) -> None:
    """Print the exact LERP vase against build123d's loft + offset of the same 14 sections."""
    print(
        f"twisted vase, LERP 14x24 net thickened along the frames' Z (exact faces) -> STEP: "
        f"dqcad {exact['s']:.2f} s wall, {exact['cpu_s']:.2f} s CPU (peak "
        f"{exact['peak_mib']:.0f} MiB, {exact['bytes'] / 1024:.0f} KiB); build123d loft + offset "
        f"+ STEP {theirs['s']:.2f} s wall, {theirs['cpu_s']:.2f} s CPU (peak "
        f"{theirs['peak_mib']:.0f} MiB, {theirs['bytes'] / 1024:.0f} KiB); ratio time "
        f"{exact['s'] / theirs['s']:.2f}x wall, {exact['cpu_s'] / theirs['cpu_s']:.2f}x CPU; "
        f"peak memory <= 1024 MiB: {'met' if exact['peak_mib'] <= 1024 else 'missed'}"
    )


def run_baseline() -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import numpy"], check=True)
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
