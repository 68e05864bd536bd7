"""Tests that kill mutants which survived the per-module mutation runs (docs/testing.md)."""

from __future__ import annotations

import numpy as np
import pytest

import dqcad
from dqcad.errors import InputError

DQ = dqcad.DualQuaternion


def test_identity_of_every_batch_shape():
    one = np.array([1.0, 0, 0, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(np.asarray(DQ.identity()), one)
    np.testing.assert_array_equal(np.asarray(DQ.identity(3)), np.tile(one, (3, 1)))
    np.testing.assert_array_equal(np.asarray(DQ.identity((2, 3))), np.tile(one, (2, 3, 1)))
    with pytest.raises(InputError, match="batch shape of non-negative ints, got -1"):
        DQ.identity(-1)


def test_norm_defects_measure_both_unit_conditions():
    # 2 * identity: |q_r| = 2, q_r . q_d = 0. A dual part along the real part: q_r . q_d = 0.5.
    scaled = np.asarray(DQ.identity()) * 2.0
    along = np.array([1.0, 0, 0, 0, 0.5, 0, 0, 0])
    defects = DQ(np.stack([scaled, along])).norm_defects()
    np.testing.assert_allclose(defects[0], [1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(defects[1], [0.0, 0.5], atol=1e-15)


# ---- interpolation: messages name the argument and the shapes that arrived --------------------


def test_unknown_method_lists_every_choice():
    from dqcad.interpolation import check_method

    with pytest.raises(InputError) as e:
        check_method("slerp")
    assert str(e.value) == "expected method one of 'lerp', 'dlb', 'sclerp', got 'slerp'"


@pytest.mark.parametrize("interpolate", [dqcad.lerp, dqcad.dlb, dqcad.sclerp])
def test_interpolation_errors_name_the_argument_and_the_shapes(interpolate):
    a = DQ.identity(2)
    with pytest.raises(InputError) as e:
        interpolate(a, a, np.zeros(3))
    assert str(e.value) == (
        "expected a, b and t with broadcastable batch shapes, got (2,), (2,) and (3,)"
    )
    with pytest.raises(InputError) as e:
        interpolate(a, DQ.identity(3), 0.5)
    assert str(e.value).endswith("got (2,), (3,) and ()")
    with pytest.raises(InputError, match=r"^expected second dual quaternions \(b\) with shape"):
        interpolate(a, np.zeros((2, 7)), 0.5)
    with pytest.raises(InputError, match="^expected finite interpolation parameters t, got NaN"):
        interpolate(a, a, [np.nan, 0.0])
