"""``dqcad build``'s argument handling, in process (``dqcad.cli.main``), one message each.

In process rather than by subprocess so that mutation testing (which cannot follow a child
process) judges the CLI's checks too; the subprocess tests in ``test_build.py`` cover the same
route end to end.
"""

from __future__ import annotations

import json

import pytest

from dqcad.cli import main
from dqcad.cli.common import format_number
from dqcad.tolerances import CHORDAL_TOLERANCE

MODEL = "import dqcad\n\n\ndef build():\n    return dqcad.box(1)\n"


@pytest.fixture
def model(tmp_path):
    path = tmp_path / "m.py"
    path.write_text(MODEL)
    return path


def refused(capfd, *argv) -> str:
    """The last stderr line of a run that must exit with status 2."""
    try:
        status = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse's own refusals
        status = exc.code
    assert status == 2
    err = capfd.readouterr().err.strip().splitlines()
    line = err[-1] if not err[-1].startswith("(see") else err[-2]
    assert line.startswith("dqcad build: error: ")
    return line


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--tolerance", "0", "argument --tolerance: expected a positive finite number, got '0'"),
        (
            "--tolerance=",
            "-1e-3",
            "argument --tolerance: expected a positive finite number, got '-1e-3'",
        ),
        (
            "--tolerance",
            "nan",
            "argument --tolerance: expected a positive finite number, got 'nan'",
        ),
        ("--tolerance", "abc", "argument --tolerance: expected a positive number, got 'abc'"),
        ("--timeout", "inf", "argument --timeout: expected a positive finite number, got 'inf'"),
        (
            "--brep-tolerance",
            "0",
            "argument --brep-tolerance: expected a positive finite number, got '0'",
        ),
        ("-j", "0", "argument -j/--jobs: expected a whole number >= 1, got '0'"),
        ("-j", "1.5", "argument -j/--jobs: expected a whole number >= 1, got '1.5'"),
    ],
)
def test_numeric_options_are_refused_with_the_option_and_the_value(
    capfd, model, tmp_path, option, value, message
):
    given = [option + value] if option.endswith("=") else [option, value]
    line = refused(capfd, "build", model, "-o", tmp_path / "x.stl", *given)
    assert line == f"dqcad build: error: {message}"


def test_the_smallest_valid_values_are_accepted(capfd, model, tmp_path):
    out = tmp_path / "x.stl"
    assert main(["build", str(model), "-o", str(out), "--tolerance", "1e-300", "-j", "1"]) == 0
    assert out.stat().st_size == 84 + 50 * 12  # a box: 12 triangles


def test_model_and_output_paths_are_checked_before_building(capfd, model, tmp_path):
    out = tmp_path / "x.stl"
    assert refused(capfd, "build", tmp_path / "no.py", "-o", out).endswith(
        f"model file not found: {tmp_path / 'no.py'}"
    )
    assert refused(capfd, "build", tmp_path, "-o", out).endswith(
        f"expected a model file, got the directory {tmp_path}"
    )
    (tmp_path / "m.txt").write_text(MODEL)
    assert refused(capfd, "build", tmp_path / "m.txt", "-o", out).endswith(
        f"expected a Python model script (.py), got {tmp_path / 'm.txt'}"
    )
    missing = tmp_path / "nodir" / "x.stl"
    assert refused(capfd, "build", model, "-o", missing).endswith(
        f"output directory does not exist: {missing.parent} (for {missing}); create it first"
    )
    assert refused(capfd, "build", model, "-o", out, "--summary", tmp_path).endswith(
        f"expected an output file name, got the directory {tmp_path}"
    )
    assert refused(capfd, "build", model, "-o", out, "--summary", out).endswith(
        f"--summary {out} is also an output (-o); pick another"
    )
    long_name = tmp_path / ("a" * 252 + ".json")
    assert refused(capfd, "build", model, "-o", out, "--summary", long_name).endswith(
        f"output file name longer than 255 bytes: {long_name}; shorten it"
    )
    assert not out.exists()


