"""One rigidity test for bodies and the algebra: the same tolerance, each caller's own message."""

from __future__ import annotations

import numpy as np
import pytest

import dqcad
from dqcad import DualQuaternion, InputError
from dqcad.algebra import MATRIX_TOLERANCE, first_non_rigid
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
        "its rotation is not orthonormal (|R^T R - I| = 1.1e-06)",
    ),
    (_last_row(1.1 * MATRIX_TOLERANCE), "its last row is not (0, 0, 0, 1)"),
    (REFLECTION, "its rotation is a reflection (det < 0)"),
    (SINGULAR, "its rotation is not orthonormal (|R^T R - I| = 1)"),
]


def test_the_tolerance_is_documented_once():
    assert MATRIX_TOLERANCE == 1e-6


@pytest.mark.parametrize("matrix", INSIDE)
def test_just_inside_the_tolerance_both_callers_accept(matrix):
    assert first_non_rigid(matrix) is None
    np.testing.assert_array_equal(check_rigid_matrices(matrix, "frames"), matrix)
    # the algebra re-orthonormalises: a unit dual quaternion of (nearly) the identity
    dq = np.asarray(DualQuaternion.from_matrix(matrix))
    np.testing.assert_allclose(dq, [1, 0, 0, 0, 0, 0, 0, 0], atol=1e-6)


@pytest.mark.parametrize(("matrix", "why"), OUTSIDE)
def test_just_outside_reflected_or_singular_both_callers_refuse(matrix, why):
    batch = np.stack([np.eye(4), np.eye(4), matrix])
    assert first_non_rigid(batch) == (2, why)
    with pytest.raises(InputError) as e:
        DualQuaternion.from_matrix(batch)
    assert str(e.value) == (
        f"expected rigid homogeneous matrices, got one that is not rigid at index 2: {why}"
    )
    with pytest.raises(InputError) as e:
        check_rigid_matrices(batch, "pattern frames")
    assert str(e.value) == (
        "expected rigid motions (orthonormal rotation with det +1, last row 0 0 0 1) for "
        f"pattern frames, got a non-rigid matrix at index 2: {why}; put scaling in the profile "
        "or the sweep's scale= instead"
    )


def test_a_body_refuses_a_scaled_move_and_takes_a_rigid_one():
    with pytest.raises(InputError, match="index 0: its rotation is not orthonormal"):
        dqcad.box(1).moved(np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(InputError, match="reflection"):
        dqcad.box(1).moved(REFLECTION)
    moved = dqcad.box(1).moved(_last_row(0.9 * MATRIX_TOLERANCE))
    assert moved is not None


def test_an_empty_batch_has_no_non_rigid_matrix():
    assert first_non_rigid(np.zeros((0, 4, 4))) is None
