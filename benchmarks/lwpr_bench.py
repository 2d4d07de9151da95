"""Benchmark of exogen's LWPR against the reference C library on the library's own
example, and exogen's figures on one PeARL task.

1. cross 2-D (the library's ``example_c/cross.c``), against the C library in the same run:
   f = max(exp(-10 x1^2), exp(-50 x2^2), 1.25 exp(-5 (x1^2 + x2^2))), x uniform on
   [-1, 1]^2; 5 seeds x 20 epochs of 1000 fresh points with uniform noise in
   [-0.05, 0.05], trained online in that order; init_D = 50 I, init_alpha = 250,
   w_gen = 0.2, no input / output scaling (the library's defaults), everything else
   default. nMSE = MSE / variance of the targets on the noiseless 41 x 41 grid.
   The C side is the driver ``cross_ref.c`` beside the library's sources (given with
   ``--reference``, default ``../shared/reference/lwpr-c`` next to the repository), built
   with the system C compiler (``cc -O2``) in a temporary directory; it prints the medians
   over its 5 seeds of nMSE, fields, updates/s (one ``lwpr_update`` per sample) and
   predictions/s (one ``lwpr_predict`` per grid point), all wall-clock. exogen trains on
   the very same samples (the driver's ``drand48`` stream, reproduced here), one
   ``partial_fit`` per epoch, and predicts 200,000 points in one batch. The two run in
   turns, ``--rounds`` times (default 7: a round takes seconds, and the machine's speed
   drifts within a round by as much as the ratios differ from 1); the ratios are taken
   within each round and their median is reported.
2. PeARL, participant 1, task H (12 inputs -> 4 forward deltas), contiguous 80/20 split:
   R^2 per output and fields per output for shuffled passes and for one time-ordered pass
   (reference: about +0.44 best test R^2, shuffled, init_D = 0.1 I; about -0.7 in time
   order), and for the class defaults (init_D = 25 I), which show the no-active-field
   pitfall.

Speeds are medians over the runs, measured after a warm-up that compiles the kernels;
exogen's wall-clock and process CPU figures are printed, with the load average. Run:
``EXOGEN_DATA_DIR=../shared/datasets python benchmarks/lwpr_bench.py`` (about 1 min).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from exogen.models.lwpr import LWPR

CROSS = {"init_D": 50.0, "init_alpha": 250.0, "w_gen": 0.2, "norm_in": 1.0, "norm_out": 1.0}
REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "lwpr-c"
C_SOURCES = ("cross_ref.c", "lwpr.c", "lwpr_aux.c", "lwpr_math.c", "lwpr_mem.c")
SEEDS, EPOCHS, EPOCH_SIZE = 5, 20, 1000


def cross(X: np.ndarray) -> np.ndarray:
    x1, x2 = X[:, 0], X[:, 1]
    return np.maximum.reduce(
        [np.exp(-10 * x1**2), np.exp(-50 * x2**2), 1.25 * np.exp(-5 * (x1**2 + x2**2))]
    )


def drand48(seed: int, count: int) -> np.ndarray:
    """The first ``count`` numbers of C's drand48() after srand48(seed) (POSIX LCG)."""
    state = (seed << 16) | 0x330E
    out = np.empty(count)
    for i in range(count):
        state = (0x5DEECE66D * state + 0xB) & ((1 << 48) - 1)
        out[i] = state / float(1 << 48)
    return out


