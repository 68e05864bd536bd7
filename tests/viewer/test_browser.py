"""The viewer in a real browser: headless chromium (WebGL on SwiftShader) driven by Selenium."""

from __future__ import annotations

import io
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dqcad.viewer.server import ViewerServer

GALLERY = Path(__file__).resolve().parents[2] / "gallery"
BACKGROUND = np.array([0xEE, 0xF0, 0xF4])


def wait(driver, script: str, timeout: float = 90.0):  # type: ignore[no-untyped-def]
    """Poll ``return (script)`` in the page until it is truthy; return its value."""
    deadline = time.monotonic() + timeout
    while True:
        value = driver.execute_script(f"return ({script});")
        if value:
            return value
        if time.monotonic() > deadline:
            logs = [e["message"] for e in driver.get_log("browser")]
            raise AssertionError(f"timed out waiting for {script}; browser log: {logs}")
        time.sleep(0.1)


def info(driver):  # type: ignore[no-untyped-def]
    return driver.execute_script("return window.dqcadViewer.info();")


def canvas_pixels(driver, path: Path) -> np.ndarray:
    """Save a screenshot to ``path`` and return the canvas's pixels (h, w, 3) from it."""
    from PIL import Image

    png = driver.get_screenshot_as_png()
    path.write_bytes(png)
    rect = driver.execute_script(
        "const r = document.getElementById('view').getBoundingClientRect();"
        "return [r.left, r.top, r.right, r.bottom, window.devicePixelRatio];"
    )
    image = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    s = rect[4]
    left, top, right, bottom = (round(v * s) for v in rect[:4])
    return image[top:bottom, left:right]


def drawn(pixels: np.ndarray) -> float:
    """Fraction of the canvas that is not the background colour."""
    return float((np.abs(pixels.astype(int) - BACKGROUND).max(axis=2) > 12).mean())


def test_load_slider_edit_break_and_fix(browser, model_dir, shots):
    model = model_dir / "box.py"
    good = model.read_text()
    with ViewerServer(model, timeout=10.0) as server:
        browser.get(server.url)
        wait(browser, "window.dqcadViewer && window.dqcadViewer.info().renderedVersion >= 1")
        first = canvas_pixels(browser, shots / "1-loaded.png")
        assert drawn(first) > 0.02, "the WebGL canvas shows only the background"
        assert len(np.unique(first.reshape(-1, 3), axis=0)) > 50  # shaded, not a flat fill
        camera = browser.execute_script("return window.dqcadViewer.camera.position.toArray();")

        # a slider generated from Param(min=1, max=50, unit="mm") rebuilds the model
        unit = browser.find_element("css selector", ".param .unit").text
        assert unit == "(mm)"
        browser.execute_script(
            "const r = document.querySelector('input[type=range][data-param=size]');"
            "r.value = 30; r.dispatchEvent(new Event('input'));"
            "r.dispatchEvent(new Event('change'));"
        )
        wait(browser, "window.dqcadViewer.info().renderedVersion >= 2")
        assert server.state.values == {"size": 30.0}
        bounds = browser.execute_script("return window.dqcadViewer.state.scene.bounds;")
        assert np.allclose(bounds, [[-15, -15, -5], [15, 15, 5]])
        second = canvas_pixels(browser, shots / "2-slider.png")
        assert drawn(second) > drawn(first) * 1.5  # wider box, same camera
        kept = browser.execute_script("return window.dqcadViewer.camera.position.toArray();")
        assert kept == pytest.approx(camera)  # the camera stays where it was

        # saving the model file reloads the page's model
        model.write_text(good.replace("box_helper.HEIGHT)", "3 * box_helper.HEIGHT)"))
        wait(browser, "window.dqcadViewer.info().renderedVersion >= 3")
        bounds = browser.execute_script("return window.dqcadViewer.state.scene.bounds;")
        assert bounds[1][2] - bounds[0][2] == pytest.approx(30.0)
        canvas_pixels(browser, shots / "3-edited.png")

        # a broken model: the error with file and line, over the last good model
        model.write_text(good.replace("    return dqcad.box", "    1 / 0\n    return dqcad.box"))
        wait(browser, "!document.getElementById('error').hidden")
        line = good.splitlines().index("    return dqcad.box((size, size, box_helper.HEIGHT), "
                                       "center=True)") + 1  # fmt: skip
        where = browser.find_element("id", "error-where").text
        assert where.endswith(f"box.py:{line}")
        text = browser.find_element("id", "error-text").text
        assert "ZeroDivisionError" in text and f"box.py:{line} in build()" in text
        broken = canvas_pixels(browser, shots / "4-error.png")
        assert drawn(broken) > 0.02  # the last good model is still drawn
        assert browser.find_element("id", "status").text == "build failed"

        # fixed: the model again, the error gone
        model.write_text(good)
        wait(browser, "window.dqcadViewer.info().renderedVersion >= 4")
        wait(browser, "document.getElementById('error').hidden")
        fixed = canvas_pixels(browser, shots / "5-fixed.png")
        assert drawn(fixed) > 0.02
        errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
        assert errors == []


