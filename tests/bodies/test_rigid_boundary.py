"""One rigidity test for bodies and the algebra: the same tolerance, each caller's own message."""

from __future__ import annotations

import numpy as np
import pytest

import dqcad
from dqcad import DualQuaternion, InputError
from dqcad.algebra import MATRIX_TOLERANCE, rigid_defect
from dqcad.algebra._convert import RIGID_FIX
from dqcad.bodies.fields import check_rigid_matrices


def _stretched(e: float) -> np.ndarray:
    """Identity with R[0, 0] = 1 + e: max |R^T R - I| = 2e + e^2."""
    m = np.eye(4)
    m[0, 0] = 1.0 + e
    return m


def _last_row(e: float) -> np.ndarray:
    m = np.eye(4)
    m[3, 1] = e
    return m


REFLECTION = np.diag([1.0, 1.0, -1.0, 1.0])
SINGULAR = np.diag([1.0, 1.0, 0.0, 1.0])

INSIDE = [_stretched(0.45 * MATRIX_TOLERANCE), _last_row(0.9 * MATRIX_TOLERANCE)]
OUTSIDE = [
    (
        _stretched(0.55 * MATRIX_TOLERANCE),
        "it scales (not orthonormal: axis lengths 1.00000055, 1, 1)",
    ),
    (_last_row(1.1 * MATRIX_TOLERANCE), "its last row is not (0, 0, 0, 1) (a projection)"),
    (REFLECTION, "its rotation is a reflection (det < 0)"),
    (SINGULAR, "it scales (not orthonormal: axis lengths 1, 1, 0)"),
]


def test_the_tolerance_is_documented_once():
    assert MATRIX_TOLERANCE == 1e-6


@pytest.mark.parametrize("matrix", INSIDE)
def test_just_inside_the_tolerance_both_callers_accept(matrix):
    assert rigid_defect(matrix) is None
    np.testing.assert_array_equal(check_rigid_matrices(matrix, "frames"), matrix)
    # the algebra re-orthonormalises: a unit dual quaternion of (nearly) the identity
    dq = np.asarray(DualQuaternion.from_matrix(matrix))
    np.testing.assert_allclose(dq, [1, 0, 0, 0, 0, 0, 0, 0], atol=1e-6)


@pytest.mark.parametrize(("matrix", "why"), OUTSIDE)
def test_just_outside_reflected_or_singular_both_callers_refuse(matrix, why):
    batch = np.stack([np.eye(4), np.eye(4), matrix])
    assert rigid_defect(batch) == (2, why)
    with pytest.raises(InputError) as e:
        DualQuaternion.from_matrix(batch)
    assert str(e.value) == (
        f"expected rigid homogeneous matrices, got one that is not rigid at index 2: {why}; "
        f"{RIGID_FIX}"
    )
    with pytest.raises(InputError) as e:
        check_rigid_matrices(batch, "pattern frames")
    assert str(e.value) == (
        "expected rigid motions (orthonormal rotation with det +1, last row 0 0 0 1) for "
        f"pattern frames, got a non-rigid matrix at index 2: {why}; {RIGID_FIX}"
    )


def test_a_body_refuses_a_scaled_move_and_takes_a_rigid_one():
    with pytest.raises(InputError, match="index 0: it scales"):
        dqcad.box(1).moved(np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(InputError, match="reflection"):
        dqcad.box(1).moved(REFLECTION)
    moved = dqcad.box(1).moved(_last_row(0.9 * MATRIX_TOLERANCE))
    assert moved is not None


def test_an_empty_batch_has_no_non_rigid_matrix():
    assert rigid_defect(np.zeros((0, 4, 4))) is None
