"""Benchmark of the study runner on a small real study (PeARL, preset paper).

Prints three figures:

1. overhead ratio: the runner's wall time with ``n_jobs=1`` against the sum of the fit
   and predict seconds it measured (goal <= 1.1; the rest is loading, selection,
   scoring, unit files and the output tables);
2. speed-up of ``n_jobs=2`` over ``n_jobs=1`` (each on a fresh unit store);
3. the time to rerun the finished study (every unit skipped).

Run: ``python benchmarks/study_bench.py`` with ``$EXOGEN_DATA_DIR`` set to the directory
that holds ``pearl-myopro-2023/`` (options: ``--participant``, ``--algorithms``,
``--tasks``). It takes a minute or two of wall time on 2 cores (a rough figure, not a
recorded measurement). Every figure it prints is wall time (``time.perf_counter``); it
measures no CPU time.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from exogen.data.registry import dataset_names
from exogen.evaluation.config import build_config, build_run_options
from exogen.experiments.study import StudyOutcome, run_study
from exogen.models.registry import model_names


def timed_study(raw: dict) -> tuple[float, StudyOutcome]:
    started = time.perf_counter()
    outcome = run_study(build_config(raw), build_run_options(raw))
    return time.perf_counter() - started, outcome


def measured_seconds(outcome: StudyOutcome) -> float:
    """The sum of every fit and prediction the study timed."""
    table = outcome.results
    return float(table[table["metric"].isin(["fit_seconds", "predict_seconds"])]["value"].sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participant", type=int, default=1)
    parser.add_argument("--algorithms", default="knn,svr,xgboost,mlp")
    parser.add_argument("--tasks", default="H,V,LR,RL,E,P")
    args = parser.parse_args()
    # import the dataset and model modules once, so that the timings measure the runner
    dataset_names()
    model_names()
    with tempfile.TemporaryDirectory() as scratch:
        root = Path(scratch)
        base = {
            "participants": [args.participant],
            "algorithms": args.algorithms.split(","),
            "tasks": args.tasks.split(","),
        }
        serial_wall, serial = timed_study({**base, "n_jobs": 1, "out": str(root / "one")})
        parallel_wall, parallel = timed_study({**base, "n_jobs": 2, "out": str(root / "two")})
        rerun_wall, rerun = timed_study({**base, "n_jobs": 2, "out": str(root / "two")})

    units = serial.summary["units"]["computed"]
    work = measured_seconds(serial)
    print(f"study: participant {args.participant}, tasks {args.tasks}, {args.algorithms}")
    print(f"units: {units} fits (preset paper)")
    print(f"n_jobs=1: wall {serial_wall:.2f} s, fits + predictions {work:.2f} s")
    print(f"overhead ratio (wall / fit+predict, n_jobs=1): {serial_wall / work:.3f} (goal <= 1.1)")
    parallel_work = measured_seconds(parallel)
    print(f"n_jobs=2: wall {parallel_wall:.2f} s, fits + predictions {parallel_work:.2f} s")
    print(f"speed-up n_jobs=2 vs 1: {serial_wall / parallel_wall:.2f}x")
    reused = rerun.summary["units"]["reused"]
    print(f"rerun of the finished study: {rerun_wall:.2f} s ({reused} units skipped)")


if __name__ == "__main__":
    main()
