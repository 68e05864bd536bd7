"""Size limits before allocation, overflow in the algebra, the export-time validity judgement."""

from __future__ import annotations

import os
import resource
import subprocess
import sys

import numpy as np
import pytest
import trimesh

import dqcad
from dqcad.errors import GeometryError, InputError
from dqcad.measures import check_exportable

D = dqcad.DualQuaternion
T = dqcad.translate
LINE = dqcad.FrameCurve([dqcad.translate(0, 0, 0), dqcad.translate(10, 0, 0)], kind="bspline")


def capped_python(code: str, memory: int = 3 << 30) -> subprocess.CompletedProcess:
    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))

    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, preexec_fn=cap
    )


# -- limits --------------------------------------------------------------------------------------
def test_a_huge_sphere_is_refused_before_allocating_under_a_memory_cap():
    done = capped_python(
        "import dqcad\n"
        "try:\n    dqcad.sphere(1e9, tolerance=1e-6).export('/dev/null.stl')\n"
        "except dqcad.InputError as e:\n    print('refused:', e)\n"
    )
    assert done.returncode == 0, done.stderr
    assert "refused: a circle of radius 1e+09 mm" in done.stdout
    assert "segments" in done.stdout and "dqcad.limits(segments=" in done.stdout


@pytest.mark.parametrize(
    "make, limit",
    [
        (lambda: dqcad.sphere(1, segments=10**7), "segments"),
        (lambda: dqcad.cylinder(1, 1, segments=10**9), "segments"),
        (lambda: dqcad.sphere(1, segments=40_000), "triangles"),
        (lambda: dqcad.cylinder(1e9, 1, tolerance=1e-6), "segments"),
        (
            lambda: dqcad.pattern(dqcad.box(1), LINE, count=10**6),
            "count",
        ),  # fmt: skip
        (
            lambda: LINE.sample(samples=10**7),
            "samples",
        ),
    ],
)
def test_sizes_past_a_limit_are_refused_with_the_fix(make, limit):
    with pytest.raises(InputError, match=f"limit of .*dqcad.limits\\({limit}="):
        make()


def test_a_sweep_is_estimated_before_its_rings_are_allocated():
    done = capped_python(
        "import dqcad\n"
        "path = dqcad.FrameCurve([dqcad.translate(0, 0, 0), dqcad.translate(0, 0, 100)], "
        "kind='bspline')\n"
        "try:\n    dqcad.sweep(dqcad.circle(5, segments=100_000), path, samples=900_000)\n"
        "except dqcad.InputError as e:\n    print('refused:', e)\n",
        memory=1 << 30,
    )
    assert done.returncode == 0, done.stderr
    assert "refused: the sweep (900,000 sections of 100,000 points)" in done.stdout


def test_limits_can_be_raised_for_a_block_and_are_restored():
    curve = LINE
    with dqcad.limits(samples=10):
        with pytest.raises(InputError, match="limit of 10"):
            curve.sample(samples=11)
        assert dqcad.get_limits().samples == 10
    assert len(curve.sample(samples=11).t) == 11
    with pytest.raises(InputError, match="no limit 'sample'"):
        dqcad.set_limits(sample=3)
    with pytest.raises(InputError, match="positive number"):
        dqcad.set_limits(samples=0)


def test_limits_from_the_environment():
    env = {**os.environ, "DQCAD_LIMITS": "segments=100, zip_ratio=12.5"}
    done = subprocess.run(
        [sys.executable, "-c", "import dqcad; l = dqcad.get_limits(); print(l.segments, "
         "l.zip_ratio)"], capture_output=True, text=True, env=env, check=True,
    )  # fmt: skip
    assert done.stdout.split() == ["100", "12.5"]


# -- overflow in the algebra ---------------------------------------------------------------------
@pytest.mark.parametrize(
    "compute",
    [
        lambda: (
            (D.from_translation((1.7e308, 0, 0)) * D.from_translation((1.7e308, 0, 0))).translation
        ),
        lambda: D.from_translation((1.7e308, 0, 0)) * D.from_translation((1.7e308, 1, 0)).pow(2),
        lambda: D.from_translation((1e300, 0, 0)).pow(1e10),
        lambda: (dqcad.rotate_z(30) * D.from_translation((1e300, 0, 0))).pow(1e300),
        lambda: D.from_translation((1e308, 1e308, 0)).transform_points([1e308, 1e308, 0]),
        lambda: (dqcad.rotate_z(30) * D.from_translation((1e307, 0, 0))).pow(1e5).log(),
    ],
)
def test_arithmetic_overflow_raises_instead_of_returning_inf(compute):
    with np.errstate(all="ignore"), pytest.raises(InputError, match="overflowed|finite"):
        compute()


