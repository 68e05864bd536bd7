"""loft(..., align="tangent") turns the sections onto the path like sweep does."""

from __future__ import annotations

import numpy as np
import pytest

import dqcad


def test_tangent_loft_stands_sections_across_the_path():
    frames = [dqcad.frame((40 * i / 3, 0, 0)) for i in range(4)]  # Z up, travelling along X
    with pytest.raises(dqcad.GeometryError, match="do not move the section"):
        dqcad.loft([dqcad.rect(4, 4)] * 4, frames)
    batch = dqcad.loft([dqcad.rect(4, 4)] * 4, frames, align="tangent")
    assert batch.volume == pytest.approx(16 * 40, rel=1e-12)
    curve = dqcad.FrameCurve(frames, kind="bspline")
    body = dqcad.loft(
        [dqcad.rect(4, 4), dqcad.circle(2), dqcad.circle(2), dqcad.rect(4, 4)],
        curve,
        align="tangent",
    )
    v = body.triangles()[0]
    start = v[np.abs(v[:, 0]) < 1e-9]
    assert np.ptp(start[:, 1]) == pytest.approx(4) and np.ptp(start[:, 2]) == pytest.approx(4)
    assert body.align == "tangent" and body.section_grid(0.002).t.size > body.grid.t.size


def test_loft_align_is_checked():
    with pytest.raises(dqcad.InputError, match="align"):
        dqcad.loft([dqcad.rect(4, 4)] * 2, [dqcad.frame(), dqcad.frame((0, 0, 5))], align="x")
