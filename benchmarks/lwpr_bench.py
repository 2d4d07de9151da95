"""Benchmark of exogen's LWPR: accuracy and speed on the reference library's own example,
and the same figures on one PeARL task.

1. cross 2-D (the library's ``example_c/cross.c``): f = max(exp(-10 x1^2), exp(-50 x2^2),
   1.25 exp(-5 (x1^2 + x2^2))), x uniform on [-1, 1]^2; 20 epochs of 1000 fresh points
   with uniform noise in [-0.05, 0.05], trained online in that order (one partial_fit per
   epoch); init_D = 50 I, init_alpha = 250, w_gen = 0.2, no input / output scaling (the
   library's defaults), everything else default. nMSE = MSE / variance of the targets on
   the noiseless 41 x 41 grid. 5 seeds. Reference library: nMSE 0.023 (0.020 to 0.025),
   56 fields (51 to 59), 300k-500k updates/s, 470k-780k predictions/s in a C loop.
2. PeARL, participant 1, task H (12 inputs -> 4 forward deltas), contiguous 80/20 split:
   R^2 per output and fields per output for shuffled passes and for one time-ordered pass
   (reference: about +0.44 best test R^2, shuffled, init_D = 0.1 I; about -0.7 in time
   order), and for the class defaults (init_D = 25 I), which show the no-active-field
   pitfall.

Speeds are medians over the runs (at least 3), measured after a warm-up that compiles
the kernels; both wall-clock and process CPU figures are printed, with the load average,
because other processes share the machine. Run:
``EXOGEN_DATA_DIR=/work/shared/datasets python benchmarks/lwpr_bench.py`` (about 1 min).
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from exogen.models.lwpr import LWPR

CROSS = {"init_D": 50.0, "init_alpha": 250.0, "w_gen": 0.2, "norm_in": 1.0, "norm_out": 1.0}


def cross(X: np.ndarray) -> np.ndarray:
    x1, x2 = X[:, 0], X[:, 1]
    return np.maximum.reduce(
        [np.exp(-10 * x1**2), np.exp(-50 * x2**2), 1.25 * np.exp(-5 * (x1**2 + x2**2))]
    )


@dataclass
class Timing:
    wall: float
    cpu: float


def timed(action: Callable[[], object]) -> Timing:
    wall, cpu = time.perf_counter(), time.process_time()
    action()
    return Timing(time.perf_counter() - wall, time.process_time() - cpu)


def load() -> str:
    return "load average " + " ".join(f"{v:.2f}" for v in os.getloadavg())


def rate(count: int, timings: list[Timing]) -> str:
    wall = np.median([count / t.wall for t in timings])
    cpu = np.median([count / t.cpu for t in timings])
    return f"{wall:,.0f}/s wall ({cpu:,.0f}/s CPU)"


def spread(values: list[float], fmt: str) -> str:
    return f"median {np.median(values):{fmt}} ({np.min(values):{fmt}} to {np.max(values):{fmt}})"


def cross_benchmark(seeds: int) -> None:
    g = np.linspace(-1.0, 1.0, 41)
    grid = np.array([(a, b) for b in g for a in g])
    truth = cross(grid)
    queries = np.random.default_rng(1234).uniform(-1, 1, (200_000, 2))
    warm = LWPR(**CROSS).partial_fit(queries[:100], cross(queries[:100]))
    warm.predict(queries[:10])
    nmse, fields, train_t, predict_t = [], [], [], []
    for seed in range(seeds):
        rng = np.random.default_rng(seed)
        epochs = []
        for _ in range(20):
            X = rng.uniform(-1, 1, (1000, 2))
            epochs.append((X, cross(X) + rng.uniform(-0.05, 0.05, 1000)))
        model = LWPR(**CROSS)

        def train(model: LWPR = model, epochs: list = epochs) -> None:
            for X, y in epochs:
                model.partial_fit(X, y)

        train_t.append(timed(train))
        predict_t.append(timed(lambda model=model: model.predict(queries)))
        nmse.append(float(np.mean((model.predict(grid) - truth) ** 2) / np.var(truth)))
        fields.append(int(model.n_receptive_fields_[0]))
    stream_y = cross(queries[:3000])
    single = LWPR(**CROSS).partial_fit(queries[:1000], stream_y[:1000])
    per_sample = timed(
        lambda: [
            single.partial_fit(queries[i : i + 1], stream_y[i : i + 1]) for i in range(1000, 3000)
        ]
    )
    print(f"cross 2-D, {seeds} seeds x 20 epochs x 1000 samples, one partial_fit per epoch")
    print(f"  nMSE on the 41 x 41 grid: {spread(nmse, '.4f')}   (reference 0.023, 0.020-0.025)")
    print(f"  receptive fields:         {spread(fields, '.0f')}   (reference 56, 51-59)")
    print(f"  updates:                  {rate(20_000, train_t)}   (reference C: 300k-500k/s)")
    print(
        f"  batch predictions:        {rate(len(queries), predict_t)}   (reference C: 470k-780k/s)"
    )
    print(f"  partial_fit per sample:   {rate(2000, [per_sample])}   (validation per call)")


def pearl_benchmark(repeats: int) -> None:
    from sklearn.metrics import r2_score

    from exogen.data.pearl import PearlDataset
    from exogen.samples import build_samples

    samples = build_samples(PearlDataset().load_task(1, "H"))
    X, Y = samples.X, samples.Y
    cut = int(0.8 * len(X))
    X_train, Y_train, X_test, Y_test = X[:cut], Y[:cut], X[cut:], Y[cut:]
    print(
        f"\nPeARL participant 1 task H: {len(X_train)} train / {len(X_test)} test samples "
        f"(contiguous 80/20), 12 inputs -> {', '.join(samples.output_names)}"
    )
    print("  inputs and outputs scaled by their training std (norm_in = norm_out = 'std')")
    settings = [
        ("shuffled, 5 passes, init_D = 0.1 I", {"init_D": 0.1}, repeats),
        ("time order, 1 pass, init_D = 0.1 I", {"init_D": 0.1, "n_passes": 1, "shuffle": False}, 1),
        ("class defaults (init_D = 25 I), 1 pass", {"n_passes": 1}, 1),
    ]
    for label, params, runs in settings:
        r2, fields, no_field, fit_t, predict_t = [], [], [], [], []
        for seed in range(runs):
            model = LWPR(**params, random_state=seed)
            fit_t.append(timed(lambda model=model: model.fit(X_train, Y_train)))
            predict_t.append(timed(lambda model=model: model.predict(X_test)))
            info = model.predict_with_info(X_test)
            r2.append(r2_score(Y_test, info.y, multioutput="raw_values"))
            fields.append(model.n_receptive_fields_)
            no_field.append(info.n_no_active_field)
        best = int(np.argmax([r.mean() for r in r2]))
        updates = len(X_train) * model.n_passes * Y.shape[1]
        print(f"  {label} ({runs} run{'s' if runs > 1 else ''}; figures of the best run):")
        print(f"    R^2 per output {np.round(r2[best], 3).tolist()}, mean {r2[best].mean():+.3f}")
        if runs > 1:
            print(f"    mean R^2 over runs: {spread([r.mean() for r in r2], '+.3f')}")
        print(f"    fields per output {fields[best].tolist()}")
        print(f"    test points without an active field, per output {no_field[best].tolist()}")
        print(
            f"    updates (one per sample and output) {rate(updates, fit_t)}; "
            f"predictions (all 4 outputs) {rate(len(X_test), predict_t)}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=5, help="cross 2-D seeds (default 5)")
    parser.add_argument("--repeats", type=int, default=3, help="PeARL shuffled runs (default 3)")
    parser.add_argument("--no-pearl", action="store_true", help="skip the PeARL task")
    args = parser.parse_args()
    print(load(), f"({os.cpu_count()} CPUs)")
    cross_benchmark(args.seeds)
    if not args.no_pearl:
        pearl_benchmark(args.repeats)
    print(load())


if __name__ == "__main__":
    main()
