"""Studies with ``residual_of``: every regressor learns what a reference misses.

- Constant velocity exact on the training task ``A`` (each state a straight line in each
  block) and not on the test task ``B`` (each state a parabola): the residual of
  ``same_step`` on ``A`` is zero up to rounding, so a KNN learns the correction 0 and its
  predictions on ``B`` are constant velocity's: skill 0 against ``same_step``, directly
  and by rollout, at every horizon (the skill is derived here, not read from the code).
- On the synthetic MyoPro a study with ``residual_of: same_step`` runs end to end, direct
  and rollout; its regressors' units have other keys than without it, its references'
  units and numbers are the very ones of the study without it.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from exogen.config.study import build_config, build_run_options
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study
from exogen.evaluation.units import fit_units
from exogen.experiments.study import run_study
from exogen.parquet import read_parquet
from tests.evaluation.forecast_fakes import FrameSource, blocks_of, canonical_frame

TOL = 1e-9
LENGTHS = [80] * 6
FORECAST = {
    "selection": {"kind": "all"},
    "history": 1,
    "horizons": [1, 5],
    "prediction": ["direct", "rollout"],
    "references": ["same_step"],
    "n_folds": 2,
    "n_jobs": 1,
}


def moving(task: str, seed: int, acceleration: float) -> pd.DataFrame:
    """Each state ``x0 + v t + acceleration * a t^2 / 2`` in each block (a, v, x0 random
    per block); thresholds constant per block, efforts random."""
    rng = np.random.default_rng(seed)
    block = blocks_of(LENGTHS)
    parts = []
    for n in LENGTHS:
        t = np.arange(n)[:, None]
        x0, v, a = rng.normal(0, 10, 4), rng.normal(0, 1, 4), rng.normal(0, 0.05, 4)
        parts.append(x0 + v * t + acceleration * a * t**2 / 2)
    thresholds = rng.integers(10, 50, size=(len(LENGTHS), 4)).astype(float)[block]
    exogenous = np.hstack([thresholds, rng.uniform(0, 100, size=(len(block), 4))])
    return canonical_frame(np.concatenate(parts), exogenous, block, task=task)


@pytest.fixture(scope="module")
def straight_then_curved(tmp_path_factory) -> pd.DataFrame:
    frames = {"A": moving("A", 0, acceleration=0.0), "B": moving("B", 1, acceleration=1.0)}
    raw = {
        **FORECAST,
        "algorithms": ["knn", "same_step"],
        "residual_of": "same_step",
        "rollout_stride": 5,
        "out": tmp_path_factory.mktemp("residual") / "out",
    }
    source = FrameSource("straight-then-curved", frames)
    return run_study(build_config(raw), build_run_options(raw), dataset=source).results


def cells(results: pd.DataFrame, algorithm: str, metric: str) -> pd.Series:
    rows = results[
        (results["algorithm"] == algorithm)
        & (results["metric"] == metric)
        & (results["output"] == "all")
        & (results["home_task"] == "A")
        & (results["test_task"] == "B")
    ]
    return rows.set_index(["fold", "prediction", "horizon"])["value"].sort_index()


def test_a_correction_learnt_where_constant_velocity_is_exact_adds_nothing(straight_then_curved):
    results = straight_then_curved
    assert set(results["algorithm"]) == {"knn_res_same_step", "same_step"}
    residual = cells(results, "knn_res_same_step", "rmse")
    same = cells(results, "same_step", "rmse")
    assert len(residual) == 2 * 2 * 2  # folds, predictions, horizons
    assert (same > 0.01).all()  # constant velocity errs on the parabolas
    np.testing.assert_allclose(residual, same, rtol=TOL, atol=0)
    # skill against same_step, from the RMSEs of the same samples: 1 - (rmse / rmse_ref)^2
    derived = 1 - (residual / same) ** 2
    np.testing.assert_allclose(derived, 0.0, rtol=0, atol=TOL)
    skill = cells(results, "knn_res_same_step", "skill_vs_same_step")
    np.testing.assert_allclose(skill, 0.0, rtol=0, atol=TOL)


SYNTHETIC = {
    **FORECAST,
    "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
    "tasks": ["H", "V"],
    "algorithms": ["knn", "same_step"],
    "max_test_samples": 200,
}


def unit_keys(raw: dict) -> dict[str, set[str]]:
    units = fit_units(resolve_study(build_config(raw)), {})
    return {name: {u.key for u in units if u.algorithm == name} for name in raw["algorithms"]}


def test_residual_of_enters_the_regressors_keys_only():
    plain, residual = unit_keys(SYNTHETIC), unit_keys({**SYNTHETIC, "residual_of": "same_step"})
    assert plain["knn"] and not plain["knn"] & residual["knn"]
    assert plain["same_step"] == residual["same_step"]
    plan = resolve_study(build_config(SYNTHETIC))
    assert all("residual_of" not in u.description["forecast"] for u in fit_units(plan, {}))


@pytest.fixture(scope="module")
def synthetic_pair(tmp_path_factory) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The results tables, as written, of the study without and with ``residual_of``."""
    out = tmp_path_factory.mktemp("synthetic")
    tables = []
    for name, extra in (("plain", {}), ("residual", {"residual_of": "same_step"})):
        raw = {**SYNTHETIC, **extra, "out": out / name}
        folder = run_study(build_config(raw), build_run_options(raw)).out
        tables.append(read_parquet(folder / "results.parquet"))
    return tables[0], tables[1]


def test_a_synthetic_residual_study_runs_direct_and_rollout(synthetic_pair):
    plain, residual = synthetic_pair
    learned = residual[residual["algorithm"] == "knn_res_same_step"]
    skill = learned[(learned["metric"] == "skill_vs_same_step") & (learned["output"] == "all")]
    assert set(skill["prediction"]) == {"direct", "rollout"}
    assert set(skill["horizon"]) == {1, 5} and skill["value"].notna().all()
    assert list(residual["algorithm"].cat.categories) == ["knn_res_same_step", "same_step"]
    same = [  # the reference's scores (not its timings) are those of the plain study
        t[(t["algorithm"] == "same_step") & ~t["metric"].str.endswith("_seconds")]
        .reset_index(drop=True)
        .astype({"algorithm": str})
        for t in (plain, residual)
    ]
    pd.testing.assert_frame_equal(same[0], same[1], check_exact=True)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ({"residual_of": "zero_delta"}, "residual_of"),
        ({"residual_of": "same_step", "target": "next_state", "references": []}, "residual_of"),
        (
            {
                "residual_of": "ridge",
                "algorithms": ["lwpr"],
                "training": {"kind": "few_shot", "shots": [10]},
            },
            "residual_of",
        ),
    ],
)
def test_a_residual_config_a_study_cannot_run_names_the_field(extra, message):
    raw = {**SYNTHETIC, "prediction": ["direct"], **extra}
    with pytest.raises(ConfigError, match=message):
        resolve_study(build_config(raw))
