"""Exact rational faces of LERP frame nets, and solids thickened along the frames' own Z.

A LERP FrameNet blends its sign-aligned control dual quaternions with the tensor-product basis
of degrees ``(n_u, n_v)``: ``C(u, v) = sum_ij B_i(u) B_j(v) Q_ij``, a polynomial per span.  Read
without normalising (see :func:`brep_rational.homogeneous_pose`), the frame at ``(u, v)`` carries
its local point ``(0, 0, h)`` to

    ``X(u, v) / W(u, v) = (h M(P)[:, 2] + 2 vec(D conj(P))) / |P|^2``,

numerator and denominator polynomials of bidegree ``(2 n_u, 2 n_v)`` with one denominator for
every ``h``.  So the net's point surface (``h = 0``) and each sheet offset along the frames' Z
(``h`` = a constant) are rational B-spline surfaces of bidegree ``(2 n_u, 2 n_v)`` whose knots
are the net's knots with multiplicity raised by ``n`` (the product keeps the net's continuity;
this is the space exact knot removal after Bézier extraction ends in).  A closed direction is a
periodic one.  A wall whose thickness is the net's blended ``"thickness"`` attribute ``s`` puts
``h = f s(u, v)``: the numerator is then of bidegree ``(3 n_u, 3 n_v)``, and so is the face.

:func:`rational_net` finds the homogeneous coefficients by collocation in that space (the space
holds the surface, so the solve reproduces it to rounding) and measures the residual against
dqcad's own evaluation at independent parameters; a net whose residual is not at rounding level
is refused, and the caller fits it instead.

:func:`exact_thicken` builds the solid of a thickened LERP net from those faces alone: two
sheets, ruled walls between their boundary curves (a segment along a frame's Z, exact), and for a
vase a floor sewn from planar faces bounded by the sheets' own curves where the floor's planes
cut them: each cut is solved on the exact form and kept as the sheet's curve in its own
parameters (within :data:`CUT_RELATIVE` of the size of its plane), the sheet's face bounded by
it.  No solid Boolean is involved, and no face is split.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.errors import GeometryError, KernelError
from dqcad.kernels import brep_rational as rational
from dqcad.kernels.brep_exact import ExactSolid

#: How far (a share of the floor thickness) a vase's outside start ring may leave its plane
#: (the same rule as the fitted floor's).
FLATNESS_SHARE: float = 0.1

#: How far above the highest point of a vase's outside start ring (a share of the thickness)
#: the floor's bottom plane goes when that ring is not planar, so that the plane cuts the wall
#: cleanly instead of touching its edge; counted in the reported deviation.
CUT_MARGIN_SHARE: float = 1e-3

#: Evaluations per period of a closed direction when a start ring is measured.
RING_SAMPLES: int = 256


@dataclass(frozen=True)
class RationalNet:
    """The homogeneous rational B-spline form of a LERP FrameNet's frames' origins and Z axes.

    A sheet at height ``h`` along the frames' Z has poles ``(h axes + origins) / weights`` and
    weights ``weights``.

    Attributes
    ----------
    u, v : KnotAxis
        Degrees ``2 n_u`` and ``2 n_v``; a closed direction is periodic.
    axes : ndarray, shape (mu, mv, 3)
        Homogeneous coefficients of ``|P|^2`` times the frames' Z axis.
    origins : ndarray, shape (mu, mv, 3)
        Homogeneous coefficients of ``|P|^2`` times the frames' origin, mm.
    weights : ndarray, shape (mu, mv)
        Coefficients of ``|P|^2``, all positive.
    residual : float
        Largest distance (mm) between this form and dqcad's evaluation of the net, at
        independent parameters, for points on the surface and at the given height.
    """

    u: rational.KnotAxis
    v: rational.KnotAxis
    axes: np.ndarray
    origins: np.ndarray
    weights: np.ndarray
    residual: float

    def sheet(self, height: float) -> tuple[np.ndarray, np.ndarray]:
        """Euclidean poles and weights of the sheet at ``height`` mm along the frames' Z.

        Parameters
        ----------
        height : float, mm

        Returns
        -------
        poles : ndarray, shape (mu, mv, 3)
        weights : ndarray, shape (mu, mv)
        """
        poles = (float(height) * self.axes + self.origins) / self.weights[..., None]
        return poles, self.weights

    def evaluate(self, u: np.ndarray, v: np.ndarray, height: float = 0.0) -> np.ndarray:
        """Points of the sheet at ``height`` on the grid ``u x v``.

        Parameters
        ----------
        u : ndarray, shape (ku,)
        v : ndarray, shape (kv,)
        height : float, mm

        Returns
        -------
        ndarray, shape (ku, kv, 3), mm
        """
        bu, bv = self.u.basis(u), self.v.basis(v)
        mu, mv = self.weights.shape
        numerator = np.concatenate(
            [float(height) * self.axes + self.origins, self.weights[..., None]], axis=-1
        )
        # One direction at a time (two matrix products), not a three-operand einsum.
        across = (bu @ numerator.reshape(mu, mv * 4)).reshape(len(u), mv, 4)
        both = np.einsum("vj,ujk->uvk", bv, across)
        return both[..., :3] / both[..., 3:]


def net_axis(
    count: int, degree: int, kind: str, closed: bool, factor: int = 2
) -> rational.KnotAxis:
    """The parameter direction of the rational form of one direction of a LERP net.

    Parameters
    ----------
    count : int
        Control frames in that direction.
    degree : int
        The net's degree ``n`` there.
    kind : {"bezier", "bspline"}
    closed : bool
        A periodic B-spline direction (uniform knots, as :class:`~dqcad.FrameNet` uses).
    factor : int
        2 for the frames, 3 when a blended attribute (the thickness) multiplies them.

    Returns
    -------
    KnotAxis
        Degree ``f n``; interior knots of multiplicity ``min(m + (f - 1) n, f n)`` for a source
        knot of multiplicity ``m``; clamped ends ``f n + 1``, or periodic.
    """
    from dqcad.curves import bspline_knots

    target = factor * degree
    if kind == "bezier":
        return rational.KnotAxis(target, np.array([0.0, 1.0]), np.array([target + 1] * 2))
    full = bspline_knots(count, degree, None, closed)
    ext = count + degree if closed else count
    lo, hi = full[degree], full[ext]
    inner = (full[degree : ext + 1] - lo) / (hi - lo)
    breaks, mults = np.unique(np.round(inner, 14), return_counts=True)
    raised = np.minimum(mults + (factor - 1) * degree, target)
    if closed:
        # A periodic direction's first and last break are one knot, of the interior kind.
        raised[0] = raised[-1] = min(1 + (factor - 1) * degree, target)
        return rational.KnotAxis(target, breaks, raised, periodic=True)
    raised[0] = raised[-1] = target + 1
    return rational.KnotAxis(target, breaks, raised)


def _collocation(axis: rational.KnotAxis) -> np.ndarray:
    """Parameters where the solve samples one direction: Chebyshev points in every span.

    ``degree + 3`` per span: more than the ``degree + 1`` a span's polynomial needs, so the
    least-squares solve is overdetermined and well conditioned.

    Parameters
    ----------
    axis : KnotAxis

    Returns
    -------
    ndarray, shape (k,)
        In [0, 1], both ends included.
    """
    per_span = axis.degree + 3
    nodes = 0.5 * (1.0 - np.cos(np.pi * (np.arange(per_span) + 0.5) / per_span))
    knots = axis.knots
    spans = [a + nodes * (b - a) for a, b in zip(knots[:-1], knots[1:], strict=True) if b > a]
    return np.concatenate(spans + [knots[:1], knots[-1:]])


def _pose_columns(net: Any, u: np.ndarray, v: np.ndarray, scale: str | None) -> np.ndarray:
    """``[s |P|^2 Z, 2 vec(D conj P), |P|^2]`` of the net's raw blend on ``u x v``.

    Parameters
    ----------
    net : FrameNet
    u, v : ndarray, shapes (ku,), (kv,)
    scale : str or None
        A blended attribute ``s`` multiplying the Z column (the thickness), or None (s = 1).

    Returns
    -------
    ndarray, shape (ku, kv, 7)
    """
    matrix, weight = rational.homogeneous_pose(np.asarray(net._raw(u, v), dtype=float))
    axes = matrix[..., :, 2]
    if scale is not None:
        axes = axes * np.asarray(net.attribute(scale, u, v), dtype=float)[..., None]
    return np.concatenate([axes, matrix[..., :, 3], weight[..., None]], axis=-1)


def _least_squares(basis: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Least-squares solution of ``basis @ x = rhs`` by its normal equations.

    A B-spline collocation basis with Chebyshev points in every span is well conditioned, so
    the normal equations keep the solution at rounding level; they avoid LAPACK's QR, whose
    threads cost seconds on a loaded machine for a few hundred rows.

    Parameters
    ----------
    basis : ndarray, shape (k, m), k >= m
    rhs : ndarray, shape (k, c)

    Returns
    -------
    ndarray, shape (m, c)
    """
    return np.linalg.solve(basis.T @ basis, basis.T @ rhs)


