"""A tuner never chooses parameters whose model says it predicts nothing on most of the
inner-fold points (``NoPredictionWarning``, LWPR where no field is active): such a
candidate is scored as no prediction (no inner R^2), even where its zeros would score
better than a real prediction. The warning stays in the unit's log, whole."""

from __future__ import annotations

import warnings

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.linear_model import Ridge
from sklearn.metrics import r2_score
from sklearn.model_selection import KFold

import exogen
from exogen.errors import NoPredictionWarning
from tests.evaluation.study_fakes import SPECS, FakeRegistry, FakeSpec, PairsSource, true_samples

#: a message longer than any cut: kept whole in every file
LONG = "predicts 0 at most query points, which is no prediction; " + "x" * 300


class SilentWhenSharp(RegressorMixin, BaseEstimator):
    """Ridge that, for ``alpha`` below 1, says it predicts nothing (and still predicts
    its ridge values, so that its inner R^2 would be the best)."""

    def __init__(self, alpha: float = 1.0):
        self.alpha = alpha

    def fit(self, X, y):
        self.ridge_ = Ridge(alpha=self.alpha).fit(X, y)
        return self

    def predict(self, X):
        if self.alpha < 1:
            warnings.warn(LONG, NoPredictionWarning, stacklevel=2)
        return self.ridge_.predict(X)


class WithSilent(FakeRegistry):
    def model_names(self):
        return (*SPECS, "silent")

    def get_spec(self, name):
        if name == "silent":
            return FakeSpec(
                "silent", "ridge", {"alpha": 1.0}, SilentWhenSharp, {"alpha": [1e-3, 1e3]}
            )
        return super().get_spec(name)


def test_a_candidate_that_predicts_nothing_is_never_chosen(tmp_path):
    config = exogen.build_config({"algorithms": ["silent"], "references": [], "tasks": ["A"]})
    outcome = exogen.run_study(
        config,
        exogen.RunOptions(out=tmp_path / "s", n_jobs=1),
        dataset=PairsSource(n_pairs=300),
        registry=WithSilent(),
    )
    tuning = outcome.tuning.set_index(outcome.tuning["params"].astype(str))
    sharp = tuning.loc['{"alpha": 0.001}']
    assert np.isnan(sharp["inner_r2"]) and not sharp["chosen"]
    assert tuning.loc['{"alpha": 1000.0}', "chosen"]
    # without its warning, the sharp candidate would have won the inner CV by far
    X, Y = true_samples(PairsSource(n_pairs=300), 1, "A")
    inner = [
        np.mean(
            [
                r2_score(
                    Y[test], SilentWhenSharp(alpha).fit(X[train], Y[train]).ridge_.predict(X[test])
                )
                for train, test in KFold(3).split(X)
            ]
        )
        for alpha in (1e-3, 1e3)
    ]
    assert inner[0] > inner[1] + 0.1
    logged = " ".join(outcome.summary["warnings"])
    assert LONG in logged  # whole, not cut