def test_frames_scrubber_and_colour_maps(browser, shots):
    with ViewerServer(GALLERY / "twisted_handle.py", timeout=60.0) as server:
        browser.get(server.url)
        wait(browser, "window.dqcadViewer && window.dqcadViewer.info().renderedVersion >= 1")
        scene = browser.execute_script(
            "const v = window.dqcadViewer.scene; const out = {};"
            "v.traverse(o => { if (o.isInstancedMesh) out[o.name] = [o.count, o.visible]; });"
            "return out;"
        )
        assert scene["control triads"] == [4, True]
        assert scene["sampled triads"][0] > 10 and scene["sampled triads"][1] is False
        labels = browser.find_elements("css selector", ".frame-label")
        assert [label.text for label in labels] == ["0", "1", "2", "3"]
        # the scrubber halfway: 45 mm up the bar, 90 degrees turned, twisting 2 deg/mm
        browser.execute_script(
            "const s = document.getElementById('scrub'); s.value = 0.5;"
            "s.dispatchEvent(new Event('input'));"
        )
        readout = browser.find_element("id", "scrub-readout").text
        assert "45.0 mm" in readout and "2.000 deg/mm" in readout and "90" in readout
        browser.execute_script(
            "const c = document.getElementById('colour'); c.value = 'twist';"
            "c.dispatchEvent(new Event('change'));"
            "document.getElementById('show-samples').click();"
        )
        assert browser.find_element("id", "legend-title").text == "twist rate (deg/mm)"
        pixels = canvas_pixels(browser, shots / "twisted_handle_twist.png")
        assert drawn(pixels) > 0.02
        # 2 deg/mm everywhere is the top of a symmetric scale: the surface is the warm end
        mean = pixels[(np.abs(pixels.astype(int) - BACKGROUND).max(axis=2) > 40)].mean(axis=0)
        assert mean[0] > mean[2] + 30, mean
        calls = info(browser)["calls"]
        assert calls <= 8  # model, control and sampled triads, polygon, scrubber: not per triad


def test_dense_net_and_ten_thousand_triads_in_one_draw_call(browser, shots):
    with ViewerServer(GALLERY / "vase.py", timeout=120.0) as server:
        browser.get(server.url)
        wait(browser, "window.dqcadViewer && window.dqcadViewer.info().renderedVersion >= 1", 180)
        labels = browser.find_elements("css selector", ".frame-label")
        count = browser.execute_script(
            "let n = 0; window.dqcadViewer.scene.traverse(o => {"
            " if (o.name === 'control triads') n = o.count; }); return n;"
        )
        assert count >= 40 and len(labels) <= 36  # every frame drawn, a sparse set labelled
        canvas_pixels(browser, shots / "vase.png")
        result = browser.execute_script("return window.dqcadViewer.benchTriads(10000);")
        assert result["instances"] == 10000 and result["calls"] == 1
        assert result["triangles"] == 10000 * 36  # three boxes of 12 triangles each
        pixels = canvas_pixels(browser, shots / "triads10000.png")
        assert drawn(pixels) > 0.05


def test_self_contained_html_works_offline(browser, tmp_path, shots):
    out = tmp_path / "twisted_handle.html"
    run = subprocess.run(
        [sys.executable, "-m", "dqcad", "view", str(GALLERY / "twisted_handle.py"), "--html",
         str(out), "-P", "twist=90"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    page = out.read_text()
    assert "http://" not in page.split("<body>")[0] and "/static/" not in page
    assert len(page) < 3_000_000
    browser.get(out.as_uri())
    wait(browser, "window.dqcadViewer && window.dqcadViewer.info().renderedVersion >= 1")
    assert drawn(canvas_pixels(browser, shots / "embedded.png")) > 0.02
    assert browser.find_element("id", "downloads").is_displayed() is False


def test_notebook_repr_renders_in_an_iframe(browser, tmp_path):
    import dqcad

    body = dqcad.sweep(dqcad.circle(5), dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 40))]))
    fragment = body._repr_html_()
    assert fragment.startswith("<iframe srcdoc=")
    page = tmp_path / "notebook.html"
    page.write_text(f"<!doctype html><html><body><h1>cell</h1>{fragment}</body></html>")
    browser.get(page.as_uri())
    browser.switch_to.frame(browser.find_element("tag name", "iframe"))
    try:
        wait(browser, "window.dqcadViewer && window.dqcadViewer.info().renderedVersion >= 1")
        assert info(browser)["triangles"] == len(body.triangles()[1])
    finally:
        browser.switch_to.default_content()


