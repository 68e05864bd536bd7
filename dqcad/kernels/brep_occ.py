"""Raw OCP helpers for the B-rep kernel: one shim over the OCP 7.9 and OCP 8 layouts."""

from __future__ import annotations

import contextlib
import functools
import os
import sys
from collections.abc import Iterator, Sequence
from types import SimpleNamespace

import numpy as np

from dqcad.errors import ExportError, GeometryError, InputError, KernelError
from dqcad.files import atomic_path
from dqcad.kernels.brep_fit import SplineAxis, SplineSurface


@functools.cache
def collections() -> SimpleNamespace:
    """Return the OCCT array classes under one set of names, for OCP 8 and OCP 7.9.

    OCP 8 moved the NCollection instantiations to ``OCP.collections`` (``Array1_double``,
    ``Array2_gp_Pnt``); OCP 7.9 has them as ``TColStd_Array1OfReal``, ``TColgp_Array2OfPnt``.
    Looked up once: a failed import of ``OCP.collections`` costs about 0.2 s every time.

    Returns
    -------
    types.SimpleNamespace
        ``Array1_double``, ``Array1_gp_Pnt``, ``Array1_gp_Pnt2d``, ``Array1_int``,
        ``Array2_double``, ``Array2_gp_Pnt``, ``ShapeMap`` (an indexed map of shapes) and
        ``ShapeList`` (a list of shapes).
    """
    try:
        from OCP.collections import (
            Array1_double,
            Array1_gp_Pnt,
            Array1_gp_Pnt2d,
            Array1_int,
            Array2_double,
            Array2_gp_Pnt,
        )
        from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
        from OCP.collections import List_TopoDS_Shape as ShapeList
    except ImportError:
        from OCP.TColgp import TColgp_Array1OfPnt as Array1_gp_Pnt
        from OCP.TColgp import TColgp_Array1OfPnt2d as Array1_gp_Pnt2d
        from OCP.TColgp import TColgp_Array2OfPnt as Array2_gp_Pnt
        from OCP.TColStd import TColStd_Array1OfInteger as Array1_int
        from OCP.TColStd import TColStd_Array1OfReal as Array1_double
        from OCP.TColStd import TColStd_Array2OfReal as Array2_double
        from OCP.TopTools import TopTools_IndexedMapOfShape as ShapeMap
        from OCP.TopTools import TopTools_ListOfShape as ShapeList
    return SimpleNamespace(
        Array1_double=Array1_double,
        Array1_int=Array1_int,
        Array1_gp_Pnt=Array1_gp_Pnt,
        Array1_gp_Pnt2d=Array1_gp_Pnt2d,
        Array2_gp_Pnt=Array2_gp_Pnt,
        Array2_double=Array2_double,
        ShapeMap=ShapeMap,
        ShapeList=ShapeList,
    )


@functools.cache
def quiet() -> None:
    """Silence OCCT's console messages (STEP statistics) for the rest of the process."""
    from OCP.Message import Message, Message_Gravity

    for printer in Message.DefaultMessenger_s().Printers():
        printer.SetTraceLevel(Message_Gravity.Message_Fail)


def _real_array(values: np.ndarray):
    array = collections().Array1_double(1, len(values))
    for i, value in enumerate(values, start=1):
        array.SetValue(i, float(value))
    return array


def _int_array(values: np.ndarray):
    array = collections().Array1_int(1, len(values))
    for i, value in enumerate(values, start=1):
        array.SetValue(i, int(value))
    return array


