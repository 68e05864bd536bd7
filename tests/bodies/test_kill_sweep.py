"""Sweeps and lofts against closed forms: the survivors of the seeded sample of ``sweep.py``.

Written for docs/testing.md's third mutation run: a scale given as one number, a loft's
``samples``, chamfered and filleted ends (the removed wedges and quarter-rounds by hand).
"""

from __future__ import annotations

import math

import pytest

import dqcad


def straight(length=20.0):
    return dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, length))], method="lerp")


def test_a_scale_given_as_one_number_scales_both_axes():
    body = dqcad.sweep(dqcad.rect(4.0, 2.0), straight(), scale=1.5)
    assert body.volume == pytest.approx(6.0 * 3.0 * 20.0, rel=1e-12)
    lo, hi = body.bounding_box
    assert [float(x) for x in hi - lo] == pytest.approx([6.0, 3.0, 20.0], rel=1e-12)


def test_a_loft_along_a_curve_has_the_samples_asked_for():
    profiles = [dqcad.rect(4.0, 2.0), dqcad.rect(2.0, 2.0)]
    assert dqcad.loft(profiles, straight(), samples=9).grid.loops[0].shape[0] == 9
    # ruled between two rectangles: a prismatoid, (A0 + 4 Am + A1) h / 6 with Am at 3 x 2
    piece = dqcad.loft(profiles, straight(), samples=9)
    assert piece.volume == pytest.approx((8.0 + 4 * 6.0 + 4.0) * 20.0 / 6.0, rel=1e-12)


def test_chamfered_and_filleted_ends_remove_their_closed_form_volumes():
    # A 10 x 6 x 20 prism, both end faces' edges treated with size 1. A chamfer removes a
    # wedge of c^2 / 2 per unit of perimeter (32 mm), less the overlap of two wedges at each of
    # the 4 corners (a pyramid of c^3 / 3). A fillet removes (1 - pi / 4) r^2 per unit of
    # perimeter, less the overlap of two such removals at each corner,
    # int_0^r (r - sqrt(r^2 - u^2))^2 du = (2 - pi / 2 - 1 / 3) r^3.
    plain = dqcad.sweep(dqcad.rect(10.0, 6.0), straight())
    chamfered = dqcad.sweep(dqcad.rect(10.0, 6.0), straight(), chamfer=1.0)
    filleted = dqcad.sweep(dqcad.rect(10.0, 6.0), straight(), fillet=1.0)
    assert plain.volume == pytest.approx(1200.0, rel=1e-12)
    wedge = 32 * 0.5 - 4 / 3
    assert plain.volume - chamfered.volume == pytest.approx(2 * wedge, rel=1e-9)
    rounds = 32 * (1 - math.pi / 4) - 4 * (2 - math.pi / 2 - 1 / 3)
    # The arcs are faceted within the chordal tolerance: the fillet faces (2 ends x 32 mm x
    # pi / 2 mm) times the tolerance bound the difference from the smooth fillet.
    slack = 2 * 32 * math.pi / 2 * dqcad.get_tolerance().chordal
    assert plain.volume - filleted.volume == pytest.approx(2 * rounds, abs=slack)


def test_an_end_treated_sweep_follows_the_alignment_asked_for():
    # Frames tilted 20 degrees about X along a straight 20 mm path: aligned to the tangent the
    # chamfered prism stands upright (10 x 6 x 20, the chamfer's closed form as above).
    tilted = dqcad.FrameCurve(
        [dqcad.frame((0, 0, z), rotate=(20, 0, 0)) for z in (0.0, 20.0)], method="lerp"
    )
    upright = dqcad.sweep(dqcad.rect(10.0, 6.0), tilted, chamfer=1.0, align="tangent")
    assert upright.volume == pytest.approx(1200.0 - 2 * (32 * 0.5 - 4 / 3), rel=1e-9)
    lo, hi = upright.bounding_box
    assert [float(x) for x in (*lo, *hi)] == pytest.approx([-5, -3, 0, 5, 3, 20], abs=1e-9)
    # as the frames stand, the sections are tilted: a shorter reach across y
    leaning = dqcad.sweep(dqcad.rect(10.0, 6.0), tilted, chamfer=1.0, align="frame")
    assert float(leaning.bounding_box[1][1]) == pytest.approx(3 * math.cos(math.radians(20)))


def test_a_node_stores_its_checked_segment_count():
    # The node's own check (run again by dataclasses.replace) stores the checked int, so a
    # numpy integer does not leak into the node's fields (its repr, equality and cache keys).
    import dataclasses

    import numpy as np

    body = dqcad.sweep(dqcad.circle(3.0), straight(), segments=16)
    again = dataclasses.replace(body, segments=np.int64(24))
    assert type(again.segments) is int and again.segments == 24
    with pytest.raises(dqcad.InputError, match="expected an integer segments >= 3"):
        dataclasses.replace(body, segments=2)
