"""Least-squares B-spline fitting of exact point grids, in numpy, for the B-rep kernel."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dqcad.curves import bspline_basis
from dqcad.errors import GeometryError, InputError

#: Degree of the fitted B-spline faces in both directions (cubic: C2, and what every CAD system
#: reads without conversion).
FIT_DEGREE: int = 3

#: Share of the tolerance given to the fit across the profile; the rest goes along the path.
#: The two errors add up at most, because B-spline values are convex combinations of poles.
PROFILE_SHARE: float = 0.5


@dataclass(frozen=True)
class SplineAxis:
    """One parameter direction of a tensor-product B-spline.

    Attributes
    ----------
    degree : int
    knots : ndarray, shape (r,)
        Distinct knots, increasing, from 0 to 1.
    multiplicities : ndarray of int, shape (r,)
        Clamped: ``degree + 1`` at both ends, 1 inside.  Periodic: all 1.
    periodic : bool
    """

    degree: int
    knots: np.ndarray
    multiplicities: np.ndarray
    periodic: bool

    @property
    def pole_count(self) -> int:
        """Number of distinct poles (for a periodic axis the wrapped ones are not repeated)."""
        total = int(self.multiplicities.sum())
        if self.periodic:
            return total - int(self.multiplicities[-1])
        return total - self.degree - 1

    def flat_knots(self) -> np.ndarray:
        """Return the full knot vector (multiplicities expanded, periodic ones unwrapped).

        Returns
        -------
        ndarray
            Clamped: the knots repeated by their multiplicities, ``pole_count + degree + 1``
            of them. Periodic: the distinct knots of [0, 1) with the last ``degree`` of them
            shifted by -1 before and the first ``degree + 1`` shifted by +1 after,
            ``pole_count + 2 degree + 1`` of them.
        """
        if not self.periodic:
            return np.repeat(self.knots, self.multiplicities)
        p = self.degree
        inner = self.knots[:-1]
        m = inner.size
        extended = np.concatenate([inner[m - p :] - 1.0, inner, inner[: p + 1] + 1.0])
        return extended

    def basis(self, x: np.ndarray) -> np.ndarray:
        """Return the basis matrix, shape (len(x), pole_count), for parameters x in [0, 1].

        Parameters
        ----------
        x : array_like, shape (k,)
            Parameters in [0, 1].

        Returns
        -------
        ndarray, shape (k, pole_count)
            Row ``i`` holds the basis functions at ``x[i]`` (a periodic axis folds the wrapped
            functions onto their poles).
        """
        flat = self.flat_knots()
        raw = bspline_basis(flat, self.degree, np.asarray(x, dtype=float))
        if not self.periodic:
            return raw
        m = self.pole_count
        folded = np.zeros((raw.shape[0], m))
        columns = np.arange(raw.shape[1]) % m
        np.add.at(folded.T, columns, raw.T)
        return folded


@dataclass(frozen=True)
class SplineSurface:
    """A fitted tensor-product B-spline surface.

    Attributes
    ----------
    poles : ndarray, shape (mu, mv, 3)
        Poles; the first index runs across the profile (u), the second along the path (v).
    u, v : SplineAxis
    max_error : float
        Largest distance from the fitted surface to the input points, in mm.
    u_data, v_data : ndarray, shapes (n,), (k,)
        Parameters of the input points across the profile and along the path.
    """

    poles: np.ndarray
    u: SplineAxis
    v: SplineAxis
    max_error: float
    u_data: np.ndarray | None = None
    v_data: np.ndarray | None = None

    def evaluate(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Return surface points on the grid ``u x v``, shape (len(v), len(u), 3).

        Parameters
        ----------
        u : array_like, shape (ku,)
            Parameters in [0, 1] along the first axis.
        v : array_like, shape (kv,)
            Parameters in [0, 1] along the second axis.

        Returns
        -------
        ndarray, shape (kv, ku, 3), mm
        """
        bu = self.u.basis(u)
        bv = self.v.basis(v)
        # Contract one direction at a time (two matrix products): a three-operand einsum
        # loops over every (v, u, i, j) at once, minutes for the dense grids of the B-rep check.
        mu, mv, _ = self.poles.shape
        across = (bu @ self.poles.reshape(mu, mv * 3)).reshape(len(bu), mv, 3)
        along = bv @ across.transpose(1, 0, 2).reshape(mv, len(bu) * 3)
        return along.reshape(len(bv), len(bu), 3)