def bspline_surface(spline: SplineSurface):
    """Return the ``Geom_BSplineSurface`` of a fitted spline (periodic flags kept).

    Returns
    -------
    OCP Geom_BSplineSurface
        Of ``spline`` (a SplineSurface); KernelError when OCCT refuses its layout.
    """
    from OCP.Geom import Geom_BSplineSurface
    from OCP.gp import gp_Pnt

    poles = spline.poles
    mu, mv, _ = poles.shape
    array = collections().Array2_gp_Pnt(1, mu, 1, mv)
    for i in range(mu):
        for j in range(mv):
            x, y, z = poles[i, j]
            array.SetValue(i + 1, j + 1, gp_Pnt(float(x), float(y), float(z)))
    u, v = spline.u, spline.v
    try:
        return Geom_BSplineSurface(
            array,
            _real_array(u.knots),
            _real_array(v.knots),
            _int_array(u.multiplicities),
            _int_array(v.multiplicities),
            u.degree,
            v.degree,
            u.periodic,
            v.periodic,
        )
    except Exception as error:  # OCCT raises Standard_ConstructionError subclasses
        raise KernelError(
            f"OCCT refused a B-spline surface with {mu} x {mv} poles: {error}"
        ) from error


def rational_surface(poles: np.ndarray, weights: np.ndarray, u, v):
    """Return a rational ``Geom_BSplineSurface`` (clamped, or periodic where an axis is).

    Parameters
    ----------
    poles : ndarray, shape (mu, mv, 3)
        Euclidean poles, mm.
    weights : ndarray, shape (mu, mv)
        Positive weights.
    u, v : KnotAxis or SplineAxis
        Degrees, distinct knots and multiplicities of the two directions: clamped, or periodic
        when the axis says so (its poles are then not repeated).

    Returns
    -------
    Geom_BSplineSurface

    Raises
    ------
    KernelError
        When OCCT refuses the data.
    """
    from OCP.Geom import Geom_BSplineSurface
    from OCP.gp import gp_Pnt

    mu, mv, _ = poles.shape
    array = collections().Array2_gp_Pnt(1, mu, 1, mv)
    wts = collections().Array2_double(1, mu, 1, mv)
    for i in range(mu):
        for j in range(mv):
            x, y, z = poles[i, j]
            array.SetValue(i + 1, j + 1, gp_Pnt(float(x), float(y), float(z)))
            wts.SetValue(i + 1, j + 1, float(weights[i, j]))
    try:
        return Geom_BSplineSurface(
            array,
            wts,
            _real_array(u.knots),
            _real_array(v.knots),
            _int_array(u.multiplicities),
            _int_array(v.multiplicities),
            u.degree,
            v.degree,
            bool(getattr(u, "periodic", False)),
            bool(getattr(v, "periodic", False)),
        )
    except Exception as error:  # OCCT raises Standard_ConstructionError subclasses
        raise KernelError(
            f"OCCT refused a rational B-spline surface with {mu} x {mv} poles: {error}"
        ) from error


def bspline_curve(points: np.ndarray, axis: SplineAxis):
    """Return a ``Geom_BSplineCurve`` with poles (m, 3) on the given axis.

    Parameters
    ----------
    points : ndarray, shape (m, 3), mm
    axis : SplineAxis
    """
    from OCP.Geom import Geom_BSplineCurve
    from OCP.gp import gp_Pnt

    array = collections().Array1_gp_Pnt(1, len(points))
    for i, (x, y, z) in enumerate(points, start=1):
        array.SetValue(i, gp_Pnt(float(x), float(y), float(z)))
    return Geom_BSplineCurve(
        array,
        _real_array(axis.knots),
        _int_array(axis.multiplicities),
        axis.degree,
        axis.periodic,
    )


def face_of_surface(surface):
    """Return the face bounded by the natural bounds of a surface.

    Returns
    -------
    OCP TopoDS_Face
        On ``surface`` (a Geom_Surface); KernelError when OCCT cannot bound it.
    """
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.Precision import Precision

    maker = BRepBuilderAPI_MakeFace(surface, Precision.Confusion_s())
    if not maker.IsDone():
        raise KernelError(f"OCCT could not bound a face on a surface (error {maker.Error()})")
    return maker.Face()