def rational_net(net: Any, reach: float = 1.0, scale: str | None = None) -> RationalNet | None:
    """The rational B-spline form of a LERP FrameNet, or None when it is not exact.

    Parameters
    ----------
    net : FrameNet
        Any method; only ``"lerp"`` is rational.
    reach : float
        Largest height along the frames' Z at which the form will be used (mm, or a multiple
        of ``scale``); the residual is measured there as well as on the surface.
    scale : str, optional
        A blended attribute of the net (``"thickness"``) that multiplies the height: the form's
        ``axes`` are then those of ``s |P|^2 Z``, of degree ``3 n``, and a sheet's ``height``
        is a multiple of ``s``.

    Returns
    -------
    RationalNet or None
        None for another method, or when the weights are not all positive or the residual is
        above :data:`brep_rational.EXACT_RELATIVE` of the net's size.
    """
    if getattr(net, "method", None) != "lerp" or not hasattr(net, "_raw"):
        return None
    (m, n), (du, dv) = net.shape, net.degree
    cu, cv = (bool(c) for c in net.closed)
    factor = 2 if scale is None else 3
    axis_u = net_axis(m, du, net.kind, cu, factor)
    axis_v = net_axis(n, dv, net.kind, cv, factor)
    u, v = _collocation(axis_u), _collocation(axis_v)
    values = _pose_columns(net, u, v, scale)  # (ku, kv, 7)
    bu, bv = axis_u.basis(u), axis_v.basis(v)
    # Least squares one direction at a time: the basis is a tensor product.
    along_u = _least_squares(bu, values.reshape(len(u), -1)).reshape(bu.shape[1], len(v), 7)
    solved = _least_squares(bv, along_u.transpose(1, 0, 2).reshape(len(v), -1))
    solved = solved.reshape(bv.shape[1], bu.shape[1], 7).transpose(1, 0, 2)
    weights = solved[..., 6]
    if not np.all(weights > 0.0):
        return None
    form = RationalNet(axis_u, axis_v, solved[..., :3], solved[..., 3:6], weights, 0.0)
    rng = np.random.default_rng(11)
    check_u = np.sort(rng.uniform(0.0, 1.0, 3 * len(axis_u.knots) + 8))
    check_v = np.sort(rng.uniform(0.0, 1.0, 3 * len(axis_v.knots) + 8))
    frames = np.asarray(net.evaluate(check_u, check_v).as_matrix())
    s = 1.0 if scale is None else np.asarray(net.attribute(scale, check_u, check_v))[..., None]
    residual = 0.0
    for height in (0.0, float(reach)):
        theirs = frames[..., :3, 3] + height * s * frames[..., :3, 2]
        ours = form.evaluate(check_u, check_v, height)
        residual = max(residual, float(np.linalg.norm(ours - theirs, axis=-1).max()))
    size = max(1.0, float(np.abs(frames[..., :3, 3]).max()) + float(np.max(reach * s)))
    if residual > rational.EXACT_RELATIVE * size:
        return None
    return RationalNet(axis_u, axis_v, form.axes, form.origins, weights, residual)


