"""Frame curves and nets by their public constructors: survivors of ``dsl/framecurve.py``'s sample.

Written for docs/testing.md's third mutation run: ``FrameCurve.through`` and ``FrameCurve.fit``
against the poses they are given, and a net attribute's refusal naming the parameter.
"""

from __future__ import annotations

import numpy as np
import pytest

import dqcad
from dqcad.errors import InputError

POSES = [
    dqcad.frame((3.0 * i, np.sin(i), 2.0 * i), rotate=(5.0 * i, 0.0, 10.0 * i)) for i in range(6)
]


def matrix(frame):
    return np.asarray(dqcad.DualQuaternion(frame).as_matrix())


def test_through_makes_a_cubic_bspline_through_every_pose():
    curve = dqcad.FrameCurve.through(POSES)
    assert (curve.kind, curve.degree) == ("bspline", 3)
    ends = curve.evaluate(np.array([0.0, 1.0])).as_matrix()
    assert np.allclose(ends[0], matrix(POSES[0]), atol=1e-9)
    assert np.allclose(ends[1], matrix(POSES[-1]), atol=1e-9)
    # every pose's origin on the path: within a sampling step (under 0.02 mm here) of it
    samples = curve.evaluate(np.linspace(0.0, 1.0, 4001)).as_matrix()[:, :3, 3]
    for pose in POSES:
        assert np.linalg.norm(samples - matrix(pose)[:3, 3], axis=1).min() < 0.02


def test_fit_approximates_the_poses_with_the_control_count_asked_for():
    curve = dqcad.FrameCurve.fit(POSES, 4)
    assert (curve.kind, len(curve)) == ("bspline", 4)
    samples = curve.evaluate(np.linspace(0.0, 1.0, 201)).as_matrix()[:, :3, 3]
    for pose in POSES:  # every pose's origin near the fitted path (the poses lie on a gentle arc)
        assert np.linalg.norm(samples - matrix(pose)[:3, 3], axis=1).min() < 1.0


def test_a_net_attribute_outside_the_domain_is_refused_naming_the_parameter():
    net = dqcad.FrameNet(
        [
            [dqcad.translate(0, 0, 0), dqcad.translate(0, 10, 0)],
            [dqcad.translate(20, 0, 0), dqcad.translate(20, 10, 0)],
        ],
        attributes={"thickness": [[1.0, 2.0], [3.0, 4.0]]},
    )
    assert net.attribute("thickness", [0.5], [0.5]).tolist() == [[2.5]]  # bilinear mean
    with pytest.raises(InputError) as e:
        net.attribute("thickness", [0.5], [1.5])
    assert str(e.value) == "expected v parameters in [0, 1], got 1.5 at index 0"
    with pytest.raises(InputError) as e:
        net.attribute("thickness", [-0.5], [0.5])
    assert str(e.value) == "expected u parameters in [0, 1], got -0.5 at index 0"


@pytest.mark.parametrize(
    ("closed", "where"), [(True, "3 control frames on a closed curve"), (False, "3 control frames")]
)
def test_a_degree_too_high_is_refused_saying_whether_the_curve_is_closed(closed, where):
    frames = [dqcad.frame((10.0 * i, 0.0, 0.0)) for i in range(3)]
    with pytest.raises(InputError) as e:
        dqcad.FrameCurve(frames, kind="bspline", degree=3, closed=closed)
    assert str(e.value) == (
        f"expected degree <= 2 for {where}, got 3; add frames or lower the degree"
    )