def edge_of_curve(curve):
    """Return an edge on a whole curve.

    Returns
    -------
    OCP TopoDS_Edge
        On ``curve`` (a Geom_Curve); KernelError when OCCT cannot make it.
    """
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge

    maker = BRepBuilderAPI_MakeEdge(curve)
    if not maker.IsDone():
        raise KernelError(f"OCCT could not make an edge (error {maker.Error()})")
    return maker.Edge()


def ruled_face(first_curve, second_curve):
    """Return the ruled face joining two curves point for point (a thickened net's wall).

    Parameters
    ----------
    first_curve, second_curve : OCP Geom_Curve
    """
    from OCP.BRepFill import BRepFill

    return BRepFill.Face_s(edge_of_curve(first_curve), edge_of_curve(second_curve))


def prism(face, vector: np.ndarray):
    """Return the solid swept by a face moved along a vector.

    Parameters
    ----------
    face : OCP TopoDS_Face
    vector : ndarray, shape (3,), mm
    """
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Vec

    maker = BRepPrimAPI_MakePrism(face, gp_Vec(*map(float, vector)))
    if not maker.IsDone():
        raise KernelError("OCCT could not extrude a planar face")
    return maker.Shape()


def wire_of_edges(edges: Sequence):
    """Return a wire joining edges given in order along a closed loop.

    Returns
    -------
    OCP TopoDS_Wire
        Of ``edges`` (TopoDS_Edge, in order); KernelError when one does not join.
    """
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeWire

    maker = BRepBuilderAPI_MakeWire()
    for edge in edges:
        maker.Add(edge)
        if not maker.IsDone():
            raise KernelError(f"OCCT could not join the edges of a cap (error {maker.Error()})")
    wire = maker.Wire()
    return wire


def planar_face(origin: np.ndarray, normal: np.ndarray, outer, holes: Sequence = ()):
    """Return a planar face in the plane (origin, normal) bounded by wires.

    The wires' orientation is corrected by ShapeFix (outer counter-clockwise about the face
    normal, holes clockwise), so callers need not track it.

    Parameters
    ----------
    origin : ndarray, shape (3,), mm
    normal : ndarray, shape (3,)
    outer : OCP TopoDS_Wire
    holes : sequence of OCP TopoDS_Wire, optional
    """
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.gp import gp_Dir, gp_Pln, gp_Pnt
    from OCP.ShapeFix import ShapeFix_Face

    plane = gp_Pln(gp_Pnt(*map(float, origin)), gp_Dir(*map(float, normal)))
    maker = BRepBuilderAPI_MakeFace(plane, outer, True)
    for hole in holes:
        maker.Add(hole)
    if not maker.IsDone():
        raise KernelError(f"OCCT could not make a planar cap (error {maker.Error()})")
    fixer = ShapeFix_Face(maker.Face())
    fixer.FixOrientation()
    fixer.Perform()
    return fixer.Face()


def _sew_shell(faces: Sequence, tolerance: float, where: str):
    """Sew faces into one closed shell."""
    from OCP.BRep import BRep_Builder
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Sewing
    from OCP.TopoDS import TopoDS_Shell

    sewing = BRepBuilderAPI_Sewing(tolerance)
    for face in faces:
        sewing.Add(face)
    sewing.Perform()
    sewn = sewing.SewedShape()
    if sewing.NbFreeEdges() or sewing.NbMultipleEdges():
        raise GeometryError(
            f"expected the faces of {where} to close up, got {sewing.NbFreeEdges()} free and "
            f"{sewing.NbMultipleEdges()} multiple edges after sewing at {tolerance:g} mm"
        )
    shells = subshapes(sewn, "shell")
    if len(shells) == 1:
        return shells[0]
    if shells:
        raise GeometryError(f"expected one closed shell for {where}, got {len(shells)}")
    # A single doubly periodic face (a torus-like tube) is already closed by its seams; sewing
    # hands it back as a bare face.
    shell = TopoDS_Shell()
    builder = BRep_Builder()
    builder.MakeShell(shell)
    for face in subshapes(sewn, "face"):
        builder.Add(shell, face)
    shell.Closed(True)
    return shell


