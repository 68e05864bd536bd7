"""Independent checks of OCP solids shared by the B-rep kernel tests (OCCT's own analyzers).

Test modules import these; OCP is imported inside each function, so importing this module costs
nothing where OCP is missing.
"""

from __future__ import annotations

import math

import numpy as np


def argument_faults(shape) -> bool:
    """OCCT's argument analyzer with every check FreeCAD's ``check(True)`` runs: any fault?"""
    from OCP.BOPAlgo import BOPAlgo_ArgumentAnalyzer

    analyzer = BOPAlgo_ArgumentAnalyzer()
    analyzer.SetShape1(shape)
    for mode in (
        "ArgumentTypeMode",
        "SelfInterMode",
        "SmallEdgeMode",
        "RebuildFaceMode",
        "TangentMode",
        "MergeVertexMode",
        "MergeEdgeMode",
        "ContinuityMode",
        "CurveOnSurfaceMode",
    ):
        setattr(analyzer, mode, True)
    analyzer.Perform()
    return analyzer.HasFaulty()


def precise_volume(shape) -> float:
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props, 1e-9)
    return props.Mass()


def projection_gap(shape, points: np.ndarray) -> float:
    """Largest distance from points (p, 3) to the nearest face of a shape."""
    from OCP.BRep import BRep_Tool
    from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
    from OCP.gp import gp_Pnt

    from dqcad.kernels import brep_occ

    surfaces = [BRep_Tool.Surface_s(f) for f in brep_occ.subshapes(shape, "face")]
    worst = 0.0
    for p in points:
        best = math.inf
        for surface in surfaces:
            projector = GeomAPI_ProjectPointOnSurf(gp_Pnt(*map(float, p)), surface)
            if projector.NbPoints():
                best = min(best, projector.LowerDistance())
        worst = max(worst, best)
    return worst


def read_one_solid(path):
    """Read a STEP file back with OCCT: one solid, valid for BRepCheck, no argument faults.

    Returns ``(shape, solid)``: the file's whole shape and its one solid.
    """
    from OCP.BRepCheck import BRepCheck_Analyzer

    from dqcad.kernels import brep_occ

    shape = brep_occ.read_step_file(path)
    solids = brep_occ.subshapes(shape, "solid")
    assert len(solids) == 1, f"expected one solid in {path}, got {len(solids)}"
    assert BRepCheck_Analyzer(shape).IsValid()
    assert not argument_faults(shape)
    return shape, solids[0]
