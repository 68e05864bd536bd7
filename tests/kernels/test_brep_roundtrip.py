"""The two mechanisms that keep a B-rep whole through OCCT's STEP reader, tested on their own.

``brep_readback.tighten_sections`` (a Boolean's section edges within half the reader's 1e-7 mm
floor of their faces) and ``brep_readback.readable_orientation`` (a shell that the reader's
infinite-point classification does not turn inside out).  The end-to-end cases, judged by
OCP's reader and FreeCAD, are in ``test_brep_demanding.py``.
"""

from __future__ import annotations

import pytest

import dqcad

pytest.importorskip("OCP")


def _largest_deviation(shape) -> float:
    from dqcad.kernels import brep_readback

    return max(
        (deviation for *_, deviation in brep_readback._section_edges(shape, 200)), default=0.0
    )


def _drilled_tube():
    axis = dqcad.FrameCurve(
        [dqcad.frame((0, 0, 0)), dqcad.frame((0, 0, 40), rotate=(0, 0, 90))], method="lerp"
    )
    tube = dqcad.sweep(dqcad.annulus(8, 6.5), axis)
    bore = dqcad.cylinder(3, 30, center=True).moved(dqcad.translate(0, 0, 20) * dqcad.rotate_y(90))
    return tube, bore


def test_section_edges_are_rebuilt_on_a_copy_within_half_the_reader_floor():
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut

    from dqcad.kernels import brep, brep_occ, brep_readback

    tube, bore = _drilled_tube()
    operands = [brep.shape_of(tube), brep.shape_of(bore)]
    raw = BRepAlgoAPI_Cut(*operands).Shape()  # OCCT's own Boolean, untouched
    assert _largest_deviation(raw) > brep_readback.READER_TOLERANCE
    volume = brep_occ.volume_of(raw)
    tight, rebuilt = brep_readback.tighten_sections(raw)
    assert rebuilt > 0 and not tight.IsSame(raw)
    assert _largest_deviation(tight) == 0.0  # no edge above TIGHTEN_ABOVE is left
    assert _largest_deviation(raw) > brep_readback.READER_TOLERANCE  # the input is kept
    assert brep_occ.volume_of(tight) == pytest.approx(volume, rel=1e-9)
    brep_occ.check_solid(tight, "the tightened cut")


def test_a_shape_without_lagging_edges_is_returned_as_it_is():
    from dqcad.kernels import brep, brep_readback

    plate = brep.shape_of(dqcad.box((20, 20, 4)) - dqcad.box((5, 5, 10)))
    same, rebuilt = brep_readback.tighten_sections(plate)
    assert same.IsSame(plate) and rebuilt == 0


def test_a_shell_is_written_from_a_face_whose_probe_reads_it_outside_out():
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    from dqcad.kernels import brep, brep_occ, brep_readback

    tap = brep.shape_of(dqcad.parts.thread("M6", 10, internal=True))
    assert not brep_readback._classified_outside(tap)  # OCCT's reader would turn this one over
    for shape in (tap, _compound(tap, BRep_Builder(), TopoDS_Compound())):
        fixed = brep_readback.readable_orientation(shape)
        for solid in brep_occ.subshapes(fixed, "solid"):
            assert brep_readback._classified_outside(solid)
        faces = brep_occ.subshapes(fixed, "face")
        assert len(faces) == len(brep_occ.subshapes(tap, "face"))
        assert all(any(f.IsEqual(g) for g in brep_occ.subshapes(tap, "face")) for f in faces)
        assert brep_occ.volume_of(fixed) == pytest.approx(brep_occ.volume_of(tap), rel=1e-12)
    box = brep.shape_of(dqcad.box((3, 4, 5)))
    assert brep_readback.readable_orientation(box).IsSame(box)  # already read right: untouched


def _compound(solid, builder, compound):
    builder.MakeCompound(compound)
    builder.Add(compound, solid)
    return compound
