"""Forecasting studies on signals whose best forecast is known, with answers derived here.

- Constant velocity inside every segment: ``same_step`` is exact, so it beats persistence
  completely and no model can beat it.
- A random walk (independent steps): nothing predicts a step, so no model beats
  persistence (``zero_delta``), and constant velocity scores exactly ``-h`` against it
  in expectation (below).
- The synthetic MyoPro: the true dynamics has a skill against ``same_step`` computed here
  from the arrays; an oracle scored through the study reaches it, rolls out the
  noise-free trajectory, and bounds the learned models, which transfer in the order the
  design predicts.
- The rows: every algorithm and horizon of a study is scored on the same samples, the
  rows with the study's history before and its longest horizon after them, counted here.

Why ``same_step`` scores ``-h`` on a random walk: with steps ``e`` of variance s^2, the
truth ``x[t+h] - x[t]`` is a sum of h future steps (variance h s^2) and the prediction
``h e[t]`` is independent of it (variance h^2 s^2), so MSE = (h + h^2) s^2 against
persistence's h s^2: skill = 1 - (h + h^2) / h = -h.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from sklearn.model_selection import KFold

from exogen.config.study import build_config, build_run_options
from exogen.data.schema import INPUTS, STATE
from exogen.data.synthetic import BLOCK_ROWS, SyntheticDataset, true_dynamics
from exogen.evaluation.resolved import resolve_study, study_samples
from exogen.evaluation.rollout import roll_out
from exogen.experiments.study import StudyOutcome, run_study
from exogen.models.recipe import ModelRecipe
from exogen.samples import rollout_windows
from tests.evaluation.forecast_fakes import (
    ForecastRegistry,
    FrameSource,
    Oracle,
    blocks_of,
    canonical_frame,
)
from tests.evaluation.study_fakes import FakeRegistry

REGISTRY = ForecastRegistry()
NAIVE = ("zero_delta", "same_step")
LEARNED = ("ridge", "knn")
FORECAST = {
    "selection": {"kind": "all"},
    "history": 2,
    "horizons": [1, 3],
    "prediction": ["direct", "rollout"],
    "references": list(NAIVE),
    "reference_start": "skip",  # the hand computations here extrapolate a real step
    "n_folds": 3,
    "n_jobs": 1,
}


def run(out, source=None, registry=REGISTRY, **fields) -> StudyOutcome:
    raw = {**FORECAST, "out": out, **fields}
    return run_study(build_config(raw), build_run_options(raw), dataset=source, registry=registry)


def overall(results: pd.DataFrame, metric: str) -> pd.DataFrame:
    """The rows of ``metric`` averaged over the outputs, with a cross-task flag."""
    rows = results[(results["metric"] == metric) & (results["output"] == "all")]
    return rows.assign(cross=rows["home_task"] != rows["test_task"])


def exogenous(rng: np.random.Generator, lengths: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Thresholds constant per block, efforts random (unrelated to the states)."""
    block = blocks_of(lengths)
    thresholds = rng.integers(10, 50, size=(len(lengths), 4)).astype(float)[block]
    return np.hstack([thresholds, rng.uniform(0, 100, size=(len(block), 4))]), block


def constant_velocity(task: str, seed: int, lengths: list[int]) -> pd.DataFrame:
    """Each state a straight line in each block: random start and (non-dyadic) slope."""
    rng = np.random.default_rng(seed)
    u, block = exogenous(rng, lengths)
    lines = [
        rng.normal(0, 10, size=4) + rng.normal(0, 1, size=4) * np.arange(n)[:, None]
        for n in lengths
    ]
    return canonical_frame(np.concatenate(lines), u, block, task=task)


def random_walk(task: str, seed: int, lengths: list[int]) -> pd.DataFrame:
    """x[t+1] = x[t] + N(0, 1) for each state, independent of everything else."""
    rng = np.random.default_rng(seed)
    u, block = exogenous(rng, lengths)
    return canonical_frame(np.cumsum(rng.normal(size=(len(block), 4)), axis=0), u, block, task=task)


# ---- constant velocity ----------------------------------------------------------------


@pytest.fixture(scope="module")
def velocity(tmp_path_factory) -> pd.DataFrame:
    frames = {task: constant_velocity(task, i, [120] * 8) for i, task in enumerate("AB")}
    out = tmp_path_factory.mktemp("velocity") / "out"
    source = FrameSource("constant-velocity", frames)
    return run(out, source, algorithms=[*NAIVE, *LEARNED], rollout_stride=10).results


