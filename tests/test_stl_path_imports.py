"""The STL path of a sweep loads only what it uses: no manifold3d, B-rep kernel or extras.

Each case runs in a fresh interpreter (a subprocess), as a user's script or ``dqcad build``
would, and reads the modules it loaded (``sys.modules`` at its end). The files written are
judged by trimesh, so a path that skipped work it needed would fail here too.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

ROOT = Path(__file__).resolve().parent.parent

#: Modules a sweep written to STL must not load (heavy, or for other bodies and commands).
NOT_ON_THE_STL_PATH = (
    "manifold3d",
    "build123d",
    "OCP",
    "cadquery",
    "scipy",
    "trimesh",
    "matplotlib",
    "numba",
    "shutil",
    "dqcad.kernels.brep",
    "dqcad.kernels.mesh_transforms",
    "dqcad.bodies.solids",
    "dqcad.bodies.transforms",
    "dqcad.dsl.interpolate",
    "dqcad.dsl.moving_frames",
    "dqcad.render",
    "dqcad.viewer",
    "dqcad.cli.render",
    "dqcad.cli.view",
    "dqcad.cli.info",
)

SCRIPT = """
import sys
import dqcad
curve = dqcad.FrameCurve(
    [dqcad.frame((0, 0, 0)), dqcad.frame((0, 10, 30), rotate=(-20, 0, 0)),
     dqcad.frame((30, 10, 50), rotate=(-20, 40, 30))],
    method="sclerp",
)
dqcad.export(dqcad.sweep(dqcad.{profile}, curve, samples=40, segments=32), sys.argv[1])
print(" ".join(sorted(sys.modules)))
"""


def _loaded_by_script(profile: str, out: Path) -> set[str]:
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT.format(profile=profile), str(out)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    return set(done.stdout.split())


def _judged(path: Path) -> trimesh.Trimesh:
    mesh = trimesh.load(path, file_type="stl")
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    return mesh


@pytest.mark.parametrize("profile", ["circle(3)", "rect(4, 2)", "regular_polygon(6, 3)"])
def test_a_script_sweeping_a_convex_section_to_stl_loads_no_kernel_it_does_not_use(
    tmp_path, profile
):
    out = tmp_path / "sweep.stl"
    loaded = _loaded_by_script(profile, out)
    assert not loaded & set(NOT_ON_THE_STL_PATH), sorted(loaded & set(NOT_ON_THE_STL_PATH))
    assert "dqcad.kernels.mesh" in loaded  # the direct mesh was judged and written
    mesh = _judged(out)
    # 40 rings of the section: strips between them, and two caps of (points - 2) triangles
    points = len(mesh.vertices) // 40
    assert len(mesh.faces) == 2 * 39 * points + 2 * (points - 2)


def test_a_section_with_a_hole_still_loads_manifold3d_for_its_caps(tmp_path):
    """The cap of an annulus is not one convex loop: manifold3d triangulates it."""
    out = tmp_path / "tube.stl"
    loaded = _loaded_by_script("annulus(3, 2)", out)
    assert "manifold3d" in loaded
    assert "dqcad.kernels.brep" not in loaded and "dqcad.bodies.solids" not in loaded
    mesh = _judged(out)
    assert mesh.volume == pytest.approx(mesh.convex_hull.volume, rel=0.9)  # a hollow tube


CLI = """
import runpy, sys
sys.argv = ["dqcad", *sys.argv[1:]]
try:
    runpy.run_module("dqcad", run_name="__main__")  # what python -m dqcad runs
except SystemExit as end:
    print(" ".join(sorted(sys.modules)), file=sys.stderr if end.code else sys.stdout)
    raise
"""


def test_dqcad_build_of_a_sweep_to_stl_loads_one_command_and_no_kernel_it_does_not_use(
    tmp_path,
):
    out = tmp_path / "sweep.stl"
    model = ROOT / "scripts" / "sweep_model.py"
    done = subprocess.run(
        [sys.executable, "-c", CLI, "build", str(model), "-P", "frames=64", "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    loaded = set(done.stdout.split())
    assert {"dqcad.cli.build", "dqcad.pipeline", "dqcad.kernels.mesh"} <= loaded
    assert not loaded & set(NOT_ON_THE_STL_PATH), sorted(loaded & set(NOT_ON_THE_STL_PATH))
    for command in ("params", "sample"):
        assert f"dqcad.cli.{command}" not in loaded
    mesh = _judged(out)
    assert len(mesh.faces) == 2 * 63 * 64 + 2 * 62


def test_the_mirror_scale_and_polyhedron_handlers_load_when_first_needed():
    code = (
        "import sys, dqcad\n"
        "import dqcad.kernels.mesh\n"
        "assert 'dqcad.kernels.mesh_transforms' not in sys.modules\n"
        "body = dqcad.box(2).mirrored((1, 0, 0))\n"
        "print(round(body.volume, 9), 'dqcad.kernels.mesh_transforms' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["8.0", "True"]


def test_an_unknown_node_type_is_still_refused_after_the_handlers_load():
    from dqcad.bodies.tree import Body
    from dqcad.errors import InputError
    from dqcad.kernels import mesh

    class Unknown(Body):
        pass

    with pytest.raises(InputError, match="expected a dqcad Body node"):
        mesh.mesh_handler(Unknown())
    with pytest.raises(InputError, match="expected a dqcad Body node, got int"):
        mesh.mesh_handler(1)


def test_the_convex_strip_is_a_triangulation_of_the_loop_and_refuses_others():
    from dqcad.kernels.mesh_nodes import _convex_strip

    angle = np.linspace(0.0, 2.0 * np.pi, 17, endpoint=False)
    loop = np.c_[3.0 * np.cos(angle) + 1.0, 2.0 * np.sin(angle)]
    tri = _convex_strip(loop)
    a, b, c = (loop[tri[:, k]] for k in range(3))
    doubled = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    assert (doubled > 0).all()  # counter-clockwise, none flat
    assert doubled.sum() / 2 == pytest.approx(3.0 * 2.0 * 17 / 2 * np.sin(2 * np.pi / 17))
    # each loop edge once (the boundary), each inner edge twice in opposite directions
    edges = {tuple(e) for t in tri for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    assert len(edges) == 3 * len(tri)
    boundary = {(i, (i + 1) % 17) for i in range(17)}
    assert boundary <= edges and all((j, i) in edges for i, j in edges - boundary)
    # points along the sides, as a subdivided rectangle has, are fine where no strip is flat
    sides = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [0, 1.0]])
    assert _convex_strip(sides).tolist() == [[0, 1, 4], [1, 3, 4], [1, 2, 3]]
    twice_round = np.c_[np.cos(2 * angle), np.sin(2 * angle)]  # winds twice
    # a point on a side that the strip would make a flat triangle of: (1, 2, 3)
    flat_strip = np.array([[0, 0], [2, 0], [2, 1], [2, 2], [0, 2.0]])
    clockwise = loop[::-1]
    for other in (twice_round, flat_strip, clockwise):
        assert _convex_strip(other) is None


def test_each_lazy_name_of_the_dsl_comes_from_the_module_that_defines_it():
    import importlib

    import dqcad.dsl

    assert set(dqcad.dsl._HOMES) | {"frames"} == set(dqcad.dsl.__all__)
    for name, home in dqcad.dsl._HOMES.items():
        value = getattr(importlib.import_module(f"dqcad.dsl.{home}"), name)
        assert getattr(dqcad.dsl, name) is value
        assert getattr(value, "__module__", f"dqcad.dsl.{home}") == f"dqcad.dsl.{home}", name