PLATE = '''"""A plate whose frames turn 1.5 degrees about their normal per mm along x."""
import numpy as np

import dqcad


def build(rate: float = 1.5):
    m = np.zeros((21, 6, 4, 4))
    for i, x in enumerate(np.linspace(0.0, 40.0, 21)):
        a = np.radians(rate * x)
        for j, y in enumerate(np.linspace(0.0, 10.0, 6)):
            m[i, j] = np.eye(4)
            m[i, j, :2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
            m[i, j, :3, 3] = (x, y, 0.0)
    return dqcad.thicken(m, 2.0, side="both")
'''


def test_colour_maps_on_a_thickened_net(browser, tmp_path, shots):
    (tmp_path / "plate.py").write_text(PLATE)
    with ViewerServer(tmp_path / "plate.py", timeout=60.0, watch=False) as server:
        browser.get(server.url)
        wait(browser, "window.dqcadViewer && window.dqcadViewer.info().renderedVersion >= 1")
        browser.execute_script(
            "const c = document.getElementById('colour'); c.value = 'twist';"
            "c.dispatchEvent(new Event('change'));"
        )
        assert browser.find_element("id", "legend-title").text == "twist rate (deg/mm)"
        ticks = [t.text for t in browser.find_elements("css selector", "#legend-ticks span")]
        assert ticks[0] == "-1.50" and ticks[-1] == "1.50"  # the constant rate, both ways
        pixels = canvas_pixels(browser, shots / "plate_twist.png")
        surface = pixels[(np.abs(pixels.astype(int) - BACKGROUND).max(axis=2) > 40)]
        mean = surface.mean(axis=0)
        assert len(surface) > 1000 and mean[0] > mean[2] + 30, mean  # all at the warm end
        browser.execute_script(
            "const c = document.getElementById('colour'); c.value = 'fold';"
            "c.dispatchEvent(new Event('change'));"
        )
        assert browser.find_element("id", "legend-title").text == "fold margin (mm)"
        assert "thickened wall" in browser.find_element("id", "legend-note").text
        canvas_pixels(browser, shots / "plate_fold.png")


TUBE = '''"""A tube net thickened inwards: its wall does not move its frames or its bounds."""
import numpy as np

import dqcad


def build(radius: float = 20.0, wall: float = 2.0):
    m = np.zeros((6, 32, 4, 4))
    for i, z in enumerate(np.linspace(0.0, 30.0, 6)):
        for j in range(32):
            t = 2 * np.pi * j / 32
            out = np.array([np.cos(t), np.sin(t), 0.0])
            along = np.array([-np.sin(t), np.cos(t), 0.0])
            m[i, j] = np.eye(4)
            m[i, j, :3, 0], m[i, j, :3, 1], m[i, j, :3, 2] = along, np.cross(out, along), out
            m[i, j, :3, 3] = radius * out + [0.0, 0.0, z]
    return dqcad.thicken(m, wall, side="in", closed=(False, True))
'''


def test_unchanged_frames_are_not_built_again(browser, tmp_path):
    (tmp_path / "tube.py").write_text(TUBE)
    with ViewerServer(tmp_path / "tube.py", timeout=60.0, watch=False) as server:
        browser.get(server.url)
        wait(browser, "window.dqcadViewer && window.dqcadViewer.info().renderedVersion >= 1")
        assert info(browser)["framesBuilt"] == 1
        server.request_build({"radius": 20.0, "wall": 3.0})  # the wall: same frames, same bounds
        wait(browser, "window.dqcadViewer.info().renderedVersion >= 2")
        assert info(browser)["framesBuilt"] == 1
        labels = browser.find_elements("css selector", ".frame-label")
        assert labels and all(label.text for label in labels)  # the labels are still there
        server.request_build({"radius": 25.0, "wall": 3.0})  # the frames move: built anew
        wait(browser, "window.dqcadViewer.info().renderedVersion >= 3")
        assert info(browser)["framesBuilt"] == 2
