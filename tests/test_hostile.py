"""A hostile corpus: several hundred bad inputs to the library, models, parameters, files and CLI.

Every case names the error class it must raise (or the exit status the command must give) and
words its message must contain: what was wrong, where, and often the fix. Each case is judged

* ``good``: the named error with those words, and no file or temporary left behind;
* ``weak``: a failure, but another error class, a generic message or another exit status;
* ``bad``: a crash (an exception outside the dqcad family, an "internal error"), a hang, a
  success where a failure is due (a wrong solid called valid), or a stray file.

The corpus must have no bad case and under 2 % weak ones; each test prints its counts. Cases
that could exhaust memory or hang run in a subprocess with a memory cap (``RLIMIT_AS``) and a
timeout. Hypothesis adds random inputs (bounded example counts) where a property fits.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import zipfile
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dqcad
from dqcad.cli.info import measure_file
from dqcad.errors import (
    DqcadError,
    ExportError,
    GeometryError,
    InputError,
    ModelError,
)
from dqcad.limits import per_sample
from dqcad.models import load_model, load_parameter_sets
from dqcad.pipeline import build_model

D = dqcad.DualQuaternion
T = dqcad.translate
MEMORY_CAP = 2 << 30


@dataclass
class Case:
    """One hostile input: what runs, the error it must give, words its message must contain."""

    name: str
    run: Any  # a callable
    error: type[BaseException] | tuple[type[BaseException], ...] = InputError
    words: tuple[str, ...] = ()
    folder: Path | None = None  # must hold no new file afterwards
    keep: set[str] = field(default_factory=set)


def no_stray_files(case: Case) -> bool:
    if case.folder is None:
        return True
    return {p.name for p in case.folder.iterdir()} <= case.keep


def judge(case: Case) -> tuple[str, str]:
    """``(outcome, detail)`` of one case."""
    try:
        result = case.run()
    except case.error as exc:
        text = str(exc)
        if not no_stray_files(case):
            return "bad", f"stray file: {sorted(p.name for p in case.folder.iterdir())}"
        missing = [w for w in case.words if w.lower() not in text.lower()]
        if missing:
            return "weak", f"message lacks {missing}: {text[:200]}"
        return "good", ""
    except DqcadError as exc:
        return "weak", f"{type(exc).__name__} instead of {case.error}: {str(exc)[:200]}"
    except Exception as exc:  # noqa: BLE001 - a crash is the outcome being judged
        return "bad", f"crash {type(exc).__name__}: {str(exc)[:200]}"
    return "bad", f"accepted: {result!r}"[:200]


def run_corpus(cases: list[Case], label: str) -> Counter:
    counts: Counter = Counter()
    problems = []
    for case in cases:
        outcome, detail = judge(case)
        counts[outcome] += 1
        if outcome != "good":
            problems.append(f"{outcome}: {case.name}: {detail}")
    print(f"\n{label}: {len(cases)} cases, {dict(counts)}")
    for line in problems:
        print("  " + line)
    assert counts["bad"] == 0, "\n".join(problems)
    assert counts["weak"] <= 0.02 * len(cases), "\n".join(problems)
    return counts


# -- the library ---------------------------------------------------------------------------------
NOT_POSITIVE = [0, -1, -1e-300, float("nan"), float("inf"), -float("inf"), None, "abc", [1, 2],
                {}, object(), complex(1, 1), np.float32("nan")]  # fmt: skip
NOT_FINITE = [float("nan"), float("inf"), -float("inf"), None, "abc", [1, 2], object(),
              complex(0, 1)]  # fmt: skip


def library_cases() -> list[Case]:
    cases: list[Case] = []
    positive_args = {
        "box": lambda v: dqcad.box(v),
        "box y": lambda v: dqcad.box((1, v, 1)),
        "cylinder r": lambda v: dqcad.cylinder(v, 1),
        "cylinder h": lambda v: dqcad.cylinder(1, v),
        "sphere r": lambda v: dqcad.sphere(v),
        "circle r": lambda v: dqcad.circle(v),
        "rect w": lambda v: dqcad.rect(v, 1),
        "rect h": lambda v: dqcad.rect(1, v),
        "tolerance chordal": lambda v: dqcad.tolerance(chordal=v).__enter__(),
        "tolerance angular": lambda v: dqcad.tolerance(angular=v).__enter__(),
    }
    for name, make in positive_args.items():
        for value in NOT_POSITIVE:
            if value is None and name.startswith("tolerance"):
                continue  # None keeps the tolerance in force
            cases.append(Case(f"{name}={value!r}", lambda make=make, v=value: make(v),
                              InputError, ("expected",)))  # fmt: skip
    finite_args = {
        "translate x": lambda v: T(v, 0, 0),
        "rotate_z": lambda v: dqcad.rotate_z(v),
        "rotate_x": lambda v: dqcad.rotate_x(v),
        "DualQuaternion": lambda v: D([1, 0, 0, 0, v, 0, 0, 0]),
        "from_translation": lambda v: D.from_translation((0, v, 0)),
        "from_axis_angle angle": lambda v: D.from_axis_angle((0, 0, 1), v),
        "pow": lambda v: T(1, 0, 0).pow(v),
    }
    batches = {"from_axis_angle angle", "pow"}  # a list of values is a batch there
    for name, make in finite_args.items():
        for value in NOT_FINITE:
            if name in batches and isinstance(value, list):
                continue
            cases.append(Case(f"{name}={value!r}", lambda make=make, v=value: make(v),
                              InputError, ("expected",)))  # fmt: skip
    for segments in (0, 2, -5, 2.5, "8", True, float("nan"), 10**7, 10**12):
        for name, make in {
            "sphere": lambda s: dqcad.sphere(1, segments=s),
            "cylinder": lambda s: dqcad.cylinder(1, 1, segments=s),
        }.items():
            cases.append(Case(f"{name} segments={segments!r}",
                              lambda make=make, s=segments: make(s), InputError,
                              ("segments",)))  # fmt: skip
    line = dqcad.FrameCurve([T(0, 0, 0), T(10, 0, 0)], kind="bspline")
    for samples in (0, 1, -1, 2.5, "10", None if False else 10**7, 10**9):
        cases.append(Case(f"sample samples={samples!r}",
                          lambda s=samples: line.sample(samples=s), InputError,
                          ("samples",)))  # fmt: skip
    for count in (0, -3, 1.5, "4", 10**6, 10**9):
        cases.append(Case(f"pattern count={count!r}",
                          lambda c=count: dqcad.pattern(dqcad.box(1), line, count=c),
                          InputError, ("count",)))  # fmt: skip
    dq = [
        ("zero rotation", lambda: D(np.zeros(8)), ("zero",)),
        ("shape 7", lambda: D(np.zeros(7)), ("shape",)),
        ("shape (2, 3)", lambda: D(np.zeros((2, 3))), ("shape",)),
        ("strings", lambda: D(["a"] * 8), ("numbers",)),
        ("compose with array", lambda: T(1, 0, 0) * np.eye(4), ("DualQuaternion",)),
        ("matrix with scale", lambda: D.from_matrix(np.diag([2.0, 2, 2, 1])), ("rotation",)),
        ("matrix nan", lambda: D.from_matrix(np.full((4, 4), np.nan)), ("finite",)),
        ("matrix shape", lambda: D.from_matrix(np.eye(3)), ("4, 4",)),
        ("axis zero", lambda: D.from_axis_angle((0, 0, 0), 1.0), ("axis",)),
        ("euler seq", lambda: D.from_euler("xyq", (1, 2, 3)), ("seq",)),
        ("overflow product",
         lambda: (D.from_translation((1.7e308, 0, 0)) * D.from_translation((1.7e308, 0, 0)))
         .translation, ("overflowed",)),
        ("overflow pow", lambda: D.from_translation((1e300, 0, 0)).pow(1e10), ("overflowed",)),
        ("overflow screw pow",
         lambda: (dqcad.rotate_z(30) * D.from_translation((1e300, 0, 0))).pow(1e300),
         ("overflowed",)),
        ("overflow points",
         lambda: D.from_translation((1e308, 0, 0)).transform_points([1e308, 0, 0]),
         ("overflowed",)),
        ("batch mismatch", lambda: D(np.tile([1.0, 0, 0, 0, 0, 0, 0, 0], (3, 1)))
         * D(np.tile([1.0, 0, 0, 0, 0, 0, 0, 0], (2, 1))), ("batch",)),
    ]  # fmt: skip
    for name, run, words in dq:
        cases.append(Case(f"algebra {name}", run, (InputError, TypeError), words))
    curves = [
        ("no frames", lambda: dqcad.FrameCurve([]), ("frame",)),
        ("one frame", lambda: dqcad.FrameCurve([T(0, 0, 0)]), ("2",)),
        ("nan frame", lambda: dqcad.FrameCurve([np.full((4, 4), np.nan), np.eye(4)]),
         ("finite",)),
        ("kind", lambda: dqcad.FrameCurve([T(0, 0, 0), T(1, 0, 0)], kind="nurbs"), ("kind",)),
        ("method", lambda: dqcad.FrameCurve([T(0, 0, 0), T(1, 0, 0)], method="slerp"),
         ("method",)),
        ("degree", lambda: dqcad.FrameCurve([T(0, 0, 0), T(1, 0, 0)], kind="bspline",
                                            degree=0), ("degree",)),
        ("evaluate nan", lambda: line.evaluate(np.nan), ("t in [0, 1]",)),
        ("sample tolerance", lambda: line.sample(tolerance=-1), ("tolerance",)),
    ]  # fmt: skip
    for name, run, words in curves:
        cases.append(Case(f"curve {name}", run, InputError, words))
    shapes = [
        ("sweep coincident frames",
         lambda: dqcad.sweep(dqcad.circle(5), [T(0, 0, 0), T(0, 0, 0)]).mesh(),
         GeometryError, ("frames 0 and 1",)),
        ("sweep not a profile",
         lambda: dqcad.sweep("circle", [T(0, 0, 0), T(0, 0, 1)]), InputError, ("Profile",)),
        ("empty difference", lambda: (dqcad.box(1) - dqcad.box(2)).mesh(), GeometryError,
         ("empty",)),
        ("empty intersection",
         lambda: (dqcad.box(1) & dqcad.box(1).moved(T(5, 0, 0))).mesh(), GeometryError,
         ("empty",)),
        ("body plus int", lambda: dqcad.box(1) + 1, InputError, ("Body",)),
        ("pattern no frames", lambda: dqcad.pattern(dqcad.box(1), []), InputError,
         ("pattern",)),
        ("moved by nan", lambda: dqcad.box(1).moved(np.full((4, 4), np.nan)), InputError,
         ("finite",)),
        ("polygon of 2 points", lambda: dqcad.polygon([[0, 0], [1, 1]]), GeometryError,
         ("3",)),
        ("polygon nan", lambda: dqcad.polygon([[0, 0], [1, np.nan], [0, 1]]), InputError,
         ("finite",)),
        ("polygon collinear", lambda: dqcad.polygon([[0, 0], [1, 0], [2, 0]]),
         GeometryError, ("zero area",)),
        ("annulus inner = outer", lambda: dqcad.annulus(5, 5), (InputError, GeometryError),
         ("annulus",)),
    ]  # fmt: skip
    for name, run, error, words in shapes:
        cases.append(Case(name, run, error, words))
    return cases


def test_library_corpus():
    run_corpus(library_cases(), "library")


def test_exports_corpus(tmp_path):
    far = dqcad.cylinder(5, 20).moved(T(1e7, 0, 0))
    touching = dqcad.box(10) + dqcad.box(10).moved(T(10, 10, 0))
    cases = []
    for suffix in (".stl", ".3mf", ".glb"):
        cases.append(Case(f"far from origin {suffix}", lambda s=suffix: far.export(
            tmp_path / f"far{s}"), GeometryError, ("1e+07", "move"), tmp_path))  # fmt: skip
    for suffix in (".stl", ".3mf", ".obj", ".glb"):
        cases.append(Case(f"touching boxes {suffix}", lambda s=suffix: touching.export(
            tmp_path / f"touch{s}"), GeometryError, ("non-manifold",), tmp_path))  # fmt: skip
    for name, target, words in [
        ("no suffix", tmp_path / "part", ("suffix",)),
        ("unknown suffix", tmp_path / "part.xyz", ("suffix",)),
        ("a folder", tmp_path, ("suffix",)),
        ("missing folder", tmp_path / "missing" / "part.stl", ("does not exist",)),
        ("a path of NUL", str(tmp_path / "a\0b.stl"), ("cannot",)),
    ]:
        cases.append(Case(f"export to {name}", lambda t=target: dqcad.box(1).export(t),
                          (ExportError, InputError), words, tmp_path))  # fmt: skip
    cases.append(Case("export a number", lambda: dqcad.export(3, tmp_path / "x.stl"),
                      InputError, ("Body",), tmp_path))  # fmt: skip
    run_corpus(cases, "exports")


# -- parameters ----------------------------------------------------------------------------------
PARAM_MODEL = '''\
"""A model with one parameter of every kind."""
import enum
from typing import Annotated, Literal

import dqcad
from dqcad import Param


class Finish(enum.Enum):
    MATTE = "matte"
    GLOSS = "gloss"


def build(
    count: int = 3,
    size: float = 1.0,
    flag: bool = False,
    label: str = "a",
    sizes: tuple[float, float] = (1.0, 2.0),
    finish: Finish = Finish.MATTE,
    mode: Literal["fast", "fine"] = "fast",
    bounded: Annotated[float, Param(min=1, max=10)] = 5.0,
):
    return dqcad.box(size)
'''

BAD_ASSIGNMENTS = [
    ("count=abc", "count"), ("count=1.5", "count"), ("count=nan", "count"),
    ("count=inf", "count"), ("count=", "count"), ("count=1e400", "count"),
    ("size=abc", "size"), ("size=nan", "size"), ("size=inf", "size"), ("size=-inf", "size"),
    ("size=", "size"), ("size=1,2", "size"), ("size=0x", "size"),
    ("flag=maybe", "flag"), ("flag=2", "flag"), ("flag=", "flag"),
    ("sizes=1", "sizes"), ("sizes=1,2,3", "sizes"), ("sizes=a,b", "sizes"),
    ("sizes=[1, nan]", "sizes"), ("finish=shiny", "finish"), ("finish=", "finish"),
    ("mode=slow", "mode"), ("bounded=0", "bounded"), ("bounded=11", "bounded"),
    ("bounded=nan", "bounded"), ("nosuch=1", "nosuch"), ("=1", "name=value"),
    ("count", "name=value"), ("1count=2", "name=value"), ("count=\x00", "count"),
    ("size=" + "9" * 5000, "size"), ("count=" + "9" * 5000 + ".5", "count"),
]  # fmt: skip

BAD_JSON_VALUES = [
    ("count", 1.5), ("count", "x"), ("count", None), ("count", [1]), ("count", True),
    ("size", "nan"), ("size", None), ("size", {}), ("size", [1.0]), ("size", True),
    ("flag", "maybe"), ("flag", 3), ("sizes", [1]), ("sizes", "1"), ("sizes", [1, "a"]),
    ("finish", "shiny"), ("finish", 3), ("mode", "slow"), ("bounded", 100), ("bounded", -1),
    ("label", 3), ("label", None), ("nosuch", 1),
]  # fmt: skip


def test_parameter_corpus(tmp_path):
    path = tmp_path / "params_model.py"
    path.write_text(PARAM_MODEL)
    model = load_model(path)
    cases = [
        Case(f"-P {text!r}", lambda t=text: model.resolve({}, [t]), InputError, (name,))
        for text, name in BAD_ASSIGNMENTS
    ]
    cases += [
        Case(f"json {name}={value!r}", lambda n=name, v=value: model.resolve({n: v}),
             InputError, (name,))
        for name, value in BAD_JSON_VALUES
    ]  # fmt: skip
    run_corpus(cases, "parameters")
    # and values that must pass exactly
    assert model.resolve({}, ["count=9007199254740993"])["count"] == 9007199254740993
    assert model.resolve({"count": 9007199254740993})["count"] == 9007199254740993


PARAM_FILES = [
    (b"", "not valid JSON"), (b"{", "not valid JSON"), (b"[]", "expected a JSON object"),
    (b"null", "expected a JSON object"), (b'"sets"', "expected a JSON object"),
    (b'{"parameterSets": []}', "expected a JSON object"),
    (b'{"parameterSets": {}}', "empty"),
    (b'{"parameterSets": {"a": 1}}', "must be an object"),
    (b'{"parameterSets": {"a": []}}', "must be an object"),
    (b'{"parameterSets": {"": {}}}', "file name"),
    (b'{"parameterSets": {"a/b": {}}}', "file name"),
    (b'{"parameterSets": {"a\\u0000": {}}}', "file name"),
    (b'{"parameterSets": {"a": {}}, "fileFormatVersion": "2"}', "fileFormatVersion"),
    (b"\xff\xfe{}", "UTF-8"), (b'{"parameterSets": {"\xc3": {}}}', "UTF-8"),
    (b"[" * 100_000 + b"]" * 100_000, "levels deep"),
    (b'{"a": ' * 200 + b"1" + b"}" * 200, "levels deep"),
    (b'{"parameterSets": {"a": {"x": ' + b"[" * 1000 + b"]" * 1000 + b"}}}", "levels deep"),
    (b'{"parameterSets": {"a": {}}} trailing', "not valid JSON"),
    (b"\x00" * 100, "not valid JSON"), (b"NaN", "expected a JSON object"),
]  # fmt: skip


def test_parameter_file_corpus(tmp_path):
    cases = []
    for index, (content, words) in enumerate(PARAM_FILES):
        path = tmp_path / f"sets{index}.json"
        path.write_bytes(content)
        cases.append(Case(f"params file {content[:40]!r}", lambda p=path: load_parameter_sets(p),
                          InputError, (words, path.name)))  # fmt: skip
    cases.append(Case("params file missing", lambda: load_parameter_sets(tmp_path / "no.json"),
                      InputError, ("no.json",)))  # fmt: skip
    cases.append(Case("params file is a folder", lambda: load_parameter_sets(tmp_path),
                      InputError, ("cannot read",)))  # fmt: skip
    run_corpus(cases, "parameter files")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=200))
def test_random_parameter_files_are_input_errors_or_sets(data):
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "sets.json"
        path.write_bytes(data)
        try:
            sets = load_parameter_sets(path)
        except InputError as exc:
            assert "sets.json" in str(exc)
        else:
            assert isinstance(sets, dict) and sets


@settings(max_examples=60, deadline=None)
@given(st.text(max_size=40))
def test_random_assignments_parse_or_are_input_errors(text):
    model = _param_model()
    try:
        model.resolve({}, [f"size={text}"])
    except InputError as exc:
        assert "size" in str(exc)


_MODEL_CACHE: dict[str, Any] = {}


def _param_model():
    if "model" not in _MODEL_CACHE:
        import tempfile

        folder = Path(tempfile.mkdtemp())
        (folder / "params_model.py").write_text(PARAM_MODEL)
        _MODEL_CACHE["model"] = load_model(folder / "params_model.py")
    return _MODEL_CACHE["model"]


# -- model scripts -------------------------------------------------------------------------------
HEADER = "import dqcad\nimport sys, os\n"
MODELS = {
    "syntax": ("def build(:\n    pass\n", ("SyntaxError",)),
    "no build": ("x = 1\n", ("no build()",)),
    "build not callable": ("build = 3\n", ("no build()",)),
    "import error": ("import no_such_module_xyz\ndef build():\n    pass\n",
                     ("no_such_module_xyz",)),
    "top raises": ("raise ValueError('bad top')\ndef build():\n    pass\n", ("bad top",)),
    "top exits": ("sys.exit(0)\ndef build():\n    pass\n", ("sys.exit",)),
    "top exits text": ("sys.exit('bye')\ndef build():\n    pass\n", ("sys.exit", "bye")),
    "build exits": ("def build():\n    sys.exit(0)\n", ("sys.exit",)),
    "build exits 3": ("def build():\n    sys.exit(3)\n", ("sys.exit",)),
    "build raise SystemExit": ("def build():\n    raise SystemExit\n", ("sys.exit",)),
    "returns None": ("def build():\n    pass\n", ("returned None",)),
    "returns int": ("def build():\n    return 3\n", ("int",)),
    "returns str": ("def build():\n    return 'box'\n", ("str",)),
    "returns list": ("def build():\n    return [dqcad.box(1)]\n", ("list",)),
    "returns empty dict": ("def build():\n    return {}\n", ("empty dict",)),
    "dict bad key": ("def build():\n    return {1: dqcad.box(1)}\n", ("part names",)),
    "dict key ..": ("def build():\n    return {'..': dqcad.box(1)}\n", ("part names",)),
    "dict key slash": ("def build():\n    return {'a/b': dqcad.box(1)}\n", ("part names",)),
    "dict value": ("def build():\n    return {'a': 3}\n", ("'a'",)),
    "raises": ("def build():\n    raise RuntimeError('boom')\n", ("boom", ":4 in build()")),
    "zero division": ("def build():\n    return 1 / 0\n", ("ZeroDivisionError",)),
    "recursion": ("def f(n):\n    return f(n + 1)\ndef build():\n    return f(0)\n",
                  ("RecursionError",)),
    "dqcad error": ("def build():\n    return dqcad.box(-1)\n", ("box", ":4 in build()")),
    "empty result": ("def build():\n    return dqcad.box(1) - dqcad.box(2)\n", ("empty",)),
    "param no default": ("def build(x):\n    return dqcad.box(1)\n", ("default",)),
    "param bad type": ("def build(x: object = object()):\n    return dqcad.box(1)\n",
                       ("x",)),
    "memory error": ("def build():\n    raise MemoryError\n", ("MemoryError",)),
    "keyboard-like": ("def build():\n    raise GeneratorExit\n", ("GeneratorExit",)),
    "huge sphere": ("def build():\n    return dqcad.sphere(1e9, tolerance=1e-6)\n",
                    ("segments", "limit")),
    "huge samples": (
        "def build():\n    c = dqcad.FrameCurve([dqcad.translate(0,0,0), "
        "dqcad.translate(1,0,0)], kind='bspline')\n    return dqcad.sweep(dqcad.circle(1), c, "
        "samples=10**7)\n", ("samples", "limit")),
    "overflow": ("def build():\n    return dqcad.box(1).moved(dqcad.DualQuaternion"
                 ".from_translation((1e300, 0, 0)).pow(1e10))\n", ("overflowed",)),
    "far away": ("def build():\n    return dqcad.cylinder(5, 20).moved(dqcad.translate(1e7, 0, "
                 "0))\n", ("move",)),
    "touching": ("def build():\n    return dqcad.box(10) + dqcad.box(10).moved("
                 "dqcad.translate(10, 10, 0))\n", ("non-manifold",)),
}  # fmt: skip


def test_model_script_corpus(tmp_path):
    cases = []
    for index, (name, (source, words)) in enumerate(MODELS.items()):
        path = tmp_path / f"model{index}.py"
        path.write_text(HEADER + source)
        out = tmp_path / f"out{index}"
        out.mkdir()
        cases.append(
            Case(f"model {name}",
                 lambda p=path, o=out: build_model(p, {}, [o / "part.stl", o / "part.3mf"]),
                 (ModelError, InputError), (*words, path.name), out)
        )  # fmt: skip
    counts = run_corpus(cases, "model scripts")
    assert sum(counts.values()) == len(MODELS)


# -- files given to dqcad info -------------------------------------------------------------------
def _zip(entries: dict[str, bytes]) -> bytes:
    import io

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in entries.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def _model_xml(vertices: str, triangles: str, item: str = "<item objectid='1'/>") -> bytes:
    return (
        "<model unit='millimeter'><resources><object id='1'><mesh><vertices>"
        f"{vertices}</vertices><triangles>{triangles}</triangles></mesh></object></resources>"
        f"<build>{item}</build></model>"
    ).encode()


CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_F = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5),
          (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]  # fmt: skip


def _obj(vertices, faces) -> bytes:
    lines = [f"v {x} {y} {z}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return ("\n".join(lines) + "\n").encode()


def _stl(vertices, faces) -> bytes:
    import struct

    data = b"\0" * 80 + struct.pack("<I", len(faces))
    for face in faces:
        data += struct.pack("<3f", 0, 0, 0)
        for index in face:
            data += struct.pack("<3f", *vertices[index])
        data += b"\0\0"
    return data


def _xml_vertices(vertices) -> str:
    return "".join(f"<vertex x='{x}' y='{y}' z='{z}'/>" for x, y, z in vertices)


def _xml_triangles(faces) -> str:
    return "".join(f"<triangle v1='{a}' v2='{b}' v3='{c}'/>" for a, b, c in faces)


def info_inputs() -> list[tuple[str, str, bytes, tuple[str, ...]]]:
    """(name, suffix, content, words): each must be an InputError or judged not valid."""
    shifted = [(x + 0.5, y, z) for x, y, z in CUBE_V]
    two = CUBE_V + shifted
    two_f = CUBE_F + [(a + 8, b + 8, c + 8) for a, b, c in CUBE_F]
    nan_v = [(float("nan"), 0, 0)] + CUBE_V[1:]
    inf_v = [(float("inf"), 0, 0)] + CUBE_V[1:]
    open_f = CUBE_F[:-1]
    flipped = CUBE_F[:-1] + [CUBE_F[-1][::-1]]
    inverted = [f[::-1] for f in CUBE_F]
    out = [
        ("empty stl", ".stl", b"", ("neither binary",)),
        ("stl short header", ".stl", b"solid", ()),
        ("stl random", ".stl", os.urandom(1000), ("neither binary",)),
        ("stl count lies", ".stl", b"\0" * 80 + (10**9).to_bytes(4, "little"), ("neither",)),
        ("stl ascii bad number", ".stl", b"solid x\nfacet normal 0 0 0\nouter loop\n"
         b"vertex a b c\nvertex 0 0 0\nvertex 0 0 0\nendloop\nendfacet\n", ("cannot read",)),
        ("stl ascii 2 vertices", ".stl", b"solid x\nvertex 0 0 0\nvertex 1 0 0\n",
         ("multiple of 3",)),
        ("stl nan", ".stl", _stl(nan_v, CUBE_F), ("NaN",)),
        ("stl inf", ".stl", _stl(inf_v, CUBE_F), ("NaN or infinite",)),
        ("stl open", ".stl", _stl(CUBE_V, open_f), ("valid",)),
        ("stl inverted", ".stl", _stl(CUBE_V, inverted), ("valid",)),
        ("stl two overlapping", ".stl", _stl(two, two_f), ("valid",)),
        ("obj empty", ".obj", b"", ("not an OBJ file", "empty")),
        ("obj nan", ".obj", _obj(nan_v, CUBE_F), ("NaN",)),
        ("obj inf", ".obj", _obj(inf_v, CUBE_F), ("NaN",)),
        ("obj open", ".obj", _obj(CUBE_V, open_f), ("valid",)),
        ("obj flipped face", ".obj", _obj(CUBE_V, flipped), ("valid",)),
        ("obj inverted", ".obj", _obj(CUBE_V, inverted), ("valid",)),
        ("obj overlapping cubes", ".obj", _obj(two, two_f), ("valid",)),
        ("obj coincident cubes", ".obj", _obj(CUBE_V + CUBE_V, CUBE_F + [
            (a + 8, b + 8, c + 8) for a, b, c in CUBE_F]), ("valid",)),
        ("obj bad vertex", ".obj", b"v 1 2 x\n", ("expected a vertex",)),
        ("obj short vertex", ".obj", b"v 1 2\n", ("3 coordinates",)),
        ("obj index 0", ".obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ("1-based",)),
        ("obj index out", ".obj", b"v 0 0 0\nf 1 2 3\n", ("does not exist",)),
        ("obj negative out", ".obj", b"v 0 0 0\nf -1 -2 -3\n", ("does not exist",)),
        ("obj bad face", ".obj", b"v 0 0 0\nf a b c\n", ("bad face",)),
        ("obj binary junk", ".obj", os.urandom(500).replace(b"\n", b" "), ()),
        ("3mf not zip", ".3mf", b"not a zip", ("cannot read",)),
        ("3mf empty zip", ".3mf", _zip({}), ("no 3D model",)),
        ("3mf empty model", ".3mf", _zip({"3D/3dmodel.model": b""}), ("malformed XML",)),
        ("3mf bad xml", ".3mf", _zip({"3D/3dmodel.model": b"<model><"}), ("malformed XML",)),
        ("3mf entity", ".3mf", _zip({"3D/3dmodel.model": b"<model>&x;</model>"}),
         ("malformed XML",)),
        ("3mf no items", ".3mf", _zip({"3D/3dmodel.model": b"<model><build/></model>"}),
         ("no items",)),
        ("3mf vertex without x", ".3mf", _zip({"3D/3dmodel.model": _model_xml(
            "<vertex y='0' z='0'/>", "")}), ("'x' attribute",)),
        ("3mf bad number", ".3mf", _zip({"3D/3dmodel.model": _model_xml(
            "<vertex x='one' y='0' z='0'/>", "")}), ("bad number",)),
        ("3mf triangle out of range", ".3mf", _zip({"3D/3dmodel.model": _model_xml(
            _xml_vertices(CUBE_V), "<triangle v1='0' v2='1' v3='99'/>")}), ("does not exist",)),
        ("3mf nan", ".3mf", _zip({"3D/3dmodel.model": _model_xml(
            _xml_vertices(nan_v), _xml_triangles(CUBE_F))}), ("NaN",)),
        ("3mf overlapping", ".3mf", _zip({"3D/3dmodel.model": _model_xml(
            _xml_vertices(CUBE_V), _xml_triangles(CUBE_F),
            "<item objectid='1'/><item objectid='1' transform='1 0 0 0 1 0 0 0 1 0.5 0 0'/>")}),
         ("valid",)),
        ("3mf bad transform", ".3mf", _zip({"3D/3dmodel.model": _model_xml(
            _xml_vertices(CUBE_V), _xml_triangles(CUBE_F),
            "<item objectid='1' transform='1 0 0'/>")}), ("12 numbers",)),
        ("3mf component cycle", ".3mf", _zip({"3D/3dmodel.model": (
            b"<model><resources><object id='1'><components><component objectid='1'/>"
            b"</components></object></resources><build><item objectid='1'/></build></model>")}),
         ("nest too deep",)),
    ]  # fmt: skip
    return out


def test_info_file_corpus(tmp_path):
    cases = []
    for index, (name, suffix, content, words) in enumerate(info_inputs()):
        path = tmp_path / f"in{index}{suffix}"
        path.write_bytes(content)

        def run(p=path, w=words):
            report = measure_file(p)
            if not report["valid"]:
                raise GeometryError("not valid")  # judged as a refusal with the word "valid"
            return report

        cases.append(Case(f"info {name}", run, (InputError, GeometryError), words))
    run_corpus(cases, "info files")


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.binary(max_size=400), st.sampled_from([".stl", ".obj", ".3mf", ".glb"]))
def test_random_bytes_are_never_a_crash_or_a_valid_solid(tmp_path, data, suffix):
    path = tmp_path / f"random{suffix}"
    path.write_bytes(data)
    try:
        report = measure_file(path)
    except InputError:
        return
    assert not report["valid"] or report["volume"] > 0


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.tuples(*[st.floats(-5, 5, allow_nan=False)] * 3), min_size=2, max_size=4),
)
def test_random_cube_unions_as_one_mesh_are_valid_only_when_apart(offsets):
    # cubes of side 1 placed at random: the mesh of all of them is a valid solid exactly when
    # no two overlap (their boxes are apart; touching faces count as apart)
    faces = []
    vertices = []
    for k, offset in enumerate(offsets):
        vertices += [tuple(np.add(v, offset)) for v in CUBE_V]
        faces += [(a + 8 * k, b + 8 * k, c + 8 * k) for a, b, c in CUBE_F]
    from dqcad.measures import measure_mesh

    report = measure_mesh(np.array(vertices, float), np.array(faces))
    gaps = [
        max(abs(a - b) for a, b in zip(p, q, strict=True))
        for i, p in enumerate(offsets)
        for q in offsets[i + 1 :]
    ]
    overlapping = any(g < 1 - 1e-9 for g in gaps)
    if overlapping:
        assert not report["valid"]
    elif all(g > 1 + 1e-9 for g in gaps):
        assert report["valid"]


# -- the command line, in a subprocess with a memory cap -------------------------------------------
DRIVER = r"""
import json, os, sys, tempfile
from dqcad.cli import main
results = []
real_out = os.dup(1)
for args in json.loads(sys.argv[1]):
    with tempfile.TemporaryFile() as capture:  # the real file descriptors: what a user sees
        sys.stdout.flush(); sys.stderr.flush()
        saved = os.dup(2)
        os.dup2(capture.fileno(), 2)
        os.dup2(capture.fileno(), 1)
        try:
            status = main(args)
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else 1
        sys.stdout.flush(); sys.stderr.flush()
        os.dup2(saved, 2)
        os.dup2(real_out, 1)
        capture.seek(0)
        results.append([status, capture.read().decode("utf-8", "replace")])
