"""GPR fit time: scikit-learn's ``GaussianProcessRegressor`` against exogen's
``GaussianProcess`` (the same model with the cheaper likelihood gradient), in one process.

The training sets are those of a plan on PeARL with the paper's averaged trials: the
training part (the first 4/5, in time order) of k pooled tasks of one participant, for
k = 1, 3 and 5 (200, 600 and 1,000 samples), inputs standardized, the paper's kernel,
``normalize_y``. Both models fit each set in ``--rounds`` interleaved rounds with one BLAS
thread (as in a study's workers); the script prints the median wall time of each
(``time.perf_counter``), their ratio, and whether both learnt the same kernel.

Run: ``python benchmarks/gpr_bench.py`` with ``$EXOGEN_DATA_DIR`` set to the directory
that holds ``pearl-myopro-2023/`` (options ``--participant``, ``--rounds``).
"""

from __future__ import annotations

import argparse
import time
import warnings
from statistics import median

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.preprocessing import StandardScaler
from threadpoolctl import threadpool_limits

from exogen.data.pearl import PearlDataset
from exogen.models.gpr import GaussianProcess
from exogen.models.kernels import paper_kernel
from exogen.samples import build_samples
from exogen.samples.selection import averaged_trials

TASKS = ("H", "V", "LR", "RL", "E", "P")
SIZES = (1, 3, 5)


def training_set(participant: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The first 4/5 of each of the first k tasks' averaged trials, pooled."""
    dataset = PearlDataset()
    parts = [averaged_trials(build_samples(dataset.load_task(participant, t))) for t in TASKS[:k]]
    X = np.vstack([p.X[: 4 * len(p.X) // 5] for p in parts])
    Y = np.vstack([p.Y[: 4 * len(p.Y) // 5] for p in parts])
    return StandardScaler().fit_transform(X), Y


def fit_seconds(model: GaussianProcessRegressor, X: np.ndarray, Y: np.ndarray) -> float:
    """Wall seconds of one fit."""
    start = time.perf_counter()
    model.fit(X, Y)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participant", type=int, default=1)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    print("k  samples  scikit-learn s  exogen s  ratio  same kernel")
    with threadpool_limits(limits=1), warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for k in SIZES:
            X, Y = training_set(args.participant, k)
            times: dict[str, list[float]] = {"sklearn": [], "exogen": []}
            kernels = {}
            for _ in range(args.rounds):
                for name, cls in (
                    ("sklearn", GaussianProcessRegressor),
                    ("exogen", GaussianProcess),
                ):
                    model = cls(paper_kernel(), normalize_y=True, random_state=0)
                    times[name].append(fit_seconds(model, X, Y))
                    kernels[name] = model.kernel_.theta
            same = np.allclose(kernels["sklearn"], kernels["exogen"], rtol=1e-9)
            reference, ours = median(times["sklearn"]), median(times["exogen"])
            print(
                f"{k}  {len(X):7d}  {reference:14.2f}  {ours:8.2f}  {reference / ours:5.2f}  {same}"
            )


if __name__ == "__main__":
    main()
