"""Benchmark: the 128-frame tube to STEP with dqcad against build123d's own loft.

The tube is a 64-segment circle of radius 3 mm swept through 128 frames of a cubic ScLERP
curve.  dqcad writes it as one fitted B-spline side face plus two planar caps; build123d
lofts the same 128 circles with ``Solid.make_loft``.  Each side runs as a whole process
(interpreter start and imports included), one after the other, in this run.

    python scripts/bench_step.py [--repeat N] [--keep DIR]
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
    args = parser.parse_args()
    directory = args.keep or tempfile.mkdtemp(prefix="bench-step-")
    os.makedirs(directory, exist_ok=True)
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
    print(f"files in {directory}")


def run_baseline() -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import numpy"], check=True)
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
