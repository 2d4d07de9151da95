"""A splitter in a config file given to ``exogen study --config``: the mapping form runs the
study with the splitter's folds and the study folder's config.yaml records it as given;
a class from outside sklearn.model_selection is refused with exit status 2 and one line."""

from __future__ import annotations

from typer.testing import CliRunner

import exogen
from exogen.cli.main import app
from exogen.results import read_results

runner = CliRunner()
BASE = (
    "dataset: {name: synthetic, params: {participants: 1, blocks: 3}}\n"
    "tasks: [H]\nalgorithms: [ridge]\nselection: {kind: all}\nunseen_answer: false\n"
)


def test_a_config_file_runs_a_study_with_a_group_kfold(tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text(
        BASE + "folds: {splitter: sklearn.model_selection.GroupKFold, params: {n_splits: 3}}\n",
        encoding="utf-8",
    )
    out = tmp_path / "out"
    result = runner.invoke(app, ["study", "-c", str(config), "-o", str(out), "-j", "1", "-q"])
    assert result.exit_code == 0, result.output
    assert sorted(set(read_results(out / "results.parquet")["fold"])) == [0, 1, 2]
    recorded = exogen.load_config(out / "config.yaml")
    assert recorded.folds == exogen.load_config(config).folds and recorded.n_folds == 3


def test_a_class_from_elsewhere_is_refused_with_one_line(tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text(BASE + "folds: {splitter: os.system}\n", encoding="utf-8")
    out = tmp_path / "out"
    result = runner.invoke(app, ["study", "-c", str(config), "-o", str(out)])
    assert result.exit_code == 2 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and not out.exists()
    assert result.stderr.startswith(
        f"error: config file {config}: field 'folds': os.system is not a cross-validation "
        "splitter of sklearn.model_selection; valid: 'contiguous', 'shuffled', 'whole'"
    )
