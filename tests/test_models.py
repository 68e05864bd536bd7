"""Model scripts: loading without building, the parameter schema, value parsing, parameter sets."""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import pytest

import dqcad
from dqcad.errors import InputError, ModelError
from dqcad.models import Param, load_model, load_parameter_sets, parse_assignment

MODELS = Path(__file__).parent / "cli" / "models"


def write_model(tmp_path: Path, source: str, name: str = "model.py") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(source))
    return path


SCHEMA_MODEL = """
    '''Every supported parameter kind.'''
    from __future__ import annotations

    import enum
    from typing import Annotated, Literal

    from dqcad.models import Param


    class Finish(enum.Enum):
        MATTE = "matte"
        GLOSS = "gloss"


    def build(
        radius: Annotated[float, Param("tube radius", gt=0, max=50, unit="mm")] = 4.0,
        turns: Annotated[int, Param(min=1, max=100, step=1)] = 5,
        hollow: bool = False,
        name: Annotated[str, "engraved text"] = "dq",
        shape: Literal["round", "square"] = "round",
        size: tuple[float, float, float] = (1, 2, 3),
        heights: list[float] = [1.0, 2.0],
        finish: Finish = Finish.MATTE,
        untyped=2.5,
        **extra,
    ):
        '''Build it.

        Parameters
        ----------
        hollow : bool
            make a hollow
            tube
        '''
        raise AssertionError("loading a model must not call build()")
"""


@pytest.fixture
def schema_model(tmp_path):
    return load_model(write_model(tmp_path, SCHEMA_MODEL))


def test_schema_lists_every_keyword_with_type_default_bounds_and_help(schema_model):
    schema = schema_model.schema()
    assert schema["description"] == "Every supported parameter kind."
    by_name = {p["name"]: p for p in schema["parameters"]}
    assert list(by_name) == [
        "radius", "turns", "hollow", "name", "shape", "size", "heights", "finish", "untyped",
    ]  # fmt: skip
    assert by_name["radius"] == {
        "name": "radius", "type": "float", "default": 4.0, "gt": 0, "max": 50, "unit": "mm",
        "help": "tube radius",
    }  # fmt: skip
    assert by_name["turns"]["type"] == "int" and by_name["turns"]["min"] == 1
    assert by_name["turns"]["step"] == 1
    assert by_name["hollow"] == {
        "name": "hollow", "type": "bool", "default": False, "help": "make a hollow tube"
    }  # fmt: skip
    assert by_name["name"]["help"] == "engraved text"
    assert by_name["shape"]["choices"] == ["round", "square"]
    assert by_name["size"]["type"] == "float[3]" and by_name["size"]["default"] == [1.0, 2.0, 3.0]
    assert by_name["heights"]["type"] == "list[float]" and by_name["heights"]["length"] is None
    assert by_name["finish"]["choices"] == ["MATTE", "GLOSS"]
    assert by_name["finish"]["default"] == "MATTE"
    assert by_name["untyped"]["type"] == "float"
    json.dumps(schema)  # JSON-ready as it is


def test_resolve_parses_command_line_text_by_type(schema_model):
    values = schema_model.resolve(
        {},
        [
            "radius=2.5", "turns=7", "hollow=yes", "name=a=b", "shape=square",
            "size=[4, 5, 6]", "heights=1 2 3.5", "finish=GLOSS", "untyped=1e2",
        ],
    )  # fmt: skip
    assert values["radius"] == 2.5 and values["turns"] == 7 and values["hollow"] is True
    assert values["name"] == "a=b"  # only the first '=' separates the name
    assert values["shape"] == "square"
    assert values["size"] == (4.0, 5.0, 6.0) and values["heights"] == (1.0, 2.0, 3.5)
    assert values["finish"].name == "GLOSS" and values["untyped"] == 100.0
    for text, expected in [("true", True), ("off", False), ("0", False), ("On", True)]:
        assert schema_model.resolve({}, [f"hollow={text}"])["hollow"] is expected