def chord_parameters(points: np.ndarray, periodic: bool) -> np.ndarray:
    """Return normalised chord-length parameters of point rows, averaged over the rows.

    Parameters
    ----------
    points : ndarray, shape (r, n, 3)
        ``r`` rows of ``n`` corresponding points.
    periodic : bool
        When true the rows are closed loops (the last point joins the first) and the
        parameters cover [0, 1).

    Returns
    -------
    ndarray, shape (n,)
    """
    closed = np.concatenate([points, points[:, :1]], axis=1) if periodic else points
    steps = np.linalg.norm(np.diff(closed, axis=1), axis=2)
    lengths = steps.sum(axis=1, keepdims=True)
    if np.any(lengths <= 0.0):
        raise GeometryError(
            f"expected rows of distinct points to fit a surface, got a row of length 0 "
            f"(row {int(np.argmin(lengths))} of {points.shape[0]})"
        )
    cumulative = np.concatenate([np.zeros((points.shape[0], 1)), np.cumsum(steps, axis=1)], axis=1)
    mean = (cumulative / lengths).mean(axis=0)
    mean = mean / mean[-1]
    if np.any(np.diff(mean) <= 0.0):
        raise GeometryError(
            "expected distinct consecutive points along each row, got repeated ones"
        )
    return mean[:-1] if periodic else mean


def make_axis(params: np.ndarray, poles: int, degree: int, periodic: bool) -> SplineAxis:
    """Return a knot layout for ``poles`` poles that puts data in every span.

    Knots follow the quantiles of the data parameters (Piegl and Tiller, The NURBS Book,
    eq. 9.69), so spans are short where the input sampling is dense, which is where the
    exact surface bends.

    Parameters
    ----------
    params : ndarray, shape (n,)
        Increasing data parameters in [0, 1] (in [0, 1) when periodic).
    poles : int
        Number of poles.
    degree : int
    periodic : bool

    Returns
    -------
    SplineAxis
    """
    n = params.size
    if periodic:
        # Data on [0, 1) wraps; the knots are quantiles of the data parameters.
        positions = np.arange(poles) * n / poles
        inner = np.interp(positions, np.arange(n), params)
        inner[0] = 0.0
        knots = np.append(inner, 1.0)
        return SplineAxis(degree, knots, np.ones(knots.size, dtype=np.int64), True)
    spans = poles - degree
    positions = np.arange(1, spans) * (n - 1) / spans
    inner = np.interp(positions, np.arange(n), params)
    knots = np.concatenate([[0.0], inner, [1.0]])
    mults = np.ones(knots.size, dtype=np.int64)
    mults[0] = mults[-1] = degree + 1
    return SplineAxis(degree, knots, mults, False)


