"""Benchmark `dqcad view` with the browser in the loop: from saving the model to the new picture.

For each model (a copy in a temporary folder), the script starts the viewer server, opens the
page in headless chromium (WebGL on SwiftShader) and saves the model file ``--rounds`` times
(each save changes a default, so every build differs). Per save it records:

* ``latency``: from just before the file is written to the first frame the page rendered with
  the new model (the page stamps ``Date.now()`` in that frame; one clock, one machine);
* ``build``: the worker's time to load the model, run build() and mesh it (what
  ``dqcad build`` must do too);
* ``overhead = latency - build``: noticing the save, handing the job to the waiting worker,
  writing the GLB and the fields, the push to the page, fetching, parsing and drawing;
* two parts of it that do not depend on the load as wall time does: ``w-cpu``, the worker's
  CPU seconds after the build (normals, fields, GLB, files), and ``page``, the wall time from
  the worker's reply to the new frame (the push, fetch, parse, colours, SwiftShader's frame);
  ``b-cpu`` is the build's own CPU seconds, beside its wall time ``build``.

The baseline, measured in the same run, is ``dqcad build MODEL -o out.glb`` as a subprocess:
what a user without the viewer waits for before they can even open the file. The ratio
``latency / baseline`` is printed. Finally the page draws 10,000 triads and the script reads
``renderer.info.render.calls`` (the target is one draw call) and the time per frame.

Run: ``python scripts/bench_view.py [--rounds 5] [--model gallery/bent_tube.py ...]``
"""

from __future__ import annotations

import argparse
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--window-size=1280,860",
]


def browser():  # type: ignore[no-untyped-def]
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium") or "/usr/bin/chromium"
    for flag in FLAGS:
        options.add_argument(flag)
    driver = shutil.which("chromedriver") or "/usr/bin/chromedriver"
    return webdriver.Chrome(service=Service(driver), options=options)


def wait(driver, script: str, timeout: float = 300.0):  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout
    while True:
        value = driver.execute_script(f"return ({script});")
        if value:
            return value
        if time.monotonic() > deadline:
            raise TimeoutError(script)
        time.sleep(0.005)


def cli_baseline(model: Path, folder: Path, rounds: int) -> float:
    times = []
    for _ in range(rounds):
        started = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "dqcad", "build", str(model), "-o", str(folder / "out.glb")],
            check=True,
            capture_output=True,
        )
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def edited(text: str, round_: int) -> str:
    """The model with its first float default nudged, so each save builds something new."""
    match = re.search(r"\] = (\d+\.\d+)", text)
    if match is None:
        return text + f"\n# edit {round_}\n"
    value = float(match.group(1)) * (1.0 + 0.002 * (round_ + 1))
    return text[: match.start(1)] + f"{value:.6g}" + text[match.end(1) :]


def bench_model(driver, source: Path, rounds: int, verbose: bool = False) -> dict[str, float]:  # type: ignore[no-untyped-def]
    from dqcad.viewer.server import ViewerServer

    folder = Path(tempfile.mkdtemp(prefix="bench-view-"))
    model = folder / source.name
    original = source.read_text()
    model.write_text(original)
    try:
        baseline = cli_baseline(model, folder, max(2, rounds // 2))
        with ViewerServer(model, timeout=600.0) as server:
            driver.get(server.url)
            wait(driver, "window.dqcadViewer && window.dqcadViewer.info().renderedVersion >= 1")
            latencies, builds, after_cpu, pages, build_cpu = [], [], [], [], []
            for i in range(rounds):
                version = server.state.version
                time.sleep(2.0)  # between saves, as when editing: the spare worker has imported
                saved = time.time()
                model.write_text(edited(original, i))
                rendered = wait(
                    driver,
                    f"window.dqcadViewer.info().renderedVersion > {version} && "
                    "window.dqcadViewer.info().renderedAt",
                )
                latencies.append(rendered / 1000.0 - saved)
                builds.append(server.state.build_time or 0.0)
                t = server.state.timing
                after_cpu.append(t["worker_cpu"] - t["build_cpu"])
                build_cpu.append(t["build_cpu"])
                pages.append(rendered / 1000.0 - t["replied"])
                if verbose:
                    page = driver.execute_script("return window.dqcadViewer.info().timing;")
                    marks = {"changed": t["changed"], "started": t["started"],
                             "replied": t["replied"]}  # fmt: skip
                    marks.update({k: v / 1000.0 for k, v in page.items()})
                    marks["rendered"] = rendered / 1000.0
                    steps = " ".join(f"{k} +{v - saved:.3f}" for k, v in marks.items())
                    print(f"  {source.name} round {i}: {steps}; worker {t['worker']:.3f} s")
            triangles = server.state.triangles or 0
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    overheads = [lat - b for lat, b in zip(latencies, builds, strict=True)]
    return {
        "triangles": triangles,
        "baseline": baseline,
        "latency": statistics.median(latencies),
        "build": statistics.median(builds),
        "overhead": statistics.median(overheads),
        "overhead_max": max(overheads),
        "after_cpu": statistics.median(after_cpu),
        "page": statistics.median(pages),
        "build_cpu": statistics.median(build_cpu),
    }


def bench_triads(driver, count: int) -> dict[str, float]:  # type: ignore[no-untyped-def]
    result = driver.execute_script(f"return window.dqcadViewer.benchTriads({count});")
    ms = driver.execute_script(
        "const v = window.dqcadViewer, gl = v.renderer.getContext(), px = new Uint8Array(4);"
        "const t0 = performance.now();"
        "for (let i = 0; i < 10; i++) { v.renderer.render(v.scene, v.camera);"
        " gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px); }"
        "return (performance.now() - t0) / 10;"
    )
    return {"calls": result["calls"], "instances": result["instances"], "frame_ms": ms}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("-v", "--verbose", action="store_true", help="print each stage's time")
    parser.add_argument(
        "--model",
        action="append",
        default=[],
        help="model scripts (default: gallery/twisted_handle.py, bent_tube.py, vase.py)",
    )
    args = parser.parse_args()
    models = [Path(m) for m in args.model] or [
        ROOT / "gallery" / name for name in ("twisted_handle.py", "bent_tube.py", "vase.py")
    ]
    driver = browser()
    try:
        print(
            f"{'model':<20}{'triangles':>10}{'cli build':>11}{'build':>8}{'save->pic':>11}"
            f"{'overhead':>10}{'max':>7}{'ratio':>7}{'b-cpu':>7}{'w-cpu':>7}{'page':>7}"
        )
        worst = 0.0
        for source in models:
            r = bench_model(driver, source, args.rounds, args.verbose)
            worst = max(worst, r["overhead"])
            print(
                f"{source.name:<20}{r['triangles']:>10,}{r['baseline']:>10.2f}s{r['build']:>7.2f}s"
                f"{r['latency']:>10.2f}s{r['overhead']:>9.2f}s{r['overhead_max']:>6.2f}s"
                f"{r['latency'] / r['baseline']:>7.2f}{r['build_cpu']:>6.2f}s"
                f"{r['after_cpu']:>6.2f}s{r['page']:>6.2f}s"
            )
        triads = bench_triads(driver, 10_000)
    finally:
        driver.quit()
    print(
        f"10,000 triads: {triads['calls']} draw call(s) for {triads['instances']:,} instances, "
        f"{triads['frame_ms']:.1f} ms per frame (SwiftShader, CPU)"
    )
    print(f"median overhead over build time, worst model: {worst:.3f} s (target <= 0.3 s)")
    return 0 if triads["calls"] == 1 else 1


if __name__ == "__main__":
    sys.exit(main())
