"""The B-rep kernel: Body trees as OCP solids with fitted B-spline faces, STEP/BREP, interop."""

from __future__ import annotations

import functools
import os
from typing import Any

import numpy as np

import dqcad.bodies.nodes as n
from dqcad.errors import (
    DqcadError,
    GeometryError,
    InputError,
    KernelError,
)
from dqcad.kernels.brep_nodes import sweep_shape, thicken_shape
from dqcad.kernels.brep_readback import tighten_sections
from dqcad.tolerances import Tolerance, as_tolerance, get_brep_tolerance, get_tolerance

__all__ = [
    "from_build123d",
    "from_cadquery",
    "mesh_of_shape",
    "occ_shape",
    "read_step",
    "shape_of",
    "to_build123d",
    "to_cadquery",
    "write_brep",
    "write_step",
]

STEP_EXTRA = "pip install dqcad[step]"
CADQUERY_EXTRA = "pip install dqcad[cadquery]"


def _require(module: str, extra: str, what: str) -> Any:
    """Import an optional dependency or raise :class:`MissingDependencyError` naming the extra."""
    from dqcad.optional import require

    return require(module, extra, what)


def _ocp() -> None:
    _require("OCP", STEP_EXTRA, "the B-rep kernel")


# -- shapes coming in ---------------------------------------------------------------------------
def occ_shape(shape: Any, where: str = "a shape") -> Any:
    """Return the ``TopoDS_Shape`` inside a build123d shape, a CadQuery shape or Workplane.

    Parameters
    ----------
    shape : build123d.Shape, cadquery.Shape, cadquery.Workplane or OCP TopoDS_Shape

    Raises
    ------
    InputError
        For anything else, or an empty Workplane.
    """
    _ocp()
    from OCP.TopoDS import TopoDS_Shape

    if isinstance(shape, TopoDS_Shape):
        inner = shape
    elif hasattr(shape, "wrapped") and isinstance(shape.wrapped, TopoDS_Shape):
        inner = shape.wrapped
    elif hasattr(shape, "vals") and hasattr(shape, "objects"):
        # A CadQuery Workplane: the shapes on its stack (its solids when it holds any), as one
        # compound when there are several.
        values = [v for v in shape.vals() if isinstance(getattr(v, "wrapped", None), TopoDS_Shape)]
        solids = [v for v in values if _has_solid(v.wrapped)]
        values = solids or values
        if not values:
            raise InputError(f"expected a CadQuery Workplane holding shapes for {where}, got none")
        inner = values[0].wrapped if len(values) == 1 else _compound([v.wrapped for v in values])
    elif hasattr(shape, "part") and hasattr(shape.part, "wrapped"):
        inner = shape.part.wrapped  # a build123d BuildPart context
    else:
        raise InputError(
            f"expected a build123d shape, a CadQuery Workplane/Shape or an OCP TopoDS_Shape for "
            f"{where}, got {type(shape).__name__}"
        )
    if inner is None or inner.IsNull():
        raise InputError(f"expected a non-empty shape for {where}, got a null shape")
    return inner


def _has_solid(shape: Any) -> bool:
    from dqcad.kernels import brep_occ as occ

    return bool(occ.subshapes(shape, "solid"))


def _compound(shapes: list) -> Any:
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    compound = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(compound)
    for shape in shapes:
        builder.Add(compound, shape)
    return compound


def from_build123d(shape: Any, tolerance: float | None = None) -> n.ShapeLeaf:
    """Return a dqcad ``ShapeLeaf`` for a build123d (or OCP) solid.

    The shape must hold at least one closed solid (checked here: a bare Face fails now, not
    at export); its mesh is its tessellation.

    Parameters
    ----------
    shape : build123d.Shape or OCP TopoDS_Shape
    tolerance : float or Tolerance, optional
        See :meth:`dqcad.Body.from_build123d`, which calls this.

    Returns
    -------
    ShapeLeaf
        Holding ``shape`` itself.
    """
    inner = occ_shape(shape, "Body.from_build123d")
    _check_leaf_solid(inner, "Body.from_build123d")
    return n.ShapeLeaf(shape, as_tolerance(tolerance, "Body.from_build123d tolerance"))


