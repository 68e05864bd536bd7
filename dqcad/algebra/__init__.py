"""The batch-aware, immutable DualQuaternion value type.

Its array-level kernels live in ``dqcad.algebra._kernels`` and the checks and conversions of
what users pass in ``dqcad.algebra._convert``; ``check_array``, ``check_dual_quaternions``,
``rigid_defect`` and the constants are importable from here.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from dqcad.algebra import _convert
from dqcad.algebra._convert import (
    _broadcast_batch,
    _finite_result,
    _refuse_zero,
    check_array,
    check_dual_quaternions,
    rigid_defect,
)
from dqcad.algebra._kernels import (
    MATRIX_TOLERANCE,
    SERIES_ANGLE,
    SMALL_ANGLE,
    ZERO_NORM,
    _dqconj,
    _dqmul,
    _exp,
    _from_rotation_translation,
    _homogeneous,
    _log,
    _normalize,
    _real_norm,
    _rotation_matrix,
    _same_transforms,
    _translation,
)
from dqcad.errors import InputError

__all__ = ["DualQuaternion", "as_dual_quaternion_array", "check_array", "check_dual_quaternions"]
__all__ += ["rigid_defect"]
__all__ += ["MATRIX_TOLERANCE", "SERIES_ANGLE", "SMALL_ANGLE", "ZERO_NORM"]


def as_dual_quaternion_array(x: Any, name: str = "dual quaternions") -> np.ndarray:
    """Array ``(..., 8)`` of a DualQuaternion, ``(..., 8)`` array or ``(..., 4, 4)`` matrices.

    Parameters
    ----------
    x : DualQuaternion, array_like (..., 8) or array_like (..., 4, 4)
        Transforms in any of dqcad's three forms; matrices must be rigid.
    name : str
        What the values are, for the error message.

    Returns
    -------
    ndarray, shape (..., 8)
        Not normalised (a DualQuaternion's stored values are returned as they are).

    Raises
    ------
    InputError
        Non-numeric input, a wrong shape, NaN/inf, a zero rotation part or a non-rigid matrix.
    """
    return x._data if isinstance(x, DualQuaternion) else _convert.transform_array(x, name)


class DualQuaternion:
    """One or many rigid transforms as dual quaternions, immutable, batch-aware.

    Parameters
    ----------
    data : array_like, shape (..., 8)
        Components ``(w, x, y, z, dw, dx, dy, dz)``, real part first, Hamilton product.  The pose
        ``x -> R x + t`` is ``q_r + eps q_d`` with ``q_d = 1/2 (0, t) q_r``.  Values are stored as
        given (a LERP blend is not unit); every geometric accessor normalises.  Non-finite
        values and a zero real part are errors naming the first offending index.

    Notes
    -----
    ``a * b`` composes like matrices: apply ``b`` first, then ``a``; batch shapes broadcast.
    ``np.asarray(dq)`` returns the ``(..., 8)`` array (read-only).  Indexing, ``len`` and
    iteration act on the leading batch axes.  ``q`` and ``-q`` are the same transform.

    Three conjugates are kept apart: :meth:`quaternion_conjugate` ``(w,-x,-y,-z, dw,-dx,-dy,-dz)``
    (the inverse of a unit value), :meth:`dual_conjugate` ``q_r - eps q_d`` and
    :meth:`combined_conjugate` ``(w,-x,-y,-z, -dw,dx,dy,dz)``, which transforms points:
    ``q (1 + eps p) q_combined`` has dual vector part ``R p + t``.

    References
    ----------
    B. Kenwright, "Dual-Quaternion Surfaces and Curves"; L. Kavan et al., "Geometric Skinning
    with Approximate Dual Quaternion Blending", ACM TOG 2008.
    """

    __slots__ = ("_data",)
    # Opt out of numpy's operators: ``ndarray * dq`` raises instead of silently multiplying
    # component-wise (``np.asarray(dq)`` still gives the array).
    __array_ufunc__ = None

    def __init__(self, data: Any) -> None:
        a = check_dual_quaternions(data)
        a = np.array(a, dtype=float, copy=True)
        a.flags.writeable = False
        self._data = a

    @classmethod
    def _trusted(cls, a: np.ndarray) -> DualQuaternion:
        obj = cls.__new__(cls)
        obj._data = _convert.frozen_result(a)
        return obj

    # ---- constructors ------------------------------------------------------------------------

    @classmethod
    def identity(cls, shape: int | Sequence[int] = ()) -> DualQuaternion:
        """Identity transforms with batch ``shape``.

        Parameters
        ----------
        shape : int or sequence of int
            The batch shape (non-negative ints); ``()`` for one transform.

        Returns
        -------
        DualQuaternion, shape ``shape``

        Raises
        ------
        InputError
            For a negative, non-integer or boolean dimension.

        Examples
        --------
        >>> from dqcad import DualQuaternion
        >>> DualQuaternion.identity(3).as_matrix().shape
        (3, 4, 4)
        """
        return cls._trusted(_convert.identity_array(shape))

    @classmethod
    def from_translation(cls, translation: Any) -> DualQuaternion:
        """Pure translations ``x -> x + t``.

        Parameters
        ----------
        translation : array_like, shape (..., 3)
            The translations ``t`` (mm in dqcad's models).

        Returns
        -------
        DualQuaternion, shape (...)

        Raises
        ------
        InputError
            For a trailing dimension other than 3 or non-finite values.

        Examples
        --------
        >>> from dqcad import DualQuaternion
        >>> DualQuaternion.from_translation([1, 2, 3]).transform_points([0, 0, 0]).tolist()
        [1.0, 2.0, 3.0]
        """
        t = check_array(translation, (3,), "translations")
        r = np.zeros((*t.shape[:-1], 4))
        r[..., 0] = 1.0
        return cls._trusted(_from_rotation_translation(r, t))

    @classmethod
    def from_quaternion(cls, quaternion: Any, translation: Any = None) -> DualQuaternion:
        """Rotations ``quaternion`` ``(..., 4)`` in ``(w, x, y, z)`` order, then ``translation``.

        Parameters
        ----------
        quaternion : array_like, shape (..., 4)
            Rotation quaternions, scalar first; normalised here.
        translation : array_like, shape (..., 3), optional
            Applied after the rotation; broadcasts against the quaternions. Default: none.

        Returns
        -------
        DualQuaternion, the broadcast batch shape; unit.

        Raises
        ------
        InputError
            A zero quaternion (the message names its index), wrong shapes, non-finite values or
            batch shapes that do not broadcast.
        """
        return cls._trusted(_convert.quaternion_array(quaternion, translation))

    @classmethod
    def from_axis_angle(
        cls, axis: Any, angle: Any, degrees: bool = False, translation: Any = None
    ) -> DualQuaternion:
        """Rotations by ``angle`` about ``axis`` through the origin, then ``translation``.

        Parameters
        ----------
        axis : array_like, shape (..., 3)
            Rotation axes of any non-zero length.
        angle : float or array_like, shape (...)
            Right-handed angles, in radians unless ``degrees``.
        degrees : bool
            Read ``angle`` in degrees.
        translation : array_like, shape (..., 3), optional
            Applied after the rotation.

        Returns
        -------
        DualQuaternion, the broadcast batch shape of the three inputs; unit.

        Raises
        ------
        InputError
            A zero axis (the message names its index), wrong shapes, non-finite values or batch
            shapes that do not broadcast.

        Examples
        --------
        >>> from dqcad import DualQuaternion
        >>> q = DualQuaternion.from_axis_angle([0, 0, 1], 90, degrees=True)
        >>> q.transform_points([1, 0, 0]).round(12).tolist()
        [0.0, 1.0, 0.0]
        """
        return cls._trusted(_convert.axis_angle_array(axis, angle, degrees, translation))

    @classmethod
    def from_euler(cls, seq: str, angles: Any, degrees: bool = False) -> DualQuaternion:
        """Rotations from Euler angles in scipy's convention (no translation).

        Parameters
        ----------
        seq : str
            One to three axes from ``xyz``: lower case extrinsic (about the fixed axes, the first
            letter applied first), upper case intrinsic (about the moving axes), like
            ``scipy.spatial.transform.Rotation.from_euler``.
        angles : array_like, shape (..., len(seq))
            Radians unless ``degrees``; a one-axis ``seq`` also takes a float or ``(...)``.
        degrees : bool

        Returns
        -------
        DualQuaternion, shape (...)
        """
        return cls._trusted(_convert.euler_array(seq, angles, degrees))

    @classmethod
    def from_matrix(cls, matrix: Any) -> DualQuaternion:
        """Rigid transforms from homogeneous matrices ``(..., 4, 4)``; result shape ``(...)``.

        Parameters
        ----------
        matrix : array_like, shape (..., 4, 4)
            Homogeneous matrices ``[[R, t], [0, 1]]``; rigid within ``MATRIX_TOLERANCE``
            (orthonormal rotation with determinant +1, last row ``0 0 0 1``). The rotation is
            re-orthonormalised.

        Returns
        -------
        DualQuaternion, shape (...)
            Unit dual quaternions of the same transforms.

        Raises
        ------
        InputError
            For a matrix that is not rigid: the message names the first bad index and why (last
            row, reflection, or not orthonormal).

        Examples
        --------
        >>> import numpy as np
        >>> from dqcad import DualQuaternion
        >>> m = np.eye(4)
        >>> m[:3, 3] = (1, 2, 3)
        >>> DualQuaternion.from_matrix(m).translation.tolist()
        [1.0, 2.0, 3.0]
        """
        return cls._trusted(_convert.matrix_array(matrix))

    @classmethod
    def from_scipy(cls, rotation: Any, translation: Any = None) -> DualQuaternion:
        """From a scipy ``Rotation`` (one or many) and ``translation`` ``(..., 3)``.

        Parameters
        ----------
        rotation : scipy.spatial.transform.Rotation
            One rotation or a stack of them (batch shape ``(...)``).
        translation : array_like, shape (..., 3), optional
            Applied after the rotation.

        Returns
        -------
        DualQuaternion, the broadcast batch shape; unit.

        Raises
        ------
        InputError
            When ``rotation`` has no ``as_quat`` method (is not a scipy Rotation).
        """
        return cls._trusted(
            _convert.quaternion_array(_convert.scipy_quaternions(rotation), translation)
        )

    @classmethod
    def from_screw(
        cls, direction: Any, moment: Any, angle: Any, displacement: Any
    ) -> DualQuaternion:
        """Screw motions from Plücker screw parameters (the inverse of :meth:`as_screw`).

        The motion rotates by ``angle`` about the line ``L`` and slides by ``displacement``
        along it; the two commute.  ``L`` is given in Plücker coordinates: its ``direction`` and
        its ``moment = p x direction`` for any point ``p`` on it (``p = direction x moment`` is
        the point of ``L`` nearest the origin, for a unit direction).

        Parameters
        ----------
        direction : array_like, shape (..., 3)
            Non-zero; normalised here (the moment is taken relative to the unit direction).
        moment : array_like, shape (..., 3)
            Its component along ``direction`` is dropped (the Plücker condition).
        angle : float or array_like, shape (...)
            Radians, right-handed about ``direction``.
        displacement : float or array_like, shape (...)
            Length along ``direction``.

        Returns
        -------
        DualQuaternion, the broadcast batch shape; unit.

        Examples
        --------
        A quarter turn about the vertical line through (1, 0, 0), rising 2:

        >>> import numpy as np
        >>> from dqcad import DualQuaternion
        >>> dq = DualQuaternion.from_screw([0, 0, 1], np.cross([1, 0, 0], [0, 0, 1]), np.pi / 2, 2)
        >>> np.round(dq.transform_points([1.0, 0.0, 0.0]), 12) + 0.0
        array([1., 0., 2.])
        """
        return cls._trusted(_convert.screw_array(direction, moment, angle, displacement))

    @classmethod
    def exp(cls, twist: Any) -> DualQuaternion:
        """Unit dual quaternions of twists ``(..., 6)`` = ``(omega, v)``; inverse of :meth:`log`.

        ``exp(s * (omega, v))`` is the screw motion that, over unit time, turns with angular
        velocity ``omega`` (angle ``|omega|`` about the axis ``omega / |omega|``) while the point
        at the origin starts with velocity ``v`` (the spatial twist, as in pytransform3d's
        exponential coordinates).

        Parameters
        ----------
        twist : array_like, shape (..., 6)
            ``omega`` in radians (first three), ``v`` in length units (last three).

        Returns
        -------
        DualQuaternion, shape (...); unit.

        Raises
        ------
        InputError
            For a trailing dimension other than 6 or non-finite values.

        Examples
        --------
        >>> import numpy as np
        >>> from dqcad import DualQuaternion
        >>> q = DualQuaternion.exp([0, 0, np.pi / 2, 0, 0, 0])
        >>> q.transform_points([1, 0, 0]).round(12).tolist()
        [0.0, 1.0, 0.0]
        """
        return cls._trusted(_exp(check_array(twist, (6,), "twists (omega, v)")))

    @classmethod
    def concatenate(cls, items: Sequence[Any]) -> DualQuaternion:
        """Join batches along the first axis; single transforms count as batches of one.

        Parameters
        ----------
        items : sequence of DualQuaternion, (..., 8) or (..., 4, 4) array_like
            Every item needs the same trailing batch shape: ``(k_i, *B)`` items join into
            ``(sum k_i, *B)``.

        Returns
        -------
        DualQuaternion, shape (sum k_i, *B)

        Raises
        ------
        InputError
            For no items, an item that is not a transform, or items whose trailing batch shapes
            differ.

        Examples
        --------
        >>> from dqcad import DualQuaternion
        >>> pair, one = DualQuaternion.identity(2), DualQuaternion.identity()
        >>> DualQuaternion.concatenate([pair, one]).shape
        (3,)
        """
        arrays = [
            as_dual_quaternion_array(x, f"item {i} to concatenate") for i, x in enumerate(items)
        ]
        return cls._trusted(_convert.concatenated(arrays))

    # ---- array protocol, indexing -----------------------------------------------------------

    @property
    def shape(self) -> tuple[int, ...]:
        """The batch shape (the array's shape without the trailing 8)."""
        return self._data.shape[:-1]

    @property
    def ndim(self) -> int:
        """The number of batch axes."""
        return self._data.ndim - 1

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        if copy:
            return np.array(self._data, dtype=dtype)
        if dtype is None or np.dtype(dtype) == self._data.dtype:
            return self._data
        if copy is False:
            raise ValueError(f"cannot give the float64 data as {dtype} without a copy")
        return self._data.astype(dtype)

    def __len__(self) -> int:
        if not self.shape:
            raise TypeError("a single DualQuaternion has no len()")
        return self.shape[0]

    def __getitem__(self, index: Any) -> DualQuaternion:
        if not self.shape:
            raise TypeError("a single DualQuaternion cannot be indexed")
        if not isinstance(index, tuple):
            index = (index,)
        return DualQuaternion._trusted(self._data[(*index, slice(None))])

    def __iter__(self) -> Iterator[DualQuaternion]:
        if not self.shape:
            raise TypeError("a single DualQuaternion is not iterable")
        return (self[i] for i in range(self.shape[0]))

    def reshape(self, *shape: int) -> DualQuaternion:
        """The same transforms with another batch shape (``-1`` allowed once, as in numpy).

        Parameters
        ----------
        *shape : int or one tuple of int
            The new batch shape, holding as many transforms as this batch.

        Returns
        -------
        DualQuaternion, shape ``shape``

        Raises
        ------
        InputError
            When the shape holds another number of transforms.
        """
        if len(shape) == 1 and not isinstance(shape[0], int):
            shape = tuple(shape[0])
        try:
            return DualQuaternion._trusted(self._data.reshape(*shape, 8))
        except (TypeError, ValueError):
            raise InputError(
                f"expected a batch shape holding {int(np.prod(self.shape))} transforms, got {shape}"
            ) from None

    def __repr__(self) -> str:
        body = np.array2string(self._data, precision=6, suppress_small=True)
        return f"DualQuaternion({body})"

    __hash__ = None  # type: ignore[assignment]

    # ---- algebra -----------------------------------------------------------------------------

    def __mul__(self, other: Any) -> DualQuaternion:
        """Composition ``self * other``: apply ``other`` first, then ``self``; batches broadcast."""
        if not isinstance(other, DualQuaternion):
            # Refuse here: returning NotImplemented would let numpy multiply element-wise.
            raise TypeError(
                f"expected a DualQuaternion to compose with, got {type(other).__name__}; "
                "wrap arrays as DualQuaternion(array) first"
            )
        _broadcast_batch(("left factor", self.shape), ("right factor", other.shape))
        return DualQuaternion._trusted(_dqmul(self._data, other._data))

    def inv(self) -> DualQuaternion:
        """Inverse transforms, unit, shape unchanged (exact for raw non-unit values too).

        Returns
        -------
        DualQuaternion, same shape
            ``q.inv() * q`` is the identity.

        Examples
        --------
        >>> import numpy as np
        >>> import dqcad
        >>> f = dqcad.frame((1, 2, 3), rotate=(10, 20, 30))
        >>> np.allclose((f.inv() * f).as_matrix(), np.eye(4))
        True
        """
        q = _normalize(self._data)
        return DualQuaternion._trusted(_dqconj(q))

    def quaternion_conjugate(self) -> DualQuaternion:
        """Quaternion conjugate of both parts ``(w,-x,-y,-z, dw,-dx,-dy,-dz)``; inverse if unit.

        Returns
        -------
        DualQuaternion, same shape
        """
        return DualQuaternion._trusted(_dqconj(self._data))

    def dual_conjugate(self) -> DualQuaternion:
        """Dual-number conjugate ``q_r - eps q_d``: ``(w,x,y,z, -dw,-dx,-dy,-dz)``.

        Returns
        -------
        DualQuaternion, same shape
        """
        return DualQuaternion._trusted(self._data * np.array([1.0] * 4 + [-1.0] * 4))

    def combined_conjugate(self) -> DualQuaternion:
        """Both conjugates ``(w,-x,-y,-z, -dw,dx,dy,dz)``; the sandwich ``q p q̄*`` moves points.

        Returns
        -------
        DualQuaternion, same shape
        """
        return DualQuaternion._trusted(
            self._data * np.array([1.0, -1.0, -1.0, -1.0, -1.0, 1.0, 1.0, 1.0])
        )

    def normalized(self) -> DualQuaternion:
        """Unit dual quaternions of the same transforms: ``r = q_r / |q_r|``, d orthogonalised.

        ``d = q_d / |q_r|`` with its component along ``r`` removed: this keeps the translation
        ``2 d r*`` (dividing by ``|q_r|`` alone would change it).

        Returns
        -------
        DualQuaternion, same shape; unit.

        Raises
        ------
        InputError
            When a rotation part vanishes (a LERP blend of opposite frames can do this).
        """
        self._checked_rotation_part()
        return DualQuaternion._trusted(_normalize(self._data))

    def norm_defects(self) -> tuple[np.ndarray, np.ndarray]:
        """How far each value is from a unit dual quaternion.

        Returns
        -------
        norm_defect : ndarray, shape (...)
            ``abs(|q_r| - 1)``.
        orthogonality_defect : ndarray, shape (...)
            ``abs(dot(q_r, q_d))``; both are 0 for a unit dual quaternion.
        """
        n = _real_norm(self._data)
        dot = np.einsum("...i,...i->...", self._data[..., :4], self._data[..., 4:])
        return np.abs(n - 1.0), np.abs(dot)

    def log(self) -> np.ndarray:
        """Twists ``(..., 6)`` = ``(omega, v)`` of the shortest screw to each transform.

        ``omega = angle * axis`` with the angle in ``[0, pi]``; ``v`` is the velocity of the
        point at the origin under the unit-time screw motion (pytransform3d's exponential
        coordinates), so ``DualQuaternion.exp(s * dq.log())`` equals ``dq.pow(s)``.
        Sign-invariant: ``q`` and ``-q`` give the same twist. At exactly 180 degrees either
        sense of the axis is shortest; one is returned.

        Returns
        -------
        ndarray, shape (..., 6)
            ``omega`` in radians, ``v`` in length units.

        Raises
        ------
        InputError
            When a rotation part vanishes.
        """
        self._checked_rotation_part()
        return _finite_result(_log(_normalize(self._data)), "log")

    def pow(self, exponent: Any) -> DualQuaternion:
        """Screw-motion powers ``q**s`` along the shortest screw.

        Parameters
        ----------
        exponent : float or array_like, shape (...)
            Broadcasts against the batch; ``q**0`` is the identity, ``q**1`` is ``q``, and
            ``q**s`` for ``s`` in ``[0, 1]`` moves along one screw at constant speed.

        Returns
        -------
        DualQuaternion, the broadcast batch shape; unit.

        Raises
        ------
        InputError
            For non-finite exponents, shapes that do not broadcast, or a vanishing rotation part.

        Examples
        --------
        >>> import dqcad
        >>> half = dqcad.screw(90, 4).pow(0.5)
        >>> half.transform_points([1, 0, 0]).round(6).tolist()
        [0.707107, 0.707107, 2.0]
        """
        s = check_array(exponent, (), "exponents")
        _broadcast_batch(("dual quaternions", self.shape), ("exponents", s.shape))
        self._checked_rotation_part()
        return DualQuaternion._trusted(_exp(s[..., None] * _log(_normalize(self._data))))

    def __pow__(self, exponent: Any) -> DualQuaternion:
        return self.pow(exponent)

    def allclose(self, other: Any, atol: float = 1e-9) -> bool:
        """True when every transform equals ``other``'s up to the sign of the dual quaternion.

        Parameters
        ----------
        other : DualQuaternion, (..., 8) or (..., 4, 4) array_like
            Broadcasts against this batch.
        atol : float
            Largest difference allowed in any normalised component.

        Returns
        -------
        bool
        """
        return _same_transforms(self._data, as_dual_quaternion_array(other), atol)

    # ---- geometric accessors (normalising) ---------------------------------------------------

    def _checked_rotation_part(self) -> np.ndarray:
        n = _real_norm(self._data)
        _refuse_zero(
            n,
            "cannot read a rigid transform from a dual quaternion whose rotation part vanishes",
            show_norm=True,
            then="; a LERP blend of opposite control frames does this",
        )
        return n

    @property
    def rotation(self) -> np.ndarray:
        """Unit quaternions ``(..., 4)`` in ``(w, x, y, z)`` order, ``w >= 0``."""
        n = self._checked_rotation_part()
        r = self._data[..., :4] / n[..., None]
        return np.where(r[..., :1] < 0.0, -r, r)

    @property
    def translation(self) -> np.ndarray:
        """Translations ``(..., 3)``: ``t = 2 vec(q_d q_r*) / |q_r|^2`` (raw values too)."""
        self._checked_rotation_part()
        return _finite_result(_translation(self._data), "translation")

    def as_rotation_matrix(self) -> np.ndarray:
        """Rotation matrices ``(..., 3, 3)``, proper orthogonal (raw values normalised).

        Returns
        -------
        ndarray, shape (..., 3, 3)

        Raises
        ------
        InputError
            When a rotation part vanishes.
        """
        self._checked_rotation_part()
        return _rotation_matrix(self._data[..., :4])

    def as_matrix(self) -> np.ndarray:
        """Homogeneous matrices ``(..., 4, 4)`` (normalising raw LERP values).

        Returns
        -------
        ndarray, shape (..., 4, 4)
            ``[[R, t], [0, 1]]`` with ``t`` in the model's length unit.

        Raises
        ------
        InputError
            When a rotation part vanishes.

        Examples
        --------
        >>> import dqcad
        >>> dqcad.frame((1, 2, 3)).as_matrix()[:3, 3].tolist()
        [1.0, 2.0, 3.0]
        """
        self._checked_rotation_part()
        return _homogeneous(self._data)

    def as_scipy(self) -> tuple[Any, np.ndarray]:
        """The rotations as a scipy ``Rotation`` and the translations; needs scipy.

        Returns
        -------
        rotation : scipy.spatial.transform.Rotation
            Batch shape ``(...)``.
        translation : ndarray, shape (..., 3)
        """
        from scipy.spatial.transform import Rotation

        r = self.rotation
        return Rotation.from_quat(r[..., [1, 2, 3, 0]]), self.translation

    def as_screw(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Plücker screw parameters of the shortest screw; the inverse of :meth:`from_screw`.

        Returns
        -------
        direction : ndarray, shape (..., 3)
            Unit direction of the screw axis.
        moment : ndarray, shape (..., 3)
            ``p x direction`` for any point ``p`` on the axis.
        angle : ndarray, shape (...)
            Rotation about the axis in ``[0, pi]`` (radians).
        displacement : ndarray, shape (...)
            Slide along ``direction``; ``displacement / angle`` is the pitch.

        Notes
        -----
        A pure translation has angle 0, the unit direction of the translation, zero moment
        and the translation's length as displacement (its axis is any parallel line).  The
        identity has direction ``(0, 0, 1)``, zero moment and zero displacement.  At exactly 180
        degrees the direction may come out either way (with the displacement's sign to match).
        """
        return _convert.screw_parameters(self.log())

    def transform_points(self, points: Any) -> np.ndarray:
        """``R p + t`` for points ``(..., 3)``, broadcasting against the batch.

        Parameters
        ----------
        points : array_like, shape (..., 3)

        Returns
        -------
        ndarray, shape: the broadcast batch shape + (3,)

        Raises
        ------
        InputError
            Wrong shapes, non-finite points, or a vanishing rotation part.

        Examples
        --------
        >>> import dqcad
        >>> f = dqcad.frame((10, 0, 0), rotate=(0, 0, 90))
        >>> f.transform_points([1, 0, 0]).round(12).tolist()
        [10.0, 1.0, 0.0]
        """
        rotated = self._rotate(points, "points")
        return _finite_result(rotated + _translation(self._data), "transformed points")

    def transform_vectors(self, vectors: Any) -> np.ndarray:
        """``R v`` for directions or normals ``(..., 3)`` (no translation).

        Parameters
        ----------
        vectors : array_like, shape (..., 3)

        Returns
        -------
        ndarray, shape: the broadcast batch shape + (3,)

        Raises
        ------
        InputError
            Wrong shapes, non-finite vectors, or a vanishing rotation part.

        Examples
        --------
        >>> import dqcad
        >>> f = dqcad.frame((10, 0, 0), rotate=(0, 0, 90))
        >>> f.transform_vectors([1, 0, 0]).round(12).tolist()
        [0.0, 1.0, 0.0]
        """
        return self._rotate(vectors, "vectors")

    def _rotate(self, vectors: Any, name: str) -> np.ndarray:
        """``R v`` for checked ``(..., 3)`` values called ``name``, broadcast with the batch."""
        v = check_array(vectors, (3,), name)
        _broadcast_batch(("transforms", self.shape), (name, v.shape[:-1]))
        self._checked_rotation_part()
        return np.einsum("...ij,...j->...i", _rotation_matrix(self._data[..., :4]), v)