def _least_squares(basis: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Least-squares solution of ``basis @ x = rhs`` by the normal equations (Cholesky).

    A B-spline basis with data in every span is well conditioned, so squaring its condition
    number costs little accuracy, and ``basis.T @ basis`` is small and banded: this is many
    times faster than an SVD of the tall basis for the wide right-hand sides of a surface fit.
    A rank-deficient basis falls back to the SVD.
    """
    if basis.shape[1] == 0:
        return np.zeros((0, rhs.shape[1]))
    normal = basis.T @ basis
    try:
        factor = np.linalg.cholesky(normal)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(basis, rhs, rcond=None)[0]
    if np.diag(factor).min() <= 1e-7 * np.diag(factor).max():
        return np.linalg.lstsq(basis, rhs, rcond=None)[0]
    y = np.linalg.solve(factor, basis.T @ rhs)
    return np.linalg.solve(factor.T, y)


def fit_rows(
    rows: np.ndarray, params: np.ndarray, axis: SplineAxis
) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares fit of every row with one spline axis; clamped ends interpolate.

    Parameters
    ----------
    rows : ndarray, shape (r, n, c)
    params : ndarray, shape (n,)
    axis : SplineAxis

    Returns
    -------
    poles : ndarray, shape (r, m, c)
    error : ndarray, shape (r, n)
        Distance from each fitted value to its data point.
    """
    basis = axis.basis(params)
    r, n, c = rows.shape
    rhs = np.moveaxis(rows, 1, 0).reshape(n, r * c)
    if axis.periodic:
        solution = _least_squares(basis, rhs)
    else:
        # Fixing the end poles to the end points keeps boundary curves exact: the corner
        # columns that neighbouring faces share, and the end sections that bound the caps.
        ends = np.stack([rhs[0], rhs[-1]])
        inner_rhs = rhs - basis[:, [0, -1]] @ ends
        inner = _least_squares(basis[:, 1:-1], inner_rhs)
        solution = np.concatenate([ends[:1], inner, ends[1:]])
    poles = np.moveaxis(solution.reshape(-1, r, c), 0, 1)
    fitted = np.einsum("nm,rmc->rnc", basis, poles)
    return poles, np.linalg.norm(fitted - rows, axis=2)


def fit_direction(
    rows: np.ndarray, params: np.ndarray, periodic: bool, tolerance: float, degree: int
) -> tuple[np.ndarray, SplineAxis, float]:
    """Fit rows with the fewest poles (from a growing sequence) that meet the tolerance.

    Degree 1 with two poles is tried first, so straight profile edges and straight paths
    become exactly ruled faces.

    Returns
    -------
    poles : ndarray, shape (r, m, 3)
    axis : SplineAxis
    error : float
        Largest distance from the fitted rows to the data.
    """
    n = params.size
    if not periodic:
        axis = make_axis(params, 2, 1, False)
        poles, error = fit_rows(rows, params, axis)
        if error.max() <= tolerance:
            return poles, axis, float(error.max())
    deg = min(degree, n - 1) if not periodic else min(degree, n - 1)
    if deg < 1 or (periodic and n < 3):
        raise GeometryError(
            f"expected at least {3 if periodic else 2} points along a face direction, got {n}"
        )
    limit = n
    count = max(deg + 1, 4 if periodic else deg + 1)
    count = min(count, limit)
    while True:
        axis = make_axis(params, count, deg, periodic)
        poles, error = fit_rows(rows, params, axis)
        worst = float(error.max())
        if worst <= tolerance or count >= limit:
            return poles, axis, worst
        # Grow geometrically (the cost of a fit is tiny next to the file size it saves) but
        # in proportion to how far off the fit is: a cubic's error falls like count**-4.
        factor = (
            2.0 if tolerance <= 0.0 else min(2.0, max(1.15, (worst / tolerance) ** 0.25 * 1.05))
        )
        count = min(limit, max(count + 1, int(np.ceil(count * factor))))


def _v_parameters(grids: list[np.ndarray], periodic_v: bool, v_params) -> np.ndarray:
    """Return the path parameters shared by every face of one solid."""
    if v_params is None:
        centroids = np.concatenate(grids, axis=1).mean(axis=1)
        if np.ptp(centroids, axis=0).max() <= 0.0:
            centroids = grids[0][:, 0]
        return chord_parameters(centroids[None], periodic_v)
    v_params = np.asarray(v_params, dtype=float)
    if v_params.shape != (grids[0].shape[0],) or np.any(np.diff(v_params) <= 0.0):
        raise InputError(
            f"expected {grids[0].shape[0]} increasing path parameters, got shape {v_params.shape}"
        )
    span = 1.0 if periodic_v else v_params[-1] - v_params[0]
    return (v_params - v_params[0]) / span


def _check_u(u: np.ndarray, n: int, periodic: bool) -> np.ndarray:
    u = np.asarray(u, dtype=float)
    if u.shape != (n,) or not np.all(np.isfinite(u)) or np.any(np.diff(u) <= 0.0):
        raise InputError(f"expected {n} increasing profile parameters, got shape {u.shape}")
    if u[0] < 0.0 or u[-1] > 1.0 or (periodic and u[-1] >= 1.0):
        raise InputError(f"expected profile parameters in [0, 1], got [{u[0]:g}, {u[-1]:g}]")
    return u


def check_grid(grid: np.ndarray, periodic_u: bool, periodic_v: bool, where: str) -> np.ndarray:
    """Return the grid as float64 (k, n, 3), or raise naming ``where``.

    Parameters
    ----------
    grid : array_like, shape (k, n, 3)
        ``k`` sections of ``n`` points, mm.
    periodic_u, periodic_v : bool
        Whether the points (u) or the sections (v) close on themselves; a periodic direction
        needs one more.
    where : str
        What the grid belongs to, for messages.

    Returns
    -------
    ndarray, shape (k, n, 3), float64

    Raises
    ------
    InputError
        For another shape, NaN/inf, or fewer than 2 (3 when periodic) sections or points.
    """
    grid = np.asarray(grid, dtype=float)
    if grid.ndim != 3 or grid.shape[2] != 3:
        raise InputError(
            f"expected a point grid with shape (k, n, 3) for {where}, got {grid.shape}"
        )
    if not np.all(np.isfinite(grid)):
        raise InputError(f"expected finite grid points for {where}, got NaN or inf")
    k, n, _ = grid.shape
    if k < 2 + periodic_v or n < 2 + periodic_u:
        raise InputError(
            f"expected at least {2 + periodic_v} sections of {2 + periodic_u} points for {where}, "
            f"got {k} x {n}"
        )
    return grid


def fit_faces(
    grids: list[np.ndarray],
    periodic_u: list[bool],
    tolerance: float,
    periodic_v: bool = False,
    degree: int = FIT_DEGREE,
    v_params: np.ndarray | None = None,
    u_params: list[np.ndarray | None] | None = None,
    ruled: bool = False,
) -> list[SplineSurface]:
    """Fit one B-spline surface per grid, all sharing one layout along the path.

    Sharing the path direction (same parameters, knots and pole count) makes the boundary
    curves of neighbouring faces identical wherever their grids share a column, so the faces
    sew without gaps.

    Parameters
    ----------
    grids : list of ndarray, each shape (k, n_i, 3)
        ``k`` sections along the path (the same for every grid), ``n_i`` points across one
        profile edge.  A periodic direction lists each point once.
    periodic_u : list of bool
        Per grid, whether its profile edge is a closed loop.
    tolerance : float
        Largest allowed distance from each surface to its grid points, in mm.
    periodic_v : bool
        Whether the path is a closed loop.
    degree : int
        Spline degree (straight directions drop to 1).
    v_params : ndarray, shape (k,), optional
        Path parameters of the sections; chord length of the section centroids by default.
    u_params : list of (ndarray of shape (n_i,) or None), optional
        Per grid, the parameters of its points across the profile edge (in [0, 1], or [0, 1)
        when periodic), e.g. the profile edges' own parameters; chord length by default.
    ruled : bool
        Interpolate the sections with straight lines (degree 1 along the path, a knot at
        every section), for lofts that are ruled between their frames.

    Returns
    -------
    list of SplineSurface
    """
    grids = [
        check_grid(g, p, periodic_v, f"face {i}")
        for i, (g, p) in enumerate(zip(grids, periodic_u, strict=True))
    ]
    if len({g.shape[0] for g in grids}) != 1:
        raise InputError(
            f"expected the same number of sections for every face, got "
            f"{[g.shape[0] for g in grids]}"
        )
    v = _v_parameters(grids, periodic_v, v_params)
    profile_tol = tolerance * PROFILE_SHARE
    stage = []
    worst_u = 0.0
    given = u_params if u_params is not None else [None] * len(grids)
    for grid, periodic, u in zip(grids, periodic_u, given, strict=True):
        if u is None:
            u = chord_parameters(grid, periodic)
        else:
            u = _check_u(u, grid.shape[1], periodic)
        q, axis, error = fit_direction(grid, u, periodic, profile_tol, degree)
        stage.append((u, q, axis))
        worst_u = max(worst_u, error)
    columns = np.concatenate([np.moveaxis(q, 1, 0) for _, q, _ in stage], axis=0)
    path_tol = max(tolerance - worst_u, tolerance * 0.05)
    if ruled:
        poles, v_axis, _ = fit_direction(columns, v, periodic_v, 0.0, 1)
    else:
        poles, v_axis, _ = fit_direction(columns, v, periodic_v, path_tol, degree)
    surfaces, start = [], 0
    for grid, (u, q, axis) in zip(grids, stage, strict=True):
        count = q.shape[1]
        face_poles = poles[start : start + count]
        start += count
        surface = SplineSurface(face_poles, axis, v_axis, 0.0)
        error = float(np.linalg.norm(surface.evaluate(u, v) - grid, axis=2).max())
        surfaces.append(SplineSurface(face_poles, axis, v_axis, error, u, v))
    return surfaces


def fit_surface(
    grid: np.ndarray,
    tolerance: float,
    periodic_u: bool = False,
    periodic_v: bool = False,
    degree: int = FIT_DEGREE,
    v_params: np.ndarray | None = None,
) -> SplineSurface:
    """Fit one B-spline surface to a grid of exact points.

    Parameters
    ----------
    grid : ndarray, shape (k, n, 3)
        ``k`` sections along the path, ``n`` points across one profile edge.  A periodic
        direction lists each point once (the first is not repeated at the end).
    tolerance : float
        Largest allowed distance from the surface to any grid point, in mm.
    periodic_u, periodic_v : bool
        Whether the profile edge (u) or the path (v) is a closed loop.
    degree : int
        Spline degree in both directions (straight directions drop to 1).
    v_params : ndarray, shape (k,), optional
        Parameters of the sections along the path; chord length of the section centroids
        by default.

    Returns
    -------
    SplineSurface

    Raises
    ------
    InputError
        For a grid of the wrong shape or with non-finite values.
    GeometryError
        For degenerate rows (repeated points, zero length).
    """
    return fit_faces([grid], [periodic_u], tolerance, periodic_v, degree, v_params)[0]
