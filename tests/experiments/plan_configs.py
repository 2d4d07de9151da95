"""A plan config on the fakes and the dataset it is planned on (``study_fakes.PairsSource``:
tasks A and B cover one region, C a region far away), for every test that runs a plan."""

from __future__ import annotations

from exogen.config.planning import build_plan_config
from tests.evaluation.study_fakes import PairsSource

SOURCE = PairsSource(n_pairs=150, participants=(1, 2))


def plan_config(out, **fields):
    return build_plan_config(
        {
            # the paper's question (R²) on the fakes: the planner's defaults name models
            # (ridge, and the forecast preset's training cuts) the fake registry lacks
            "preset": "paper",
            "algorithms": ["knn"],
            "selection": {"kind": "all"},
            "plan": {"budget": [1, 2], "metric": "r2"},
            "statistics": {"bootstrap": 100},
            "n_jobs": 1,
            "out": str(out),
            **fields,
        }
    )
