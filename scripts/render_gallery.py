"""Rebuild every gallery model (STL, 3MF, PNG) and every paper figure (PNG)."""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

GALLERY = Path(__file__).resolve().parents[1] / "gallery"

#: Camera per model (a name from dqcad.render.VIEWS or "AZ,EL"); the default is "iso".
VIEWS = {
    "spring": "-60,20",
    "thread": "-60,18",
    "bracelet": "-60,35",
    "vase": "-60,20",
    "bent_tube": "-50,-30",
    "loft_transition": "-35,12",
    "staircase": "30,15",
    "mobius": "-60,35",
    "fastener": "-60,20",
    "duct": "-40,20",
}


#: Models that also get a ``<name>_frames.png`` with their control and sampled frames drawn.
FRAME_PICTURES = {"bent_tube", "bracelet", "loft_transition", "twisted_handle"}


def model_paths() -> list[Path]:
    """Gallery model scripts: every gallery/*.py that is not a paper plot or a helper."""
    return sorted(p for p in GALLERY.glob("*.py") if not p.name.startswith(("_", "paper_")))


def paper_paths() -> list[Path]:
    """The paper-figure scripts gallery/paper_*.py."""
    return sorted(GALLERY.glob("paper_*.py"))


def _import(path: Path):
    if str(GALLERY) not in sys.path:
        sys.path.insert(0, str(GALLERY))
    spec = importlib.util.spec_from_file_location(f"gallery_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def shrink_png(path: Path) -> None:
    """Re-save a rendered PNG with a 256-colour palette (about half the bytes, no visible loss
    on flat-shaded parts), when pillow is installed."""
    try:
        from PIL import Image
    except ImportError:
        return
    with Image.open(path) as image:
        small = image.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT)
    small.save(path, format="PNG", optimize=True)


def render_model(path: Path, out: Path | None, pictures: Path = GALLERY) -> str:
    """Build one model at its defaults, write its STL/3MF (when ``out``) and its PNG."""
    import dqcad
    from dqcad.render import render, render_body, save_png

    outputs = []
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        outputs = [out / "{part}.stl", out / "{part}.3mf"]
    record = dqcad.build_model(path, outputs=outputs, measure=False)
    lines = []
    for name, body in record.bodies.items():
        vertices, faces = body.triangles()
        view = VIEWS.get(path.stem, "iso")
        png = pictures / f"{name}.png"
        save_png(render(vertices, faces, size=(800, 600), view=view), png)
        shrink_png(png)
        if path.stem in FRAME_PICTURES:
            image = render_body(body, frames=True, size=(800, 600), view=view)
            save_png(image, pictures / f"{name}_frames.png")
            shrink_png(pictures / f"{name}_frames.png")
        lines.append(f"{name}: {len(faces)} triangles, {body.volume:.1f} mm^3 -> {png.name}")
    return "; ".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__,
        epilog="Pictures go next to the scripts in gallery/ (or --pictures); STL and 3MF files "
        "go to --out (gallery/build/ by default, which git ignores).",
    )
    parser.add_argument("--out", type=Path, default=GALLERY / "build", help="STL/3MF folder")
    parser.add_argument("--pictures", type=Path, default=GALLERY, help="PNG folder")
    parser.add_argument("--only", nargs="*", default=None, help="script names (no .py)")
    parser.add_argument("--no-mesh-files", action="store_true", help="pictures only")
    args = parser.parse_args(argv)
    out = None if args.no_mesh_files else args.out
    wanted = set(args.only) if args.only else None
    scripts = paper_paths() + model_paths()
    unknown = sorted((wanted or set()) - {p.stem for p in scripts})
    if unknown:
        known = ", ".join(p.stem for p in scripts)
        print(f"unknown gallery script(s): {', '.join(unknown)}; known: {known}", file=sys.stderr)
        return 2
    args.pictures.mkdir(parents=True, exist_ok=True)
    failures = 0
    for path in scripts:
        if wanted is not None and path.stem not in wanted:
            continue
        start = time.perf_counter()
        try:
            if path.name.startswith("paper_"):
                png = args.pictures / f"{path.stem}.png"
                _import(path).plot(png)
                what = f"-> {png.name}"
            else:
                what = render_model(path, out, args.pictures)
        except Exception as exc:  # report every broken script, keep going
            failures += 1
            print(f"FAILED {path.name}: {type(exc).__name__}: {exc}", file=sys.stderr)
            continue
        print(f"{path.name}: {what} ({time.perf_counter() - start:.1f} s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