def test_command_line_strings_may_be_quoted_as_in_openscad(schema_model):
    # OpenSCAD's -D needs string values in double quotes (-D 'name="text"'); the quotes are
    # syntax, not part of the value, for scalars and inside bracketed vectors alike.
    values = schema_model.resolve({}, ['name="engraved, text"', 'shape="square"'])
    assert values["name"] == "engraved, text" and values["shape"] == "square"
    assert schema_model.resolve({}, ['name="say \\"hi\\""'])["name"] == 'say "hi"'
    assert schema_model.resolve({}, ['name=it"s'])["name"] == 'it"s'  # not a quoted string
    assert schema_model.resolve({}, ["heights=[1, 2.5e1]"])["heights"] == (1.0, 25.0)


def test_command_line_vectors_of_strings(tmp_path):
    model = load_model(
        write_model(
            tmp_path, "def build(labels: list[str] = ['a'], flags: list[bool] = [True]):\n  pass\n"
        )
    )
    assert model.resolve({}, ['labels=["x, y", "z"]'])["labels"] == ("x, y", "z")
    assert model.resolve({}, ["labels=x,y"])["labels"] == ("x", "y")
    assert model.resolve({}, ["flags=[true, false]"])["flags"] == (True, False)
    assert model.resolve({}, ["flags=[yes, no]"])["flags"] == (True, False)
    with pytest.raises(InputError, match="parameter 'labels': expected a str, got 3"):
        model.resolve({}, ['labels=["x", 3]'])


def test_resolve_takes_json_values_native_or_as_openscad_strings(schema_model):
    values = schema_model.resolve({"radius": "3", "turns": 9.0, "size": [1, 1, 1], "hollow": True})
    assert values["radius"] == 3.0 and values["turns"] == 9 and isinstance(values["turns"], int)
    assert values["size"] == (1.0, 1.0, 1.0) and values["hollow"] is True
    # later -P assignments override the set
    assert schema_model.resolve({"radius": 3}, ["radius=7"])["radius"] == 7.0


@pytest.mark.parametrize(
    ("assignment", "expected"),
    [
        ("radius=0", "expected a float in (0, 50]"),
        ("radius=51", "got 51.0"),
        ("radius=abc", "expected a float, got 'abc'"),
        ("radius=nan", "finite"),
        ("turns=2.5", "expected an int"),
        ("turns=0", "in [1, 100]"),
        ("hollow=maybe", "expected true or false"),
        ("shape=triangle", "expected one of 'round', 'square'"),
        ("size=1,2", "expected 3 values"),
        ("size=1,x,3", "expected a float"),
        ("finish=SHINY", "expected one of MATTE, GLOSS"),
        ("nope=1", "has no parameter 'nope'"),
        ("radius", "expected -P name=value"),
        ("=3", "expected -P name=value"),
    ],
)
def test_bad_values_raise_input_error_listing_the_parameters(schema_model, assignment, expected):
    with pytest.raises(InputError) as info:
        schema_model.resolve({}, [assignment])
    message = str(info.value)
    assert expected in message
    assert "parameters of model.py:" in message
    for name in ("radius", "turns", "finish"):
        assert f"  {name}: " in message


def test_bad_json_values_are_refused(schema_model):
    with pytest.raises(InputError, match="expected an int"):
        schema_model.resolve({"turns": 2.5})
    with pytest.raises(InputError, match="expected a bool"):
        schema_model.resolve({"hollow": 1})
    with pytest.raises(InputError, match="expected a list"):
        schema_model.resolve({"size": 3})
    with pytest.raises(InputError, match="no parameter 'bogus'"):
        schema_model.resolve({"bogus": 1})


def test_loading_runs_no_build_and_build_gets_the_values(tmp_path):
    marker = tmp_path / "built.txt"
    model = load_model(MODELS / "sideeffect.py")
    assert not marker.exists()
    result = model.build(model.resolve({}, [f"marker={marker}"]))
    assert marker.read_text() == "built"
    assert result.single and list(result.parts) == ["sideeffect"]
    assert isinstance(result.parts["sideeffect"], dqcad.Body)