def test_parameter_set_options(capfd, model, tmp_path):
    out = tmp_path / "x.stl"
    sets = tmp_path / "sets.json"
    sets.write_text(json.dumps({"parameterSets": {"a": {}, "b": {}}, "fileFormatVersion": "1"}))
    assert refused(capfd, "build", model, "-o", out, "--set", "a").endswith(
        "--set needs a parameter-set file: --params FILE.json"
    )
    assert refused(capfd, "build", model, "-o", out, "--params", tmp_path / "no.json").endswith(
        f"parameter file not found: {tmp_path / 'no.json'}"
    )
    assert refused(capfd, "build", model, "-o", out, "--params", sets, "--set", "c").endswith(
        f"no parameter set 'c' in {sets}; it has: a, b"
    )
    assert refused(capfd, "build", model, "-o", out, "--params", sets).endswith(
        f"2 parameter sets would all write {out}; put {{set}} in the output name "
        "(e.g. -o 'out/{set}.stl') or pick one with --set"
    )
    # one set picked twice is one set
    assert (
        main(
            ["build", str(model), "-o", str(out), "--params", str(sets), "--set", "b", "--set", "b"]
        )
        == 0
    )
    assert out.exists()


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (0.0, "0"),
        (1234.5678, "1234.57"),
        (1e-3, "0.001"),
        (9.99e-4, "9.9900e-04"),
        (1e7, "1.0000e+07"),
        (9999999.0, "1e+07"),
        (-2.5, "-2.5"),
    ],
)
def test_measures_print_with_six_digits_and_an_exponent_far_from_one(value, text):
    assert format_number(value) == text


SIZED = (
    "import dqcad\n\n\ndef build(size: float = 1.0):\n"
    "    if size > 5:\n        raise ValueError('too big')\n    return dqcad.box(size)\n"
)


def test_parameters_sets_and_the_summary(capfd, tmp_path):
    model = tmp_path / "p.py"
    model.write_text(SIZED)
    summary = tmp_path / "s.json"
    one = tmp_path / "one.stl"
    argv = ["build", str(model), "-o", str(one), "-P", "size=3", "--tolerance", "0.05", "-q"]
    assert main([*argv, "--summary", str(summary)]) == 0
    report = json.loads(summary.read_text())
    assert report["tolerance"]["chordal"] == 0.05 and report["ok"] is True
    (build,) = report["builds"]
    assert build["parameters"] == {"size": 3.0} and build["ok"] is True
    (output,) = build["outputs"]
    assert (output["volume"], output["area"], output["triangles"]) == (27.0, 54.0, 12)
    assert output["bounding_box"] == {"min": [0.0, 0.0, 0.0], "max": [3.0, 3.0, 3.0]}
    assert isinstance(report["time"], float) and report["time"] > 0
    # two sets, one failing: the other is written, the run fails naming the bad set
    sets = tmp_path / "sets.json"
    sets.write_text(
        json.dumps(
            {"parameterSets": {"a": {"size": "2"}, "b": {"size": "9"}}, "fileFormatVersion": "1"}
        )
    )
    out = tmp_path / "{set}.stl"
    # --no-cache: the plain route of several sets (with the cache they take the batch route)
    argv = ["build", str(model), "-o", str(out), "--params", str(sets), "-j", "1", "-q"]
    status = main([*argv, "--no-cache", "--summary", str(summary)])
    assert status == 1
    assert capfd.readouterr().err.strip().splitlines()[-1] == (
        "dqcad build: error: 1 of 2 parameter sets failed: b"
    )
    assert (tmp_path / "a.stl").stat().st_size == 84 + 50 * 12 and not (tmp_path / "b.stl").exists()
    report = json.loads(summary.read_text())
    assert report["ok"] is False and report["tolerance"]["chordal"] == CHORDAL_TOLERANCE
    assert [(b["set"], b["ok"], b.get("status")) for b in report["builds"]] == [
        ("a", True, None),
        ("b", False, 1),
    ]


def test_an_unexpected_exception_is_reported_as_an_internal_error():
    import io

    from dqcad.cli.common import report_error

    stream = io.StringIO()
    assert report_error("build", RuntimeError("boom"), False, stream) == 1
    assert stream.getvalue() == (
        "dqcad build: error: internal error RuntimeError: boom\n"
        "(run again with --debug for the traceback, and please report it)\n"
    )


def test_progress_lines_on_a_terminal_and_a_second_stage_after_close():
    import io

    from dqcad.cli.common import Progress

    stream = io.StringIO()
    progress = Progress(True, stream)
    with progress.stage("loading m.py"):
        pass
    progress.close()
    with progress.stage("building"):  # the clock restarts after close()
        progress.update("building 1 of 2")
        progress.line("wrote x.stl")
    progress.close()
    text = stream.getvalue()
    assert "\r\x1b[Kloading m.py ... " in text and "\r\x1b[Kbuilding 1 of 2 ... " in text
    assert "\r\x1b[Kwrote x.stl\n" in text and text.endswith("\r\x1b[K")


def test_help_lists_the_common_options(capfd):
    with pytest.raises(SystemExit) as e:
        main(["build", "--help"])
    assert e.value.code == 0
    out = capfd.readouterr().out
    words = " ".join(out.split())
    assert "-q, --quiet no progress or result lines on stderr -" in words
    assert "-P NAME=VALUE, -D NAME=VALUE set a model parameter" in words