print(json.dumps(results))
"""


def run_cli_batch(argvs: list[list[str]], cwd: Path) -> list[tuple[int, str]]:
    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP * 2, MEMORY_CAP * 2))

    done = subprocess.run(
        [sys.executable, "-c", DRIVER, json.dumps(argvs)], capture_output=True, text=True,
        cwd=cwd, timeout=600, preexec_fn=cap,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return [tuple(r) for r in json.loads(done.stdout.splitlines()[-1])]


def test_cli_corpus(tmp_path):
    (tmp_path / "ok.py").write_text(
        "import dqcad\ndef build(n: int = 1):\n    return dqcad.box(1)\n"
    )
    (tmp_path / "exit.py").write_text("import sys\ndef build():\n    sys.exit(0)\n")
    (tmp_path / "loop.py").write_text("def build():\n    while True:\n        pass\n")
    (tmp_path / "big.py").write_text(
        "import dqcad\ndef build():\n    return dqcad.sphere(1e9, tolerance=1e-6)\n"
    )
    (tmp_path / "bad.json").write_bytes(b"\xff")
    (tmp_path / "deep.json").write_bytes(b"[" * 100_000)
    (tmp_path / "dots.json").write_text('{"parameterSets": {"..": {}}}')
    (tmp_path / "two.json").write_text('{"parameterSets": {"a": {}, "b": {}}}')
    (tmp_path / "out").mkdir()
    cases = [
        (["build", "missing.py", "-o", "x.stl"], 2, ("not found",)),
        (["build", "ok.py", "-o", "x.xyz"], 2, ("suffix",)),
        (["build", "ok.py", "-o", "nodir/x.stl"], 2, ("does not exist",)),
        (["build", "ok.py", "-o", "out"], 2, ("suffix",)),
        (["build", "ok.py", "-o", "x.stl", "-P", "n=abc"], 2, ("'n'",)),
        (["build", "ok.py", "-o", "x.stl", "-P", "zz=1"], 2, ("no parameter 'zz'",)),
        (["build", "ok.py", "-o", "x.stl", "-P", "n"], 2, ("name=value",)),
        (["build", "ok.py", "-o", "x.stl", "--params", "bad.json"], 2, ("UTF-8",)),
        (["build", "ok.py", "-o", "x.stl", "--params", "deep.json"], 2, ("levels deep",)),
        (["build", "ok.py", "-o", "out/{set}/x.stl", "--params", "dots.json"], 2, ("'..'",)),
        (["build", "ok.py", "-o", "x.stl", "--params", "two.json"], 2, ("{set}",)),
        (["build", "ok.py", "-o", "x.stl", "--params", "no.json"], 2, ("not found",)),
        (["build", "ok.py", "-o", "x.stl", "--set", "a"], 2, ("--params",)),
        (["build", "ok.py", "-o", "x.stl", "--summary", "nodir/s.json"], 2, ("does not exist",)),
        (["build", "ok.py", "-o", "x.stl", "--summary", "x.stl"], 2, ("also an output",)),
        (["build", "ok.py", "-o", "é" * 130 + ".stl"], 2, ("255",)),
        (["build", "ok.py", "-o", "x.stl", "--tolerance", "0"], 2, ("tolerance",)),
        (["build", "ok.py", "-o", "x.stl", "--tolerance", "nan"], 2, ("tolerance",)),
        (["build", "ok.py", "-o", "x.stl", "--timeout", "-1"], 2, ("timeout",)),
        (["build", "ok.py", "-o", "x.stl", "-j", "0"], 2, ("jobs",)),
        (["build", "exit.py", "-o", "x.stl"], 1, ("sys.exit",)),
        (["build", "loop.py", "-o", "x.stl", "--timeout", "1"], 1, ("did not finish",)),
        (["build", "big.py", "-o", "x.stl"], 1, ("segments",)),
        (["info", "missing.stl"], 2, ("not found",)),
        (["info", "ok.py"], 2, ("expected a file ending",)),
        (["params", "missing.py"], 2, ("not found",)),
        (["render", "missing.py", "-o", "x.png"], 2, ("not found",)),
    ]  # fmt: skip
    results = run_cli_batch([args for args, _, _ in cases], tmp_path)
    counts: Counter = Counter()
    problems = []
    before = {"ok.py", "exit.py", "loop.py", "big.py", "bad.json", "deep.json", "dots.json",
              "two.json", "out"}  # fmt: skip
    for (args, status, words), (got, stderr) in zip(cases, results, strict=True):
        if "internal error" in stderr or got not in (1, 2):
            outcome = "bad"
        elif got != status or not all(w in stderr for w in words):
            outcome = "weak"
        else:
            outcome = "good"
        counts[outcome] += 1
        if outcome != "good":
            problems.append(f"{outcome}: {args}: exit {got}: {stderr[-300:]}")
    stray = {p.name for p in tmp_path.iterdir()} - before
    stray |= {p.name for p in (tmp_path / "out").iterdir()}
    print(f"\ncli: {len(cases)} cases, {dict(counts)}")
    for line in problems:
        print("  " + line)
    assert not stray, stray
    assert counts["bad"] == 0, "\n".join(problems)
    assert counts["weak"] <= max(0, 0.02 * len(cases)), "\n".join(problems)


# -- budgets: counts derived from the input, estimated before allocating (memory-capped) ---------
BUDGET_CAP = 3_000_000_000
BUDGET_DRIVER = r"""
import json, sys
import numpy as np
import dqcad
results = []
for code in json.loads(sys.argv[1]):
    try:
        exec(code, {"dqcad": dqcad, "np": np, "T": dqcad.translate})
        results.append(["accepted", ""])
    except dqcad.DqcadError as exc:
        results.append([type(exc).__name__, str(exc)])
    except BaseException as exc:  # a crash (MemoryError included) is what is judged
        results.append(["crash " + type(exc).__name__, str(exc)[:300]])