def test_build_of_a_real_sweep_gives_the_closed_form_volume():
    model = load_model(MODELS / "tube.py")
    body = model.build(model.resolve({}, ["radius=3", "length=7", "segments=40"])).parts["tube"]
    # a swept regular 40-gon: (n/2) r^2 sin(2 pi / n) * length
    assert body.volume == pytest.approx(20 * 9 * math.sin(2 * math.pi / 40) * 7, rel=1e-9)


def test_build_refuses_unknown_parameter_names():
    model = load_model(MODELS / "tube.py")
    with pytest.raises(InputError, match="tube.py has no parameter 'colour'"):
        model.build({"colour": "red"})


def test_interop_results_are_wrapped_as_bodies(tmp_path):
    source = "import manifold3d\ndef build():\n    return manifold3d.Manifold.cube((2, 3, 4))\n"
    body = load_model(write_model(tmp_path, source)).build().parts["model"]
    assert isinstance(body, dqcad.Body) and body.volume == pytest.approx(24.0)


def test_dict_of_bodies_becomes_named_parts():
    result = load_model(MODELS / "parts.py").build()
    assert not result.single and list(result.parts) == ["block", "peg"]


def test_model_errors_name_the_model_file_and_line():
    model = load_model(MODELS / "raises.py")
    with pytest.raises(ModelError) as info:
        model.build()
    message = str(info.value)
    assert message.splitlines()[0].endswith("raises.py:7 in helper()")
    assert "return dqcad.circle(r)" in message
    assert "called from line 11 in build()" in message
    assert message.splitlines()[-1].startswith("InputError: ")
    assert isinstance(info.value.original, InputError)
    assert info.value.lineno == 7


def test_python_bug_in_a_model_is_a_model_error():
    with pytest.raises(ModelError, match=r"zerodiv.py:5 in build\(\)[\s\S]*ZeroDivisionError"):
        load_model(MODELS / "zerodiv.py").build()


def test_a_bug_inside_dqcad_is_called_one(tmp_path):
    # a private helper fed garbage raises a plain TypeError/AttributeError inside dqcad's code
    source = "import dqcad.render\ndef build():\n    return dqcad.render._downsample(None, 2)\n"
    with pytest.raises(ModelError) as info:
        load_model(write_model(tmp_path, source)).build()
    message = str(info.value)
    assert "model.py:3 in build()" in message
    assert "raised inside dqcad at dqcad/render.py:" in message
    assert "this is a bug in dqcad, not in the model" in message


def test_dqcad_input_errors_are_not_called_bugs():
    with pytest.raises(ModelError) as info:
        load_model(MODELS / "raises.py").build()
    assert "bug in dqcad" not in str(info.value)


def test_non_body_result_is_refused():
    with pytest.raises(ModelError, match="returned list; expected a dqcad Body"):
        load_model(MODELS / "notbody.py").build()


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("def build():\n    return {}\n", "empty dict"),
        ("import dqcad\ndef build():\n    return {'a b': dqcad.box(1)}\n", "part names"),
        ("import dqcad\ndef build():\n    return {'a': 3}\n", r"build\(\)\['a'\] returned int"),
    ],
)
def test_bad_dict_results_are_refused(tmp_path, source, expected):
    with pytest.raises(ModelError, match=expected):
        load_model(write_model(tmp_path, source)).build()


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("SIZE = 1\n", "defines no build"),
        ("build = 3\n", "defines no build"),
        ("def build(size):\n    pass\n", "'size' has no default"),
        ("def build(size: dict = None):\n    pass\n", "expected a type hint"),
        ("def build(n: int = 1.5):\n    pass\n", "default of parameter 'n'"),
        ("def build(r: float = 5, /):\n    pass\n", "positional-only"),
        (
            "raise RuntimeError('top level failed')\n",
            r"model.py:1\n    raise [\s\S]*RuntimeError: top",
        ),
        ("def build(:\n", "SyntaxError"),
        ("def build(x: 'Undefined' = 1):\n    pass\n", "cannot resolve the type hints"),
    ],
)
def test_broken_model_scripts_raise_model_error(tmp_path, source, expected):
    with pytest.raises(ModelError, match=expected):
        load_model(write_model(tmp_path, source))


