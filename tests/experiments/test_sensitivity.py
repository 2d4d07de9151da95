"""``exogen sensitivity``: the grid, its variants as normal studies sharing one unit store,
the history and horizon axes (each variant scored at its own horizon), the sensitivity
table against known numbers, the test-set cap, and the command."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.stats import kendalltau
from sklearn.metrics import r2_score
from typer.testing import CliRunner

from exogen.analysis.diagnosis import input_shift
from exogen.analysis.published import ALGORITHM_SCORES, paper_name
from exogen.analysis.sensitivity import (
    NAMED_AXES,
    VariantResults,
    closest_variant,
    horizon_rows,
    score_variant,
    sensitivity_table,
    variant_summary,
)
from exogen.cli.main import app
from exogen.config.run_options import RunOptions
from exogen.config.sensitivity import (
    DEFAULT_RESTRICTIONS,
    SensitivityConfig,
    build_sensitivity_config,
    load_sensitivity_config,
)
from exogen.config.study import build_config
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study
from exogen.evaluation.units import fit_units
from exogen.evaluation.work import derived_seed
from exogen.experiments.sensitivity import run_sensitivity, variants
from exogen.experiments.study import run_study
from exogen.layout import StudyDir
from exogen.parquet import read_parquet
from exogen.results import read_results
from exogen.samples import build_samples, subsample
from tests.analysis.synthetic_study import ALGORITHMS, known_matrix, results_table
from tests.evaluation.sensitivity_fakes import (
    STEPS_BLOCK,
    DriftSource,
    GuardedRegistry,
    small_config,
    steps_config,
)
from tests.evaluation.study_fakes import FakeRegistry, PairsSource

SOURCE = DriftSource()
REGISTRY = FakeRegistry()
SCORES = ["participant", "algorithm", "home_task", "fold", "test_task", "output", "metric"]
#: the choices every test variant of ``sensitivity_table`` shares
ONE_STEP = {"folds": "contiguous", "target": "forward_delta", "history": 0, "horizon": 1}


def run(config: SensitivityConfig):
    return run_sensitivity(config, dataset=SOURCE, registry=REGISTRY)


def model_numbers(table: pd.DataFrame) -> pd.DataFrame:
    kept = table[table["metric"].isin(["r2", "rmse", "mae"])]
    return kept.sort_values(SCORES).reset_index(drop=True)


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    out = tmp_path_factory.mktemp("sensitivity") / "out"
    return run(small_config(out))


def within(outcome, variant: str, algorithm: str) -> float:
    table = outcome.table
    row = table[(table["variant"] == variant) & (table["algorithm"] == algorithm)]
    return float(row["within_task_r2"].iloc[0])


def test_shuffled_folds_leak_an_autocorrelated_series_and_contiguous_do_not(first):
    # the next step of the walk is almost its neighbours' in time: shuffled folds put them
    # in the training set, contiguous blocks do not
    contiguous = within(first, "contiguous-forward_delta-all-paper", "knn")
    shuffled = within(first, "shuffled-forward_delta-all-paper", "knn")
    assert shuffled > 90
    assert contiguous < 0
    effects = first.effects.set_index(["axis", "value"])
    assert effects.loc[("folds", "shuffled"), "median_within_change"] > 50
    assert effects.loc[("folds", "shuffled"), "pairs"] == 4


def test_default_variant_equals_the_study_of_the_base_config(first, tmp_path):
    out = first.out
    assert (out / "results.parquet").is_file() and (out / "config.yaml").is_file()
    base = small_config(out).base
    alone = run_study(
        base,
        RunOptions(n_jobs=1, out=tmp_path / "alone", unit_store=tmp_path / "units"),
        dataset=SOURCE,
        registry=REGISTRY,
    )
    assert alone.summary["units"]["reused"] == 0  # computed afresh, in its own store
    from_sensitivity = read_results(out / "results.parquet")
    pd.testing.assert_frame_equal(model_numbers(from_sensitivity), model_numbers(alone.results))
    default = first.summary[first.summary["default"]]
    assert default["variant"].to_list() == ["contiguous-forward_delta-averaged_trials-paper"]
    record = json.loads((StudyDir(out).sensitivity.record).read_text())
    assert record["variants"][0]["directory"] == str(out)
    assert all(
        v["directory"] == str(StudyDir(out).sensitivity.variant(v["name"]).path)
        for v in record["variants"][1:]
    )


def test_a_second_run_computes_nothing_and_writes_the_same_tables(first):
    computed = first.record["units"]["computed"]
    # 8 variants x 2 algorithms x 2 tasks x 5 folds
    assert computed == 160 and first.record["units"]["reused"] == 0
    again = run(small_config(first.out))
    assert again.record["units"] == {"computed": 0, "reused": computed}
    pd.testing.assert_frame_equal(again.table, first.table)
    stored = read_parquet(StudyDir(first.out).sensitivity.table)
    pd.testing.assert_frame_equal(stored, first.table)


def test_restricted_variants_say_how(first):
    summary = first.summary.set_index("variant")
    for name, row in summary.iterrows():
        if row["selection"] == "all":
            assert "ridge 200" in row["restricted"] and "300 samples" in row["restricted"]
            study = json.loads(
                (StudyDir(first.out).sensitivity.variant(name).summary_json).read_text()
            )
            assert study["choices"]["max_test_samples"].startswith("300:")
            assert study["restricted"][0].startswith("ridge: max_train_samples 200")
            assert "max_test_samples=300" in study["label"]
        else:
            assert row["restricted"] == "none"


def test_diagnosis_files_hold_the_shift_of_the_study_samples(first):
    folder = StudyDir(first.out).sensitivity
    shift = read_parquet(folder.shift)
    rows = shift[(shift["selection"] == "all") & (shift["home_task"] == "A")]
    home = build_samples(SOURCE.load_task(1, "A"))
    dest = build_samples(SOURCE.load_task(1, "B"))
    expected = input_shift(home.X, dest.X, home.input_names)
    np.testing.assert_allclose(rows["out_of_range"], expected["out_of_range"])
    # B continues A's walk: its angles leave A's range, the constant thresholds do not
    by_input = rows.set_index("input")["out_of_range"]
    assert by_input["elbow_angle"] > 0 and by_input["biceps_threshold"] == 0
    correlation = pd.read_csv(folder.correlation_csv)
    assert set(correlation["variant"]) == set(first.summary["variant"])
    outputs = pd.read_csv(folder.output_summary_csv)
    assert set(outputs["output"]) >= {"elbow_angle_delta", "elbow_angle_next"}


def test_test_set_cap_scores_a_seeded_subsample_and_is_in_the_key(tmp_path):
    source = PairsSource(n_pairs=300)
    raw = {"selection": {"kind": "all"}, "algorithms": ["ridge"], "tasks": ["A", "B"]}
    capped = build_config({**raw, "max_test_samples": 50})
    options = RunOptions(n_jobs=1, out=tmp_path / "c")
    outcome = run_study(capped, options, dataset=source, registry=REGISTRY)
    home = build_samples(source.load_task(1, "A"))
    other = build_samples(source.load_task(1, "B"))
    train = np.arange(len(home))[len(home) // 5 :]  # contiguous fold 0 holds out the first fifth
    model = REGISTRY.build_model("ridge").fit(home.X[train], home.Y[train])
    scored = subsample(other, 50, derived_seed(0, 1, "B", "test"))
    table = outcome.results
    cell = table[
        (table["home_task"] == "A")
        & (table["test_task"] == "B")
        & (table["fold"] == 0)
        & (table["output"] == "all")
        & (table["metric"] == "r2")
    ]
    assert cell["value"].iloc[0] == pytest.approx(100 * r2_score(scored.Y, model.predict(scored.X)))
    plain = build_config(raw)
    capped_keys = {
        u.key for u in fit_units(resolve_study(capped, dataset=source, registry=REGISTRY), {})
    }
    plain_units = fit_units(resolve_study(plain, dataset=source, registry=REGISTRY), {})
    assert not capped_keys & {u.key for u in plain_units}
    assert all("max_test_samples" not in u.description for u in plain_units)


def test_sensitivity_table_against_known_scores():
    known = results_table()
    shifted = known.assign(value=known["value"] + np.where(known["metric"] == "r2", 10.0, 0.0))
    choices = {**ONE_STEP, "selection": "all"}
    table = sensitivity_table(
        [
            VariantResults("a", {**choices, "inputs": "paper"}, "none", True, known),
            VariantResults("b", {**choices, "inputs": "x"}, "none", False, shifted),
        ]
    )
    rows = table[table["variant"] == "a"].set_index("algorithm")
    ours = {}
    for algorithm in ALGORITHMS:
        matrix = known_matrix(algorithm).to_numpy()
        off = matrix[~np.eye(6, dtype=bool)]
        ours[paper_name(algorithm)] = off.mean()
        assert rows.loc[algorithm, "cross_task_r2"] == pytest.approx(off.mean())
        assert rows.loc[algorithm, "within_task_r2"] == pytest.approx(95.0)
        assert rows.loc[algorithm, "cross_task_median_r2"] == pytest.approx(np.median(off))
    names = list(ALGORITHM_SCORES.values)
    mine = [ours[n] for n in names]
    paper = [ALGORITHM_SCORES.values[n] for n in names]
    assert rows["kendall_tau"].iloc[0] == pytest.approx(kendalltau(mine, paper).statistic)
    mad = np.mean(np.abs(np.subtract(mine, paper)))
    assert rows["mean_abs_difference"].iloc[0] == pytest.approx(mad)
    assert rows.loc["lwpr", "rank"] == 1 and rows.loc["gpr", "rank"] == 6
    summary = variant_summary(table)
    shifted_mad = np.mean(np.abs(np.add(mine, 10.0) - np.array(paper)))
    assert summary.set_index("variant").loc["b", "mean_abs_difference"] == pytest.approx(
        shifted_mad
    )
    expected = "a" if mad < shifted_mad else "b"
    assert closest_variant(summary)["variant"] == expected
    assert summary["below_zero"].to_list() == [0, 0]


def test_score_variant_without_published_algorithms_has_no_tau():
    table = results_table(("knn",)).assign(algorithm="ridge")
    variant = VariantResults(
        "r", {**ONE_STEP, "selection": "all", "inputs": "paper"}, "none", True, table
    )
    rows = score_variant(variant)
    assert math.isnan(rows["kendall_tau"].iloc[0]) and rows["algorithms_compared"].iloc[0] == 0


def test_default_grid_has_the_required_variants_and_restrictions():
    config = build_sensitivity_config({}, {"out": "runs/x"})
    grid = variants(config)
    assert len(grid) == 32  # 2 x 3 x 2 x 2, and the 12-feature targets with averaged trials
    assert grid[0].default and grid[0].config == config.base
    assert grid[0].name == "contiguous-forward_delta-averaged_trials-paper"
    assert len({v.name for v in grid}) == 32
    for variant in grid:
        # the names (and folders) a grid without history and horizon always had
        assert variant.name == "-".join(str(variant.choices[a]) for a in NAMED_AXES)
        assert variant.config.history == 0 and variant.config.horizons == [1]
        assert (variant.choices["history"], variant.choices["horizon"]) == (0, 1)
        assert variant.options.unit_store_dir(variant.config) == Path("runs/x/units")
        restricted = variant.choices["selection"] == "all"
        expected = DEFAULT_RESTRICTIONS["all"].max_test_samples if restricted else None
        assert variant.config.max_test_samples == expected
    targets = {v.choices["target"] for v in grid if v.choices["selection"] == "averaged_trials"}
    assert targets == {"forward_delta", "backward_delta", "next_state", "next_all", "delta_all"}


def test_config_errors_name_the_field(tmp_path):
    with pytest.raises(
        ConfigError,
        match=re.escape("field 'grid.0.colour' is not a config field; valid: folds, target"),
    ):
        build_sensitivity_config({"grid": [{"colour": ["red"]}]})
    block = {"folds": ["contiguous"], "target": ["forward_delta"], "selection": ["all"]}
    with pytest.raises(ConfigError, match=r"unknown input set 'angles'.*no_integrated_angles"):
        build_sensitivity_config({"grid": [{**block, "inputs": ["angles"]}]})
    with pytest.raises(ConfigError, match=r"field 'n_folds'"):
        build_sensitivity_config({"n_folds": 1})
    with pytest.raises(ConfigError, match=r"field 'sensitivity.grids' is not a config field"):
        build_sensitivity_config({"sensitivity": {"grids": []}})
    path = tmp_path / "grid.toml"
    path.write_text(
        '[base]\nalgorithms = ["knn"]\n[[grid]]\nfolds = ["shuffled"]\n'
        'target = ["next_all"]\nselection = ["averaged_trials"]\ninputs = ["paper"]\n'
    )
    config = load_sensitivity_config(path, {"out": str(tmp_path / "o")})
    assert [v.name for v in variants(config)][1] == "shuffled-next_all-averaged_trials-paper"


def test_command_runs_the_grid_and_reports_the_closest_variant(tmp_path):
    path = tmp_path / "grid.yaml"
    path.write_text(
        "base:\n"
        "  dataset: {name: synthetic, params: {participants: 1, blocks: 2, tasks: [H, V]}}\n"
        "  algorithms: [knn]\n  selection: {kind: all}\n  n_jobs: 1\n"
        "grid:\n  - {folds: [contiguous, shuffled], target: [forward_delta],"
        " selection: [all], inputs: [paper]}\n"
        "restrictions: {}\n"
    )
    out = tmp_path / "out"
    result = CliRunner().invoke(
        app, ["sensitivity", "--config", str(path), "--out", str(out), "--no-progress"]
    )
    assert result.exit_code == 0, result.output
    assert "The variant closest to the published scores is" in result.output
    assert (out / "results.parquet").is_file()
    table = pd.read_csv(StudyDir(out).sensitivity.table_csv)
    assert set(table["variant"]) == {
        "contiguous-forward_delta-all-paper",
        "shuffled-forward_delta-all-paper",
    }
    bad = CliRunner().invoke(app, ["sensitivity", "--config", str(tmp_path / "none.yaml")])
    assert bad.exit_code == 2 and "none.yaml: no such file" in bad.output


# ---- the history and horizon axes -----------------------------------------------------

STEP_NAMES = {
    "contiguous-forward_delta-all-paper": (0, 1),
    "contiguous-forward_delta-all-paper-horizon3": (0, 3),
    "contiguous-forward_delta-all-paper-history1": (1, 1),
    "contiguous-forward_delta-all-paper-history1-horizon3": (1, 3),
}


@pytest.fixture(scope="module")
def steps(tmp_path_factory):
    out = tmp_path_factory.mktemp("steps") / "out"
    return run_sensitivity(steps_config(out), dataset=SOURCE, registry=GuardedRegistry())


def test_history_and_horizon_axes_give_the_variants_of_their_product(tmp_path):
    grid = variants(steps_config(tmp_path / "out"))
    assert {v.name: (v.choices["history"], v.choices["horizon"]) for v in grid} == STEP_NAMES
    assert [v.default for v in grid] == [True, False, False, False]
    for variant in grid:
        history, horizon = STEP_NAMES[variant.name]
        assert variant.config.history == history
        assert variant.config.horizons == [horizon]
        assert variant.config.selection.kind == "all" and variant.config.target == "forward_delta"


def own_scores(results: pd.DataFrame, horizon: int) -> pd.DataFrame:
    """Within- and cross-task R^2 per algorithm from a results table's h-step direct rows:
    fold means per cell, averaged over participants, then the diagonal's and the
    off-diagonal's mean (the paper's graph score)."""
    rows = results[
        (results["metric"] == "r2")
        & (results["output"] == "all")
        & (results["prediction"] == "direct")
        & (results["horizon"] == horizon)
    ]
    cells = rows.groupby(["participant", "algorithm", "home_task", "test_task"])["value"].mean()
    averaged = cells.groupby(["algorithm", "home_task", "test_task"]).mean().reset_index()
    diagonal = averaged["home_task"] == averaged["test_task"]
    return pd.DataFrame(
        {
            "within_task_r2": averaged[diagonal].groupby("algorithm")["value"].mean(),
            "cross_task_r2": averaged[~diagonal].groupby("algorithm")["value"].mean(),
        }
    )


def test_each_variant_is_scored_from_its_own_horizon_rows(steps):
    table = steps.table
    assert set(table["variant"]) == set(STEP_NAMES)
    folders = {v["name"]: Path(v["directory"]) for v in steps.record["variants"]}
    for name, (history, horizon) in STEP_NAMES.items():
        rows = table[table["variant"] == name].set_index("algorithm")
        assert set(rows["history"]) == {history} and set(rows["horizon"]) == {horizon}
        results = StudyDir(folders[name]).read_results()
        assert set(results["horizon"]) == {horizon}
        expected = own_scores(results, horizon).loc[rows.index]
        np.testing.assert_allclose(rows["within_task_r2"], expected["within_task_r2"], rtol=1e-12)
        np.testing.assert_allclose(rows["cross_task_r2"], expected["cross_task_r2"], rtol=1e-12)
    by_steps = table.set_index(["history", "horizon", "algorithm"])["within_task_r2"]
    for history in {h for h, _ in STEP_NAMES.values()}:  # horizon 3 scores otherwise than 1
        assert np.all(np.abs(by_steps.loc[history, 3] - by_steps.loc[history, 1]) > 1)


def test_a_step_of_history_makes_the_next_step_of_the_drift_predictable(steps):
    # the next step is PHI times the last one plus unit noise: a linear model that sees the
    # last step (history 1, as a difference) predicts it; without it no model can
    ridge = steps.table[steps.table["algorithm"] == "ridge"].set_index("variant")
    assert ridge.loc["contiguous-forward_delta-all-paper-history1", "within_task_r2"] > 80
    assert ridge.loc["contiguous-forward_delta-all-paper", "within_task_r2"] < 0
    effects = steps.effects.set_index(["axis", "value"])
    assert effects.loc[("history", 1), "pairs"] == 2  # horizons 1 and 3
    assert effects.loc[("history", 1), "median_within_change"] > 80
    assert effects.loc[("horizon", 3), "reference"] == 1
    text = " ".join(steps.closest)
    assert "It differs from the default in history (0 -> 1): 1 step(s) of history" in text


def test_horizon_rows_keep_the_direct_rows_of_one_horizon_as_horizon_1():
    base = {"participant": 1, "algorithm": "knn", "output": "all", "metric": "r2"}
    table = pd.DataFrame(
        [
            {**base, "horizon": 1, "prediction": "direct", "value": 1.0},
            {**base, "horizon": 3, "prediction": "direct", "value": 2.0},
            {**base, "horizon": 3, "prediction": "rollout", "value": 3.0},
        ]
    )
    rows = horizon_rows(table, 3)
    assert rows["value"].to_list() == [2.0] and rows["horizon"].to_list() == [1]
    old = table.drop(columns=["horizon", "prediction"])  # a table from before horizons
    assert horizon_rows(old, 1)["value"].to_list() == [1.0, 2.0, 3.0]
    assert horizon_rows(old, 3).empty


@pytest.mark.parametrize(
    ("values", "field"),
    [
        ({"horizon": [0]}, "grid.0.horizon.0"),
        ({"horizon": [1, -2]}, "grid.0.horizon.1"),
        ({"history": [-1]}, "grid.0.history.0"),
        ({"history": ["2"]}, "grid.0.history.0"),
        ({"history": []}, "grid.0.history"),
    ],
)
def test_history_and_horizon_out_of_range_are_errors_naming_the_field(values, field):
    with pytest.raises(ConfigError, match=re.escape(f"field '{field}'")) as error:
        build_sensitivity_config({"grid": [{**STEPS_BLOCK, **values}]})
    assert "\n" not in str(error.value)


def test_a_variant_its_study_refuses_fails_before_anything_is_computed(tmp_path):
    block = {**STEPS_BLOCK, "target": ["backward_delta"], "history": [0]}
    config = small_config(tmp_path / "out", grid=[block], restrictions={})
    with pytest.raises(ConfigError, match=r"variant contiguous-backward_delta-all-paper-horizon3"):
        run_sensitivity(config, dataset=SOURCE, registry=GuardedRegistry())
    assert not (tmp_path / "out").exists()


def test_a_grid_file_of_the_earlier_shape_reads_as_today_s_with_a_note():
    grid = [{"folds": ["shuffled"], "target": ["next_all"], "selection": ["all"]}]
    grid[0]["inputs"] = ["paper"]
    earlier = build_sensitivity_config({"base": {"n_folds": 3}, "grid": grid, "restrictions": {}})
    today = build_sensitivity_config(
        {"n_folds": 3, "sensitivity": {"grid": grid, "restrictions": {}}}
    )
    assert earlier.model_dump(exclude={"notes"}) == today.model_dump(exclude={"notes"})
    assert today.notes == ()
    (note,) = earlier.notes
    assert "field 'base' is the earlier shape of a grid file" in note and "\n" not in note
