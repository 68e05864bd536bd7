"""B-rep handlers for the mirror and scale nodes (registered when dqcad.kernels.brep loads)."""

from __future__ import annotations

from typing import Any

from dqcad.bodies.transforms import Mirrored, Scaled
from dqcad.kernels.brep import brep_handler, evaluate


def _checked(shape: Any, where: str) -> Any:
    from dqcad.kernels import brep_occ as occ

    occ.check_solid(shape, where)
    return shape


@brep_handler.register(Mirrored)
def _mirrored(node: Mirrored, chordal: float, angular: float) -> Any:
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt, gp_Trsf

    trsf = gp_Trsf()
    trsf.SetMirror(gp_Ax2(gp_Pnt(0.0, 0.0, 0.0), gp_Dir(*(float(x) for x in node.normal))))
    shape = BRepBuilderAPI_Transform(evaluate(node.child, chordal, angular), trsf, True).Shape()
    return _checked(shape, "the mirrored body")


@brep_handler.register(Scaled)
def _scaled(node: Scaled, chordal: float, angular: float) -> Any:
    from OCP.BRepBuilderAPI import BRepBuilderAPI_GTransform, BRepBuilderAPI_Transform
    from OCP.gp import gp_GTrsf, gp_Mat, gp_Pnt, gp_Trsf

    child = evaluate(node.child, chordal, angular)
    sx, sy, sz = (float(x) for x in node.factors)
    if node.uniform:
        trsf = gp_Trsf()
        trsf.SetScale(gp_Pnt(0.0, 0.0, 0.0), sx)
        shape = BRepBuilderAPI_Transform(child, trsf, True).Shape()
    else:
        gtrsf = gp_GTrsf()
        gtrsf.SetVectorialPart(gp_Mat(sx, 0.0, 0.0, 0.0, sy, 0.0, 0.0, 0.0, sz))
        shape = BRepBuilderAPI_GTransform(child, gtrsf, True).Shape()
    return _checked(shape, "the scaled body")
