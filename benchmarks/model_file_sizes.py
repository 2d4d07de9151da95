"""Model files: the size of each model's file, and the exogen types loading it builds.

Fits ridge (alpha 1), KNN, XGBoost, LWPR (``init_D`` 0.5), MLP, SVR and ``same_step``
with ``exogen.fit_model`` on participant 1's task H of PeARL (preset ``paper``: 250
averaged-trials samples), saves each, and prints the samples, the file's size in bytes,
the exogen types and the other types ``skops.io.get_untrusted_types`` lists. Run from the
repository root: ``EXOGEN_DATA_DIR=../shared/datasets python benchmarks/model_file_sizes.py``.
"""

from __future__ import annotations

import os
import tempfile
import time
import warnings

import skops.io as sio

import exogen

FIXED = {"lwpr": {"init_D": 0.5}, "ridge": {"alpha": 1.0}}
NAMES = ("ridge", "knn", "xgboost", "lwpr", "mlp", "svr", "same_step")


def main() -> None:
    warnings.simplefilter("ignore")  # LWPR's no-active-field warning
    config = exogen.build_config({"dataset": {"name": "pearl-myopro-2023"}})
    folder = tempfile.mkdtemp()
    for name in NAMES:
        started = time.time()
        model = exogen.fit_model(
            name, participant=1, tasks=["H"], config=config, params=FIXED.get(name, {})
        )
        path = model.save(os.path.join(folder, f"{name}.skops"))
        types = sorted(sio.get_untrusted_types(file=path))
        ours = [t for t in types if t.startswith("exogen.")]
        others = [t for t in types if not t.startswith("exogen.")]
        print(
            f"{name}: {model.metadata['n_train']} samples, {os.path.getsize(path)} bytes, "
            f"exogen types {ours}, other types {others} ({time.time() - started:.1f} s)"
        )


if __name__ == "__main__":
    main()
