"""Every place a user's matrix becomes a placement refuses scale, shear and reflection.

The message says which of them the matrix does and points at the operations that do them on
purpose (``Body.scaled``, ``Body.mirrored``), instead of giving sheared geometry.
"""

from __future__ import annotations

import numpy as np
import pytest

import dqcad


def _lift(m3: np.ndarray, t=(1.0, 2.0, 3.0)) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = m3
    m[:3, 3] = t
    return m


BAD = {
    "scales": _lift(np.diag([2.0, 2.0, 2.0])),
    "scales unevenly": _lift(np.diag([1.0, 1.0, 3.0])),
    "shears": _lift(np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])),
    "reflects": _lift(np.diag([1.0, -1.0, 1.0])),
    "projects": np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0.1, 1]]),
}
WHY = {
    "scales": "scales",
    "scales unevenly": "scales",
    "shears": "shears",
    "reflects": "reflection",
    "projects": "last row",
}


def _two(m: np.ndarray) -> np.ndarray:
    start = np.eye(4)
    return np.stack([start, m])


PLACEMENTS = {
    "Body.moved": lambda m: dqcad.box(1).moved(m),
    "DualQuaternion.from_matrix": lambda m: dqcad.DualQuaternion.from_matrix(m),
    "sweep path": lambda m: dqcad.sweep(dqcad.circle(1), _two(m)),
    "loft path": lambda m: dqcad.loft([dqcad.circle(1), dqcad.circle(2)], _two(m)),
    "FrameCurve control frames": lambda m: dqcad.FrameCurve(list(_two(m))),
    "pattern frames": lambda m: dqcad.pattern(dqcad.box(1), _two(m)),
    "frame list": lambda m: dqcad.pattern(dqcad.box(1), [dqcad.translate(5, 0, 0), m]),
}


@pytest.mark.parametrize("kind", sorted(BAD))
@pytest.mark.parametrize("where", sorted(PLACEMENTS))
def test_a_non_rigid_placement_is_an_error_naming_the_fix(where, kind):
    with pytest.raises(dqcad.InputError) as caught:
        PLACEMENTS[where](BAD[kind])
    text = str(caught.value)
    assert WHY[kind] in text
    assert "Body.scaled" in text and "Body.mirrored" in text


@pytest.mark.parametrize("where", sorted(PLACEMENTS))
def test_a_rigid_placement_is_accepted(where):
    turn = _lift(np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), (0.0, 0.0, 5.0))
    PLACEMENTS[where](turn)


def test_the_operations_the_message_names_do_what_the_matrix_meant():
    box = dqcad.box((1.0, 2.0, 3.0))
    assert box.scaled(2).volume == pytest.approx(8 * box.volume)
    lo, hi = box.mirrored((0, 1, 0)).bounding_box
    np.testing.assert_allclose([lo[1], hi[1]], [-2.0, 0.0], atol=1e-12)