def test_large_but_finite_results_still_work():
    moved = D.from_translation((1e150, 0, 0)) * D.from_translation((1e150, 0, 0))
    assert moved.translation == pytest.approx([2e150, 0, 0])


# -- the export-time judgement -------------------------------------------------------------------
def test_two_boxes_touching_along_an_edge_are_refused_in_every_mesh_format(tmp_path):
    body = dqcad.box(10) + dqcad.box(10).moved(dqcad.translate(10, 10, 0))
    for suffix in (".stl", ".3mf", ".obj", ".glb"):
        with pytest.raises(GeometryError, match="non-manifold edges"):
            body.export(tmp_path / f"touch{suffix}")
    assert list(tmp_path.iterdir()) == []


def test_a_part_far_from_the_origin_is_refused_in_float32_formats(tmp_path):
    far = dqcad.cylinder(5, 20).moved(dqcad.translate(1e7, 0, 0))
    for suffix in (".stl", ".3mf", ".glb"):
        with pytest.raises(GeometryError, match=r"reach 1e\+07 mm.*resolves only 1 mm.*move"):
            far.export(tmp_path / f"far{suffix}")
    assert list(tmp_path.iterdir()) == []
    near = dqcad.cylinder(5, 20).moved(dqcad.translate(1e3, 0, 0))
    near.export(tmp_path / "near.stl")
    reread = trimesh.load(tmp_path / "near.stl")  # an independent reader
    assert reread.is_watertight and reread.is_volume


def test_check_exportable_refuses_overlapping_and_coincident_shells():
    a = trimesh.creation.box((10, 10, 10))
    for other in (a.copy(), a.copy().apply_translation((3, 0, 0))):
        both = trimesh.util.concatenate([a, other])
        with pytest.raises(GeometryError, match="overlapping|non-manifold"):
            check_exportable(both.vertices, both.faces, False, "x.3mf")
    crossing = trimesh.util.concatenate([a, a.copy().apply_translation((3, 0.5, 0.25))])
    with pytest.raises(GeometryError, match="overlapping or wrongly nested shells"):
        check_exportable(crossing.vertices, crossing.faces, False, "x.3mf")
    m = check_exportable(a.vertices, a.faces, True, "x.stl")
    assert m["valid"] and m["volume"] == pytest.approx(1000.0)


def test_a_sliver_wall_is_refused_as_too_thin_for_float32(tmp_path):
    # The sliver profile is refused where it is made, naming its width and the minimum ...
    with pytest.raises(GeometryError, match=r"about 1e-09 mm wide .* at least 1e-05 mm thick"):
        dqcad.annulus(5, 5 - 1e-9)
    # ... and a sliver left by a Boolean of two bodies is refused when written.
    tube = dqcad.cylinder(5, 10, segments=64)
    sliver = tube - dqcad.cylinder(5 - 1e-9, 12, segments=64).moved(T(0, 0, -1))
    with pytest.raises(GeometryError, match="thinner than float32.*thicker"):
        sliver.export(tmp_path / "sliver.stl")
    assert list(tmp_path.iterdir()) == []


def test_folds_of_near_half_turns_are_named_and_rolls_are_not_folds(tmp_path):
    turned = dqcad.FrameCurve([T(0, 0, 0), T(0, 0, 10) * dqcad.rotate_y(179)])
    with pytest.raises(GeometryError, match=r"folds over itself for path parameter t in \["):
        dqcad.sweep(dqcad.circle(5), turned).mesh()
    # a half roll about the path: the circle maps onto itself, a cylinder (closed form)
    rolled = dqcad.FrameCurve([T(0, 0, 0), T(0, 0, 10) * dqcad.rotate_z(180)])
    body = dqcad.sweep(dqcad.circle(5), rolled)
    body.export(tmp_path / "rolled.stl")
    reread = trimesh.load(tmp_path / "rolled.stl")  # an independent judge
    assert reread.is_volume
    assert reread.volume == pytest.approx(np.pi * 25 * 10, rel=5e-3)