def _iso(surface: Any, direction: int, value: float) -> Any:
    """The boundary curve of a sheet where net parameter ``direction`` (0: u, 1: v) is fixed.

    Parameters
    ----------
    surface : Geom_BSplineSurface
    direction : int
    value : float

    Returns
    -------
    Geom_Curve
    """
    return surface.UIso(float(value)) if direction == 0 else surface.VIso(float(value))


#: Cubic spans per span of the sheet along the cut, for the cut's curve in parameter space.
CUT_SPANS: int = 4

#: Largest distance of a floor's cut from its plane, relative to the model's size; the cut's
#: cubic gets twice the spans (up to :data:`CUT_REFINEMENTS` times) while it strays further.
CUT_RELATIVE: float = 1e-10

#: Doublings of the cut's spans allowed.
CUT_REFINEMENTS: int = 4

#: Newton steps from the chord's root of a table bracket to the cut's parameter.
NEWTON_STEPS: int = 3


def _level_curve(
    form: RationalNet, height: float, direction: int, origin: np.ndarray, axis: np.ndarray
) -> tuple[np.ndarray, float]:
    """The cut of a sheet by a plane across its open direction, as a curve in its parameters.

    For every parameter ``s`` of the closed direction, the open parameter ``r(s)`` where the
    sheet meets the plane is found by bisection on the exact rational form (the wall rises
    through the plane once).  ``r(s)`` is then fitted by a clamped cubic B-spline in ``s``
    with :data:`CUT_SPANS` spans per span of the sheet.

    Parameters
    ----------
    form : RationalNet
    height : float, mm
        The sheet's height along the frames' Z.
    direction : int
        The open direction (0: u, 1: v).
    origin, axis : ndarray, shape (3,)
        A point of the plane and its unit normal, pointing up the wall.

    Returns
    -------
    poles : ndarray, shape (m, 2)
        Poles ``(r, s)`` of the cubic on the knots of :func:`_cut_axis` (first open, then
        closed parameter, the sheet's own (u, v) order is restored by the caller).
    stray : float, mm
        Largest distance from the plane of the sheet's points on the fitted curve, measured
        between the fitted points.

    Raises
    ------
    GeometryError
        When the wall does not cross the plane between its open ends.
    """
    closed_axis = form.v if direction == 0 else form.u
    open_axis = form.u if direction == 0 else form.v
    homogeneous = np.concatenate(
        [float(height) * form.axes + form.origins, form.weights[..., None]], axis=-1
    )
    if direction == 1:
        homogeneous = homogeneous.transpose(1, 0, 2)  # (open, closed, 4)
    spans = CUT_SPANS * (len(closed_axis.knots) - 1)

    def curves(s: np.ndarray) -> np.ndarray:
        """The sheet's curves along the open direction at ``s``: homogeneous poles (k, m, 4)."""
        mo, mc, _ = homogeneous.shape
        flat = homogeneous.transpose(1, 0, 2).reshape(mc, mo * 4)
        return (closed_axis.basis(s) @ flat).reshape(len(s), mo, 4)

    def heights(r: np.ndarray, columns: np.ndarray) -> np.ndarray:
        points = np.einsum("ki,kic->kc", open_axis.basis(r), columns)
        return (points[:, :3] / points[:, 3:] - origin) @ axis

    def solve(s: np.ndarray) -> np.ndarray:
        columns = curves(s)
        table = np.linspace(0.0, 1.0, 4 * len(open_axis.knots) + 1)
        points = np.einsum("ti,kic->ktc", open_axis.basis(table), columns)
        rise = (points[..., :3] / points[..., 3:] - origin) @ axis  # (k, table)
        crossed = rise >= 0.0
        if np.any(crossed[:, 0]) or not np.all(crossed[:, -1]):
            raise GeometryError(
                "expected the wall to cross the floor's plane between its open ends, got a "
                "wall that stays below or above it; make the net taller than its floor"
            )
        i = np.argmax(crossed, axis=1)  # the first sample at or above the plane
        rows = np.arange(len(s))
        lo, hi = table[i - 1], table[i]
        a, b = rise[rows, i - 1], rise[rows, i]
        r = lo + (hi - lo) * (-a) / (b - a)  # the chord's root in the table's bracket
        for _ in range(NEWTON_STEPS):
            value = heights(r, columns)
            slope = (heights(r + 1e-7, columns) - value) / 1e-7
            r = np.clip(r - value / np.where(slope > 0.0, slope, 1.0), lo, hi)
        return r

    size = max(1.0, float(np.abs(form.origins / form.weights[..., None]).max()))
    for _ in range(CUT_REFINEMENTS + 1):
        cut = _cut_axis(spans)
        s = np.linspace(0.0, 1.0, 2 * spans + 1)
        r = solve(s)
        basis = cut.basis(s)
        poles_r = np.linalg.solve(basis.T @ basis, basis.T @ r)
        poles_r[0] = poles_r[-1] = r[0]  # the cut closes on the closed direction
        between = np.linspace(0.0, 1.0, 4 * spans + 1)[1::2]
        stray = float(np.abs(heights(cut.basis(between) @ poles_r, curves(between))).max())
        if stray <= CUT_RELATIVE * size:
            break
        spans *= 2
    greville = np.convolve(cut.flat[1:-1], np.ones(3) / 3.0, mode="valid")
    return np.column_stack([poles_r, greville]), stray


