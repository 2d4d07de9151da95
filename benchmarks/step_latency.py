"""Latency of streaming prediction (``FittedModel.step``) on one core: what a 20 Hz
control loop waits for each tick (goal: p99 under 2 ms).

Each model is fitted with ``exogen.fit_model`` on one participant's tasks H and V of the
chosen dataset (history 2, so the model reads a buffer of earlier rows), then fed the rows
of task E one at a time, as a controller would, timing every ``step`` call with
``time.perf_counter_ns`` after ``--warmup`` calls. The process is pinned to one CPU
(``os.sched_setaffinity``) and BLAS/OpenMP are limited to one thread (environment before
the imports, and ``threadpoolctl``). Parameters are fixed (no tuning) so the run is short:
ridge alpha 1, KNN 5 neighbours, XGBoost's library defaults, LWPR ``init_D`` 0.5.

Run from the repository root: ``python benchmarks/step_latency.py`` (synthetic MyoPro),
or ``--dataset pearl-myopro-2023`` with ``EXOGEN_DATA_DIR`` set. Prints one line per model:
p50, p99 and max in milliseconds over ``--steps`` calls.
"""

from __future__ import annotations

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import argparse  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from threadpoolctl import threadpool_limits  # noqa: E402

import exogen  # noqa: E402
from exogen.data.schema import STATE  # noqa: E402
from exogen.experiments.streaming import ACTIONS  # noqa: E402

MODELS = {
    "ridge": {"alpha": 1.0},
    "knn": {"n_neighbors": 5},
    "xgboost": {},
    "lwpr": {"init_D": 0.5},
}


def latencies(model: exogen.FittedModel, rows: np.ndarray, warmup: int, steps: int) -> np.ndarray:
    """Milliseconds of each ``step`` after ``warmup`` calls (rows reused cyclically)."""
    times = np.empty(steps)
    for i in range(warmup + steps):
        row = rows[i % len(rows)]
        started = time.perf_counter_ns()
        model.step(row[: len(STATE)], row[len(STATE) :])
        if i >= warmup:
            times[i - warmup] = (time.perf_counter_ns() - started) / 1e6
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="synthetic")
    parser.add_argument("--participant", type=int, default=1)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--warmup", type=int, default=100)
    args = parser.parse_args()
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    params = {"participants": 1} if args.dataset == "synthetic" else {}
    config = exogen.build_config(
        {"dataset": {"name": args.dataset, "params": params}, "history": 2}
    )
    data = exogen.load_dataset(args.dataset, **params)
    rows = data.load_task(args.participant, "E")[[*STATE, *ACTIONS]].to_numpy()
    print(
        f"{args.dataset}, participant {args.participant}: {args.steps} steps after "
        f"{args.warmup} warm-up, one core"
    )
    with threadpool_limits(1), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # LWPR's no-active-field warning, per step
        for name, fixed in MODELS.items():
            model = exogen.fit_model(
                name, participant=args.participant, tasks=["H", "V"], config=config, params=fixed
            )
            times = latencies(model, rows, args.warmup, args.steps)
            p50, p99 = np.percentile(times, [50, 99])
            print(
                f"{name:8s} p50 {p50:6.3f} ms  p99 {p99:6.3f} ms  max {times.max():7.3f} ms  "
                f"(trained on {model.metadata['n_train']} samples)"
            )


if __name__ == "__main__":
    main()
