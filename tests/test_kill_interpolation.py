"""ScLERP and DLB refuse a bad frame in a large batch, whichever side it is on.

Written for the survivors of the seeded mutation sample of ``interpolation.py``
(docs/testing.md): batches large enough that the kernels screen them instead of checking them
first, with one zero rotation part in ``a`` (blended with one small ``b``) or in ``b``.
"""

from __future__ import annotations

import numpy as np
import pytest

import dqcad
from dqcad.errors import InputError
from dqcad.interpolation import _SCREEN_SIZE

ROWS = _SCREEN_SIZE // 8 + 10  # above the size the kernels screen instead of checking first


def batch():
    frames = [dqcad.frame((i, 2.0, -1.0), rotate=(0.0, 0.0, 0.5 * i)) for i in range(ROWS)]
    return np.array([np.asarray(f) for f in frames], dtype=np.float64)


@pytest.mark.parametrize("method", ["sclerp", "dlb"])
@pytest.mark.parametrize("side", ["a", "b"])
def test_a_zero_frame_in_a_large_batch_is_refused_by_name_and_index(method, side):
    good = batch()
    bad = good.copy()
    bad[7] = 0.0
    blend = getattr(dqcad, method)
    which = "first dual quaternions (a)" if side == "a" else "second dual quaternions (b)"
    with pytest.raises(InputError) as e:
        if side == "a":
            blend(bad, good[0], 0.5)  # a large, b one frame
        else:
            blend(good, bad, 0.5)
    assert str(e.value) == (
        f"expected {which} with a non-zero rotation part, got a zero quaternion at index 7 "
        "(|q_r| = 0)"
    )
    # the good batch blends to unit frames half way along
    out = np.asarray(blend(good, good[::-1].copy(), 0.5))
    assert np.allclose(np.linalg.norm(out[:, :4], axis=1), 1.0, atol=1e-12)