def _cut_axis(spans: int) -> rational.KnotAxis:
    """The clamped uniform cubic knots of a cut's curve in parameter space.

    Parameters
    ----------
    spans : int

    Returns
    -------
    KnotAxis
        Degree 3, ``spans + 3`` poles.
    """
    counts = np.full(spans + 1, 1)
    counts[0] = counts[-1] = 4
    return rational.KnotAxis(3, np.linspace(0.0, 1.0, spans + 1), counts)


def _pcurve_edge(curve2d: Any, geom: Any, where: str) -> Any:
    """An edge on a surface from its curve in the surface's parameters, 3D curve built on it.

    Parameters
    ----------
    curve2d : Geom2d_Curve
        Parametrised on [0, 1].
    geom : Geom_Surface
    where : str

    Returns
    -------
    TopoDS_Edge

    Raises
    ------
    KernelError
        When OCCT cannot make the edge or its 3D curve.
    """
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
    from OCP.BRepLib import BRepLib

    maker = BRepBuilderAPI_MakeEdge(curve2d, geom, 0.0, 1.0)
    if not maker.IsDone():
        raise KernelError(f"OCCT could not make an edge of the floor of {where} ({maker.Error()})")
    edge = maker.Edge()
    if not BRepLib.BuildCurves3d_s(edge, 1e-9):
        raise KernelError(f"OCCT could not build the 3D curve of an edge of the floor of {where}")
    return edge