print(json.dumps(results))
"""
BEND = (
    "c = dqcad.FrameCurve([dqcad.frame((0, 0, 0)), dqcad.frame((100, 0, 0), rotate=(0, 0, 90)),"
    " dqcad.frame((200, 50, 0), rotate=(0, 0, 180))])\n"
)
NET = (
    "net = dqcad.FrameNet([[T(i * 10, j * 10, (i * j) % 3) for j in range(4)] for i in range(4)])\n"
)
LIMIT = "dqcad.limits("
BUDGET_CASES = [
    ("extrude twist=1e9", "dqcad.extrude(dqcad.circle(3), 10, twist=1e9)",
     ("twist=1e+09", "triangles", LIMIT)),
    ("extrude twist=1e5 at 1e-6", "dqcad.extrude(dqcad.circle(1), 10, twist=1e5, tolerance=1e-6)",
     ("twist", "coarser tolerance")),
    ("thread length=1e9", "dqcad.parts.thread(length=1e9)", ("length=1e+09", "shorter", LIMIT)),
    ("thread length=1e5", "dqcad.parts.thread('M8', length=1e5)", ("length=100000", LIMIT)),
    ("bolt length=1e6", "dqcad.parts.bolt('M8', 1e6)", ("thread(", LIMIT)),
    ("thread tolerance 1e-12", "dqcad.parts.thread('M8', length=10, tolerance=1e-12)",
     ("spiral", "segments")),
    ("spring 1e6 turns", "dqcad.parts.spring(1, 10, 1e6)", ("spring(1, 10, 1e+06)", "fewer turns")),
    ("spring 5e4 turns", "dqcad.parts.spring(1, 10, 5e4)", ("spring(", "triangles")),
    ("spring diameter 1e9", "dqcad.parts.spring(1, 1e9, 10)", ("spring(", "triangles")),
    ("torus R=1e9", "dqcad.torus(1e9, 1)", ("revolve", "triangles")),
    ("torus tolerance 1e-12", "dqcad.torus(10, 1, tolerance=1e-12)", ("segments",)),
    ("revolve tolerance 1e-12",
     "dqcad.revolve(dqcad.circle(1).translated(5, 0), 360, tolerance=1e-12)", ("segments",)),
    ("sphere tolerance 1e-12", "dqcad.sphere(1, tolerance=1e-12)", ("segments",)),
    ("angular tolerance 1e-300", "with dqcad.tolerance(angular=1e-300):\n    dqcad.sphere(1)",
     ("angular tolerance 1e-300", "segments")),
    ("extrude angular 1e-9", "dqcad.extrude(dqcad.circle(1), 10, twist=360, "
     "tolerance=dqcad.Tolerance(chordal=0.02, angular=1e-9))", ("angular tolerance", "segments")),
    ("regular_polygon n=1e9", "dqcad.regular_polygon(10**9, 5)", ("regular_polygon", "segments")),
    ("offset by 1e12", "dqcad.rect(10, 10).offset(1e12).polygons()", ("arc", "segments")),
    ("sweep at 1e-9", BEND + "dqcad.sweep(dqcad.circle(5), c, tolerance=1e-9)",
     ("adaptive sampling", "estimated", "coarser tolerance")),
    ("sweep rect at 1e-12", BEND + "dqcad.sweep(dqcad.rect(2, 2), c, tolerance=1e-12)",
     ("adaptive sampling", LIMIT)),
    ("sweep tangent at 1e-12",
     BEND + "dqcad.sweep(dqcad.rect(2, 2), c, align='tangent', tolerance=1e-12)",
     ("adaptive sampling",)),
    ("loft at 1e-12",
     BEND + "dqcad.loft([dqcad.rect(2, 2), dqcad.circle(1), dqcad.rect(3, 1)], c, tolerance=1e-12)",
     ("segments",)),
    ("sweep samples=1e6",
     "dqcad.sweep(dqcad.circle(1), [T(0, 0, 0), T(0, 0, 1)], samples=10**6)", ("triangles",)),
    ("thicken net at 1e-9",
     NET + "dqcad.thicken(net, 1, tolerance=1e-9).mesh()", ("net", "triangles")),
    ("net sample at 1e-12", NET + "net.sample(tolerance=1e-12)", ("net", LIMIT)),
    ("curve under a small samples limit",
     BEND + "with dqcad.limits(samples=50):\n    c.sample(tolerance=1e-6)",
     ("adaptive sampling", "limits(samples=")),
    ("curve extent 1e300", BEND + "c.sample(extent=1e300)", ("not finite",)),
    ("through 20000 poses",
     "dqcad.FrameCurve.through([dqcad.frame((i, (i % 2) * 1e-3, 0)) for i in range(20000)])",
     ("matrix", "FrameCurve.fit")),
    ("fit 20000 poses to 5000",
     "dqcad.FrameCurve.fit([dqcad.frame((i, (i % 2) * 1e-3, 0)) for i in range(20000)], 5000)",
     ("matrix",)),
    ("frames_along 1e7 points",
     "dqcad.frames_along(np.cumsum(np.random.default_rng(0).random((10**7, 3)), axis=0))",
     ("frames_along", "samples")),
    ("from_points 3000 x 3000",
     "dqcad.FrameNet.from_points(np.random.default_rng(0).random((3000, 3000, 3)))",
     ("3,000 x 3,000", "samples")),
    ("pattern of 1e6 frames", "dqcad.pattern(dqcad.box(1), np.tile(np.eye(4), (10**6, 1, 1)))",
     ("count",)),
    ("ellipse 1e9 x 1e-9", "dqcad.extrude(dqcad.ellipse(1e9, 1e-9), 1)", ("thick",)),
    ("evaluate 1e8 parameters", "dqcad.FrameCurve([T(0, 0, 0), T(0, 0, 10)])"
     ".evaluate(np.full(10**8, 0.5))", ("100,000,000 curve parameters", LIMIT)),
    ("velocity 1e8 parameters", "dqcad.FrameCurve([T(0, 0, 0), T(0, 0, 10)])"
     ".velocity(np.linspace(0, 1, 10**8))", ("curve parameters", LIMIT)),
    ("scale attribute 1e300", "dqcad.sweep(dqcad.circle(1), dqcad.FrameCurve([T(0, 0, 0), "
     "T(0, 0, 10)], attributes={'scale': [1, 1e300]}))", ("not finite",)),
    ("scale function raising", "dqcad.sweep(dqcad.circle(1), dqcad.FrameCurve([T(0, 0, 0), "
     "T(0, 0, 10)]), scale=lambda t: 1 / 0)", ("scale function", "ZeroDivisionError")),
    ("scale function of strings", "dqcad.sweep(dqcad.circle(1), dqcad.FrameCurve([T(0, 0, 0), "
     "T(0, 0, 10)]), scale=lambda t: 'x')", ("numbers",)),
]  # fmt: skip


def test_budget_corpus_under_a_memory_cap():
    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (BUDGET_CAP, BUDGET_CAP))

    done = subprocess.run(
        [sys.executable, "-c", BUDGET_DRIVER, json.dumps([code for _, code, _ in BUDGET_CASES])],
        capture_output=True, text=True, timeout=600, preexec_fn=cap,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    results = json.loads(done.stdout.splitlines()[-1])
    cases = []
    for (name, _, words), (kind, text) in zip(BUDGET_CASES, results, strict=True):
        error = GeometryError if "thick" in words else InputError

        def run(kind=kind, text=text):
            if kind == "accepted":
                return "accepted"
            if kind.startswith("crash"):
                raise RuntimeError(f"{kind}: {text}")
            raise {"InputError": InputError, "GeometryError": GeometryError}.get(kind, DqcadError)(
                text
            )

        cases.append(Case(name, run, error, words))
    run_corpus(cases, "budgets (3 GB cap)")


# -- profiles too thin for any float32 file, self-crossing polyhedra, limits misused -------------
def _warped_torus() -> tuple[np.ndarray, np.ndarray]:
    """A torus mesh whose two halves are pushed through each other: one shell, self-crossing."""
    mesh = dqcad.torus(10, 3, segments=24).mesh().to_mesh()
    v = np.asarray(mesh.vert_properties[:, :3], dtype=float)
    v[:, 0] -= np.sign(v[:, 0]) * 9.0
    return v, np.asarray(mesh.tri_verts, dtype=np.int64)


def thin_and_crossing_cases(tmp_path: Path) -> list[Case]:
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    inner = np.array([[1e-9, 1e-9], [1e-9, 10 - 1e-9], [10 - 1e-9, 10 - 1e-9], [10 - 1e-9, 1e-9]])
    strip = [(0, 0), (10, 0), (10, 1e-9), (0, 1e-9)]
    line = [T(0, 0, 0), T(0, 0, 10)]
    warped_v, warped_f = _warped_torus()
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    two = [*quads, *[tuple(i + 8 for i in q) for q in quads]]
    obj = tmp_path / "warped.obj"
    obj.write_bytes(_obj(warped_v.tolist(), warped_f.tolist()))
    stl = tmp_path / "warped.stl"
    stl.write_bytes(_stl(warped_v.tolist(), warped_f.tolist()))

    def info(path: Path) -> Any:
        report = measure_file(path)
        if not report["valid"]:
            raise GeometryError(f"{report.get('self_intersections')} crossing triangles")
        return report

    rows = [
        ("annulus(5, 5 - 1e-9)", lambda: dqcad.annulus(5, 5 - 1e-9), GeometryError,
         ("1e-09 mm wide", "at least 1e-05 mm thick")),
        ("annulus(1e6, 1e6 - 1e-3)", lambda: dqcad.annulus(1e6, 1e6 - 1e-3), GeometryError,
         ("thick",)),
        ("rect(1e-300, 1)", lambda: dqcad.rect(1e-300, 1), GeometryError, ("rect(", "thick")),
        ("rect(1e-7, 1)", lambda: dqcad.rect(1e-7, 1), GeometryError, ("thick",)),
        ("ellipse(1, 1e-9)", lambda: dqcad.ellipse(1, 1e-9), GeometryError, ("ellipse(", "thick")),
        ("polygon strip", lambda: dqcad.polygon(strip), GeometryError, ("thick",)),
        ("Profile strip", lambda: dqcad.Profile(np.array(strip, float)), GeometryError,
         ("thick",)),
        ("scaled to a strip", lambda: dqcad.rect(1, 1).scaled((1, 1e-9)), GeometryError,
         ("transformed", "thick")),
        ("transformed to a strip",
         lambda: dqcad.rect(1, 1).transformed([[1, 0], [0, 1e-9]]), GeometryError, ("thick",)),
        ("raw loops with a sliver wall", lambda: dqcad.sweep([square, inner], line),
         GeometryError, ("thick",)),
        ("difference leaving a sliver",
         lambda: dqcad.circle(5) - dqcad.circle(5 - 1e-9), GeometryError, ("difference",)),
        ("polyhedron through itself",
         lambda: dqcad.polyhedron(warped_v, warped_f.tolist()), GeometryError,
         ("pass through itself", "crossing triangles")),
        ("polyhedron of crossing cubes",
         lambda: dqcad.polyhedron(np.vstack([corners, corners + 0.5]), two), GeometryError,
         ("overlapping",)),
        ("info OBJ through itself", lambda: info(obj), GeometryError, ("crossing",)),
        ("info STL through itself", lambda: info(stl), GeometryError, ("crossing",)),
        ("limits triangles=0", lambda: dqcad.limits(triangles=0).__enter__(), InputError,
         ("positive",)),
        ("limits count=True", lambda: dqcad.set_limits(count=True), InputError, ("positive",)),
        ("limits samples=nan", lambda: dqcad.set_limits(samples=float("nan")), InputError,
         ("positive",)),
        ("limits bogus", lambda: dqcad.limits(bogus=1).__enter__(), InputError, ("no limit",)),
        ("per_sample unknown limit",
         lambda: per_sample("bogus", 1, "x").__enter__(),
         (InputError, AttributeError), ()),
    ]  # fmt: skip
    return [Case(name, run, error, words) for name, run, error, words in rows]


def test_thin_and_crossing_corpus(tmp_path):
    run_corpus(thin_and_crossing_cases(tmp_path), "thin profiles, self-crossing meshes, limits")


def test_touching_is_not_crossing_and_neighbours_are_not_judged():
    from dqcad.measures import self_intersections

    cube = np.array(CUBE_V, float), np.array(CUBE_F)
    for offset in [(1, 0, 0), (1, 1, 0), (1, 1, 1), (0.5, 0.5, 1), (0.25, 1, 0.25)]:
        v = np.vstack([cube[0], cube[0] + offset])
        f = np.vstack([cube[1], cube[1] + 8])
        assert self_intersections(v, f) == 0, offset  # faces, edges, corners that only touch
    v = np.vstack([cube[0], cube[0] + (0.3, 0.4, 0.6)])
    assert self_intersections(v, np.vstack([cube[1], cube[1] + 8])) > 0
    for body in (dqcad.torus(10, 3), dqcad.parts.spring(1, 10, 3), dqcad.sphere(5)):
        mesh = body.mesh().to_mesh()
        assert self_intersections(mesh.vert_properties[:, :3], mesh.tri_verts) == 0


@settings(max_examples=40, deadline=None)
@given(st.tuples(*[st.floats(-1.8, 1.8, allow_nan=False)] * 3))
def test_two_cubes_cross_exactly_when_their_insides_overlap(offset):
    from dqcad.measures import self_intersections

    # Generic offsets (away from the touching values 0 and +-1) cross iff every axis overlaps.
    assume = [abs(abs(d) - 1) > 1e-6 and abs(d) > 1e-6 for d in offset]
    if not all(assume):
        return
    v = np.vstack([np.array(CUBE_V, float), np.array(CUBE_V, float) + offset])
    f = np.vstack([np.array(CUBE_F), np.array(CUBE_F) + 8])
    overlapping = all(abs(d) < 1 for d in offset)
    assert (self_intersections(v, f) > 0) == overlapping


def test_sample_counts_are_refused_before_any_set_is_made(tmp_path):
    (tmp_path / "m.py").write_text(
        "import dqcad\n\ndef build(a: float = 1.0, b: int = 2):\n    return dqcad.box(a)\n"
    )
    (tmp_path / "out").mkdir()
    cases = [
        (["sample", "m.py", "--random", "1000000000", "-o", "out/s.json"], ("--random", "items")),
        (["sample", "m.py", "--lhs", "1000000000", "-o", "out/s.json"], ("--lhs", "items")),
        (["sample", "m.py", "--grid", "a=0:1:100000000", "-o", "out/s.json"], ("--grid a=",)),
        (["sample", "m.py", "--grid", "a=0:1:1000", "--grid", "b=0:1000:1000", "-o",
          "out/s.json"], ("--grid b=", "limit")),
        (["sample", "m.py", "--grid", "a=0:1:1000", "--random", "1000", "-o", "out/s.json"],
         ("over 1,000 grid points",)),
    ]  # fmt: skip
    results = run_cli_batch([args for args, _ in cases], tmp_path)
    for (args, words), (status, text) in zip(cases, results, strict=True):
        assert status == 2 and "internal error" not in text, (args, text)
        assert all(w in text for w in words), (args, text)
    assert not list((tmp_path / "out").iterdir())


ATTACKS = {
    "osexit.py": "import os\ndef build():\n    os._exit(0)\n",
    "osexit_top.py": "import os\nos._exit(0)\ndef build():\n    pass\n",
    "badstr.py": "class E(Exception):\n    def __str__(self):\n        raise RuntimeError('no')\n"
    "def build():\n    raise E()\n",
    "badexit.py": "import sys\nclass C:\n    def __repr__(self):\n        raise ValueError\n"
    "def build():\n    sys.exit(C())\n",
    "twist.py": "import dqcad\ndef build():\n"
    "    return dqcad.extrude(dqcad.circle(3), 10, twist=1e9)\n",
    "thread.py": "import dqcad\ndef build():\n    return dqcad.parts.thread(length=1e9)\n",
    "thin.py": "import dqcad\ndef build():\n"
    "    return dqcad.extrude(dqcad.annulus(5, 5 - 1e-9), 1)\n",
    "crossing.py": "import dqcad\nimport numpy as np\ndef build():\n"
    "    m = dqcad.torus(10, 3, segments=24).mesh().to_mesh()\n"
    "    v = np.asarray(m.vert_properties[:, :3], float)\n"
    "    v[:, 0] -= np.sign(v[:, 0]) * 9\n"
    "    return dqcad.polyhedron(v, np.asarray(m.tri_verts).tolist())\n",
    "ok.py": "import dqcad\ndef build(a: float = 1.0):\n    return dqcad.sphere(a)\n",
}


def test_attacker_models_and_options_at_the_cli(tmp_path):
    for name, text in ATTACKS.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "out").mkdir()
    cases = [
        (["build", "osexit.py", "-o", "out/x.stl"], 1, ("os._exit(0)", "osexit.py:3")),
        (["build", "osexit_top.py", "-o", "out/x.stl"], 1, ("os._exit(0)",)),
        (["build", "badstr.py", "-o", "out/x.stl"], 1, ("badstr.py:5", "cannot be shown")),
        (["build", "badexit.py", "-o", "out/x.stl"], 1, ("sys.exit()", "cannot be shown")),
        (["build", "twist.py", "-o", "out/x.stl"], 1, ("twist=1e+09", "triangles")),
        (["build", "thread.py", "-o", "out/x.stl"], 1, ("length=1e+09",)),
        (["build", "thin.py", "-o", "out/x.stl"], 1, ("thick", "annulus(5, 4.999999999)")),
        (["build", "crossing.py", "-o", "out/x.stl"], 1, ("pass through itself",)),
        (["build", "ok.py", "-o", "out/x.stl", "--timeout", "1e30"], 2, ("at most",)),
        (["build", "ok.py", "-o", "out/x.stl", "--tolerance", "1e-12"], 1, ("segments",)),
        (["sample", "ok.py", "--random", "3", "--range", "a=1:2", "--seed", "-1", "-o",
          "out/s.json"], 2, ("--seed",)),
    ]  # fmt: skip
    results = run_cli_batch([args for args, _, _ in cases], tmp_path)
    for (args, status, words), (got, text) in zip(cases, results, strict=True):
        assert got == status and "internal error" not in text, (args, got, text)
        assert all(w in text for w in words), (args, text)
    assert not list((tmp_path / "out").iterdir())


def test_a_malformed_limits_variable_is_a_usage_error_not_an_import_crash(tmp_path):
    (tmp_path / "ok.py").write_text(ATTACKS["ok.py"])
    for value, words in [
        ("triangles=abc", "expected triangles=NUMBER"),
        ("bogus=1", "no limit 'bogus'"),
        ("triangles=-1", "DQCAD_LIMITS: expected a positive number"),
    ]:
        done = subprocess.run(
            [sys.executable, "-m", "dqcad", "build", "ok.py", "-o", "x.stl"], cwd=tmp_path,
            capture_output=True, text=True, timeout=120,
            env={**os.environ, "DQCAD_LIMITS": value},
        )  # fmt: skip
        assert done.returncode == 2, done.stderr
        assert words in done.stderr and "Traceback" not in done.stderr, done.stderr
        assert not (tmp_path / "x.stl").exists()


def test_info_attacks_name_what_is_wrong(tmp_path):
    cube = [f"<vertex x='{x}' y='{y}' z='{z}'/>" for x, y, z in CUBE_V]
    tris = [f"<triangle v1='{a}' v2='{b}' v3='{c}'/>" for a, b, c in CUBE_F]
    xml = _model_xml("".join(cube), "".join(tris))
    files = {
        "huge index.obj": (_obj(CUBE_V, [*CUBE_F[:-1], (0, 1, 10**22)]), InputError,
                           ("does not exist",)),
        "missing object.3mf": (_zip({"3D/3dmodel.model": xml.replace(
            b"objectid='1'", b"objectid='7'")}), InputError, ("object '7'",)),
        "flattening transform.3mf": (_zip({"3D/3dmodel.model": xml.replace(
            b"<item objectid='1'/>", b"<item objectid='1' transform='0 0 0 0 0 0 0 0 0 0 0 0'/>"
        )}), InputError, ("invertible",)),
        "vertices only.obj": (b"v 0 0 0\n" * 1000, GeometryError, ("no triangles",)),
        "utf-16.obj": (_obj(CUBE_V, CUBE_F).decode().encode("utf-16"), InputError,
                       ("not an OBJ file", "no 'v' (vertex) or 'f' (face) lines")),
    }  # fmt: skip
    cases = []
    for index, (name, (content, error, words)) in enumerate(files.items()):
        path = tmp_path / f"f{index}{Path(name).suffix}"
        path.write_bytes(content)

        def run(p=path):
            from dqcad.cli.info import format_report

            report = measure_file(p)
            if not report["valid"]:
                raise GeometryError(format_report(report))
            return report

        cases.append(Case(f"info {name}", run, error, words))
    run_corpus(cases, "info attacks")
