"""Lofts and thickened nets that pinch to a point or a line are refused where they are made.

The closed forms: a square turned by 180 degrees between two frames, joined point to point
by straight rulings, has every ruling through the axis at mid-height (the halfway section is a
point); a net whose middle row runs backwards has zero width halfway between the rows.
"""

import numpy as np
import pytest

import dqcad
from dqcad.errors import GeometryError


def _turned(degrees):
    return dqcad.frames([dqcad.frame(), dqcad.frame((0, 0, 10), rotate=(0, 0, degrees))])


def test_a_loft_whose_section_turns_half_a_turn_between_two_frames_is_refused():
    with pytest.raises(GeometryError) as e:
        dqcad.loft([dqcad.rect(10, 10)] * 2, _turned(180))
    text = str(e.value)
    assert "halfway between frames 0 and 1" in text and "zero area" in text
    assert "[0.0, 0.0, 5.0]" in text and "add frames in between" in text


def test_a_loft_turned_less_keeps_its_closed_form_volume():
    # A square of side a turned by theta along straight rulings: the halfway section is the
    # square scaled by cos(theta / 2); the volume is the prismatoid formula h/6 (A0 + 4 Am + A1).
    for degrees in (90, 170):
        body = dqcad.loft([dqcad.rect(10, 10)] * 2, _turned(degrees))
        mid = 100 * np.cos(np.radians(degrees) / 2) ** 2
        assert body.volume == pytest.approx(10 / 6 * (100 + 4 * mid + 100), rel=1e-9)


def test_a_net_whose_rows_fold_back_is_refused_when_first_evaluated(tmp_path):
    rows = [[dqcad.frame((10 * i, 10 * j if i != 1 else 20 - 10 * j, 0)) for j in range(3)]
            for i in range(3)]  # fmt: skip
    # a FrameNet is sampled on first use: the mesh and the B-rep both run the check
    with pytest.raises(GeometryError) as e:
        dqcad.thicken(dqcad.FrameNet(rows), 1).mesh()
    text = str(e.value)
    assert "narrows to zero width near u = 0.5 " in text and "two plates joined" in text
    with pytest.raises(GeometryError, match="narrows to zero width"):
        dqcad.thicken(dqcad.FrameNet(rows), 1).export(tmp_path / "pinched.step")
    assert list(tmp_path.iterdir()) == []
    # the same net with every row the same way is a plate of 20 x 20 x 1
    rows = [[dqcad.frame((10 * i, 10 * j, 0)) for j in range(3)] for i in range(3)]
    assert dqcad.thicken(dqcad.FrameNet(rows), 1).volume == pytest.approx(400.0, rel=1e-9)


def test_a_dome_net_with_a_pole_at_its_edge_still_thickens():
    # A row that shrinks to a point at the net's edge is a pole, not a pinch.
    rows = [
        [dqcad.frame((r * np.cos(a), r * np.sin(a), 0)) for a in np.linspace(0, np.pi, 5)]
        for r in (0.0, 5.0, 10.0)
    ]
    body = dqcad.thicken(dqcad.FrameNet(rows), 1)
    assert body.volume > 0
