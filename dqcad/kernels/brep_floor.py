"""The B-rep of a vase: a thickened tube with a floor, one shell sewn from its faces.

The floor is built from the faces it closes, with no Boolean: the outside sheet starts on the
floor's bottom plane, the inside sheet on its top plane (``thickness`` higher), and two planar
faces bounded by those sheets' own start curves close them.  Sheets whose start ring is not in
that plane are trimmed to it: each is re-fitted from points of the fitted sheet taken from the
plane upwards, so its start curve lies in the plane (a least-squares B-spline reproduces the
constant height of the start row exactly).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.errors import GeometryError
from dqcad.kernels.brep_fit import SplineSurface, fit_faces

#: How far (a share of the floor thickness) the outside start ring may leave its plane; the
#: floor's bottom plane is put through its highest point and the sheet trimmed to it.
FLATNESS_SHARE: float = 0.1

#: Evaluations per column of a fitted sheet when looking for its crossing with a floor plane.
COLUMN_SAMPLES: int = 512


@dataclass(frozen=True)
class FloorSolid:
    """The sewn vase and what was measured while building it.

    Attributes
    ----------
    shape : TopoDS_Solid
    deviation : float
        Largest distance (mm) between the fitted sheets and the exact points they were fitted
        to (the trimmed sheets: to the untrimmed fit, added).
    """

    shape: Any
    deviation: float


def _column_points(surface: SplineSurface, u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Points (len(u), len(w), 3) of a fitted sheet along its columns u, at ``w`` along them."""
    across = np.einsum("um,mvk->uvk", surface.u.basis(u), surface.poles)  # (U, mv, 3)
    return np.einsum("wv,uvk->uwk", surface.v.basis(w), across)


def _trim(
    surface: SplineSurface, origin: np.ndarray, axis: np.ndarray, height: float, tol: float
) -> SplineSurface:
    """Re-fit a sheet (periodic across, open along) from the plane ``height`` upwards."""
    mu, mv, _ = surface.poles.shape
    columns = max(4 * mu, 64)
    u = np.arange(columns) / columns
    w = np.linspace(0.0, 1.0, COLUMN_SAMPLES)
    heights = (_column_points(surface, u, w) - origin) @ axis  # (U, W)
    start = np.empty(columns)
    for j, column in enumerate(heights):
        above = np.flatnonzero(column >= height)
        if len(above) == 0 or np.any(np.diff(column[: above[0] + 2]) <= 0.0):
            raise GeometryError(
                "expected the wall of the vase to rise steadily from its open start through "
                f"the floor (height {height:.4g} mm above the start), got a wall that does not "
                "(it turns back or stays below the floor); make the wall rise at its start or "
                "use bottom=False"
            )
        i = int(above[0])
        if i == 0:
            start[j] = 0.0
            continue
        a, b = column[i - 1], column[i]
        start[j] = w[i - 1] + (height - a) / (b - a) * (w[i] - w[i - 1])
    rows = max(4 * mv, 16)
    s = np.linspace(0.0, 1.0, rows)
    grid = np.empty((rows, columns, 3))
    for j in range(columns):
        params = start[j] + (1.0 - start[j]) * s
        grid[:, j] = _column_points(surface, u[j : j + 1], params)[0]
    # The crossing found on a polyline of the column: put it exactly on the plane.
    grid[0] -= np.outer((grid[0] - origin) @ axis - height, axis)
    return fit_faces([grid], [True], tol, v_params=s, u_params=[u])[0]


def floor_solid(
    sheets: list[SplineSurface], thickness: float, tol: float, where: str = "the vase"
) -> FloorSolid:
    """Sew a thickened tube with a floor at its open start (fit-v = 0) into one solid.

    Parameters
    ----------
    sheets : list of two SplineSurface
        The two offset sheets, periodic across (u) and open along the tube (v), fitted within
        ``tol / 2``.
    thickness : float
        Floor thickness, mm.
    tol : float
        The B-rep tolerance, mm; the trimmed sheets are re-fitted within half of it.
    where : str
        What to name in errors.

    Raises
    ------
    GeometryError
        When the start rings are not a tube's (no plane to stand on) or a wall does not rise.
    """
    from dqcad.kernels import brep_occ as occ
    from dqcad.kernels.brep_build import SEWING_RELATIVE

    u = np.linspace(0.0, 1.0, 256, endpoint=False)
    rings = [s.evaluate(u, np.array([0.0, 0.02])) for s in sheets]
    centre = rings[0][0].mean(axis=0)
    axis = np.linalg.svd(rings[0][0] - centre)[2][2]
    if float(np.dot(rings[0][1].mean(axis=0) - centre, axis)) < 0.0:
        axis = -axis
    radii = [float(np.linalg.norm(r[0] - centre, axis=1).mean()) for r in rings]
    outside, inside = (0, 1) if radii[0] >= radii[1] else (1, 0)
    bottom = float(((rings[outside][0] - centre) @ axis).max())
    top = bottom + float(thickness)
    size = max(1.0, float(np.abs(np.concatenate([s.poles.reshape(-1, 3) for s in sheets])).max()))
    flat = float(np.ptp((rings[outside][0] - centre) @ axis))
    limit = max(tol, FLATNESS_SHARE * float(thickness))
    if flat > limit:
        raise GeometryError(
            f"expected a planar rim at the open start of {where} for its floor, got one "
            f"{flat:.3g} mm out of plane (at most {limit:.3g} mm: the B-rep tolerance or "
            f"{FLATNESS_SHARE:g} of the thickness); start the net on a plane, or use bottom=False"
        )
    outer = sheets[outside]
    if flat > 1e-9 * size:
        outer = _trim(outer, centre, axis, bottom, tol / 2.0)
    inner = _trim(sheets[inside], centre, axis, top, tol / 2.0)
    geoms = [occ.bspline_surface(s) for s in (outer, inner)]
    faces = [occ.face_of_surface(g) for g in geoms]
    rim = occ.ruled_face(geoms[0].VIso(1.0), geoms[1].VIso(1.0))
    floors = []
    for geom, height in ((geoms[0], bottom), (geoms[1], top)):
        wire = occ.wire_of_edges([occ.edge_of_curve(geom.VIso(0.0))])
        floors.append(occ.planar_face(centre + height * axis, axis, wire))
    shape = occ.sew_solid([faces + [rim] + floors], SEWING_RELATIVE * size, where)
    deviation = max(s.max_error for s in sheets) + max(outer.max_error, inner.max_error)
    return FloorSolid(shape, deviation)
