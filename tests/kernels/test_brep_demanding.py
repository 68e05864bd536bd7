"""Demanding B-rep cases, each judged by what dqcad does not compute itself.

Each STEP file is read back through OCP: ``BRepCheck_Analyzer`` and OCCT's
``BOPAlgo_ArgumentAnalyzer`` (the analysis behind FreeCAD's check) clean, one closed solid,
and the volume against an independent reference (a closed form or a quadrature of the part's
definition, never the mesh of the same samples).  FreeCAD itself judges the file where it is
installed.  A case that cannot pass must be refused by the build, naming the node and the fix.
"""

from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest

import dqcad
from tests.kernels.test_brep_freecad import JUDGE, SYSTEM_PYTHON, freecad_library

pytest.importorskip("OCP")

#: Every mode of the argument analyzer, self-interference included.
ALL_CHECKS = (
    "ArgumentTypeMode",
    "SelfInterMode",
    "SmallEdgeMode",
    "CurveOnSurfaceMode",
    "ContinuityMode",
)


#: OCCT's self-interference check of a long thread costs minutes of CPU: FreeCAD's check(True)
#: runs the same analysis on threads where it is installed.
THREAD_CHECKS = tuple(c for c in ALL_CHECKS if c != "SelfInterMode")


def reread(path):
    """The shape of a STEP file, read by OCP's own reader (not dqcad's)."""
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader

    reader = STEPControl_Reader()
    assert reader.ReadFile(str(path)) == IFSelect_RetDone
    reader.TransferRoots()
    return reader.OneShape()


def judge(shape, checks=ALL_CHECKS):
    """(solids, closed, volume) of a shape that must pass both OCCT analyzers."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    from OCP.TopAbs import TopAbs_SHELL, TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer

    from dqcad.kernels import brep_occ as occ

    assert BRepCheck_Analyzer(shape).IsValid()
    assert occ.argument_fault(shape, checks) is None
    solids = 0
    explorer = TopExp_Explorer(shape, TopAbs_SOLID)
    while explorer.More():
        solids += 1
        explorer.Next()
    shells = TopExp_Explorer(shape, TopAbs_SHELL)
    closed = True
    while shells.More():
        closed = closed and BRep_Tool.IsClosed_s(shells.Current())
        shells.Next()
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props, 1e-9, False)  # adaptive, to 1e-9
    return solids, closed, props.Mass()


def freecad_judges(path):
    """FreeCAD's record of a STEP file, or None without FreeCAD."""
    import json

    library = freecad_library()
    if library is None:
        return None
    done = subprocess.run(
        [SYSTEM_PYTHON, "-c", JUDGE, library, str(path)],
        capture_output=True,
        text=True,
        timeout=600,
        env={"PATH": "/usr/bin:/bin", "HOME": str(path.parent)},
    )
    return json.loads(done.stdout.splitlines()[-1])


def iso_section_area(d: float, p: float, depth: float = 1.0) -> float:
    """Area of an ISO 68-1 thread's section across the axis, by a 200 000 point quadrature of
    the basic profile (crest P/8 at d/2, root P/4 at d1/2, straight flanks) at axial offset
    P a / 2 pi; ``depth`` scales the ridge above the minor radius."""
    h = math.sqrt(3) / 2 * p
    r_min = d / 2 - 5 / 8 * h
    r_max = r_min + depth * 5 / 8 * h
    u = (np.arange(200_000) + 0.5) / 200_000 * p
    w = np.abs(u - p / 2)
    r = np.where(
        w <= p / 8,
        r_min,
        np.where(w >= p / 2 - p / 16, r_max, r_min + (w - p / 8) / (5 * p / 16) * (r_max - r_min)),
    )
    return float(np.pi * np.mean(r * r))


def _accepted_everywhere(body, path, checks=ALL_CHECKS):
    body.export(path)
    solids, closed, volume = judge(reread(path), checks)
    assert solids == 1 and closed
    record = freecad_judges(path)
    if record is not None:
        assert record.get("bop") == "ok" and record["solids"] == 1 and record["valid"], record
        assert record["faceted"] == 0, record
    return volume