def test_constant_velocity_same_step_is_exact_and_no_model_beats_it(velocity):
    """Measured: same_step's RMSE is at most 2.1e-14 (rounding of lines up to 343 in
    size; tolerance 1e-12), its skill against persistence 1 exactly (persistence's RMSE is
    0.87 or more). Against same_step, exact up to rounding (its squared error below 1e-20 of
    the truth's spread), no skill is defined: every learned model's and persistence's is
    NaN (``exogen.evaluation.metrics.skill``), rather than the -2.4e27 that dividing by
    rounding gave (the bound <= 0 holds either way)."""
    rmse = overall(velocity, "rmse")
    same = rmse[rmse["algorithm"] == "same_step"]
    assert same["value"].max() < 1e-12
    assert (rmse[rmse["algorithm"] == "zero_delta"]["value"] > 0.5).all()  # persistence errs
    vs_zero = overall(velocity, "skill_vs_zero_delta")
    same_vs_zero = vs_zero[vs_zero["algorithm"] == "same_step"]["value"]
    np.testing.assert_allclose(same_vs_zero, 1.0, rtol=0, atol=1e-12)
    vs_same = overall(velocity, "skill_vs_same_step")
    learned = vs_same[vs_same["algorithm"].isin((*LEARNED, "zero_delta"))]
    assert len(learned) == 3 * 2 * 3 * 2 * 2 * 2  # models, homes, folds, tests, horizons, kinds
    assert learned["value"].isna().all()


# ---- random walk ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def walk(tmp_path_factory) -> pd.DataFrame:
    frames = {task: random_walk(task, 10 + i, [200] * 12) for i, task in enumerate("AB")}
    out = tmp_path_factory.mktemp("walk") / "out"
    source = FrameSource("random-walk", frames)
    return run(out, source, algorithms=[*NAIVE, *LEARNED], rollout_stride=3).results


def test_random_walk_no_model_beats_persistence(walk):
    """A model independent of the next steps scores at most r^2 against persistence, r
    its sample correlation with them. Each test set holds n >= 260 effectively independent
    targets (a fold of 780 samples whose 3-step targets overlap, or 260 rollout starts 3
    rows apart), so P(r^2 > 0.02) ~ P(chi2_1 > 5.2) ~ 2% for the best-scaled such
    predictor, far less for a fitted one. Measured: the largest skill of ridge and knn,
    cross-task and within-task, direct and rollout, is 0.0017 (ridge, rollout, horizon 3,
    within-task); every mean is negative."""
    skill = overall(walk, "skill_vs_zero_delta")
    learned = skill[skill["algorithm"].isin(LEARNED)]
    assert set(learned["cross"]) == {True, False}
    assert set(learned["prediction"]) == {"direct", "rollout"}
    assert learned["value"].max() <= 0.02
    for (algorithm, cross), values in learned.groupby(["algorithm", "cross"])["value"]:
        assert values.mean() <= 0.0, (algorithm, cross)


def test_random_walk_constant_velocity_scores_minus_the_horizon(walk):
    """Measured on the direct test sets (780 to 2340 samples): skill within 0.11 h of
    -h; tolerance 0.15 h."""
    skill = overall(walk, "skill_vs_zero_delta")
    same = skill[(skill["algorithm"] == "same_step") & (skill["prediction"] == "direct")]
    for horizon, values in same.groupby("horizon")["value"]:
        np.testing.assert_allclose(values, -horizon, rtol=0, atol=0.15 * horizon)


# ---- synthetic MyoPro -----------------------------------------------------------------

SYNTHETIC = {"participants": 1, "tasks": "H,LR,RL,P", "blocks": 9, "noise": 1.0, "seed": 0}


def skill_of_truth(
    task: str, rows: slice | np.ndarray = slice(None), at_rest: bool = False
) -> float:
    """The true dynamics' skill against same_step at horizon 1, from the arrays: every
    row with a row before and after it in its threshold block (blocks of BLOCK_ROWS
    rows, docs/synthetic.md), averaged over the 4 outputs. ``at_rest``: a block's first
    row too, constant velocity extrapolating a step of 0 there."""
    source = SyntheticDataset(**SYNTHETIC)
    frame = source.load_task(1, task)
    first = 0 if at_rest else 1
    in_block = np.arange(len(frame)) % BLOCK_ROWS
    t = np.flatnonzero(np.isin(in_block, range(first, BLOCK_ROWS - 1)))[rows]
    x = frame.loc[:, list(STATE)].to_numpy()
    truth, last = x[t + 1] - x[t], x[t] - x[t - 1]
    last[in_block[t] == 0] = 0.0
    predicted = true_dynamics(source, 1)(frame.loc[:, list(INPUTS)].to_numpy()[t])
    ratio = ((truth - predicted) ** 2).sum(axis=0) / ((truth - last) ** 2).sum(axis=0)
    return float(np.mean(1.0 - ratio))


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory) -> pd.DataFrame:
    out = tmp_path_factory.mktemp("synthetic") / "out"
    return run(
        out,
        dataset={"name": "synthetic", "params": SYNTHETIC},
        history=0,
        horizons=[1],
        prediction=["direct"],
        n_folds=2,
        algorithms=["oracle", "other_oracle", "xgboost"],
    ).results


