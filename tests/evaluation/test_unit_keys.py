"""Unit keys describe every parameter exactly and name the code that computes the units,
so a stale result is never reused, and a rerun after an upgrade says why it recomputes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from exogen.analysis.summary import summary_lines
from exogen.config.study import build_config, build_run_options
from exogen.data.schema import INPUT_SETS
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study
from exogen.evaluation.units import fit_units
from exogen.experiments.study import run_study
from exogen.models.kernels import paper_kernel
from exogen.store import identity
from exogen.store.unit_store import identity_key
from tests.evaluation.unit_key_fakes import REGISTRY, SOURCE, inverse_distance, keys_of, units_of

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    ("one", "other"),
    [
        ({"length_scale": 2.0}, {"length_scale": 2.0004}),
        ({"noise_level": 1.0}, {"noise_level": 1.0001}),
    ],
)
def test_kernels_equal_to_three_digits_get_different_keys(one, other):
    first, second = paper_kernel(**one), paper_kernel(**other)
    assert repr(first) == repr(second)  # what the keys were built on before
    keys = keys_of({"gpr": {"kernel": first}})
    assert keys.isdisjoint(keys_of({"gpr": {"kernel": second}}))
    assert keys == keys_of({"gpr": {"kernel": paper_kernel(**one)}})  # another equal object


def test_a_lambda_parameter_fails_at_plan_time_naming_its_field():
    config = build_config({"algorithms": {"knn": {"weights": lambda d: 1 / d}}})
    with pytest.raises(ConfigError, match=r"'algorithms\.knn\.weights'.*lambda.*module level"):
        resolve_study(config, dataset=SOURCE, registry=REGISTRY)
    named = keys_of({"knn": {"weights": inverse_distance}})
    assert named == keys_of({"knn": {"weights": inverse_distance}})
    assert named.isdisjoint(keys_of({"knn": {}}))


def study(tmp_path: Path, name: str):
    raw = {
        "algorithms": ["ridge"],
        "selection": {"kind": "all"},
        "n_jobs": 1,
        "out": tmp_path / name,
        "unit_store": tmp_path / "units",
    }
    return run_study(build_config(raw), build_run_options(raw), dataset=SOURCE, registry=REGISTRY)


def test_an_upgraded_library_recomputes_and_the_rerun_says_why(tmp_path, monkeypatch):
    first = study(tmp_path, "before")
    assert first.summary["units"]["computed"] == 15  # 3 home tasks x 5 folds
    installed = identity.library_versions()
    upgraded = {**installed, "scikit-learn": "99.0"}
    monkeypatch.setattr(identity, "library_versions", lambda: upgraded)
    after = study(tmp_path, "after")
    reason = f"scikit-learn {installed['scikit-learn']} -> 99.0"
    assert after.summary["units"] == {
        "computed": 15,
        "reused": 0,
        "recomputed": 15,
        "recomputed_because": {reason: 15},
    }
    assert any(f"15 recomputed: {reason} x15" in line for line in summary_lines(after.summary))
    again = study(tmp_path, "again")
    assert again.summary["units"]["reused"] == 15 and again.summary["units"]["recomputed"] == 0


def test_the_code_entry_changes_the_key_but_not_the_identity(monkeypatch):
    before = units_of({"ridge": {}})
    monkeypatch.setattr(identity, "installed_code_identity", lambda roots: "edited")
    after = units_of({"ridge": {}})
    assert {u.key for u in before}.isdisjoint(u.key for u in after)
    assert [identity_key(u.description) for u in before] == [
        identity_key(u.description) for u in after
    ]
    assert identity.change_reason(before[0].description["code"], after[0].description["code"]) == (
        "exogen code changed"
    )


KEYS_SCRIPT = """
import json
from tests.evaluation.unit_key_fakes import inverse_distance, keys_of
from exogen.models.kernels import paper_kernel
print(json.dumps(sorted(keys_of({"gpr": {"kernel": paper_kernel(length_scale=2.0004)},
                                 "knn": {"weights": inverse_distance}}))))
"""


def test_the_same_config_gets_the_same_keys_in_another_process():
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO / "src"), str(REPO)])}
    runs = [
        subprocess.run(
            [sys.executable, "-c", KEYS_SCRIPT],
            cwd=REPO,
            env={**env, "PYTHONHASHSEED": str(seed)},
            capture_output=True,
            text=True,
            check=True,
        )
        for seed in (1, 2)
    ]
    first, second = (json.loads(run.stdout) for run in runs)
    here = keys_of(
        {"gpr": {"kernel": paper_kernel(length_scale=2.0004)}, "knn": {"weights": inverse_distance}}
    )
    assert first == second == sorted(here)
    assert len(first) == 30  # 2 algorithms x 3 home tasks x 5 folds


def test_a_units_forecast_is_described_in_the_fields_stored_units_have():
    """The recipe enters a unit's key in the names and values units were described with
    before it existed, so that every stored unit keeps its key (written out by hand: the
    fields of the forecast of a one-step study, and of a residual model's, history 1)."""
    raw = {
        "dataset": {"name": "synthetic", "params": {"participants": 1, "blocks": 2}},
        "algorithms": ["knn"],
        "selection": {"kind": "all"},
        "history": 1,
        "horizons": [1, 5],
        "references": ["same_step"],
        "reference_start": "skip",
    }
    plain = fit_units(resolve_study(build_config(raw)), {})[0].description["forecast"]
    floors = [0.5] * 12 + [0.025] * 12
    expected = {
        "direct": True,
        "features": "inputs",
        "history": 1,
        "history_form": "differences",
        "horizon": 1,
        "horizon_param": None,
        "input_columns": list(INPUT_SETS["paper"]),
        "references": ["same_step"],
        "rollout_horizons": [],
        "rollout_stride": 0,
        "scale_floor": floors,
    }
    assert plain == expected
    residual = build_config({**raw, "residual_of": "same_step"})
    described = fit_units(resolve_study(residual), {})[0].description["forecast"]
    assert described == {**expected, "features": "last_step+inputs", "residual_of": "same_step"}