def _cut_face(
    geom: Any,
    form: RationalNet,
    height: float,
    direction: int,
    origin: np.ndarray,
    axis: np.ndarray,
    where: str,
) -> tuple:
    """The part of a sheet above a plane, bounded by the cut and the sheet's far end.

    The cut is the sheet's own curve ``(r(s), s)`` in its parameters (:func:`_level_curve`);
    the face is the exact surface bounded by it and by the far end's iso-line (ShapeFix adds
    the seam of the closed direction).  No face is split and no Boolean runs.

    Parameters
    ----------
    geom : Geom_BSplineSurface
        The sheet's surface.
    form : RationalNet
    height : float, mm
        The sheet's height along the frames' Z.
    direction : int
        The open direction (0: u, 1: v).
    origin, axis : ndarray, shape (3,)
        A point of the plane and its unit normal (pointing up the wall, to the part kept).
    where : str

    Returns
    -------
    face : TopoDS_Face
    wire : TopoDS_Wire
        The cut, for the floor's planar face.
    stray : float, mm
        Largest distance of the cut from the plane (the fitted curve in parameter space).

    Raises
    ------
    GeometryError
        When the wall does not cross the plane.
    KernelError
        When OCCT cannot build the edges or the face.
    """
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.Geom2d import Geom2d_BSplineCurve, Geom2d_Line
    from OCP.gp import gp_Dir2d, gp_Pnt2d
    from OCP.ShapeFix import ShapeFix_Face

    from dqcad.kernels import brep_occ as occ

    poles, stray = _level_curve(form, height, direction, origin, axis)
    if direction == 1:
        poles = poles[:, ::-1]
    array = occ.collections().Array1_gp_Pnt2d(1, len(poles))
    for i, (a, b) in enumerate(poles, start=1):
        array.SetValue(i, gp_Pnt2d(float(a), float(b)))
    knots = _cut_axis(len(poles) - 3)
    curve = Geom2d_BSplineCurve(
        array, occ._real_array(knots.knots), occ._int_array(knots.multiplicities), 3, False
    )
    if direction == 0:
        far = Geom2d_Line(gp_Pnt2d(1.0, 0.0), gp_Dir2d(0.0, 1.0))
    else:
        far = Geom2d_Line(gp_Pnt2d(0.0, 1.0), gp_Dir2d(1.0, 0.0))
    cut = occ.wire_of_edges([_pcurve_edge(curve, geom, where)])
    maker = BRepBuilderAPI_MakeFace(geom, cut, True)
    maker.Add(occ.wire_of_edges([_pcurve_edge(far, geom, where)]))
    if not maker.IsDone():
        raise KernelError(f"OCCT could not bound a wall of {where} by its floor ({maker.Error()})")
    fixer = ShapeFix_Face(maker.Face())
    fixer.FixOrientation()
    fixer.FixMissingSeam()
    fixer.Perform()
    return fixer.Face(), cut, stray


