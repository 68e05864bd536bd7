"""Every gallery model's STEP, at its defaults, read and checked by FreeCAD itself.

FreeCAD's Python modules are built for the system's ``python3``: the check runs there, in a
subprocess, on files this test writes with dqcad.  ``shape.check(True)`` is FreeCAD's BOP check
(curve on surface, C0 geometry, self-interference); a STEP passes when it reads as one closed,
valid solid that passes it and has no faceted face (a degree-1 direction with many poles).
"""

from __future__ import annotations

import glob
import json
import os
import runpy
import shutil
import subprocess
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: Gallery models whose STEP does not pass yet, and why (open work, listed so it stays visible):
#: they are not built here, to keep the test's time bounded.
NOT_YET: dict[str, str] = {}
GALLERY = sorted(
    p
    for p in (ROOT / "gallery").glob("*.py")
    if "\ndef build(" in p.read_text(encoding="utf-8") and p.stem not in NOT_YET
)


def freecad_library() -> str | None:
    """The folder holding FreeCAD's ``Part.so`` for the system python3, or None."""
    for pattern in ("/usr/lib/freecad-python3/lib/Part.so", "/usr/lib/freecad*/lib/Part.so"):
        found = sorted(glob.glob(pattern))
        if found:
            return os.path.dirname(found[0])
    return None


SYSTEM_PYTHON = "/usr/bin/python3"

JUDGE = textwrap.dedent(
    """
    import json, sys
    sys.path.append(sys.argv[1])
    import FreeCAD, Part  # FreeCAD first: Part alone does not load
    for path in sys.argv[2:]:
        r = {"file": path}
        try:
            s = Part.read(path)
            r["solids"] = len(s.Solids)
            r["closed"] = bool(s.Shells) and all(sh.isClosed() for sh in s.Shells)
            r["valid"] = s.isValid()
            try:
                s.check(True)
                r["bop"] = "ok"
            except Exception as error:
                r["bop"] = " ".join(str(error).split())[:300]
            r["volume"] = s.Volume
            r["faceted"] = sum(
                1 for f in s.Faces
                if type(f.Surface).__name__ == "BSplineSurface"
                and ((f.Surface.UDegree == 1 and f.Surface.NbUPoles > 8)
                     or (f.Surface.VDegree == 1 and f.Surface.NbVPoles > 8))
            )
        except Exception as error:
            r["error"] = str(error)[:300]
        print(json.dumps(r), flush=True)
    """
)


def judge_bodies(bodies: dict, folder: Path) -> dict:
    """Write each body's STEP and judge them all in one FreeCAD run: name -> (record, volume).

    Parameters
    ----------
    bodies : dict name -> callable returning a dqcad Body
    folder : Path
        Where the files go (removed afterwards).
    """
    library = freecad_library()
    if library is None or not Path(SYSTEM_PYTHON).exists():
        pytest.skip("FreeCAD is not installed (apt-get install freecad)")
    pytest.importorskip("OCP")
    files, volumes = [], {}
    for name, build in bodies.items():
        body = build()
        path = folder / f"{name}.step"
        body.export(path)
        files.append(str(path))
        volumes[str(path)] = body.volume
    done = subprocess.run(
        [SYSTEM_PYTHON, "-c", JUDGE, library, *files],
        capture_output=True,
        text=True,
        timeout=600,
        env={"PATH": "/usr/bin:/bin", "HOME": str(folder)},
    )
    results = {}
    for line in done.stdout.splitlines():
        if line.startswith("{"):
            record = json.loads(line)
            results[Path(record["file"]).stem] = (record, volumes[record["file"]])
    shutil.rmtree(folder, ignore_errors=True)
    return results


@pytest.fixture(scope="module")
def judged(tmp_path_factory):
    scripts = {p.stem: (lambda p=p: runpy.run_path(str(p))["build"]()) for p in GALLERY}
    return judge_bodies(scripts, tmp_path_factory.mktemp("gallery_step"))


def exact_vase():
    """The twisted hexagonal vase of a 14 x 24 LERP net, 1.2 mm wall along the frames' Z."""
    import dqcad

    from .test_brep_net import WALL, vase_net

    return dqcad.thicken(vase_net(base=0), WALL, side="in", bottom=True, along="z")