def cell(results: pd.DataFrame, algorithm: str, home: str, fold: int, test: str) -> float:
    skill = overall(results, "skill_vs_same_step")
    row = skill[
        (skill["algorithm"] == algorithm)
        & (skill["home_task"] == home)
        & (skill["fold"] == fold)
        & (skill["test_task"] == test)
    ]
    assert len(row) == 1
    return float(row["value"].iloc[0])


def test_oracle_scores_the_skill_of_the_true_dynamics(synthetic):
    """Measured: the study's numbers equal the hand computation exactly (difference 0, on
    every cell and fold); tolerance 1e-12. The skills are 0.79 (LR) to 0.90 (H)."""
    tasks = SYNTHETIC["tasks"].split(",")
    for test in tasks:
        expected = skill_of_truth(test)
        assert 0.5 < expected < 1  # the truth beats constant velocity, but noise remains
        for home in tasks:
            if home != test:
                assert cell(synthetic, "oracle", home, 0, test) == pytest.approx(
                    expected, abs=1e-12
                )
    n = 9 * (BLOCK_ROWS - 2)
    for fold, (_, held_out) in enumerate(KFold(2).split(np.zeros(n))):
        expected = skill_of_truth("LR", held_out)
        assert cell(synthetic, "oracle", "LR", fold, "LR") == pytest.approx(expected, abs=1e-12)


def test_at_rest_scores_every_blocks_first_row_against_a_step_of_0(tmp_path):
    """``reference_start: at_rest`` (preset paper's): the first row of a block is scored
    too, constant velocity reading a step of 0 there; the oracle's skill equals the hand
    computation on those rows (tolerance 1e-12, as above) and differs from the skip
    rule's."""
    results = run(
        tmp_path / "out",
        dataset={"name": "synthetic", "params": SYNTHETIC},
        history=0,
        horizons=[1],
        prediction=["direct"],
        n_folds=2,
        algorithms=["oracle"],
        reference_start="at_rest",
    ).results
    expected = skill_of_truth("P", at_rest=True)
    assert abs(expected - skill_of_truth("P")) > 1e-3
    assert cell(results, "oracle", "H", 0, "P") == pytest.approx(expected, abs=1e-12)


def test_models_stay_below_the_truth_and_transfer_in_the_designed_order(synthetic):
    """The truth bounds every model on every test set (no margin needed: measured, every
    xgboost cell is 0.097 or more below the oracle's); another wearer's dynamics loses 0.35
    or more on every one; trees trained on the broad task H transfer better than trained on
    the narrow LR (docs/synthetic.md; measured, mean over the folds: H -> RL -0.01, P 0.06;
    LR -> RL -9.3, P -7.6)."""
    skill = overall(synthetic, "skill_vs_same_step")
    index = ["home_task", "fold", "test_task"]
    by_model = skill.pivot_table(index=index, columns="algorithm", values="value")
    assert (by_model["xgboost"] < by_model["oracle"]).all()
    assert (by_model["other_oracle"] < by_model["oracle"] - 0.2).all()
    trees = by_model["xgboost"].groupby(["home_task", "test_task"]).mean()
    for test in ("RL", "P"):
        assert trees["H", test] > trees["LR", test] + 1.0


