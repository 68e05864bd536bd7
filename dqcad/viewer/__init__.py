"""The dqcad viewer: a local browser page for a model, and the same view as one HTML file.

``dqcad view model.py`` (see :mod:`dqcad.cli.view`) serves the page with live reload and
parameter inputs; :func:`body_html` and :func:`write_html` make a self-contained page (the
model as base64 GLB, three.js inlined and gzip-compressed) for notebooks and for sharing.
Nothing here is imported by ``import dqcad``.
"""

from __future__ import annotations

import base64
import gzip
import html
import json
import os
import re
from pathlib import Path
from typing import Any

__all__ = ["ViewerServer", "body_html", "page_html", "write_html"]

#: The viewer's own assets (the page, its script and the vendored three.js).
STATIC = Path(__file__).resolve().parent / "static"

#: Module names of the inlined page -> files under static/ (the served page maps the same names
#: through its import map).
_MODULES = {
    "three": "vendor/three/build/three.module.js",
    "three/core": "vendor/three/build/three.core.js",
    "three/addons/controls/OrbitControls.js": "vendor/three/addons/controls/OrbitControls.js",
    "three/addons/loaders/GLTFLoader.js": "vendor/three/addons/loaders/GLTFLoader.js",
    "three/addons/renderers/CSS2DRenderer.js": "vendor/three/addons/renderers/CSS2DRenderer.js",
    "three/addons/utils/BufferGeometryUtils.js": "vendor/three/addons/utils/BufferGeometryUtils.js",
    "three/addons/utils/SkeletonUtils.js": "vendor/three/addons/utils/SkeletonUtils.js",
    "dqcad/viewer.js": "viewer.js",
}

_BOOT = """
(async () => {
  const sources = JSON.parse(document.getElementById('dqcad-modules').textContent);
  const urls = {};
  for (const [name, b64] of Object.entries(sources)) {
    const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
    const text = await new Response(stream).text();
    urls[name] = URL.createObjectURL(new Blob([text], { type: 'text/javascript' }));
  }
  const map = document.createElement('script');
  map.type = 'importmap';
  map.textContent = JSON.stringify({ imports: urls });
  document.head.appendChild(map);
  await import(urls['dqcad/viewer.js']);
})();
"""


def __getattr__(name: str) -> Any:
    if name == "ViewerServer":
        from dqcad.viewer.server import ViewerServer

        return ViewerServer
    raise AttributeError(name)


def _module_source(name: str) -> str:
    """A module's text with its relative imports turned into the names of :data:`_MODULES`.

    Blob URLs have no folder to resolve ``./x.js`` against, so ``three.module.js``'s import of
    ``./three.core.js`` becomes ``three/core`` and an addon's ``../utils/X.js`` becomes
    ``three/addons/utils/X.js``.
    """
    text = (STATIC / _MODULES[name]).read_text(encoding="utf-8")
    base = _MODULES[name].rsplit("/", 1)[0]

    def rename(match: re.Match[str]) -> str:
        target = os.path.normpath(f"{base}/{match.group(2)}").replace(os.sep, "/")
        for key, file in _MODULES.items():
            if file == target:
                return f"{match.group(1)}{key}{match.group(3)}"
        raise ValueError(f"{_MODULES[name]} imports {match.group(2)}, which is not vendored")

    return re.sub(r"""(from\s*['"])(\.{1,2}/[^'"]+)(['"])""", rename, text)


def page_html(glb: bytes, scene: dict[str, Any], title: str, description: str = "") -> str:
    """One self-contained HTML page showing a model: no server, no network, no other file.

    Parameters
    ----------
    glb : bytes
        The model as GLB (from :func:`dqcad.viewer.scene.view_payload`).
    scene : dict
        Its frames and fields (from :func:`dqcad.viewer.scene.view_payload`).
    title : str
        Shown as the page's heading.
    description : str, optional
        One line under the heading.

    Returns
    -------
    str
        The page; three.js and the viewer script are inlined gzip-compressed (about 0.6 MB),
        plus the GLB as base64 (4/3 of its size).
    """
    page = (STATIC / "index.html").read_text(encoding="utf-8")
    css = (STATIC / "viewer.css").read_text(encoding="utf-8")
    link = '<link rel="stylesheet" href="/static/viewer.css">'
    page = page.replace(link, f"<style>{css}</style>")
    page = re.sub(r"<!--IMPORTMAP-->.*<!--/IMPORTMAP-->", "", page, flags=re.S)
    modules = {
        name: base64.b64encode(gzip.compress(_module_source(name).encode(), 9, mtime=0)).decode()
        for name in _MODULES
    }
    embed = {
        "glb": base64.b64encode(glb).decode("ascii"),
        "scene": scene,
        "title": title,
        "description": description,
        "schema": {"model": title},
    }
    data = json.dumps(embed).replace("</", "<\\/")
    scripts = (
        f"<script>window.DQCAD_EMBED = {data};</script>\n"
        f'<script type="application/json" id="dqcad-modules">'
        f"{json.dumps(modules)}</script>\n<script>{_BOOT}</script>"
    )
    page = re.sub(r"<!--EMBED-->.*<!--/EMBED-->", lambda _m: scripts, page, flags=re.S)
    return page.replace("<title>dqcad view</title>", f"<title>{html.escape(title)}</title>")


def _body_page(parts: dict[str, Any], title: str, description: str = "") -> str:
    from dqcad.viewer.scene import view_payload

    glb, scene, _, _ = view_payload(parts)
    return page_html(glb, scene, title, description)


def body_html(body: Any, title: str = "dqcad body", height: int = 480) -> str:
    """The viewer for ``body`` as an HTML fragment for a notebook cell (``Body._repr_html_``).

    The page of :func:`page_html` sits in an ``<iframe srcdoc>``, so its import map and styles
    cannot clash with the notebook's own.

    Parameters
    ----------
    body : Body
    title : str
    height : int
        Pixels.

    Returns
    -------
    str
    """
    page = _body_page({"body": body}, title)
    return (
        f'<iframe srcdoc="{html.escape(page, quote=True)}" style="width:100%;height:{height}px;'
        'border:1px solid #dde1e8;border-radius:6px" sandbox="allow-scripts allow-downloads">'
        "</iframe>"
    )


def write_html(parts: dict[str, Any], path: str | os.PathLike[str], title: str) -> Path:
    """Write the self-contained viewer page of built parts to ``path`` (atomically).

    Parameters
    ----------
    parts : dict of str to Body
    path : str or path-like
    title : str

    Returns
    -------
    pathlib.Path
    """
    from dqcad.files import write_atomic

    target = Path(path)
    write_atomic(target, _body_page(parts, title).encode("utf-8"))
    return target