def from_cadquery(workplane: Any, tolerance: float | None = None) -> n.ShapeLeaf:
    """Return a dqcad ``ShapeLeaf`` for a CadQuery Workplane or Shape (through its OCP shape).

    Returns
    -------
    ShapeLeaf
        Holding the OCP shape inside ``workplane``; the arguments and errors are those of
        :meth:`dqcad.Body.from_cadquery`, which calls this.
    """
    inner = occ_shape(workplane, "Body.from_cadquery")
    _check_leaf_solid(inner, "Body.from_cadquery")
    return n.ShapeLeaf(inner, as_tolerance(tolerance, "Body.from_cadquery tolerance"))


def _check_leaf_solid(shape: Any, where: str) -> None:
    from dqcad.kernels import brep_occ as occ

    if not occ.subshapes(shape, "solid"):
        raise GeometryError(
            f"expected a shape with at least one solid for {where}, got a "
            f"{type(shape).__name__} without solids (faces or wires only)"
        )
    occ.check_solid(shape, where)


# -- evaluation of a Body tree ------------------------------------------------------------------
def _brep_tolerance(tolerance: Any) -> Tolerance:
    """The tolerance of the B-rep's approximated faces: the B-rep tolerance in force by default.

    A number or a :class:`Tolerance` given explicitly is used as it is (its chordal value, mm).
    """
    if tolerance is None:
        return Tolerance(get_brep_tolerance(), get_tolerance().angular)
    return as_tolerance(tolerance, "B-rep tolerance")


def shape_of(body: Any, tolerance: Any = None) -> Any:
    """Return the OCP shape (a ``TopoDS_Solid`` or compound of solids) of a Body, cached.

    Parameters
    ----------
    body : dqcad.Body
    tolerance : float or Tolerance, optional
        Chordal tolerance in mm of the fitted faces; the tolerance in force by default.

    Raises
    ------
    InputError
        For a mesh-only leaf anywhere in the tree (it has no B-rep).
    GeometryError
        When a node's B-rep is not a valid closed solid or is empty.
    """
    if not isinstance(body, n.Body):
        raise InputError(f"expected a dqcad Body for the B-rep kernel, got {type(body).__name__}")
    _ocp()
    tol = _brep_tolerance(tolerance)
    _refuse_mesh_leaves(body)
    return evaluate(body, tol.chordal, tol.angular)


#: How the face report starts in the FILE_DESCRIPTION of the STEP files dqcad writes.
STEP_REPORT_PREFIX = "dqcad B-rep: "