def test_oracle_rolls_out_the_noise_free_trajectory(tmp_path):
    """Without noise the synthetic states follow the truth exactly, so the oracle fed its
    own states reproduces them. Measured over 40 steps (states up to 34 in size): 2.9e-13
    directly, RMSE 5.9e-14 through the study at horizon 20 and skill against persistence
    1 exactly; tolerance 1e-11."""
    params = {**SYNTHETIC, "blocks": 3, "noise": 0.0}
    source = SyntheticDataset(**params)
    oracle = Oracle(1).fit(None, None)
    for task in source.tasks():
        windows = rollout_windows(source.load_task(1, task), before=0, steps=40, stride=7)
        trajectory = roll_out(oracle, windows, ModelRecipe(INPUTS))
        np.testing.assert_allclose(trajectory, windows.values, rtol=0, atol=1e-11)
    results = run(
        tmp_path / "out",
        dataset={"name": "synthetic", "params": params},
        history=0,
        horizons=[1, 5, 20],
        n_folds=2,
        algorithms=["oracle"],
    ).results
    rollout = results[results["prediction"] == "rollout"]
    rmse = overall(rollout, "rmse")
    assert set(rmse["horizon"]) == {1, 5, 20} and (rmse["value"] < 1e-11).all()
    skill = overall(rollout, "skill_vs_zero_delta")["value"]
    np.testing.assert_allclose(skill, 1.0, rtol=0, atol=1e-12)


# ---- the same rows for every algorithm and horizon ------------------------------------

#: blocks of 1 to 5 rows hold no sample with 2 rows before and 3 after; 6 rows hold one
SEGMENTS = {"A": [3, 5, 6, 7, 30, 1, 12, 50, 8, 44], "B": [40, 2, 9, 6, 25, 61]}


def rows_by_hand(lengths: list[int], before: int = 2, after: int = 3) -> list[int]:
    rows, first = [], 0
    for n in lengths:
        rows += [first + i for i in range(before, n - after)]
        first += n
    return rows


@pytest.mark.parametrize("registry", [REGISTRY, FakeRegistry()], ids=["real", "injected"])
def test_every_algorithm_and_horizon_is_scored_on_the_same_rows(tmp_path, registry):
    """ridge and knn of the real registry, and of the registry the protocol tests inject
    (``study_fakes.FakeRegistry``, whose scaler is scikit-learn's StandardScaler)."""
    frames = {
        task: random_walk(task, 20 + i, lengths)
        for i, (task, lengths) in enumerate(SEGMENTS.items())
    }
    source = FrameSource("segments", frames)
    fields = {"algorithms": list(LEARNED), "references": [], "rollout_stride": 4}
    outcome = run(tmp_path / "out", source, registry, **fields)
    hand = {task: rows_by_hand(lengths) for task, lengths in SEGMENTS.items()}
    assert [len(rows) for rows in hand.values()] == [
        1 + 2 + 25 + 7 + 45 + 3 + 39,
        35 + 4 + 1 + 20 + 56,
    ]
    plan = resolve_study(build_config({**FORECAST, **fields}), dataset=source, registry=registry)
    samples = study_samples(plan, {(1, task): frame for task, frame in frames.items()})
    for task in SEGMENTS:
        for horizon in (1, 3):
            assert samples[(1, task, horizon)].row.tolist() == hand[task]
    direct, rollout = stored_counts(outcome.out / "units")
    # direct: one count per (home, fold, test task), whatever the algorithm and horizon
    assert set(direct.groupby(["home", "fold", "test"])["n"].nunique()) == {1}
    assert set(direct.groupby(["home", "fold", "test"]).size()) == {len(LEARNED) * 2}
    for (home, fold, test), n in direct.groupby(["home", "fold", "test"])["n"].first().items():
        if home != test:
            assert n == len(hand[test])
        else:
            assert n == len(np.array_split(np.arange(len(hand[home])), 3)[fold])
    # rollouts: the same windows for both algorithms and both rollout horizons
    assert set(rollout.groupby(["home", "fold", "test"])["n"].nunique()) == {1}
    assert set(rollout.groupby(["home", "fold", "test"]).size()) == {len(LEARNED) * 2}


def stored_counts(units) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The test-set sizes of every fit unit in the store: direct and rollout."""
    direct, rollout = [], []
    for path in sorted(units.glob("*/*.json")):
        record = json.loads(path.read_text())
        if record["kind"] != "fit":
            continue
        about = record["description"]
        where = {"algorithm": about["algorithm"], "home": about["home_task"], "fold": about["fold"]}
        horizon = about["forecast"]["horizon"]
        for test, scores in record.get("tests", {}).items():
            direct.append({**where, "test": test, "horizon": horizon, "n": scores["n"]})
        for test, scores in record.get("rollout", {}).items():
            for h in about["forecast"]["rollout_horizons"]:
                rollout.append({**where, "test": test, "horizon": h, "n": scores[str(h)]["n"]})
    return pd.DataFrame(direct), pd.DataFrame(rollout)
