"""Benchmark of the study runner on a small real study (PeARL, preset paper).

Prints three figures:

1. overhead ratio: the runner's wall time with ``n_jobs=1`` against the sum of the fit
   and predict seconds it measured (goal <= 1.1; the rest is loading, selection,
   scoring, unit files and the output tables);
2. speed-up of ``n_jobs=2`` over ``n_jobs=1`` (each on a fresh unit store), for each
   parallel backend (``--backends``, default ``joblib``; ``dask`` with the cluster
   extra; each paying its own worker start-up), with where the time outside the units
   goes: from the start until the first unit is done, and from the last unit to the end.
   The studies run in ``--rounds`` rounds (serial, then each backend) and the medians of
   the rounds' figures are printed, since a shared virtual machine's speed drifts within minutes;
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
from statistics import median
from typing import NamedTuple

from exogen.config.study import build_config, build_run_options
from exogen.datasets import dataset_names
from exogen.experiments.study import StudyOutcome, run_study
from exogen.models.registry import model_names


class Timed(NamedTuple):
    """A study's wall time, its outcome, and when its first and last units finished
    (seconds from its start)."""

    wall: float
    outcome: StudyOutcome
    first_unit: float
    last_unit: float


def timed_study(raw: dict) -> Timed:
    finished: list[float] = []
    started = time.perf_counter()
    outcome = run_study(
        build_config(raw),
        build_run_options(raw),
        progress=lambda _: finished.append(time.perf_counter() - started),
    )
    wall = time.perf_counter() - started
    return Timed(wall, outcome, finished[0] if finished else 0.0, finished[-1] if finished else 0.0)


def measured_seconds(outcome: StudyOutcome) -> float:
    """The sum of every fit and prediction the study timed."""
    table = outcome.results
    return float(table[table["metric"].isin(["fit_seconds", "predict_seconds"])]["value"].sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participant", type=int, default=1)
    parser.add_argument("--algorithms", default="knn,svr,xgboost,mlp")
    parser.add_argument("--tasks", default="H,V,LR,RL,E,P")
    parser.add_argument("--backends", default="joblib")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    # import the dataset and model modules once, so that the timings measure the runner
    dataset_names()
    model_names()
    backends = args.backends.split(",")
    base = {
        "participants": [args.participant],
        "algorithms": args.algorithms.split(","),
        "tasks": args.tasks.split(","),
    }
    print(f"study: participant {args.participant}, tasks {args.tasks}, {args.algorithms}")
    speed_ups: dict[str, list[float]] = {backend: [] for backend in backends}
    overheads = []
    with tempfile.TemporaryDirectory() as scratch:
        root = Path(scratch)
        for round_ in range(1, args.rounds + 1):
            serial = timed_study({**base, "n_jobs": 1, "out": str(root / f"one{round_}")})
            work = measured_seconds(serial.outcome)
            overheads.append(serial.wall / work)
            print(
                f"round {round_}: n_jobs=1 wall {serial.wall:.2f} s, fits + predictions "
                f"{work:.2f} s, overhead ratio {overheads[-1]:.3f}; {outside_units(serial)}"
            )
            for backend in backends:
                out = str(root / f"{backend}{round_}")
                timed = timed_study({**base, "n_jobs": 2, "backend": backend, "out": out})
                speed_ups[backend].append(serial.wall / timed.wall)
                print(
                    f"  n_jobs=2 {backend}: wall {timed.wall:.2f} s, fits + predictions "
                    f"{measured_seconds(timed.outcome):.2f} s, speed-up "
                    f"{speed_ups[backend][-1]:.2f}x; {outside_units(timed)}"
                )
        units = serial.outcome.summary["units"]["computed"]
        rerun = timed_study({**base, "n_jobs": 2, "backend": backends[-1], "out": out})
    print(f"units: {units} fits (preset paper), {args.rounds} rounds, medians:")
    print(f"overhead ratio (wall / fit+predict, n_jobs=1): {median(overheads):.3f} (goal <= 1.1)")
    for backend, values in speed_ups.items():
        print(f"speed-up n_jobs=2 vs 1, backend {backend}: {median(values):.2f}x (goal >= 1.8x)")
    reused = rerun.outcome.summary["units"]["reused"]
    print(f"rerun of the finished study: {rerun.wall:.2f} s ({reused} units skipped)")


def outside_units(timed: Timed) -> str:
    return (
        f"first unit done at {timed.first_unit:.2f} s, "
        f"{timed.wall - timed.last_unit:.2f} s from the last unit to the end"
    )


if __name__ == "__main__":
    main()
