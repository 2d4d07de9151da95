"""A candidate of ``exogen choose`` fitted again from its config file
(``OUT/candidates/NAME/config.yaml``) with ``exogen.fit_model`` (what ``exogen fit
--config`` runs) is the model the choice scored: on the held-out task's rows, its errors
are the ones the choice's unit stored, per output, to rounding."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import exogen
from exogen.config.choice import build_choice_config
from exogen.datasets import get_dataset
from exogen.experiments.choice import run_choice
from exogen.samples.build import RowMargin

SYNTHETIC = {"participants": 1, "blocks": 2}
TASKS = ["H", "V", "E"]
CANDIDATES = [
    {"name": "ridge", "algorithm": "ridge", "params": {"alpha": 3.0}},
    {
        "name": "knn-no-integrated",
        "algorithm": "knn",
        "params": {"n_neighbors": 7},
        "study": {"inputs": "no_integrated_angles"},
    },
]


@pytest.fixture(scope="module")
def choice(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("refit") / "choice"
    raw = {
        "dataset": {"name": "synthetic", "params": SYNTHETIC},
        "tasks": TASKS,
        "selection": {"kind": "all"},  # the default choice's: every valid sample
        "max_train_samples": {},
        "max_test_samples": None,
        "history": 1,
        "horizons": [2, 4],
        "n_jobs": 1,
        "out": str(out),
        "choice": {"candidates": CANDIDATES},
    }
    run_choice(build_choice_config(raw))
    return out


def stored_unit(
    store: Path, algorithm: str, members: list[str], held_out: str, horizon: int
) -> dict:
    """The unit of ``algorithm`` trained on ``members`` for ``horizon`` whose test set is
    ``held_out``."""
    for path in store.rglob("*.json"):
        record = json.loads(path.read_text())
        described = record.get("description", {})
        if (
            described.get("algorithm") == algorithm
            and described.get("home_task") == "+".join(members)
            and described.get("forecast", {}).get("horizon") == horizon
            and held_out in record.get("tests", {})
        ):
            return record
    raise AssertionError(f"no unit of {algorithm} on {members} tested on {held_out}")


@pytest.mark.parametrize("candidate", CANDIDATES, ids=lambda c: c["name"])
@pytest.mark.parametrize("horizon", [2, 4])
def test_a_candidate_fitted_from_its_config_is_the_model_the_choice_scored(
    choice, candidate, horizon
):
    held_out, members = "E", ["H", "V"]
    config = exogen.load_config(choice / "candidates" / candidate["name"] / "config.yaml")
    model = exogen.fit_model(
        candidate["algorithm"], participant=1, tasks=members, config=config, horizon=horizon
    )
    assert model.metadata["params"] == candidate["params"]
    unit = stored_unit(choice / "units", candidate["algorithm"], members, held_out, horizon)
    assert unit["n_train"] == model.metadata["n_train"]
    before, after = unit["description"]["data"]["margin"]
    frame = get_dataset("synthetic", **SYNTHETIC).load_task(1, held_out)
    samples = model.recipe.samples(frame, horizon, RowMargin(before=before, after=after))
    errors = (samples.Y - model.predict_features(model.recipe.sample_features(samples))) ** 2
    stored = unit["tests"][held_out]
    assert len(samples.Y) == stored["n"]
    np.testing.assert_allclose(errors.sum(axis=0), stored["sse"], rtol=1e-12)