def cross_reference_data(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The samples cross_ref.c trains on for its seed index (srand48(seed + 1))."""
    u = drand48(seed + 1, 3 * EPOCHS * EPOCH_SIZE).reshape(-1, 3)
    X = 2.0 * u[:, :2] - 1.0
    return X, cross(X) + 0.1 * (u[:, 2] - 0.5)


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


def build_reference(source: Path, workdir: Path) -> Path | None:
    """Compile cross_ref.c with the library into workdir; None without sources or compiler."""
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None or not all((source / name).is_file() for name in C_SOURCES):
        return None
    binary = workdir / "cross_ref"
    command = [compiler, "-O2", f"-I{source}", "-o", str(binary)]
    command += [str(source / name) for name in C_SOURCES] + ["-lm", "-lpthread"]
    subprocess.run(command, check=True, capture_output=True)
    return binary


def run_reference(binary: Path) -> dict[str, float]:
    """One run of the C driver: medians over its seeds (updates and predictions per s wall)."""
    fields = subprocess.run([str(binary)], check=True, capture_output=True, text=True).stdout
    nmse, n_fields, updates, predictions = (float(v) for v in fields.split())
    return {"nmse": nmse, "fields": n_fields, "updates": updates, "predictions": predictions}


def cross_grid() -> np.ndarray:
    """The driver's 41 x 41 grid, x = -1 + 0.05 i."""
    g = -1.0 + 0.05 * np.arange(41)
    return np.array([(a, b) for a in g for b in g])


def run_exogen(data: list[tuple[np.ndarray, np.ndarray]], queries: np.ndarray) -> dict:
    """exogen on the driver's samples: medians over the seeds, as the driver reports them."""
    grid = cross_grid()
    truth = cross(grid)
    nmse, fields, train_t, predict_t = [], [], [], []
    for X, y in data:
        model = LWPR(**CROSS)

        def train(model: LWPR = model, X: np.ndarray = X, y: np.ndarray = y) -> None:
            for start in range(0, len(X), EPOCH_SIZE):
                model.partial_fit(X[start : start + EPOCH_SIZE], y[start : start + EPOCH_SIZE])

        train_t.append(timed(train))
        predict_t.append(timed(lambda model=model: model.predict(queries)))
        nmse.append(float(np.mean((model.predict(grid) - truth) ** 2) / np.var(truth)))
        fields.append(int(model.n_receptive_fields_[0]))
    return {
        "nmse": nmse,
        "fields": fields,
        "updates": float(np.median([len(data[0][0]) / t.wall for t in train_t])),
        "predictions": float(np.median([len(queries) / t.wall for t in predict_t])),
        "train_t": train_t,
        "predict_t": predict_t,
    }


def cross_benchmark(rounds: int, reference: Path) -> None:
    data = [cross_reference_data(seed) for seed in range(SEEDS)]
    queries = np.random.default_rng(1234).uniform(-1, 1, (200_000, 2))
    LWPR(**CROSS).partial_fit(queries[:100], cross(queries[:100])).predict(queries[:10])
    with tempfile.TemporaryDirectory() as tmp:
        binary = build_reference(reference, Path(tmp))
        ours, theirs = [], []
        for _ in range(rounds):
            if binary is not None:
                theirs.append(run_reference(binary))
            ours.append(run_exogen(data, queries))
    print(f"cross 2-D, {SEEDS} seeds x {EPOCHS} epochs x {EPOCH_SIZE} samples (the C driver's")
    print(f"  drand48 samples), one partial_fit per epoch; {rounds} rounds, C and exogen in turns")
    last = ours[-1]
    print(f"  exogen nMSE on the 41 x 41 grid: {spread(last['nmse'], '.5f')}")
    print(f"  exogen receptive fields:         {spread(last['fields'], '.0f')}")
    print(f"  exogen updates:                  {rate(len(data[0][0]), last['train_t'])}")
    print(f"  exogen batch predictions:        {rate(len(queries), last['predict_t'])}")
    print(f"  exogen partial_fit per sample:   {per_sample_rate(data[0])}   (validation per call)")
    if not theirs:
        print(f"  no C reference: no compiler or no sources in {reference}")
        return
    print(
        f"  C library: nMSE {theirs[-1]['nmse']:.5f}, {theirs[-1]['fields']:.0f} fields (medians)"
    )
    for key in ("updates", "predictions"):
        ratios = [o[key] / t[key] for o, t in zip(ours, theirs, strict=True)]
        print(
            f"  {key}/s wall, C: {', '.join(f'{t[key]:,.0f}' for t in theirs)}; "
            f"exogen: {', '.join(f'{o[key]:,.0f}' for o in ours)}"
        )
        listed = ", ".join(f"{r:.2f}" for r in ratios)
        print(f"  {key} exogen / C: median {np.median(ratios):.2f}x (rounds: {listed})")


def per_sample_rate(data: tuple[np.ndarray, np.ndarray]) -> str:
    """Updates per second with one sample per partial_fit call (input validation each time)."""
    X, y = data
    model = LWPR(**CROSS).partial_fit(X[:1000], y[:1000])
    return rate(
        2000,
        [timed(lambda: [model.partial_fit(X[i : i + 1], y[i : i + 1]) for i in range(1000, 3000)])],
    )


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
    parser.add_argument("--rounds", type=int, default=7, help="cross 2-D rounds (default 7)")
    parser.add_argument("--reference", type=Path, default=REFERENCE, help="C sources")
    parser.add_argument("--repeats", type=int, default=3, help="PeARL shuffled runs (default 3)")
    parser.add_argument("--no-pearl", action="store_true", help="skip the PeARL task")
    args = parser.parse_args()
    print(load(), f"({os.cpu_count()} CPUs)")
    cross_benchmark(args.rounds, args.reference)
    if not args.no_pearl:
        pearl_benchmark(args.repeats)
    print(load())


if __name__ == "__main__":
    main()