def _start_plane(form: RationalNet, direction: int, heights: tuple[float, float]) -> tuple:
    """Centre, axis into the tube, and the start rings of both sheets.

    Parameters
    ----------
    form : RationalNet
    direction : int
        The open direction (0: u, 1: v).
    heights : (float, float), mm
        The sheets' heights along the frames' Z.

    Returns
    -------
    centre : ndarray (3,)
    axis : ndarray (3,)
        Unit normal of the outside start ring's best-fit plane, pointing up the tube.
    rings : list of two ndarray (k, 3)
        The start rings of the two sheets.
    """
    ring = np.linspace(0.0, 1.0, RING_SAMPLES, endpoint=False)
    start, near = np.array([0.0]), np.array([0.02])

    def points(height: float) -> np.ndarray:
        t = np.concatenate([start, near])
        grid = form.evaluate(t, ring, height) if direction == 0 else form.evaluate(ring, t, height)
        return grid if direction == 0 else grid.transpose(1, 0, 2)  # (start/near, ring, 3)

    first = points(heights[0])
    rings = [first[0], points(heights[1])[0]]
    centre = rings[0].mean(axis=0)
    axis = np.linalg.svd(rings[0] - centre)[2][2]
    if float(np.dot(first[1].mean(axis=0) - centre, axis)) < 0.0:
        axis = -axis
    return centre, axis, rings


