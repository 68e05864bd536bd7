"""`dqcad render`: a shaded PNG of a model or mesh file, optionally with its frames as triads."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from dqcad.cli.common import (
    EXIT_OK,
    Progress,
    UsageError,
    add_parameter_options,
    check_model_path,
    check_output_dir,
)
from dqcad.errors import InputError

EXAMPLES = """\
examples:
  dqcad render spring.py -o spring.png
  dqcad render spring.py -o frames.png --frames --view front --size 1200x900
  dqcad render spring.py -P turns=3 -o preview.png --view 30,20     # azimuth,elevation
  dqcad render part.stl -o part.png --view top
  dqcad render spring.py -o 'spring-{view}.png' --view front --view top --view iso

--frames draws the control frames of every sweep, loft and thickened net as large axis
triads (x red, y green, z blue) joined by the control polygon, and the interpolated
frames along the curve as small ones; parts hidden by the solid are drawn faint.
Views: iso, iso-back, iso-left, iso-right, front, back, left, right, top, bottom, or AZ,EL.
"""


#: The sub-command's name and help texts (the keywords of ``command_parser``).
COMMAND = dict(
    name="render",
    help="render a model or mesh file to a shaded PNG (headless), optionally with frames",
    description="Render MODEL.py (built with its parameters) or a mesh/STEP file to PNG "
    "with a numpy z-buffer: no display, no GPU.",
    epilog=EXAMPLES,
    model=False,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``dqcad render``:the source, the PNG output, ``--frames``, ``--view`` and
    ``--size``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser :func:`~dqcad.cli.common.command_parser` made from :data:`COMMAND`.
    """
    parser.add_argument(
        "source",
        metavar="MODEL.py|FILE",
        help="a model script or a .stl/.3mf/.obj/.glb/.step/.brep",
    )
    parser.add_argument("-o", "--output", required=True, metavar="OUT.png", help="PNG to write")
    parser.add_argument(
        "--frames", action="store_true", help="draw control and interpolated frames as triads"
    )
    parser.add_argument(
        "--view",
        dest="views",
        action="append",
        metavar="VIEW",
        help="camera view (default iso); repeat it with {view} in the output for several",
    )
    parser.add_argument(
        "--size", default="800x600", metavar="WxH", help="image size in pixels (default 800x600)"
    )
    parser.add_argument("--no-edges", action="store_true", help="no silhouette/crease lines")
    add_parameter_options(parser)


def run(args: argparse.Namespace) -> int:
    """Run ``dqcad render``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options: source, output, views, size, frames, parameters.

    Returns
    -------
    int
        0 when every PNG was written.

    Raises
    ------
    UsageError
        A non-.png output, several views without ``{view}``, a bad view or size.
    DqcadError
        A model, geometry, read or write failure.
    """
    from dqcad.render import check_size, render, save_png, view_basis

    views = list(dict.fromkeys(args.views or ["iso"]))
    if Path(args.output).suffix.lower() != ".png":
        raise UsageError(f"expected a .png output, got {args.output}")
    if len(views) > 1 and "{view}" not in args.output:
        raise UsageError(
            f"{len(views)} views would all write {args.output}; put {{view}} in the output "
            "name (e.g. -o 'preview-{view}.png')"
        )
    outputs = [Path(args.output.replace("{view}", v.replace(",", "_"))) for v in views]
    for output in outputs:
        check_output_dir(str(output))
    try:
        size = check_size(args.size)
        for view in views:
            view_basis(view)
    except InputError as exc:
        raise UsageError(str(exc)) from None

    progress = Progress.for_args(args)
    try:
        source = Path(args.source)
        if source.suffix.lower() == ".py":
            vertices, faces, frame_sets = _from_model(args, progress)
        else:
            vertices, faces, frame_sets = _from_file(args, source, progress)
        for view, output in zip(views, outputs, strict=True):
            with progress.stage(f"rendering {len(faces):,} triangles, view {view}"):
                image = render(
                    vertices,
                    faces,
                    size=size,
                    view=view,
                    frame_sets=frame_sets,
                    edges=not args.no_edges,
                )
                save_png(image, output)
            progress.line(f"wrote {output} ({size[0]}x{size[1]}, view {view})")
    finally:
        progress.close()
    return EXIT_OK


def _from_file(args: argparse.Namespace, source: Path, progress: Progress):
    from dqcad.cli.info import BREP_SUFFIXES
    from dqcad.cli.meshfiles import MESH_SUFFIXES, read_mesh

    suffix = source.suffix.lower()
    if suffix not in (*MESH_SUFFIXES, *BREP_SUFFIXES):
        raise UsageError(
            f"expected a model (.py) or a file ending in "
            f"{', '.join((*MESH_SUFFIXES, *BREP_SUFFIXES))}, got {args.source}"
        )
    if not source.is_file():
        raise UsageError(f"file not found: {args.source}")
    if args.frames:
        raise UsageError(f"--frames needs a model script; {source.name} holds only triangles")
    if args.assignments or args.params or args.parts:
        raise UsageError("-P, --params and --part apply to model scripts, not to mesh files")
    with progress.stage(f"reading {source.name}"):
        if suffix in BREP_SUFFIXES:
            from dqcad.kernels import brep

            body = brep.read_step(source, args.tolerance)
            vertices, faces = body.triangles()
        else:
            vertices, faces = read_mesh(source)
    return vertices, faces, []


def _from_model(args: argparse.Namespace, progress: Progress):
    import numpy as np

    from dqcad.models import load_model, load_parameter_sets
    from dqcad.pipeline import build_model
    from dqcad.render import collect_frame_sets

    model_path = check_model_path(args.source)
    values: dict[str, Any] = {}
    if args.params:
        if not Path(args.params).is_file():
            raise UsageError(f"parameter file not found: {args.params}")
        try:
            sets = load_parameter_sets(args.params)
        except InputError as exc:
            raise UsageError(str(exc)) from None
        if len(args.sets) > 1 or (not args.sets and len(sets) > 1):
            raise UsageError(
                f"render draws one parameter set; choose one with --set ({', '.join(sets)})"
            )
        name = args.sets[0] if args.sets else next(iter(sets))
        if name not in sets:
            raise UsageError(
                f"no parameter set {name!r} in {args.params}; it has: {', '.join(sets)}"
            )
        values = sets[name]
    elif args.sets:
        raise UsageError("--set needs a parameter-set file: --params FILE.json")
    with progress.stage(f"loading {model_path.name}"):
        model = load_model(model_path)
    try:
        record = build_model(
            model, values, assignments=args.assignments, tolerance=args.tolerance,
            parts=args.parts or None, measure=False, reporter=progress,
        )  # fmt: skip
    except InputError as exc:  # the call is wrong: a usage error
        raise UsageError(str(exc)) from None
    vertices, faces, frame_sets, offset = [], [], [], 0
    with progress.stage("meshing"):
        for body in record.bodies.values():
            v, f = body.triangles()
            vertices.append(v)
            faces.append(f + offset)
            offset += len(v)
            if args.frames:
                frame_sets.extend(collect_frame_sets(body))
    if args.frames and not frame_sets:
        progress.line("note: no sweep, loft or net frames found in this model")
    return np.concatenate(vertices), np.concatenate(faces), frame_sets
