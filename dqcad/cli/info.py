"""`dqcad info`: measure a mesh, STEP or BREP file and say whether it is a valid closed solid."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from dqcad.cli.common import (
    EXIT_FAILURE,
    EXIT_OK,
    PROG,
    UsageError,
    format_number,
)
from dqcad.errors import DqcadError

EXAMPLES = """\
examples:
  dqcad info part.stl
  dqcad info part.3mf --json
  dqcad info part.step
  dqcad info part.brep
  dqcad info out/*.stl              # several files: exit 1 if any is not a valid solid

Exit status: 0 a valid closed solid, 1 not (open, non-manifold, inside out, unreadable),
2 usage error (missing file, unknown suffix). Of several files, an unreadable one is reported
and the others are still measured.
"""

STEP_SUFFIXES = (".step", ".stp")
#: B-rep files read through OCP: STEP and OCCT's native .brep.
BREP_SUFFIXES = (*STEP_SUFFIXES, ".brep")


#: The sub-command's name and help texts (the keywords of ``command_parser``).
COMMAND = dict(
    name="info",
    help="volume, area, bounds and validity of an STL/3MF/OBJ/GLB/STEP/BREP file",
    description="Measure FILE and check that it is a closed, consistently oriented solid.",
    epilog=EXAMPLES,
    model=False,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``dqcad info``:the files to measure and ``--json``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser :func:`~dqcad.cli.common.command_parser` made from :data:`COMMAND`.
    """
    parser.add_argument(
        "files", metavar="FILE", nargs="+", help="a .stl, .3mf, .obj, .glb, .step or .brep file"
    )
    parser.add_argument("--json", action="store_true", help="print the measures as JSON")


def run(args: argparse.Namespace) -> int:
    """Run ``dqcad info``; returns 0 when every file is a valid closed solid, 1 otherwise.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options: ``files`` and ``json``.

    Returns
    -------
    int
        0 when every file is readable and a valid closed solid, else 1.

    Raises
    ------
    UsageError
        A missing file or an unknown suffix.
    """
    from dqcad.cli.meshfiles import MESH_SUFFIXES

    known = (*MESH_SUFFIXES, *BREP_SUFFIXES)
    for name in args.files:
        if Path(name).suffix.lower() not in known:
            raise UsageError(f"expected a file ending in {', '.join(known)}, got {name}")
        if not Path(name).is_file():
            raise UsageError(f"file not found: {name}")
    reports = []
    for name in args.files:
        try:
            reports.append(measure_file(Path(name)))
        except DqcadError as exc:
            if len(args.files) == 1:
                raise
            # one unreadable file of several: say so and still measure the others
            sys.stderr.write(f"{PROG} info: error: {type(exc).__name__}: {exc}\n")
            suffix = Path(name).suffix.lower()[1:]
            reports.append({"file": name, "format": suffix, "valid": False, "error": str(exc)})
    if args.json:
        data = reports[0] if len(reports) == 1 else reports
        sys.stdout.write(json.dumps(data, indent=2) + "\n")
    else:
        sys.stdout.write("\n".join(format_report(r) for r in reports))
    return EXIT_OK if all(r["valid"] for r in reports) else EXIT_FAILURE


def measure_file(path: Path) -> dict[str, Any]:
    """The info report of one mesh, STEP or BREP file.

    Parameters
    ----------
    path : pathlib.Path
        A .stl, .3mf, .obj, .glb, .step, .stp or .brep file.

    Returns
    -------
    dict
        ``file``, ``format``, volume (mm^3), area (mm^2), bounds (mm), validity and its defects;
        for STEP and BREP also solids, shells, faces and dqcad's header notes.

    Raises
    ------
    DqcadError
        An unreadable or malformed file; OCP missing for STEP/BREP.
    """
    from dqcad.cli.meshfiles import read_mesh
    from dqcad.measures import measure_mesh as measure

    suffix = path.suffix.lower()
    if suffix in BREP_SUFFIXES:
        report = measure_step(path)
    else:
        report = measure(*read_mesh(path), self_check=True)
    return {"file": str(path), "format": suffix[1:], **report}


def measure_step(path: Path) -> dict[str, Any]:
    """Volume, area, bounds, solids, shells and faces of a STEP or BREP file (through OCP).

    Parameters
    ----------
    path : pathlib.Path
        A .step, .stp or .brep file.

    Returns
    -------
    dict
        volume (mm^3), area (mm^2), bounds (mm), counts of solids, shells and faces, validity.

    Raises
    ------
    MissingDependencyError
        Without OCP (``pip install dqcad[step]``).
    InputError
        When OCCT cannot read the file.
    """
    from dqcad.optional import require

    require("OCP", "pip install dqcad[step]", f"reading {path.suffix.lower()[1:].upper()}")
    from dqcad.kernels import brep, brep_occ

    reader = brep_occ.read_brep_file if path.suffix.lower() == ".brep" else brep_occ.read_step_file
    with _console_silenced():  # OCCT prints its own (coloured) parse errors: we raise ours
        shape = reader(path)
    solids = brep_occ.subshapes(shape, "solid")
    shells = brep_occ.subshapes(shape, "shell")
    faces = brep_occ.subshapes(shape, "face")
    closed = [brep_occ.is_closed(s) for s in solids]
    volume = float(sum(brep_occ.volume_of(s) for s in solids))
    box = None
    if faces:
        # bounds of the tessellation: exact at vertices, within the chordal tolerance elsewhere
        vertices, _ = brep.mesh_of_shape(shape)
        if len(vertices):
            box = {"min": vertices.min(axis=0).tolist(), "max": vertices.max(axis=0).tolist()}
    report: dict[str, Any] = {
        "volume": volume,
        "area": brep_occ.area_of(shape),
        "bounding_box": box,
        "solids": len(solids),
        "shells": len(shells),
        "faces": len(faces),
        "edges": len(brep_occ.subshapes(shape, "edge")),
        "open_solids": closed.count(False),
        "watertight": bool(solids) and all(closed),
    }
    report["valid"] = bool(report["watertight"] and volume > 0)
    if path.suffix.lower() in STEP_SUFFIXES:
        # Written by dqcad: which faces are exact, how far the fitted ones are from the math.
        faces_report = brep.read_face_report(path)
        if faces_report is not None:
            report["brep"] = faces_report
    return report


@contextlib.contextmanager
def _console_silenced() -> Iterator[None]:
    """Send what compiled code prints on file descriptors 1 and 2 to /dev/null in the block."""
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        for fd, copy in zip((1, 2), saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


def format_report(r: dict[str, Any]) -> str:
    """Human-readable lines for an info report.

    Parameters
    ----------
    r : dict
        A report of :func:`measure_file` (or one with an ``error``).

    Returns
    -------
    str
        The lines, newline-terminated.
    """
    lines = [f"{r['file']} ({r['format'].upper()})"]
    if "error" in r:
        return "\n".join([*lines, f"  NOT readable: {r['error']}"]) + "\n"
    box = r.get("bounding_box")
    if box:
        size = [hi - lo for lo, hi in zip(box["min"], box["max"], strict=True)]
        fmt = ", ".join
        lines.append(f"  bounding box  min ({fmt(format_number(v) for v in box['min'])})")
        lines.append(f"                max ({fmt(format_number(v) for v in box['max'])})")
        lines.append(f"                size {' x '.join(format_number(v) for v in size)} mm")
    lines.append(f"  volume        {format_number(r['volume'])} mm^3")
    lines.append(f"  area          {format_number(r['area'])} mm^2")
    if "brep" in r:
        b = r["brep"]
        lines.append(
            f"  faces exact   {b['exact_faces']}, fitted {b['fitted_faces']} (max deviation "
            f"{format_number(b['max_deviation_mm'])} mm, B-rep tolerance "
            f"{format_number(b['brep_tolerance_mm'])} mm)"
        )
        for name, v in b.get("nodes", {}).items():
            lines.append(
                f"    {name:<11} exact {v['exact_faces']}, fitted {v['fitted_faces']}"
                + (f", max {format_number(v['max_deviation_mm'])} mm" if v["fitted_faces"] else "")
            )
    if "triangles" in r:
        lines.append(f"  triangles     {r['triangles']:,}  (vertices {r['vertices']:,})")
        lines.append(f"  shells        {r['shells']}")
        problems = [
            f"{r[key]} {text}"
            for key, text in (
                ("boundary_edges", "open (boundary) edges"),
                ("non_manifold_edges", "non-manifold edges"),
                ("misoriented_edges", "edges with inconsistent winding"),
                ("degenerate_triangles", "degenerate triangles"),
                ("nonfinite_vertices", "vertices with NaN or infinite coordinates"),
                ("overlapping_shells", "overlapping or wrongly nested shells (self-intersecting)"),
                ("self_intersections", "pairs of crossing triangles (passes through itself)"),
            )
            if r.get(key)
        ]
    else:
        lines.append(
            f"  solids        {r['solids']}  (shells {r['shells']}, faces {r['faces']}, "
            f"edges {r['edges']})"
        )
        problems = []
        if r["open_solids"]:
            problems.append(f"{r['open_solids']} solids open or failing the B-rep check")
        if not r["solids"]:
            problems.append("no solid, only surfaces")
    if r["volume"] < 0:
        problems.append("negative volume (inside out)")
    if not r["valid"] and not problems:
        problems.append("no triangles" if not r.get("triangles", 1) else "zero volume")
    lines.append(f"  watertight    {'yes' if r['watertight'] else 'no'}")
    verdict = "valid closed solid" if r["valid"] else "NOT a valid closed solid"
    if problems:
        verdict += ": " + ", ".join(problems)
    lines.append(f"  {verdict}")
    return "\n".join(lines) + "\n"