def _has_c0_knots(axis: rational.KnotAxis) -> bool:
    """True when a knot inside the face has multiplicity >= degree (a C0 or worse joint).

    Parameters
    ----------
    axis : KnotAxis

    Returns
    -------
    bool
    """
    inner = axis.multiplicities if axis.periodic else axis.multiplicities[1:-1]
    return bool(np.any(inner >= axis.degree))


def exact_thicken(body: Any, where: str = "the thickened net") -> ExactSolid | None:
    """The exact B-rep of a LERP FrameNet thickened along its frames' Z, or None.

    Exact when the net is a LERP FrameNet thickened with ``along="z"`` and sampled with the
    net's own closedness: both sheets are rational faces of bidegree ``(2 n_u, 2 n_v)``
    (``(3 n_u, 3 n_v)`` when the thickness is the net's blended ``"thickness"`` attribute),
    the walls ruled between their boundary curves, a vase's floor planar.

    Parameters
    ----------
    body : Thicken
    where : str
        What to name in errors.

    Returns
    -------
    ExactSolid or None

    Raises
    ------
    GeometryError
        A vase whose start ring is not planar (within :data:`FLATNESS_SHARE` of the thickness)
        or whose wall does not rise through the floor, or faces that do not close into one
        valid solid (naming the node and the fix).
    """
    from dqcad.kernels import brep_occ as occ
    from dqcad.kernels.brep_build import SEWING_RELATIVE

    net = getattr(body, "frame_net", None)
    if net is None or getattr(body, "along", "normal") != "z":
        return None
    closed = tuple(bool(c) for c in body.wraps)
    if closed != tuple(bool(c) for c in net.closed):
        return None  # an open net whose ends meet: the fitted path joins them
    a, b = {"both": (0.5, 0.5), "out": (1.0, 0.0), "in": (0.0, 1.0)}[body.side]
    thickness = float(body.thickness)
    # A varying wall: the heights are multiples of the net's blended thickness.
    scale = "thickness" if body.varying else None
    base = 1.0 if body.varying else thickness
    heights = (a * base, -b * base)
    form = rational_net(net, max(abs(h) for h in heights), scale)
    if form is None or _has_c0_knots(form.u) or _has_c0_knots(form.v):
        # A degree-1 direction makes C0 knots inside the sheets: left to the fitted path.
        return None
    check_sheets(body)
    sheets = [form.sheet(h) for h in heights]
    size = max(1.0, max(float(np.abs(p).max()) for p, _ in sheets))
    geoms = [occ.rational_surface(p, w, form.u, form.v) for p, w in sheets]
    faces = [occ.face_of_surface(g) for g in geoms]
    walls = []
    for direction in (0, 1):
        if not closed[direction]:
            ends = (0.0, 1.0)[1 if body.bottom else 0 :]
            walls += [
                occ.ruled_face(_iso(geoms[0], direction, e), _iso(geoms[1], direction, e))
                for e in ends
            ]
    poles = 2 * form.weights.size
    stray = 0.0
    if body.bottom:
        faces, stray = _floor(faces, geoms, form, closed, heights, thickness, size, where)
    try:
        if walls:
            shape = occ.sew_solid([faces + walls], SEWING_RELATIVE * size, where)
        else:
            shape = occ.sew_solid([[faces[0]], [faces[1]]], SEWING_RELATIVE * size, where)
    except (GeometryError, KernelError) as error:
        raise type(error)(
            f"{error}; the exact faces of {where} (thicken along='z' of a LERP FrameNet) did not "
            "close into one valid solid: use along='normal' for fitted sheets, or a thinner "
            "wall"
        ) from None
    count = len(occ.subshapes(shape, "face"))
    return ExactSolid(shape, count, max(form.residual, stray), poles)