def sew_solid(groups: Sequence[Sequence], tolerance: float, where: str):
    """Sew each group of faces into a closed shell and return the solid they bound.

    The shell enclosing the largest volume is the outer boundary; the others are voids (the
    holes of a profile swept along a closed path).

    Raises
    ------
    GeometryError
        When the faces do not close up (free edges remain) or the solid is invalid.
    """
    from OCP.BRep import BRep_Builder
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeSolid
    from OCP.BRepLib import BRepLib
    from OCP.TopoDS import TopoDS, TopoDS_Solid

    oriented = []
    for faces in groups:
        maker = BRepBuilderAPI_MakeSolid(_sew_shell(faces, tolerance, where))
        if not maker.IsDone():
            raise KernelError(f"OCCT could not make a solid of {where}")
        solid = maker.Solid()
        BRepLib.OrientClosedSolid_s(solid)
        volume = volume_sign_of(solid)
        if volume < 0.0:
            # OCCT's classifier could not orient the shell (it can fail on a shell whose
            # faces meet at a tangent seam, e.g. a fillet's last section); the sewn shell is
            # closed and consistently oriented, only inward, so turn it as a whole.
            solid = TopoDS.Solid(solid.Reversed())
            volume = -volume
        oriented.append((volume, solid))
    oriented.sort(key=lambda item: -item[0])
    known = None
    if len(oriented) == 1:
        known, solid = oriented[0]
    else:
        solid = TopoDS_Solid()
        builder = BRep_Builder()
        builder.MakeSolid(solid)
        builder.Add(solid, subshapes(oriented[0][1], "shell")[0])
        for _, void in oriented[1:]:
            builder.Add(solid, subshapes(void, "shell")[0].Reversed())
    check_solid(solid, where, known)
    return solid


def shape_list(shapes: Sequence):
    """An OCCT list of shapes (for the Boolean algorithms' arguments and tools).

    Returns
    -------
    ``List_TopoDS_Shape`` (OCP 8) or ``TopTools_ListOfShape`` (OCP 7.9)
    """
    out = collections().ShapeList()
    for shape in shapes:
        out.Append(shape)
    return out


def size_of(shape) -> float:
    """The diagonal of a shape's bounding box, mm (at least 1).

    Returns
    -------
    float, mm
    """
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    box = Bnd_Box()
    BRepBndLib.Add_s(shape, box)
    if box.IsVoid():
        return 1.0
    return max(1.0, box.CornerMin().Distance(box.CornerMax()))


#: The argument analyzer's checks run on Boolean operands, with the names they report under.
ARGUMENT_CHECKS = {
    "ArgumentTypeMode": "a wrong shape type",
    "SelfInterMode": "self-intersections",
    "SmallEdgeMode": "too small edges",
    "CurveOnSurfaceMode": "edges off their faces",
    "ContinuityMode": "C0 (kinked) faces or edges",
}


def argument_fault(shape, checks: Sequence[str] = tuple(ARGUMENT_CHECKS)) -> str | None:
    """What OCCT's ``BOPAlgo_ArgumentAnalyzer`` finds wrong with a shape, or None.

    Parameters
    ----------
    shape : TopoDS_Shape
    checks : sequence of str
        Mode names of the analyzer (keys of :data:`ARGUMENT_CHECKS`) to run.
    """
    from OCP.BOPAlgo import BOPAlgo_ArgumentAnalyzer

    found = []
    for mode in checks:
        analyzer = BOPAlgo_ArgumentAnalyzer()
        analyzer.SetShape1(shape)
        setattr(analyzer, mode, True)
        analyzer.Perform()
        if analyzer.HasFaulty():
            found.append(ARGUMENT_CHECKS.get(mode, mode))
    return ", ".join(found) if found else None


