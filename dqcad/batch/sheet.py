"""The contact sheet: a grid of small renders of a batch's sets, labelled with their names.

Each tile is rendered by :func:`dqcad.render.render` (the renderer of ``dqcad render``); the
labels are drawn with Pillow, which comes with ``pip install 'dqcad[dask]'``. A set that failed
gets a grey tile labelled ``NAME (failed)``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

from dqcad.errors import InputError

__all__ = ["contact_sheet", "require_pillow"]

_LABEL = 18  # pixels under each tile for its name
_GAP = 4


def require_pillow() -> None:
    """Raise InputError naming the extra to install when Pillow is missing.

    Raises
    ------
    InputError
        When Pillow cannot be imported.
    """
    _pillow()


def _pillow():
    try:
        from PIL import Image, ImageDraw, ImageFont
    except ImportError:
        raise InputError(
            "--contact-sheet needs Pillow for the labels, which is not installed: "
            "pip install 'dqcad[dask]'"
        ) from None
    return Image, ImageDraw, ImageFont


def contact_sheet(
    tiles: Sequence[tuple[str, tuple[np.ndarray, np.ndarray] | None]],
    path: str | os.PathLike[str],
    *,
    tile: int = 160,
    columns: int | None = None,
    view: str = "iso",
) -> np.ndarray:
    """Render each set's mesh into a grid with its name under it and write a PNG atomically.

    Parameters
    ----------
    tiles : sequence of (str, (vertices, faces) or None)
        The label and mesh of each set (vertices ``(n, 3)`` mm, faces ``(m, 3)``); None for a
        set that failed.
    path : str or os.PathLike
        The PNG file; its folder must exist.
    tile : int, optional
        Width and height of each render in pixels (32 to 1024).
    columns : int, optional
        Tiles per row (default: about square).
    view : str, optional
        A view of :func:`dqcad.render.render` (``"iso"``, ``"front"``, ``"AZ,EL"``, ...).

    Returns
    -------
    ndarray, (height, width, 3) uint8
        The sheet as written.

    Raises
    ------
    InputError
        When there is nothing to draw, a size is out of range, or Pillow is missing.
    ExportError
        When the file cannot be written.
    """
    from dqcad.render import render, save_png

    Image, ImageDraw, ImageFont = _pillow()
    if not tiles:
        raise InputError("expected at least one set for the contact sheet, got none")
    if not 32 <= int(tile) <= 1024:
        raise InputError(f"expected a tile size within 32..1024 pixels, got {tile}")
    cols = columns or math.ceil(math.sqrt(len(tiles)))
    rows = math.ceil(len(tiles) / cols)
    step_x, step_y = tile + _GAP, tile + _LABEL + _GAP
    sheet = np.full((rows * step_y + _GAP, cols * step_x + _GAP, 3), 255, dtype=np.uint8)
    for i, (_, mesh) in enumerate(tiles):
        x, y = _GAP + (i % cols) * step_x, _GAP + (i // cols) * step_y
        if mesh is None or not len(mesh[1]):
            sheet[y : y + tile, x : x + tile] = 200
        else:
            sheet[y : y + tile, x : x + tile] = render(
                mesh[0], mesh[1], size=(tile, tile), view=view, supersample=2
            )
    image = Image.fromarray(sheet)
    draw = ImageDraw.Draw(image)
    try:
        font = ImageFont.load_default(size=12)
    except (TypeError, OSError, ImportError):  # Pillow without FreeType: its bitmap font
        font = ImageFont.load_default()
    for i, (label, mesh) in enumerate(tiles):
        x, y = _GAP + (i % cols) * step_x, _GAP + (i // cols) * step_y + tile
        text = label if mesh is not None else f"{label} (failed)"
        if draw.textlength(text, font=font) > tile:
            while len(text) > 1 and draw.textlength(text + "...", font=font) > tile:
                text = text[:-1]
            text += "..."
        colour = (30, 30, 40) if mesh is not None else (180, 30, 30)
        width = draw.textlength(text, font=font)
        draw.text((x + (tile - width) / 2, y + 2), text, fill=colour, font=font)
    out = np.asarray(image, dtype=np.uint8)
    save_png(out, path)
    return out
