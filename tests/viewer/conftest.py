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