#: Uniform samples per control frame (in each direction) of the grid on which the exact sheets
#: are checked for folds and for far parts of the wall running into each other.
CHECK_PER_CONTROL: int = 4


def check_sheets(body: Any) -> None:
    """Run a thickened FrameNet's fold and overlap checks on a uniform grid of the net.

    The mesh checks its own adaptive samples; the B-rep does not sample for the mesh, so the
    same checks (:meth:`Thicken.section_grid`) run on :data:`CHECK_PER_CONTROL` samples per
    control frame in each direction.

    Parameters
    ----------
    body : Thicken
        A thickened FrameNet.

    Raises
    ------
    GeometryError
        As :func:`dqcad.thicken` describes (folds, overlaps, no area).
    """
    net = body.frame_net
    counts = [
        CHECK_PER_CONTROL * count + (0 if closed else 1)
        for count, closed in zip(net.shape, net.closed, strict=True)
    ]
    body.section_grid(samples=(counts[0], counts[1]))


def _floor(faces, geoms, form, closed, heights, thickness, size, where) -> tuple[list, float]:
    """The sheets trimmed to a vase's floor and the floor's two planar faces.

    The floor's bottom plane goes through the highest point of the outside start ring (just
    above it, by :data:`CUT_MARGIN_SHARE` of the thickness, when the ring is not planar), its
    top plane ``thickness`` higher; each sheet is cut by its plane and bounded by that cut
    (an outside start ring already in its plane is the floor's edge as it is).

    Parameters
    ----------
    faces, geoms : list of two
        The sheets' faces and surfaces.
    form : RationalNet
    closed : (bool, bool)
    heights : (float, float), mm
        The sheets' heights along the frames' Z.
    thickness : float, mm
    size : float, mm
    where : str

    Returns
    -------
    faces : list of four TopoDS_Face
        Outside sheet, inside sheet, bottom, top of the floor.
    stray : float, mm
        Largest distance of a cut from its plane, or the margin when there is one.

    Raises
    ------
    GeometryError
        A start ring out of plane by more than :data:`FLATNESS_SHARE` of the thickness.
    """
    from dqcad.kernels import brep_occ as occ

    direction = 0 if not closed[0] else 1
    centre, axis, rings = _start_plane(form, direction, heights)
    radii = [float(np.linalg.norm(r - centre, axis=1).mean()) for r in rings]
    outside, inside = (0, 1) if radii[0] >= radii[1] else (1, 0)
    levels = (rings[outside] - centre) @ axis
    flat = float(np.ptp(levels))
    limit = FLATNESS_SHARE * thickness
    if flat > limit:
        raise GeometryError(
            f"expected a planar rim at the open start of {where} for its floor, got one "
            f"{flat:.3g} mm out of plane (at most {limit:.3g} mm, {FLATNESS_SHARE:g} of the "
            "thickness); start the net on a plane, or use bottom=False"
        )
    stray = 0.0
    margin = 0.0 if flat <= 1e-9 * size else CUT_MARGIN_SHARE * thickness
    bottom = centre + (float(levels.max()) + margin) * axis
    if flat <= 1e-9 * size:
        outer = faces[outside]
        start = _iso(geoms[outside], direction, 0.0)
        outer_wire = occ.wire_of_edges([occ.edge_of_curve(start)])
    else:
        outer, outer_wire, stray = _cut_face(
            geoms[outside], form, heights[outside], direction, bottom, axis, where
        )
    top = bottom + thickness * axis
    inner, inner_wire, stray_in = _cut_face(
        geoms[inside], form, heights[inside], direction, top, axis, where
    )
    floors = [occ.planar_face(bottom, axis, outer_wire), occ.planar_face(top, axis, inner_wire)]
    return [outer, inner, *floors], max(stray, stray_in, margin)
