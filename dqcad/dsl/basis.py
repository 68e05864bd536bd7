"""Scalar basis matrices (Bernstein, B-spline) for per-control-point attributes."""

from __future__ import annotations

import math

import numpy as np

from dqcad.curves import bspline_basis, bspline_knots


def bernstein_matrix(n: int, t: np.ndarray) -> np.ndarray:
    """Bernstein basis of degree ``n - 1`` at ``t`` (k,): shape (k, n), rows sum to 1.

    Parameters
    ----------
    n : int
        Number of control points.
    t : ndarray, shape (k,)
        Parameters in [0, 1].

    Returns
    -------
    ndarray, shape (k, n)

    Examples
    --------
    >>> import numpy as np
    >>> from dqcad.dsl.basis import bernstein_matrix
    >>> bernstein_matrix(3, np.array([0.5])).tolist()
    [[0.25, 0.5, 0.25]]
    """
    deg = n - 1
    i = np.arange(n)
    coef = np.array([math.comb(deg, int(j)) for j in i], dtype=float)
    tt = t[:, None]
    return coef * tt**i * (1.0 - tt) ** (deg - i)


def bspline_matrix(
    n: int, degree: int, t: np.ndarray, knots: object = None, closed: bool = False
) -> np.ndarray:
    """B-spline basis at ``t`` (k,) in [0, 1] mapped onto the knot domain: shape (k, n).

    Uses the same knot vectors as :func:`dqcad.bspline_curve` (clamped uniform by default, or
    periodic when ``closed``, whose ``n + degree`` extended functions fold back onto ``n``).

    Parameters
    ----------
    n : int
        Number of control points.
    degree : int
    t : ndarray, shape (k,)
        Parameters in [0, 1] (taken modulo 1 when closed).
    knots : array_like, optional
        As for :func:`dqcad.curves.bspline_knots`.
    closed : bool

    Returns
    -------
    ndarray, shape (k, n)
        Rows sum to 1.

    Raises
    ------
    InputError
        A bad knot vector.
    """
    p = degree
    full = bspline_knots(n, p, knots, closed)
    n_ext = n + p if closed else n
    lo, hi = full[p], full[n_ext]
    u = lo + (np.mod(t, 1.0) if closed else t) * (hi - lo)
    out = bspline_basis(full, p, u)
    if closed:
        folded = out[:, :n].copy()
        folded[:, :p] += out[:, n:]
        return folded
    return out
