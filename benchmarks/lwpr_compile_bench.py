"""What numba's first compile of LWPR's kernels costs, the price a fresh install pays once.

Each run is a fresh Python process that imports exogen's LWPR, fits it on 300 samples of
4 inputs and predicts them. The first run gets an empty numba cache directory
(``NUMBA_CACHE_DIR``), so it compiles :mod:`exogen.models.lwpr_kernels`; the second
reuses what the first wrote, as every later run on the machine does. Printed: both wall
times (of the whole process: interpreter start, imports, fit, predict) and their
difference, the compile's cost. Run: ``python benchmarks/lwpr_compile_bench.py`` (about
40 s on a quiet 2-core machine).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

FIT = """
import numpy as np
from exogen.models.lwpr import LWPR
rng = np.random.default_rng(0)
X = rng.normal(size=(300, 4))
LWPR().fit(X, X[:, 0] ** 2 + X[:, 1]).predict(X)
"""


def timed_run(cache_dir: str) -> float:
    """Wall seconds of one fresh process fitting and predicting with ``cache_dir``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", FIT], env=env, check=True)
    return time.perf_counter() - start


def main() -> None:
    with tempfile.TemporaryDirectory() as cache_dir:
        cold = timed_run(cache_dir)
        warm = timed_run(cache_dir)
    print(f"fit + predict in a fresh process, empty numba cache: {cold:.1f} s wall")
    print(f"the same with the cache the first run wrote:         {warm:.1f} s wall")
    print(f"numba's compile of the kernels:                      {cold - warm:.1f} s")
    print("load average {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))


if __name__ == "__main__":
    main()
