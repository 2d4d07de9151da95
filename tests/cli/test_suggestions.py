"""A misspelled value or option is answered with the closest valid names, closest first
(``-a knnn``: ``knn``; ``--outt``: ``--out``, not ``--quiet``), on the same one error line
and exit status 2; a name like none of the valid ones gets no guess. And ``exogen fit``
refuses a model file name without ``.skops`` before it trains."""

from __future__ import annotations

from difflib import SequenceMatcher

import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.cli.suggestions import CUTOFF, closest, with_suggestion

runner = CliRunner()


def test_the_closest_name_comes_first_and_a_far_one_is_left_out():
    assert closest("knnn", ["lwpr", "knn", "svr", "ridge"]) == ["knn"]
    # difflib: '--out' 10/11 alike, '--quiet' 8/13 (over the cutoff, far behind)
    assert SequenceMatcher(None, "--outt", "--quiet").ratio() == pytest.approx(8 / 13)
    assert closest("--outt", ["--quiet", "--out"]) == ["--out"]
    assert closest("knn", ["knn", "kn"]) == []  # a valid name needs no guess
    assert closest("zzzz", ["lwpr", "knn"]) == []
    assert SequenceMatcher(None, "zzzz", "lwpr").ratio() < CUTOFF


def test_two_names_equally_close_are_both_named_in_their_order():
    assert closest("abcd", ["zzzz", "abcx", "xbcd"]) == ["abcx", "xbcd"]  # 6/8 alike each


@pytest.mark.parametrize(
    ("message", "expected"),
    [
        ("unknown algorithm 'knnn'; valid: lwpr, knn", "; did you mean 'knn'?"),
        ("field 'tasks': 'HH' is not in the dataset; valid: H, V, LR", "; did you mean 'H'?"),
        ("--backend: Input should be 'joblib' or 'dask' (got 'daskk')", "; did you mean 'dask'?"),
        ("'warn' is not one of 'info', 'warning', 'error'.", "; did you mean 'warning'?"),
    ],
)
def test_each_form_of_error_gets_its_suggestion(message, expected):
    assert with_suggestion(message) == message.rstrip(".") + expected


def test_a_message_naming_no_valid_names_is_left_as_it_is():
    assert with_suggestion("file x.csv: no such file") == "file x.csv: no such file"


def error_line(arguments: list[str]) -> str:
    result = runner.invoke(app, arguments, prog_name="exogen")
    assert result.exit_code == 2, result.output
    (line,) = [line for line in result.stderr.splitlines() if line.strip()]
    return line


CASES = {
    "an algorithm": (["study", "-a", "knnn"], "did you mean 'knn'?"),
    "a preset": (["study", "--preset", "papr"], "did you mean 'paper'?"),
    "a training kind": (["study", "--training", "subset"], "did you mean 'subsets'?"),
    "fit's algorithm": (["fit", "-a", "ridg", "-p", "1", "-t", "H", "-o", "m.skops"], "'ridge'?"),
    "a severity": (["data", "quality", "--min-severity", "warn"], "did you mean 'warning'?"),
    "an option": (["study", "--outt", "x"], "No such option: --outt; did you mean --out?"),
}


@pytest.mark.parametrize(("arguments", "said"), CASES.values(), ids=CASES.keys())
def test_a_misspelled_name_gets_the_closest_on_its_one_line(arguments, said):
    assert said in error_line(arguments)


def test_an_option_like_no_other_gets_no_guess():
    line = error_line(["study", "--zzzzzz"])
    assert "No such option: --zzzzzz" in line and "did you mean" not in line


def test_fit_refuses_a_model_file_without_skops_before_training(tmp_path):
    out = tmp_path / "x.txt"
    arguments = ["fit", "-a", "knn", "-p", "1", "-t", "H", "-d", "synthetic", "-o", str(out)]
    line = error_line(arguments)
    assert line == (
        f"error: --out: {out} is not a model file name; a model file ends in .skops "
        f"(e.g. {out.with_suffix('.skops')})"
    )
    assert list(tmp_path.iterdir()) == []