def read_face_report(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The face report dqcad wrote into a STEP file's header, or None (another writer).

    Returns
    -------
    dict or None
        As :func:`face_report` returns it.
    """
    with open(path, "rb") as stream:
        head = stream.read(8192).decode("latin-1")
    start = head.find(STEP_REPORT_PREFIX)
    if start < 0:
        return None
    end = head.find("'", start)
    out: dict[str, Any] = {}
    for item in head[start + len(STEP_REPORT_PREFIX) : end].split():
        key, _, value = item.partition("=")
        if key == "nodes":
            out[key] = _read_nodes(value)
        else:
            out[key] = _number(value)
    return out


def _number(value: str) -> int | float:
    """One number of the header's face report.

    Parameters
    ----------
    value : str

    Returns
    -------
    int or float
    """
    return float(value) if "." in value or "e" in value else int(value)


def _read_nodes(value: str) -> dict[str, dict[str, Any]]:
    """The per-node-type counts of the header (``Sweep:2:3:0.003,Box:6:0:0``) as a dict.

    Parameters
    ----------
    value : str

    Returns
    -------
    dict of str to dict
    """
    out = {}
    for entry in filter(None, value.split(",")):
        name, exact, fitted, deviation = entry.split(":")
        out[name] = {
            "exact_faces": int(exact),
            "fitted_faces": int(fitted),
            "max_deviation_mm": float(deviation),
        }
    return out


def _header_item(key: str, value: Any) -> str:
    """One ``key=value`` item of the header's face report (nodes as ``Type:e:f:d,...``).

    Parameters
    ----------
    key : str
    value : object

    Returns
    -------
    str
    """
    if key != "nodes":
        return f"{key}={value}"
    entries = (
        f"{name}:{v['exact_faces']}:{v['fitted_faces']}:{v['max_deviation_mm']!r}"
        for name, v in value.items()
    )
    return "nodes=" + ",".join(entries)


def face_report(body: Any, tolerance: Any = None) -> dict[str, Any]:
    """Which faces of a Body's B-rep are exact and how far the fitted ones are from the math.

    Evaluates the B-rep (cached) and sums the reports of its sweep-like nodes; primitives and
    build123d leaves count as exact.  Booleans may split faces, so the counts are per node.

    Parameters
    ----------
    body : dqcad.Body
    tolerance : float or Tolerance, optional
        As for :func:`shape_of`.

    Returns
    -------
    dict
        ``exact_faces`` and ``fitted_faces`` (int), ``max_deviation_mm`` (float, the largest
        distance measured between a fitted face and dqcad's exact evaluation; 0 when all faces
        are exact), ``brep_tolerance_mm`` (float), and ``nodes``: per node type (``"Sweep"``,
        ``"Loft"``, ``"Box"``, ...) the same three figures, which says which faces are exact.
    """
    from dqcad.kernels import brep_occ as occ
    from dqcad.kernels.brep_nodes import FaceReport

    shape_of(body, tolerance)
    tol = _brep_tolerance(tolerance)
    nodes: dict[str, dict[str, Any]] = {}

    def add(node: Any, exact: int, fitted: int, deviation: float) -> None:
        entry = nodes.setdefault(
            type(node).__name__, {"exact_faces": 0, "fitted_faces": 0, "max_deviation_mm": 0.0}
        )
        entry["exact_faces"] += exact
        entry["fitted_faces"] += fitted
        worst = max(entry["max_deviation_mm"], deviation)
        entry["max_deviation_mm"] = float(f"{worst:.3g}")

    for node in body.walk():
        if isinstance(node, n.Box | n.Cylinder | n.Sphere | n.ShapeLeaf):
            add(node, len(occ.subshapes(evaluate(node, tol.chordal, tol.angular), "face")), 0, 0)
            continue
        report = node.cached(("brep-report", tol.chordal), lambda: None)
        if isinstance(report, FaceReport):
            add(node, report.exact, report.fitted, report.deviation)
    values = nodes.values()
    return {
        "exact_faces": sum(v["exact_faces"] for v in values),
        "fitted_faces": sum(v["fitted_faces"] for v in values),
        "max_deviation_mm": max((v["max_deviation_mm"] for v in values), default=0.0),
        "brep_tolerance_mm": tol.chordal,
        "nodes": nodes,
    }


def _refuse_mesh_leaves(body: n.Body) -> None:
    # Checked over the whole tree first, so a refusal comes before any face is fitted.
    for node in body.walk():
        if isinstance(node, n.MeshLeaf):
            _mesh_leaf(node, 0.0, 0.0)


def evaluate(body: n.Body, chordal: float, angular: float) -> Any:
    """Return the cached OCP shape of ``body`` at this chordal tolerance (mm).

    Handlers evaluate their children through this function, so every node is evaluated once
    per tolerance.

    Parameters
    ----------
    body : Body
    chordal : float, mm
        Chordal tolerance of the fitted faces (part of the cache key).
    angular : float, degrees
        Angular tolerance.

    Returns
    -------
    OCP TopoDS_Shape
        A closed solid or a compound of them.
    """
    return body.cached(("brep", chordal), lambda: brep_handler(body, chordal, angular))


# -- the registry: one handler per node type ----------------------------------------------------
@functools.singledispatch
def brep_handler(node: Any, chordal: float, angular: float) -> Any:
    """Evaluate one node into an OCP shape; dispatched on the node's type.

    A node type registers its handler with ``@brep_handler.register(NodeType)``; the handler
    gets ``(node, chordal mm, angular degrees)`` and returns a ``TopoDS_Shape`` (a closed
    solid, or a compound of them), evaluating children through :func:`evaluate`.  Lookup
    follows the MRO.

    Parameters
    ----------
    node : Body
    chordal : float, mm
    angular : float, degrees

    Returns
    -------
    OCP TopoDS_Shape

    Raises
    ------
    KernelError
        For a node type without a registered handler (this default).
    """
    raise KernelError(f"the B-rep kernel cannot evaluate a {type(node).__name__} node")


@brep_handler.register(n.Box)
def _box(body: n.Box, chordal: float, angular: float) -> Any:
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox
    from OCP.gp import gp_Pnt

    size = np.asarray(body.size, dtype=float)
    corner = -size / 2.0 if body.center else np.zeros(3)
    return BRepPrimAPI_MakeBox(gp_Pnt(*map(float, corner)), *map(float, size)).Solid()


@brep_handler.register(n.Cylinder)
def _cylinder(body: n.Cylinder, chordal: float, angular: float) -> Any:
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

    z0 = -body.h / 2.0 if body.center else 0.0
    axis = gp_Ax2(gp_Pnt(0.0, 0.0, float(z0)), gp_Dir(0.0, 0.0, 1.0))
    return BRepPrimAPI_MakeCylinder(axis, float(body.r), float(body.h)).Solid()


@brep_handler.register(n.Sphere)
def _sphere(body: n.Sphere, chordal: float, angular: float) -> Any:
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeSphere

    return BRepPrimAPI_MakeSphere(float(body.r)).Solid()


def _trsf(matrix: np.ndarray) -> Any:
    from OCP.gp import gp_Trsf

    m = np.asarray(matrix, dtype=float)
    trsf = gp_Trsf()
    trsf.SetValues(*(float(m[i, j]) for i in range(3) for j in range(4)))
    return trsf


@brep_handler.register(n.Moved)
def _moved(body: n.Moved, chordal: float, angular: float) -> Any:
    from OCP.TopLoc import TopLoc_Location

    shape = evaluate(body.child, chordal, angular)
    return shape.Moved(TopLoc_Location(_trsf(body.matrix)))


@brep_handler.register(n.ShapeLeaf)
def _shape_leaf(body: n.ShapeLeaf, chordal: float, angular: float) -> Any:
    shape = occ_shape(body.shape, "a build123d leaf")
    _check_leaf_solid(shape, "a build123d leaf (Body.from_build123d)")
    return shape


@brep_handler.register(n.MeshLeaf)
def _mesh_leaf(body: n.MeshLeaf, chordal: float, angular: float) -> Any:
    raise InputError(
        "expected a body with a B-rep for STEP/BREP output, got a mesh-only leaf "
        "(Body.from_mesh / from_manifold, e.g. an imported STL): a triangle mesh has no "
        "exact surfaces; export this body as .stl/.3mf, or model that part with dqcad "
        "operations or a build123d shape (Body.from_build123d)"
    )


@brep_handler.register(n.Sweep)
@brep_handler.register(n.Loft)
def _swept(body: n.Sweep | n.Loft, chordal: float, angular: float) -> Any:
    return sweep_shape(body, chordal)


@brep_handler.register(n.Thicken)
def _thickened(body: n.Thicken, chordal: float, angular: float) -> Any:
    return thicken_shape(body, chordal)


_BOOLEAN_NAMES = {n.Union: "Union", n.Difference: "Difference", n.Intersection: "Intersection"}


@brep_handler.register(n.Union)
@brep_handler.register(n.Difference)
@brep_handler.register(n.Intersection)
def _csg(body: n.Union | n.Difference | n.Intersection, chordal: float, angular: float) -> Any:
    kind = _BOOLEAN_NAMES[type(body)]
    parts = [evaluate(child, chordal, angular) for child in body.children]
    if kind == "Union" and _apart(parts):
        # Solids whose boxes do not meet: their union is their compound, exactly, with no
        # Boolean to run (OCCT's fuse would intersect every pair of faces) or to cross-check.
        return _compound(parts)
    result = boolean(kind, parts)
    _check_against_mesh(body, result, kind, chordal)
    return result


def _apart(parts: list) -> bool:
    """True when the operands' bounding boxes are pairwise further apart than the fuzzy value.

    The boxes hold the faces' poles (no triangulation is used), so boxes apart mean solids
    apart.

    Parameters
    ----------
    parts : list of TopoDS_Shape

    Returns
    -------
    bool
    """
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    from dqcad.kernels import brep_occ as occ

    gap = FUZZY_RELATIVE * max(occ.size_of(part) for part in parts)
    boxes = []
    for part in parts:
        box = Bnd_Box()
        BRepBndLib.Add_s(part, box, False)
        box.Enlarge(gap)
        boxes.append(box)
    return all(a.IsOut(b) for i, a in enumerate(boxes) for b in boxes[i + 1 :])


#: OCCT's fuzzy value for Booleans, relative to the operands' size: touching faces that the
#: kernels placed within rounding of each other (a sweep's cap on a plate) are one face.
FUZZY_RELATIVE: float = 1e-7

#: The argument analyzer's checks run on every Boolean operand.
BOOLEAN_CHECKS = ("ArgumentTypeMode", "SmallEdgeMode", "CurveOnSurfaceMode", "ContinuityMode")


def boolean(kind: str, parts: list) -> Any:
    """Fuse, cut or intersect solids with OCCT's Boolean operations; the result is checked.

    Parameters
    ----------
    kind : {"Union", "Difference", "Intersection"}
    parts : list of TopoDS_Shape

    Returns
    -------
    TopoDS_Shape

    Raises
    ------
    GeometryError
        Invalid operands or an empty result.
    KernelError
        When OCCT's Boolean fails.
    """
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Common, BRepAlgoAPI_Cut, BRepAlgoAPI_Fuse

    from dqcad.kernels import brep_occ as occ

    operation = {"Union": BRepAlgoAPI_Fuse, "Difference": BRepAlgoAPI_Cut}
    operation["Intersection"] = BRepAlgoAPI_Common
    for index, part in enumerate(parts):
        # Self-intersection is left out: it costs minutes on a long helical face, and the
        # sweeps check their own folds and overlaps when they are built.
        fault = occ.argument_fault(part, BOOLEAN_CHECKS)
        if fault:
            raise GeometryError(
                f"expected valid operands for the {kind} node, got operand {index} with {fault} "
                "(OCCT's argument analyzer); export .stl or .3mf, or change that operand"
            )
    fuzzy = FUZZY_RELATIVE * max(occ.size_of(part) for part in parts)
    result = parts[0]
    for index, tool in enumerate(parts[1:], start=1):
        algorithm = operation[kind]()
        algorithm.SetArguments(occ.shape_list([result]))
        algorithm.SetTools(occ.shape_list([tool]))
        algorithm.SetFuzzyValue(fuzzy)
        algorithm.Build()
        if not algorithm.IsDone():
            raise KernelError(
                f"OCCT's Boolean {kind.lower()} failed at operand {index} of {len(parts)}"
            )
        result = algorithm.Shape()
    result = _unify(result)
    # the section edges, approximated to about the STEP reader's tolerance floor, rebuilt so
    # that they stay on their faces when the file is read back
    result, _ = tighten_sections(result)
    solids = occ.subshapes(result, "solid")
    if not solids or occ.volume_sign_of(result) <= 0.0:
        raise GeometryError(
            f"expected a solid with positive volume, got an empty result from the {kind} node "
            f"(check that the operands overlap as intended)"
        )
    if len(solids) == 1:
        result = solids[0]
    occ.check_solid(result, f"the {kind} node")
    return result


#: Relative accuracy of the B-rep volume in the mesh cross-check of a Boolean result (a
#: twentieth of the 0.5 % the check allows at least; 1e-5 cost 0.2 s on a tapped handle).
CROSS_CHECK_EPS: float = 1e-4


def _check_against_mesh(body: Any, shape: Any, kind: str, chordal: float) -> None:
    """Refuse a Boolean result whose volume the mesh kernel contradicts.

    OCCT can return operands unmerged when it misses their intersection (a thread ridge round a
    core came back as two overlapping solids, 7 % too much volume).  The mesh kernel evaluates
    the same node independently; both approximate the exact surfaces within the chordal
    tolerance, so their volumes may differ by about ``area * chordal`` — three times that (or
    0.5 %) is a disagreement, not rounding.

    Parameters
    ----------
    body : Body
        The Boolean node.
    shape : TopoDS_Shape
        Its B-rep result.
    kind : str
    chordal : float
        The B-rep tolerance, mm.

    Raises
    ------
    KernelError
        When the volumes disagree.
    """
    from dqcad.kernels import brep_occ as occ

    # A 0.5 % comparison: the integration needs a few digits, not nine.
    brep_volume = occ.volume_of(shape, CROSS_CHECK_EPS)
    mesh_volume = body.volume
    bound = max(3.0 * body.area * chordal, 0.005 * abs(mesh_volume))
    if abs(brep_volume - mesh_volume) > bound:
        raise KernelError(
            f"OCCT's Boolean {kind.lower()} gave a solid of {brep_volume:.6g} mm^3 where the mesh "
            f"kernel finds {mesh_volume:.6g} mm^3 for the same node (allowed difference "
            f"{bound:.3g} mm^3 at a chordal tolerance of {chordal:g} mm); the B-rep Boolean is "
            "not reliable here: export .stl or .3mf, or change the operands slightly"
        )


def _unify(shape: Any) -> Any:
    """Merge faces that a Boolean split but that lie on one surface (coplanar box faces)."""
    from OCP.ShapeUpgrade import ShapeUpgrade_UnifySameDomain

    unify = ShapeUpgrade_UnifySameDomain(shape, True, True, False)
    unify.Build()
    return unify.Shape()


# -- outputs ------------------------------------------------------------------------------------
def write_step(body: Any, path: str | os.PathLike[str], tolerance: Any = None) -> None:
    """Write a Body as a STEP (AP214, mm) file with its exact B-rep, atomically.

    Parameters
    ----------
    body : dqcad.Body
    path : str or os.PathLike
    tolerance : float or Tolerance, optional
        Chordal tolerance (mm) of the fitted faces; the tolerance in force by default.

    Raises
    ------
    InputError
        For a mesh-only leaf in the tree.
    ExportError
        When the file cannot be written.
    """
    from dqcad.kernels import brep_occ as occ

    shape = shape_of(body, tolerance)
    report = face_report(body, tolerance)
    description = STEP_REPORT_PREFIX + " ".join(_header_item(k, v) for k, v in report.items())
    occ.write_step_file(shape, path, name=occ.product_name(path), description=description)


def write_brep(body: Any, path: str | os.PathLike[str], tolerance: Any = None) -> None:
    """Write a Body in OCCT's native ``.brep`` format, atomically (see :func:`write_step`).

    Parameters
    ----------
    body, path, tolerance
        As for :func:`write_step`, which also names the errors.
    """
    from dqcad.kernels import brep_occ as occ

    shape = shape_of(body, tolerance)
    occ.write_brep_file(shape, path)


def read_step(path: str | os.PathLike[str], tolerance: float | None = None) -> Any:
    """Read a STEP (or ``.brep``) file as a dqcad ``ShapeLeaf`` (a B-rep leaf of a CSG tree).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.step``/``.stp`` file, or ``.brep`` (OCCT's native format) by suffix.
    tolerance : float or Tolerance, optional
        Chordal tolerance (mm) of the leaf's tessellation; the tolerance in force by default.

    Returns
    -------
    ShapeLeaf
        The file's shape as a B-rep leaf.

    Raises
    ------
    InputError
        For a missing or unreadable file, or one without a shape.
    GeometryError
        For a shape without a solid, or one that is not a valid closed solid.
    """
    from dqcad.kernels import brep_occ as occ

    _ocp()
    suffix = os.path.splitext(os.fspath(path))[1].lower()
    reader = occ.read_brep_file if suffix == ".brep" else occ.read_step_file
    shape = reader(path)
    _check_leaf_solid(shape, f"the file {os.fspath(path)!r}")
    return n.ShapeLeaf(shape, as_tolerance(tolerance, "read_step tolerance"))


def to_build123d(body: Any, tolerance: Any = None) -> Any:
    """Return a Body as a build123d ``Solid`` (a ``Compound`` when it has several solids).

    Parameters
    ----------
    body : Body
    tolerance : float or Tolerance, optional
        See :meth:`dqcad.Body.to_build123d`, which calls this.

    Returns
    -------
    build123d.Solid or build123d.Compound
    """
    from dqcad.kernels import brep_occ as occ

    shape = shape_of(body, tolerance)
    build123d = _require("build123d", STEP_EXTRA, "Body.to_build123d")
    if len(occ.subshapes(shape, "solid")) == 1 and shape.ShapeType().name == "TopAbs_SOLID":
        return build123d.Solid(shape)
    return build123d.Compound(shape)


def to_cadquery(body: Any, tolerance: Any = None) -> Any:
    """Return a Body as a CadQuery ``Workplane`` holding its solid (the ``cadquery`` extra).

    Returns
    -------
    cadquery.Workplane
        On the XY plane, holding one ``Solid`` (or a ``Compound`` of several); the arguments and
        errors are those of :meth:`dqcad.Body.to_cadquery`, which calls this.
    """
    from dqcad.kernels import brep_occ as occ

    cadquery = _require("cadquery", CADQUERY_EXTRA, "Body.to_cadquery")
    shape = shape_of(body, tolerance)
    solids = occ.subshapes(shape, "solid")
    if len(solids) == 1:
        value = cadquery.Solid(solids[0])
    else:
        value = cadquery.Compound(shape)
    return cadquery.Workplane("XY").newObject([value])


def mesh_of_shape(shape: Any, tolerance: Any = None) -> tuple[np.ndarray, np.ndarray]:
    """Tessellate a build123d/CadQuery/OCP shape into a welded, outward-wound triangle mesh.

    Parameters
    ----------
    shape : build123d.Shape, cadquery.Workplane/Shape or TopoDS_Shape
    tolerance : float or Tolerance, optional
        Chordal deflection in mm (and angular deflection from a Tolerance).

    Returns
    -------
    vertices : ndarray of float64, shape (n, 3)
    faces : ndarray of int64, shape (m, 3)
    """
    from dqcad.kernels import brep_occ as occ

    inner = occ_shape(shape, "the mesh of a build123d leaf")
    try:
        tol = as_tolerance(tolerance, "B-rep tolerance")
        return occ.triangulate(inner, tol.chordal, tol.angular)
    except DqcadError:
        raise
    except Exception as error:  # OCCT raises its own Standard_Failure types
        raise KernelError(f"OCCT could not tessellate the shape: {error}") from error


import dqcad.kernels.brep_screw  # noqa: E402, F401  (registers the screw-surface thread)
import dqcad.kernels.brep_solids  # noqa: E402, F401  (registers the exact extrusion and revolution)
import dqcad.kernels.brep_transforms  # noqa: E402, F401  (registers the mirror and scale handlers)