def check_solid(shape, where: str, volume: float | None = None) -> None:
    """Raise unless the shape passes ``BRepCheck_Analyzer`` and has a positive volume.

    Parameters
    ----------
    shape : TopoDS_Shape
    where : str
        What to name in the error.
    volume : float, optional
        The shape's volume (mm^3) when the caller has just measured it.

    Raises
    ------
    GeometryError
        An invalid shape, or a volume that is not positive.
    """
    from OCP.BRepCheck import BRepCheck_Analyzer

    if not BRepCheck_Analyzer(shape).IsValid():
        raise GeometryError(f"expected a valid B-rep solid for {where}, BRepCheck_Analyzer failed")
    volume = volume_sign_of(shape) if volume is None else volume
    if volume <= 0.0:
        raise GeometryError(f"expected a positive volume for {where}, got {volume:g}")


#: Relative accuracy of OCCT's adaptive integration of volumes and areas.  OCCT's default
#: fixed-order Gauss rule is off by 0.3 % on a B-spline tube (565.48 mm^3 read as 563.98).
INTEGRATION_EPS: float = 1e-9


def volume_of(shape, eps: float = INTEGRATION_EPS) -> float:
    """Return the volume enclosed by a shape, in mm^3 (adaptive integration).

    Parameters
    ----------
    shape : TopoDS_Shape
    eps : float
        Relative accuracy asked of the integration (:data:`INTEGRATION_EPS` by default; a
        comparison at a coarser level can ask for less and be many times faster).

    Returns
    -------
    float
    """
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props, eps)
    return float(props.Mass())


def volume_sign_of(shape) -> float:
    """The volume of a shape to :data:`SIGN_EPS`, fast, for its sign.

    OCCT's adaptive integration at three digits is many times faster than its fixed Gauss rule
    on high-degree faces (0.02 s against 0.2 s on a thread), and more accurate (that rule is
    0.6 % off on a lofted duct); either is far too close to change a solid's sign.

    Returns
    -------
    float
        Signed volume of the TopoDS_Shape, mm^3 (negative for an inside-out solid).
    """
    return volume_of(shape, SIGN_EPS)


#: Relative accuracy of the volume that :func:`volume_sign_of` (every solid check) asks for.
SIGN_EPS: float = 1e-3


def area_of(shape) -> float:
    """Return the surface area of a shape, in mm^2 (adaptive integration).

    Returns
    -------
    float, mm^2
    """
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(shape, props, INTEGRATION_EPS)
    return float(props.Mass())


def subshapes(shape, kind: str) -> list:
    """Return the distinct sub-shapes of one kind ("face", "edge", "wire", "shell", "solid"),
    downcast.

    Parameters
    ----------
    shape : OCP TopoDS_Shape
    kind : {"face", "edge", "wire", "shell", "solid"}
    """
    from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID, TopAbs_WIRE
    from OCP.TopExp import TopExp
    from OCP.TopoDS import TopoDS

    enum, cast = {
        "face": (TopAbs_FACE, TopoDS.Face),
        "edge": (TopAbs_EDGE, TopoDS.Edge),
        "wire": (TopAbs_WIRE, TopoDS.Wire),
        "shell": (TopAbs_SHELL, TopoDS.Shell),
        "solid": (TopAbs_SOLID, TopoDS.Solid),
    }[kind]
    found = collections().ShapeMap()
    TopExp.MapShapes_s(shape, enum, found)
    return [cast(found.FindKey(i)) for i in range(1, found.Extent() + 1)]


def is_closed(shape) -> bool:
    """Return whether every edge of the shape bounds exactly two faces (or is a seam).

    Returns
    -------
    bool
    """
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.ShapeAnalysis import ShapeAnalysis_FreeBounds
    from OCP.TopAbs import TopAbs_SOLID

    if shape.ShapeType() != TopAbs_SOLID and not subshapes(shape, "solid"):
        return False
    free = ShapeAnalysis_FreeBounds(shape)
    closed_wires = free.GetClosedWires()
    open_wires = free.GetOpenWires()
    return (
        bool(closed_wires.IsNull() or not subshapes(closed_wires, "edge"))
        and bool(open_wires.IsNull() or not subshapes(open_wires, "edge"))
        and (BRepCheck_Analyzer(shape).IsValid())
    )


