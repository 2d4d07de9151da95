"""Cost model of a study on PeARL: wall time against participants, tasks and samples.

Runs the study of preset ``paper``'s choices with a seeded subsample of ``n`` samples
per task (selection ``subsample``) at three sizes along each axis, the other two held at
the middle size: samples per task (``--samples``), participants (``--participants``)
and tasks (``--tasks``), each study on a fresh unit store with ``--jobs`` workers. For
each axis it prints the wall time and the fits' and predictions' seconds at each size and
the exponent ``e`` of the power law ``wall = a * size**e`` fitted by least squares in
log-log (three sizes: one degree of freedom left, printed as the largest relative
error of the fit). The protocol says what to expect: a study's units grow as
participants x tasks (every home task of every participant), each unit predicts every
other task, so predictions grow as participants x tasks^2, and a fit's cost grows with
its training samples as the algorithm does (KNN about linearly, an exact GPR as n^3).

Then, when dask.distributed is installed (extra ``cluster``), the middle-size study on a
dask ``LocalCluster`` of 1 and of 2 single-threaded workers: the speed-up, and whether
its scores equal the ``joblib`` backend's exactly.

Run: ``python benchmarks/cost_bench.py`` with ``$EXOGEN_DATA_DIR`` set to the directory
that holds ``pearl-myopro-2023/``. Every figure is wall time (``time.perf_counter``);
it measures no CPU time. Run it on a quiet machine: it takes several minutes.
"""

from __future__ import annotations

import argparse
import importlib.util
import tempfile
import time
from itertools import count
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.config.study import build_config, build_run_options
from exogen.datasets import dataset_names
from exogen.experiments.study import StudyOutcome, run_study
from exogen.models.registry import model_names
from study_bench import measured_seconds  # the script's folder is on sys.path

SCORES = ["r2", "rmse", "mae"]
_RUNS = count()


def study(root: Path, raw: dict) -> tuple[float, StudyOutcome]:
    """The wall time and outcome of the study ``raw`` in a fresh folder under ``root``."""
    raw = {**raw, "out": str(root / f"study{next(_RUNS)}")}
    started = time.perf_counter()
    outcome = run_study(build_config(raw), build_run_options(raw))
    return time.perf_counter() - started, outcome


def power_law(sizes: list[float], walls: list[float]) -> tuple[float, float]:
    """The exponent of ``wall = a * size**e`` (least squares in log-log) and the largest
    relative error of that fit at the measured sizes."""
    x, y = np.log(sizes), np.log(walls)
    exponent, intercept = np.polyfit(x, y, 1)
    fitted = np.exp(intercept + exponent * x)
    return float(exponent), float(np.max(np.abs(fitted / np.asarray(walls) - 1)))


def axis(root: Path, name: str, values: list, base: dict, field) -> None:
    """Print the studies of ``base`` with ``field(value)`` for each value, and the fit."""
    walls, sizes = [], []
    for value in values:
        wall, outcome = study(root, {**base, **field(value)})
        walls.append(wall)
        sizes.append(float(value if isinstance(value, int) else len(value)))
        units = outcome.summary["units"]["computed"]
        print(
            f"  {name} {sizes[-1]:g}: wall {wall:.1f} s, {units} units, "
            f"fits + predictions {measured_seconds(outcome):.1f} s"
        )
    exponent, error = power_law(sizes, walls)
    print(f"  wall ~ {name}^{exponent:.2f} (largest relative error of the fit {error:.1%})")


def dask_check(root: Path, base: dict, reference: pd.DataFrame) -> None:
    if importlib.util.find_spec("distributed") is None:
        print("dask: not installed (pip install 'exogen[cluster]'); skipped")
        return
    walls = {}
    for workers in (1, 2):
        walls[workers], outcome = study(root, {**base, "backend": "dask", "n_jobs": workers})
        same = scores(outcome.results).equals(scores(reference))
        print(
            f"  LocalCluster, {workers} worker(s): wall {walls[workers]:.1f} s, "
            f"scores equal to backend joblib: {same}"
        )
    print(f"  speed-up 2 vs 1 dask workers: {walls[1] / walls[2]:.2f}x")


def scores(table: pd.DataFrame) -> pd.DataFrame:
    return table[table["metric"].isin(SCORES)].reset_index(drop=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algorithms", default="knn,lwpr,svr_nystroem,xgboost,mlp,gpr_sparse")
    parser.add_argument("--samples", default="250,500,1000")
    parser.add_argument("--participants", default="1,2,3")
    parser.add_argument("--tasks", default="H,V|H,V,LR,RL|H,V,LR,RL,E,P")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    dataset_names()
    model_names()
    samples = [int(n) for n in args.samples.split(",")]
    participants = [int(p) for p in args.participants.split(",")]
    tasks = [t.split(",") for t in args.tasks.split("|")]
    base = {
        "algorithms": args.algorithms.split(","),
        "n_jobs": args.jobs,
        "selection": {"kind": "subsample", "n": samples[1]},
        "participants": list(range(1, participants[1] + 1)),
        "tasks": tasks[1],
    }
    print(
        f"algorithms {args.algorithms}; {args.jobs} workers; middle size: {samples[1]} "
        f"samples per task, {participants[1]} participants, {len(tasks[1])} tasks"
    )
    with tempfile.TemporaryDirectory() as scratch:
        root = Path(scratch)
        print("samples per task:")
        axis(root, "n", samples, base, lambda n: {"selection": {"kind": "subsample", "n": n}})
        print("participants:")
        axis(root, "P", participants, base, lambda p: {"participants": list(range(1, p + 1))})
        print("tasks:")
        axis(root, "T", tasks, base, lambda t: {"tasks": t})
        print("dask:")
        _, reference = study(root, base)
        dask_check(root, base, reference.results)


if __name__ == "__main__":
    main()
