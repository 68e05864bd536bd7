"""`dqcad sample`: grids, random and Latin hypercube sets from a model's bounds."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

from dqcad.batch.sample import sample_sets
from dqcad.errors import InputError
from dqcad.models import load_model, load_parameter_sets

from .conftest import SPRING, run_cli

BOUNDED = '''"""A plate whose every number is bounded."""

from typing import Annotated, Literal

import dqcad
from dqcad.models import Param


def build(
    width: Annotated[float, Param("width", gt=0, max=40)] = 10.0,
    depth: Annotated[float, Param("depth", min=5, lt=25)] = 8.0,
    holes: Annotated[int, Param("holes", min=0, max=6)] = 2,
    finish: Literal["matte", "gloss"] = "matte",
    label: str = "A",
):
    return dqcad.box((width, depth, 2.0))
'''


@pytest.fixture
def bounded(tmp_path):
    path = tmp_path / "plate.py"
    path.write_text(BOUNDED)
    return load_model(path)


def test_grid_is_the_product_of_evenly_spaced_values(bounded):
    sets = sample_sets(bounded, grid=["width=10:40:4", "holes=0,3"])
    expected = list(itertools.product([10.0, 20.0, 30.0, 40.0], [0, 3]))
    assert [(s["width"], s["holes"]) for s in sets.values()] == expected
    assert list(sets) == [f"set{i:04d}" for i in range(1, 9)]


def test_latin_hypercube_puts_one_sample_in_every_stratum(bounded):
    n = 40
    sets = sample_sets(bounded, lhs=n, seed=3)
    assert len(sets) == n
    widths = np.array([s["width"] for s in sets.values()])
    depths = np.array([s["depth"] for s in sets.values()])
    # strata of (0, 40] and [5, 25): each of the n equal intervals holds exactly one sample
    assert sorted(np.floor(widths / 40 * n).astype(int)) == list(range(n))
    assert sorted(np.floor((depths - 5) / 20 * n).astype(int)) == list(range(n))
    holes = [s["holes"] for s in sets.values()]
    assert set(holes) == set(range(7))  # 40 strata over 7 whole numbers reach every one
    assert {s["finish"] for s in sets.values()} == {"matte", "gloss"}
    assert all("label" not in s for s in sets.values())  # free text is not sampled


def test_random_samples_stay_in_bounds_and_repeat_with_the_seed(bounded):
    a = sample_sets(bounded, random=200, seed=7)
    b = sample_sets(bounded, random=200, seed=7)
    c = sample_sets(bounded, random=200, seed=8)
    assert a == b and a != c
    for values in a.values():
        assert 0 < values["width"] <= 40 and 5 <= values["depth"] < 25
        assert 0 <= values["holes"] <= 6 and isinstance(values["holes"], int)


def test_grid_times_samples_and_fixed_values(bounded):
    sets = sample_sets(bounded, grid=["holes=1,2,3"], random=5, fixed=["finish=gloss"])
    assert len(sets) == 15
    assert all(s["finish"] == "gloss" for s in sets.values())
    firsts = [s["width"] for s in list(sets.values())[:5]]
    assert firsts == [s["width"] for s in list(sets.values())[5:10]]  # same samples per point


def test_an_unbounded_parameter_says_which_bound_to_add():
    spring = load_model(SPRING)
    with pytest.raises(InputError) as info:
        sample_sets(spring, lhs=10)
    message = str(info.value)
    assert "radius, which has no upper bound" in message
    assert "add max=... to its Param(...) in spring.py" in message
    assert "--range radius=LO:HI" in message and "-P radius=VALUE" in message


@pytest.mark.parametrize(
    ("options", "needle"),
    [
        ({"grid": ["width=1:2"]}, "LO:HI:N"),  # not three pieces: parsed as values
        ({"grid": ["width=1:5:0"]}, "N >= 2"),
        ({"grid": ["nope=1:2:3"]}, "no parameter 'nope'"),
        ({"grid": ["width=50:60:2"]}, "parameter set set0001"),
        ({"random": 3, "lhs": 3}, "not both"),
        ({}, "nothing says which sets"),
    ],
)
def test_bad_specifications_are_input_errors(bounded, options, needle):
    with pytest.raises(InputError) as info:
        sample_sets(bounded, **options)
    assert needle in str(info.value)


def test_cli_writes_a_parameter_file_that_build_reads(tmp_path):
    out = tmp_path / "sets.json"
    result = run_cli(
        "sample", SPRING, "--lhs", "6", "--seed", "2", "--range", "radius=4:8",
        "--range", "wire=0.5:1", "--range", "pitch=2:4", "--range", "turns=1:2",
        "-P", "per_turn=12", "-o", out,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "wrote 6 parameter sets" in result.stderr
    data = json.loads(out.read_text())
    assert data["fileFormatVersion"] == "1"
    # values are strings, as OpenSCAD's customizer writes them
    assert all(isinstance(v, str) for s in data["parameterSets"].values() for v in s.values())
    sets = load_parameter_sets(out)
    spring = load_model(SPRING)
    for values in sets.values():
        resolved = spring.resolve(values)
        assert 4 <= resolved["radius"] <= 8 and resolved["per_turn"] == 12
    built = run_cli("build", SPRING, "--params", out, "-o", tmp_path / "{set}.stl", "-j", "1")
    assert built.returncode == 0, built.stderr
    assert len(list(tmp_path.glob("set*.stl"))) == 6


def test_cli_unbounded_is_a_usage_error(tmp_path):
    result = run_cli("sample", SPRING, "--random", "3", "-o", tmp_path / "s.json")
    assert result.returncode == 2
    assert "no upper bound" in result.stderr and not (tmp_path / "s.json").exists()