def test_missing_or_non_python_model(tmp_path):
    with pytest.raises(ModelError, match="model file not found"):
        load_model(tmp_path / "absent.py")
    (tmp_path / "model.scad").write_text("cube(1);")
    with pytest.raises(ModelError, match=r"expected a Python model script \(\.py\)"):
        load_model(tmp_path / "model.scad")


def test_loading_leaves_no_bytecode_beside_the_model(tmp_path):
    path = write_model(tmp_path, "import dqcad\ndef build():\n    return dqcad.box(1)\n")
    load_model(path).build()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.py"]


def test_model_can_import_a_helper_module_beside_it(tmp_path):
    (tmp_path / "helpers_for_model.py").write_text("SIDE = 3.0\n")
    source = "import dqcad\nimport helpers_for_model\ndef build():\n"
    source += "    return dqcad.box(helpers_for_model.SIDE)\n"
    body = load_model(write_model(tmp_path, source)).build().parts["model"]
    assert body.volume == pytest.approx(27.0)


def test_param_marker_choices_and_annotated_types_style_bounds(tmp_path):
    source = """
        from typing import Annotated
        from dqcad.models import Param

        class Ge:  # the shape of annotated_types.Ge, without the dependency
            def __init__(self, ge):
                self.ge = ge

        def build(
            teeth: Annotated[int, Param(choices=(12, 24, 36))] = 24,
            gap: Annotated[float, Ge(0.1)] = 0.2,
        ):
            pass
    """
    model = load_model(write_model(tmp_path, source))
    assert model.parameter("teeth").choices == (12, 24, 36)
    assert model.resolve({}, ["teeth=36"])["teeth"] == 36
    with pytest.raises(InputError, match="expected one of 12, 24, 36"):
        model.resolve({}, ["teeth=13"])
    with pytest.raises(InputError, match=r"in \[0.1, inf\)"):
        model.resolve({}, ["gap=0.05"])


def test_param_marker_is_frozen():
    marker = Param("x", min=0)
    with pytest.raises(AttributeError):
        marker.min = 1  # type: ignore[misc]


def test_parse_assignment():
    assert parse_assignment("a=1") == ("a", "1")
    assert parse_assignment(" b = x=y") == ("b", " x=y")
    with pytest.raises(InputError, match="expected -P name=value"):
        parse_assignment("2x=1")


def test_parameter_set_files(tmp_path):
    path = tmp_path / "sets.json"
    path.write_text(
        json.dumps(
            {
                "parameterSets": {"small": {"radius": "1"}, "big": {"radius": 9}},
                "fileFormatVersion": "1",
            }
        )
    )
    sets = load_parameter_sets(path)
    assert list(sets) == ["small", "big"] and sets["small"] == {"radius": "1"}


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("{not json", "not valid JSON"),
        ("[1, 2]", "expected a JSON object like"),
        ('{"sets": {}}', "expected a JSON object like"),
        ('{"parameterSets": {}, "fileFormatVersion": "1"}', "parameterSets is empty"),
        ('{"parameterSets": {"a": {}}, "fileFormatVersion": "2"}', 'fileFormatVersion "1"'),
        ('{"parameterSets": {"a": [1]}}', "must be an object"),
        ('{"parameterSets": {"a/b": {}}}', "cannot be used in a file name"),
        ('{"parameterSets": {"a\\nb": {}}}', "cannot be used in a file name"),
        ('{"parameterSets": {"' + "L" * 201 + '": {}}}', "cannot be used in a file name"),
        ('{"parameterSets": {"x": {"s": 1}, "x": {"s": 2}}}', "'x' appears 2 times"),
        ('{"parameterSets": {"x": {"s": 1, "s": 2}}}', "'s' appears 2 times"),
    ],
)
def test_bad_parameter_set_files(tmp_path, text, expected):
    path = tmp_path / "sets.json"
    path.write_text(text)
    with pytest.raises(InputError, match=expected):
        load_parameter_sets(path)


def test_missing_parameter_set_file(tmp_path):
    with pytest.raises(InputError, match="cannot read parameter file"):
        load_parameter_sets(tmp_path / "absent.json")