def atomic_write(path: os.PathLike | str, write) -> None:
    """Call ``write(temporary_path)`` and move the result onto ``path`` only on success.

    The temporary comes from :func:`dqcad.files.atomic_path` (beside the target, the umask's
    mode; inside an enclosing atomic group it is that group's temporary itself).

    Parameters
    ----------
    path : str or os.PathLike
    write : callable (str) -> None
    """
    with atomic_path(path) as temporary:
        write(str(temporary))


def product_name(path: os.PathLike | str) -> str:
    """The STEP product name for a file: its stem without hidden-file or temporary parts.

    Returns
    -------
    str
    """
    name = os.path.basename(os.fspath(path)).lstrip(".").split(".")[0]
    return name or "dqcad"


def write_step_file(
    shape, path: os.PathLike | str, name: str = "dqcad", description: str | None = None
) -> None:
    """Write a shape as AP214 STEP in millimetres, atomically.

    ``description`` (plain ASCII, no quotes) goes into the header's FILE_DESCRIPTION.

    Parameters
    ----------
    shape : TopoDS_Shape
    path : str or os.PathLike
    name : str
        The product name.
    description : str, optional

    Raises
    ------
    KernelError, ExportError
        When OCCT cannot translate or write the file.
    """
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_StepModelType, STEPControl_Writer

    quiet()

    def write(temporary: str) -> None:
        writer = STEPControl_Writer()
        Interface_Static.SetCVal_s("write.step.unit", "MM")
        Interface_Static.SetCVal_s("write.step.product.name", name)
        # The file's one uncertainty is what a reader gives every edge: the greatest edge
        # tolerance of the shape, not their average, or the section edges of a Boolean read
        # back as off their faces (FreeCAD's check: InvalidCurveOnSurface).
        Interface_Static.SetIVal_s("write.precision.mode", 1)
        from dqcad.kernels.brep_readback import readable_orientation

        readable = readable_orientation(shape)
        status = writer.Transfer(readable, STEPControl_StepModelType.STEPControl_AsIs)
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            raise KernelError(f"OCCT could not translate the shape to STEP (status {status})")
        if description:
            from OCP.APIHeaderSection import APIHeaderSection_MakeHeader
            from OCP.TCollection import TCollection_HAsciiString

            header = APIHeaderSection_MakeHeader(writer.Model())
            header.SetDescriptionValue(1, TCollection_HAsciiString(description))
        status = writer.Write(temporary)
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            raise ExportError(f"OCCT could not write the STEP file {path!s} (status {status})")

    atomic_write(path, write)


def write_brep_file(shape, path: os.PathLike | str) -> None:
    """Write a shape in OCCT's native .brep format, atomically.

    Raises
    ------
    ExportError
        When the file cannot be written.
    """
    from OCP.BRepTools import BRepTools

    def write(temporary: str) -> None:
        if not BRepTools.Write_s(shape, temporary):
            raise ExportError(f"OCCT could not write the BREP file {path!s}")

    atomic_write(path, write)


@contextlib.contextmanager
def _stdout_to_stderr() -> Iterator[None]:
    """Send what OCCT prints on the process's stdout to stderr while the block runs.

    OCCT's file readers print parse errors with C++ streams straight to file descriptor 1,
    past the message printers that :func:`quiet` silences; on stdout they would corrupt what
    the command line writes there (``--json``).
    """
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (AttributeError, OSError, ValueError):
        yield  # no real stdout to protect (embedded interpreter, closed stream)
        return
    try:
        os.dup2(2, 1)
        yield
    finally:
        _flush_c_streams()
        os.dup2(saved, 1)
        os.close(saved)


def _flush_c_streams() -> None:
    """Flush the C stdio buffers (C++ streams share them), so their text goes where fd 1 is now."""
    import ctypes

    with contextlib.suppress(OSError, AttributeError, TypeError):
        ctypes.CDLL(None).fflush(None)