def exact_loft():
    """A loft of four rounded rectangles along a twisting LERP Bézier: exact faces."""
    import dqcad

    from .test_brep_loft import CURVES, rounded

    return dqcad.loft(rounded(4), CURVES["bezier3"]())


#: Demanding B-rep cases beyond the gallery, judged by FreeCAD the same way.
CASES = {"exact_lerp_vase": exact_vase, "exact_lerp_loft": exact_loft}


@pytest.fixture(scope="module")
def judged_cases(tmp_path_factory):
    return judge_bodies(CASES, tmp_path_factory.mktemp("case_step"))


@pytest.mark.parametrize("name", sorted(CASES))
def test_freecad_accepts_the_demanding_cases(judged_cases, name):
    record, mesh_volume = judged_cases[name]
    assert "error" not in record, record
    assert record["solids"] == 1 and record["closed"] and record["valid"], record
    assert record["bop"] == "ok", record
    assert record["faceted"] == 0, record
    # FreeCAD's fixed Gauss rule reads faces of degree 6 to within a percent.
    assert record["volume"] == pytest.approx(mesh_volume, rel=0.01)


@pytest.mark.parametrize("script", GALLERY, ids=lambda p: p.stem)
def test_freecad_accepts_the_gallery_step(judged, script):
    record, mesh_volume = judged[script.stem]
    assert "error" not in record, record
    assert record["solids"] == 1 and record["closed"] and record["valid"], record
    assert record["bop"] == "ok", record
    assert record["faceted"] == 0, record
    # FreeCAD's volume of our STEP against dqcad's mesh of the same model.
    assert record["volume"] == pytest.approx(mesh_volume, rel=0.01)


def bounded_bodies() -> dict:
    """A ScLERP sweep, a DLB sweep, a screw with pitch and a callable scale: fitted faces."""
    import numpy as np

    import dqcad

    start, middle = dqcad.frame(), dqcad.frame((10, 0, 25), rotate=(0, 35, 60))
    end = dqcad.frame((30, 10, 40), rotate=(20, 80, 100))
    helix = dqcad.frame((8, 0, 0), rotate=(-90, 0, 0))

    def grow(t):
        return 1.0 + 0.5 * np.asarray(t, dtype=float)

    return {
        "sclerp": dqcad.sweep(
            dqcad.rect(6, 4, radius=1), dqcad.FrameCurve([start, middle, end], method="sclerp")
        ),
        "dlb": dqcad.sweep(dqcad.circle(3), dqcad.FrameCurve([start, middle, end], method="dlb")),
        "screw": dqcad.sweep(
            dqcad.rect(3, 2), dqcad.FrameCurve([helix, dqcad.screw(540, 12) * helix])
        ),
        "scale": dqcad.sweep(
            dqcad.annulus(3, 1.5), dqcad.FrameCurve([start, middle, end]), scale=grow
        ),
    }


def test_freecad_accepts_bounded_sweeps(tmp_path):
    library = freecad_library()
    if library is None or not Path(SYSTEM_PYTHON).exists():
        pytest.skip("FreeCAD is not installed (apt-get install freecad)")
    pytest.importorskip("OCP")
    from dqcad.kernels import brep

    files, volumes = [], {}
    for name, body in bounded_bodies().items():
        path = tmp_path / f"{name}.step"
        body.export(path)
        assert brep.face_report(body)["fitted_faces"] > 0  # these are the approximated faces
        files.append(str(path))
        volumes[name] = body.volume
    done = subprocess.run(
        [SYSTEM_PYTHON, "-c", JUDGE, library, *files],
        capture_output=True,
        text=True,
        timeout=300,
        env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)},
    )
    records = [json.loads(x) for x in done.stdout.splitlines() if x.startswith("{")]
    assert len(records) == len(files), done.stderr[-2000:]
    for record in records:
        assert "error" not in record, record
        assert record["solids"] == 1 and record["closed"] and record["valid"], record
        assert record["bop"] == "ok", record
        assert record["faceted"] == 0, record
        assert record["volume"] == pytest.approx(volumes[Path(record["file"]).stem], rel=0.01)
