"""Fixtures of the viewer tests: a small model folder and a running viewer server."""

from __future__ import annotations

import http.client as http_client
import json
from pathlib import Path

import pytest

BOX_MODEL = '''"""A test box beside a helper module."""
from typing import Annotated

import dqcad
from dqcad.models import Param

import box_helper


def build(size: Annotated[float, Param("edge length", min=1, max=50, unit="mm")] = 10.0):
    return dqcad.box((size, size, box_helper.HEIGHT), center=True)
'''


@pytest.fixture
def model_dir(tmp_path: Path) -> Path:
    """A folder with ``box.py`` (parameter ``size``) importing ``box_helper.py`` (``HEIGHT``)."""
    (tmp_path / "box_helper.py").write_text("HEIGHT = 10.0\n")
    (tmp_path / "box.py").write_text(BOX_MODEL)
    return tmp_path


@pytest.fixture
def viewer(model_dir: Path):
    """A started ViewerServer on ``box.py`` with its first build done (5 s timeout)."""
    from dqcad.viewer.server import ViewerServer

    server = ViewerServer(model_dir / "box.py", timeout=5.0)
    server.start()
    try:
        server.wait_for(lambda s: s["status"] != "building", 120)
        yield server
    finally:
        server.close()


@pytest.fixture
def http():  # type: ignore[no-untyped-def]
    """``http(server, method, path, body=None, headers=None) -> (status, headers, body)``."""
    return _request


def _request(server, method: str, path: str, body=None, headers=None):  # type: ignore[no-untyped-def]
    """One raw HTTP request; the path is sent as given (not normalised)."""
    conn = http_client.HTTPConnection("127.0.0.1", server.port, timeout=120)
    try:
        sent = {"Host": f"127.0.0.1:{server.port}"}
        sent.update(headers or {})
        data = json.dumps(body).encode() if isinstance(body, dict) else body
        if isinstance(body, dict):
            sent.setdefault("Content-Type", "application/json")
        conn.request(method, path, body=data, headers=sent)
        response = conn.getresponse()
        return response.status, dict(response.getheaders()), response.read()
    finally:
        conn.close()


CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
#: Headless WebGL on the CPU (SwiftShader through ANGLE): no GPU needed.
CHROMIUM_FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--window-size=1280,860",
    "--disable-dev-shm-usage",
]


def start_browser():  # type: ignore[no-untyped-def]
    """Selenium driving the system chromium, or pytest.skip naming what is missing."""
    import shutil

    chromium = shutil.which("chromium") or (CHROMIUM if Path(CHROMIUM).exists() else None)
    driver = shutil.which("chromedriver") or (CHROMEDRIVER if Path(CHROMEDRIVER).exists() else None)
    if chromium is None or driver is None:
        pytest.skip("the browser tests need Debian's chromium and chromium-driver")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.skip("the browser tests need selenium (pip install 'dqcad[test]')")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(driver), options=options)


@pytest.fixture(scope="module")
def browser():  # type: ignore[no-untyped-def]
    """A headless chromium shared by the tests of one module."""
    driver = start_browser()
    try:
        yield driver
    finally:
        driver.quit()


@pytest.fixture
def shots(tmp_path_factory):  # type: ignore[no-untyped-def]
    """A folder for screenshots (DQCAD_SHOTS, when set, keeps them somewhere to look at)."""
    import os

    folder = os.environ.get("DQCAD_SHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        return Path(folder)
    return tmp_path_factory.mktemp("shots")