def read_step_file(path: os.PathLike | str):
    """Read a STEP file and return its shape (one solid or a compound).

    Raises
    ------
    InputError
        For a missing file, one OCCT cannot parse, or one without a shape.
    """
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.STEPControl import STEPControl_Reader

    quiet()
    target = os.fspath(path)
    if not os.path.isfile(target):
        raise InputError(f"expected an existing STEP file, got {target!r}")
    reader = STEPControl_Reader()
    with _stdout_to_stderr():
        status = reader.ReadFile(target)
    if status != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise InputError(f"expected a readable STEP file, could not parse {target!r}")
    with _stdout_to_stderr():
        reader.TransferRoots()
    shape = reader.OneShape()
    if shape.IsNull():
        raise InputError(f"expected a shape in the STEP file {target!r}, found none")
    return shape


def read_brep_file(path: os.PathLike | str):
    """Read an OCCT .brep file.

    Raises
    ------
    InputError
        For a missing file or one OCCT cannot parse.
    """
    from OCP.BRep import BRep_Builder
    from OCP.BRepTools import BRepTools
    from OCP.TopoDS import TopoDS_Shape

    target = os.fspath(path)
    if not os.path.isfile(target):
        raise InputError(f"expected an existing BREP file, got {target!r}")
    shape = TopoDS_Shape()
    with _stdout_to_stderr():
        read = BRepTools.Read_s(shape, target, BRep_Builder())
    if not read:
        raise InputError(f"expected a readable BREP file, could not parse {target!r}")
    return shape


def triangulate(shape, tolerance: float, angular_degrees: float = 5.0):
    """Tessellate a shape into one welded triangle mesh.

    Returns
    -------
    vertices : ndarray of float64, shape (n, 3)
    faces : ndarray of int64, shape (m, 3)
        Counter-clockwise seen from outside (reversed faces are flipped).
    """
    from OCP.BRep import BRep_Tool
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.TopAbs import TopAbs_REVERSED
    from OCP.TopLoc import TopLoc_Location

    BRepMesh_IncrementalMesh(shape, tolerance, False, np.radians(angular_degrees), True)
    all_points, all_triangles, offset = [], [], 0
    for face in subshapes(shape, "face"):
        location = TopLoc_Location()
        triangulation = BRep_Tool.Triangulation_s(face, location)
        if triangulation is None or triangulation.NbTriangles() == 0:
            raise KernelError("OCCT produced no triangulation for a face of the shape")
        transform = location.Transformation()
        points = np.empty((triangulation.NbNodes(), 3))
        for i in range(1, triangulation.NbNodes() + 1):
            point = triangulation.Node(i).Transformed(transform)
            points[i - 1] = point.X(), point.Y(), point.Z()
        triangles = np.empty((triangulation.NbTriangles(), 3), dtype=np.int64)
        for i in range(1, triangulation.NbTriangles() + 1):
            triangles[i - 1] = triangulation.Triangle(i).Get()
        triangles -= 1
        if face.Orientation() == TopAbs_REVERSED:
            triangles = triangles[:, ::-1]
        all_points.append(points)
        all_triangles.append(triangles + offset)
        offset += len(points)
    if not all_points:
        raise GeometryError("expected a shape with faces to tessellate, got none")
    points = np.concatenate(all_points)
    triangles = np.concatenate(all_triangles)
    # Adjacent faces share their edges' discretisation, so shared nodes coincide to rounding.
    scale = max(1.0, float(np.abs(points).max()))
    keys = np.round(points / (scale * 1e-9)).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    welded = triangles.reshape(-1)
    welded = inverse.reshape(-1)[welded].reshape(-1, 3)
    keep = (
        (welded[:, 0] != welded[:, 1])
        & (welded[:, 1] != welded[:, 2])
        & (welded[:, 0] != welded[:, 2])
    )
    return points[first].astype(np.float64), welded[keep].astype(np.int64)
