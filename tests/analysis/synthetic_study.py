"""Synthetic study outputs with known answers, for the analysis and report tests.

``known_matrix(a)`` is the participant-averaged R^2 matrix of algorithm ``a``; the table
adds per-participant offsets (-3, 0, +3) and per-fold offsets (-2..+2) that cancel in the
means, and per-output rows far from the ``all`` rows, so an analysis that averages the
wrong rows or forgets a level gets a different number.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

ALGORITHMS = ("lwpr", "knn", "svr", "xgboost", "mlp", "gpr")
TASKS = ("H", "V", "LR", "RL", "E", "P")
PARTICIPANTS = (1, 2, 3)
FOLDS = 5
PARTICIPANT_OFFSET = {1: -3.0, 2: 0.0, 3: 3.0}
FOLD_OFFSET = (-2.0, -1.0, 0.0, 1.0, 2.0)
OUTPUTS = ("elbow_angle", "elbow_velocity")
#: mean seconds per fit of each algorithm
FIT_SECONDS = {a: 0.01 * (i + 1) for i, a in enumerate(ALGORITHMS)}
#: one strongly negative cell, to exercise the negative-R^2 drawing
NEGATIVE_CELL = ("gpr", "V", "LR", -150.0)


def known_matrix(algorithm: str) -> pd.DataFrame:
    """R^2: diagonal 95; off-diagonal 90 - 8 a - 2 i (a algorithm index, i home index)."""
    a = ALGORITHMS.index(algorithm)
    values = np.full((len(TASKS), len(TASKS)), 95.0)
    for i in range(len(TASKS)):
        for j in range(len(TASKS)):
            if i != j:
                values[i, j] = 90.0 - 8.0 * a - 2.0 * i
    matrix = pd.DataFrame(values, index=list(TASKS), columns=list(TASKS))
    name, home, dest, value = NEGATIVE_CELL
    if algorithm == name:
        matrix.loc[home, dest] = value
    return matrix


def results_table(algorithms: tuple[str, ...] = ALGORITHMS) -> pd.DataFrame:
    """The full long table: 3 participants x algorithms x 6 x 6 tasks x 5 folds."""
    records = []
    for algorithm in algorithms:
        matrix = known_matrix(algorithm)
        for p in PARTICIPANTS:
            for home in TASKS:
                for fold in range(FOLDS):
                    key = {"participant": p, "algorithm": algorithm, "home_task": home}
                    key["fold"] = fold
                    seconds = FIT_SECONDS[algorithm] * (1.0 + 0.1 * FOLD_OFFSET[fold])
                    records.append(
                        key
                        | {"test_task": home, "output": "all", "metric": "fit_seconds"}
                        | {"value": seconds}
                    )
                    for dest in TASKS:
                        r2 = matrix.loc[home, dest] + PARTICIPANT_OFFSET[p] + FOLD_OFFSET[fold]
                        cell = key | {"test_task": dest}
                        metrics = {"r2": r2, "rmse": (100.0 - r2) / 100.0, "mae": 0.004}
                        metrics["predict_seconds"] = 0.001
                        for metric, value in metrics.items():
                            records.append(
                                cell | {"output": "all", "metric": metric, "value": value}
                            )
                        for output in OUTPUTS:
                            records.append(
                                cell | {"output": output, "metric": "r2", "value": r2 - 500.0}
                            )
    return pd.DataFrame.from_records(records)


def trials_table(points: int = 250, trials: int = 4) -> pd.DataFrame:
    """Elbow angle and velocity per participant, task, trial and point (Fig. 3 input)."""
    t = np.linspace(0.0, 1.0, points)
    frames = []
    for p in PARTICIPANTS:
        for k, task in enumerate(TASKS):
            for trial in range(trials):
                angle = (40 + 5 * k + p) * np.sin(2 * np.pi * t) + trial
                velocity = np.gradient(angle, t) / 20.0
                for column, values in (("elbow_angle", angle), ("elbow_velocity", velocity)):
                    frames.append(
                        pd.DataFrame(
                            {
                                "participant": p,
                                "task": task,
                                "trial": trial,
                                "point": np.arange(points),
                                "column": column,
                                "value": values,
                            }
                        )
                    )
    return pd.concat(frames, ignore_index=True)


CONFIG_YAML = """\
preset: paper
dataset: pearl-myopro-2023
algorithms: [lwpr, knn, svr, xgboost, mlp, gpr]
folds: {k: 5, kind: contiguous}
selection: {kind: averaged_trials, trials: 4, points: 250}
target: forward_delta
"""

LABEL = "preset 'paper': OUR INTERPRETATION of the paper's protocol (synthetic test study)"
CHOICES = {
    "preset": "paper",
    "selection": "averaged trials: 4 trials, 250 points",
    "target": "forward_delta",
    "folds": "5 contiguous folds",
    "r2_averaging": "uniform",
}
PROVENANCE = {
    "label": LABEL,
    "choices": CHOICES,
    "dataset": {
        "dataset": "pearl-myopro-2023",
        "source": "https://raw.githubusercontent.com/cjcocokrisp/m3x/0000/datasets",
        "sha256": {"participant1/Processed_data_H.csv": "ab" * 32},
    },
    "algorithms": {"knn": {"params": {"n_neighbors": 5, "p": 1}, "tuned": {}}},
    "packages": {"numpy": "2.0.0", "scikit-learn": "1.6.0", "exogen": "0.1.0"},
    "python": "3.11.7",
}

SUMMARY = {
    "label": LABEL,
    "choices": CHOICES,
    "algorithms": [
        {"algorithm": "knn", "within_task_r2": 95.0, "cross_task_r2": 77.0, "fits": 90},
        {"algorithm": "svr", "within_task_r2": 95.0, "cross_task_r2": 69.0, "fits": 90},
    ],
    "restricted": ["nothing: every fit used its whole training fold"],
    "wall_seconds": 12.5,
}

QUALITY = [
    {
        "severity": "warning",
        "file": "participant2/Processed_data_H_new.csv",
        "column": "extra",
        "check": "schema",
        "message": "one extra column; not used",
    },
    {
        "severity": "info",
        "file": "participant1/Processed_data_LR.csv",
        "column": "del_psi_gyro_E",
        "check": "nan_rows",
        "message": "2 NaN rows (recording starts)",
    },
]


def write_study(
    directory: Path,
    results: pd.DataFrame | None = None,
    *,
    trials: bool = True,
    quality: list[dict] | None = None,
) -> Path:
    """A study output directory as ``exogen study --out`` writes it."""
    directory.mkdir(parents=True, exist_ok=True)
    (results if results is not None else results_table()).to_parquet(directory / "results.parquet")
    if trials:
        trials_table().to_parquet(directory / "trials.parquet")
    (directory / "config.yaml").write_text(CONFIG_YAML)
    (directory / "provenance.json").write_text(json.dumps(PROVENANCE))
    (directory / "summary.json").write_text(json.dumps(SUMMARY))
    if quality is not None:
        (directory / "quality.json").write_text(json.dumps(quality))
    return directory
