"""Benchmark of the unseen-task studies' cost: the leave-one-task-out study of ridge and
the references, then the same study with XGBoost on ridge's residuals beside it.

The goals (issue "Say what the data says about unseen tasks"): the ridge study under 5
minutes of wall time on 2 cores, the residual XGBoost study under 15. Both run on PeARL
(all three participants unless ``--participants``), every valid sample, history 2,
horizons 5 and 20 (250 ms and 1 s), direct predictions, references ``zero_delta`` and
``same_step``; XGBoost's training folds are cut to ``--xgboost-train`` samples (4000),
test sets to 2000, as in docs/forecasting.md. Each study starts on a fresh unit store
(nothing reused), ``n_jobs`` 2. Prints each study's wall time (``time.perf_counter``),
its ratio to its goal and to the ridge study's time, and the median unseen-task skill
of each model at each horizon (read from the study's summary), so one run gives both
the cost and the numbers it bought.

Run: ``python benchmarks/residual_bench.py`` with ``$EXOGEN_DATA_DIR`` set to the
directory that holds ``pearl-myopro-2023/``. It takes about as long as its two studies
(several minutes); say in any figure quoted whether the machine was busy.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study

#: wall-time goals in seconds, 2 cores
GOALS = {"ridge": 5 * 60, "residual xgboost": 15 * 60}


def study_fields(participants: list[int], xgboost_train: int) -> dict[str, dict[str, Any]]:
    """The two studies' configs (without ``out``)."""
    common: dict[str, Any] = {
        "preset": "forecast",
        "participants": participants,
        "horizons": [5, 20],
        "prediction": ["direct"],
        "references": ["zero_delta", "same_step"],
        "training": {"kind": "leave_one_task_out"},
        "max_test_samples": 2000,
        "n_jobs": 2,
    }
    return {
        "ridge": {**common, "algorithms": ["ridge"]},
        "residual xgboost": {
            **common,
            "algorithms": ["ridge", "xgboost"],
            "residual_of": "ridge",
            "max_train_samples": {"xgboost": xgboost_train},
        },
    }


def timed(raw: dict[str, Any]) -> tuple[float, dict[str, Any]]:
    """Wall seconds of one study and its summary."""
    started = time.perf_counter()
    outcome = run_study(build_config(raw), build_run_options(raw))
    return time.perf_counter() - started, outcome.summary


def skill_lines(summary: dict[str, Any]) -> list[str]:
    """Median unseen-task skill against constant velocity per model and horizon."""
    return [
        f"    {r['algorithm']:>18} h{r['horizon']:<3} median {r['median']:+.3f} "
        f"[{r['median_low']:+.3f}, {r['median_high']:+.3f}] over {r['cells']} cells"
        for r in summary.get("unseen_task_skill") or []
        if r["reference"] == "same_step"
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--participants", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--xgboost-train", type=int, default=4000)
    args = parser.parse_args()
    walls: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as scratch:
        for name, raw in study_fields(args.participants, args.xgboost_train).items():
            wall, summary = timed({**raw, "out": str(Path(scratch) / name.replace(" ", "-"))})
            walls[name] = wall
            print(
                f"{name}: {wall:.0f} s wall, {wall / GOALS[name]:.2f} of its goal "
                f"({GOALS[name] // 60} min), {wall / walls['ridge']:.2f}x the ridge study"
            )
            print("\n".join(skill_lines(summary)))


if __name__ == "__main__":
    main()