def test_a_metric_thread_at_its_defaults(tmp_path):
    rod = dqcad.parts.thread()  # M8 coarse, 20 mm, one-pitch run-out at both ends
    d, p, length = 8.0, 1.25, 20.0
    volume = _accepted_everywhere(rod, tmp_path / "m8.step", THREAD_CHECKS)
    # over each run-out the section area is quadratic in the ridge depth: Simpson is exact
    core = np.pi * (d / 2 - 5 / 8 * math.sqrt(3) / 2 * p) ** 2
    full = iso_section_area(d, p)
    runout = p * (core + 4 * iso_section_area(d, p, 0.5) + full) / 6
    from dqcad.kernels import brep, brep_occ

    report = brep.read_face_report(tmp_path / "m8.step")
    assert report["fitted_faces"] == 4 * 16 and report["max_deviation_mm"] <= 0.01
    # the faces stray from the screw surface by at most the reported deviation
    area = brep_occ.area_of(reread(tmp_path / "m8.step"))
    expected = full * (length - 2 * p) + 2 * runout
    assert abs(volume - expected) <= area * report["max_deviation_mm"]
    assert volume == pytest.approx(expected, rel=1e-3)


def test_a_spring_with_closed_ends(tmp_path):
    wire, outer, turns = 1.0, 10.0, 5
    spring = dqcad.parts.spring(wire, outer, turns, ends="closed")
    volume = _accepted_everywhere(spring, tmp_path / "spring.step")
    # a tube's volume is its section's area times the length of its centre line (no fold):
    # the centre line's pitch is 1.05 wire over the end coils, 2.5 wire between, blended
    # linearly over half a turn, as the parts library documents
    tau, rm = 2 * math.pi, (outer - wire) / 2
    total = turns + 2
    knots = [0.0, tau, 1.5 * tau, (total - 1.5) * tau, (total - 1) * tau, total * tau]
    values = [1.05 * wire, 1.05 * wire, 2.5 * wire, 2.5 * wire, 1.05 * wire, 1.05 * wire]
    phi = (np.arange(400_000) + 0.5) / 400_000 * knots[-1]
    slope = np.interp(phi, knots, values) / tau
    length = float(np.mean(np.sqrt(rm**2 + slope**2)) * knots[-1])
    assert volume == pytest.approx(np.pi * (wire / 2) ** 2 * length, rel=1e-3)


def test_a_bolt_and_its_nut_are_one_shell_each(tmp_path):
    bolt = dqcad.parts.bolt("M6", length=10)
    nut = dqcad.parts.nut("M6")
    # no Boolean: the faces are the head's, the thread's and the planar ring between them
    bolt_volume = _accepted_everywhere(bolt, tmp_path / "bolt.step", THREAD_CHECKS)
    nut_volume = _accepted_everywhere(nut, tmp_path / "nut.step", THREAD_CHECKS)
    s_bolt, k = 10.0, 4.0  # ISO 4017 M6
    head = 3 * math.sqrt(3) / 2 * (s_bolt / math.sqrt(3)) ** 2 * k
    top = min(0.1 * k, 0.05 * s_bolt)
    head -= 6 * (s_bolt / math.sqrt(3)) * top**2 / 2  # the top chamfer, to first order
    core = np.pi * (3 - 5 / 8 * math.sqrt(3) / 2) ** 2
    runout = (core + 4 * iso_section_area(6, 1, 0.5) + iso_section_area(6, 1)) / 6
    rod = iso_section_area(6, 1) * 9 + runout
    assert bolt_volume == pytest.approx(head + rod, rel=2e-3)
    s_nut, m = 10.0, 5.2  # ISO 4032 M6
    prism = 3 * math.sqrt(3) / 2 * (s_nut / math.sqrt(3)) ** 2 * m
    edge = min(0.1 * m, 0.05 * s_nut)
    prism -= 2 * 6 * (s_nut / math.sqrt(3)) * edge**2 / 2
    assert nut_volume == pytest.approx(prism - iso_section_area(6, 1) * m, rel=2e-3)


def test_a_chamfer_that_folds_is_refused_naming_the_node(tmp_path):
    # a 0.5 mm chamfer on a *twisted* clip is not a straight prism: it takes the fitted loft of
    # its offset sections, whose edges change where the short inner edge vanishes; that folds
    r = 6.0
    ring = (
        dqcad.circle(r) - dqcad.circle(4) - dqcad.rect(6, r).transformed([[1, 0], [0, 1]], (0, r))
    )
    plate = dqcad.rect(r + 12, 2).transformed([[1, 0], [0, 1]], ((r + 12) / 2, -r + 1))
    clip = dqcad.extrude(ring + plate, 10, twist=1, chamfer=0.5)
    target = tmp_path / "clip.step"
    with pytest.raises(dqcad.GeometryError, match="chamfered or filleted extrusion.*stl"):
        clip.export(target)
    assert not target.exists()
