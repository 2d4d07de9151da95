"""How close the scalable twins stay to the exact SVR and GPR, on the same folds.

Runs one study on PeARL (preset ``full``, so every valid sample is built) with the exact
models and their twins side by side, every training fold cut to the same seeded subsample
of ``--train`` samples (2000 by default: the exact GPR still fits in minutes there), and
prints, per pair, the within-task and cross-task R^2 (%, mean over the participant-averaged
transfer matrix, and the cross-task median) of the exact model and of the twin, their
differences (the goal: within 1 R^2 point), and the mean fit and predict seconds per unit
(wall time of each unit's fit and prediction as the study measured them).

Run: ``python benchmarks/scalable_bench.py`` with ``$EXOGEN_DATA_DIR`` set to the
directory that holds ``pearl-myopro-2023/`` (options ``--participants``, ``--tasks``,
``--train``, ``--n-jobs``). With the defaults (participant 1, every task) it runs 30 units
per algorithm; the exact GPR's dominate the time.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import pandas as pd

from exogen.analysis.scores import headline_scores
from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study

PAIRS = {"svr": "svr_nystroem", "gpr": "gpr_sparse"}
COLUMNS = ("within_task_r2", "cross_task_r2", "cross_task_median_r2")


def side_by_side(results: pd.DataFrame) -> pd.DataFrame:
    """Per exact model: its headline scores, its twin's, and twin minus exact."""
    scores = headline_scores(results).set_index("algorithm")
    seconds = (
        results[results["metric"].isin(["fit_seconds", "predict_seconds"])]
        .groupby(["algorithm", "metric"])["value"]
        .mean()
        .unstack()
    )
    rows = []
    for exact, twin in PAIRS.items():
        if exact not in scores.index or twin not in scores.index:
            continue
        for column in COLUMNS:
            rows.append(
                {
                    "pair": f"{exact} / {twin}",
                    "score": column,
                    "exact": scores.at[exact, column],
                    "twin": scores.at[twin, column],
                    "twin_minus_exact": scores.at[twin, column] - scores.at[exact, column],
                }
            )
        for metric in ("fit_seconds", "predict_seconds"):
            rows.append(
                {
                    "pair": f"{exact} / {twin}",
                    "score": f"mean {metric}",
                    "exact": seconds.at[exact, metric],
                    "twin": seconds.at[twin, metric],
                    "twin_minus_exact": seconds.at[twin, metric] - seconds.at[exact, metric],
                }
            )
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", default="1")
    parser.add_argument("--tasks", default="H,V,LR,RL,E,P")
    parser.add_argument("--train", type=int, default=2000)
    parser.add_argument("--n-jobs", type=int, default=2)
    args = parser.parse_args()
    algorithms = [name for pair in PAIRS.items() for name in pair]
    with tempfile.TemporaryDirectory() as scratch:
        raw = {
            "preset": "full",
            "approximations": {},
            "participants": [int(p) for p in args.participants.split(",")],
            "tasks": args.tasks.split(","),
            "algorithms": algorithms,
            "max_train_samples": {name: args.train for name in algorithms},
            "n_jobs": args.n_jobs,
            "out": str(Path(scratch) / "study"),
        }
        outcome = run_study(build_config(raw), build_run_options(raw))
    table = side_by_side(outcome.results)
    print(f"training folds cut to {args.train} samples, participants {args.participants}")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.2f}"))


if __name__ == "__main__":
    main()
