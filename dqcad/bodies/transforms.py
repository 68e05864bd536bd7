"""Non-rigid placements of a body: mirror images and scaled copies (nodes of the Body tree)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dqcad.bodies.tree import Body, _set, frozen_array
from dqcad.dsl.frames import check_vector
from dqcad.errors import InputError

__all__ = ["Mirrored", "Scaled", "mirror_matrix"]


def mirror_matrix(normal: Any) -> np.ndarray:
    """The (4, 4) reflection in the plane through the origin with ``normal``: I - 2 n n^T.

    Parameters
    ----------
    normal : array_like, shape (3,)
        Any non-zero length.

    Returns
    -------
    ndarray, shape (4, 4)

    Raises
    ------
    InputError
        A zero, non-finite or malformed normal.
    """
    n = check_vector(normal, "the mirror normal")
    length = float(np.linalg.norm(n))
    if not length > 1e-12:
        raise InputError(f"expected a non-zero mirror normal, got {normal!r}")
    n = n / length
    m = np.eye(4)
    m[:3, :3] -= 2.0 * np.outer(n, n)
    return m


@dataclass(frozen=True, eq=False)
class Mirrored(Body):
    """``child`` reflected in the plane through the origin with unit ``normal`` (3,).

    Both kernels keep the solid outward: the mesh kernel flips the triangles' winding, the
    B-rep kernel mirrors with ``gp_Trsf.SetMirror``.

    Parameters
    ----------
    child : Body
    normal : array_like, shape (3,)
        Normalised and stored read-only.

    Raises
    ------
    InputError
        A child that is not a Body, or a zero or malformed normal.
    """

    child: Body
    normal: np.ndarray

    def __post_init__(self) -> None:
        if not isinstance(self.child, Body):
            raise InputError(f"expected a Body to mirror, got {type(self.child).__name__}")
        n = check_vector(self.normal, "the mirror normal")
        length = float(np.linalg.norm(n))
        if not length > 1e-12:
            raise InputError(f"expected a non-zero mirror normal, got {self.normal!r}")
        _set(self, "normal", frozen_array(n / length))

    @property
    def children(self) -> tuple[Body, ...]:  # type: ignore[override]
        """``(child,)``."""
        return (self.child,)

    @property
    def matrix(self) -> np.ndarray:
        """The (4, 4) reflection."""
        return mirror_matrix(self.normal)


@dataclass(frozen=True, eq=False)
class Scaled(Body):
    """``child`` scaled about the origin by positive ``factors`` (sx, sy, sz).

    Parameters
    ----------
    child : Body
    factors : array_like, shape (3,)
        Positive factors along x, y, z.

    Raises
    ------
    InputError
        A child that is not a Body, or a factor that is not positive and finite.
    """

    child: Body
    factors: np.ndarray

    def __post_init__(self) -> None:
        if not isinstance(self.child, Body):
            raise InputError(f"expected a Body to scale, got {type(self.child).__name__}")
        f = check_vector(self.factors, "the scale factors")
        if not (f > 0).all():
            raise InputError(
                f"expected positive scale factors, got {f.tolist()}; use Body.mirrored(normal) "
                "for a mirror image"
            )
        _set(self, "factors", frozen_array(f))

    @property
    def children(self) -> tuple[Body, ...]:  # type: ignore[override]
        """``(child,)``."""
        return (self.child,)

    @property
    def uniform(self) -> bool:
        """True when the three factors are equal (a similarity)."""
        return bool(np.ptp(self.factors) <= 1e-12 * float(self.factors.max()))


def scale_factors(s: Any) -> np.ndarray:
    """``s`` (one factor or three) as (3,) factors, checked positive and finite.

    Parameters
    ----------
    s : float or array_like, shape (3,)

    Returns
    -------
    ndarray, shape (3,)

    Raises
    ------
    InputError
        A value that is not a finite number (or three of them).
    """
    if np.ndim(s) == 0:
        try:
            v = float(s)
        except (TypeError, ValueError):
            raise InputError(f"expected a scale factor or (sx, sy, sz), got {s!r}") from None
        if not math.isfinite(v):
            raise InputError(f"expected a finite scale factor, got {s!r}")
        return np.full(3, v)
    return check_vector(s, "the scale factors")
