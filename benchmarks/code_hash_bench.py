"""What naming the code of a unit costs a process (``exogen.store.identity.code_entry``,
goal: under 0.1 s): cold (an empty code-hash cache: every module of the closures parsed)
and warm (the cache written by an earlier process: the files read and hashed, nothing
parsed), for a fit unit on one dataset (synthetic) and on the three built-in ones.

Each figure is the median (and the largest) of ``--rounds`` fresh processes (default 5),
wall time of ``code_entry`` alone (``time.perf_counter`` in the process, after its imports;
the library versions included, read once per process). The cache is a temporary
``EXOGEN_CACHE_DIR``, so the user's is not touched. Run:
``python benchmarks/code_hash_bench.py`` from the repository root (about a minute on the
busy 2-core machine: each of the 12 processes imports the evaluation layer first).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from statistics import median

#: a fresh process: import, then time code_entry for the datasets named in argv[1]
TIMED = """
import sys, time
from exogen.evaluation.units import FitUnit
from exogen.store.identity import code_entry
started = time.perf_counter()
for dataset in sys.argv[1].split(","):
    code_entry(FitUnit.CODE, dataset)
print(time.perf_counter() - started)
"""
CASES = {"one dataset": "synthetic", "three datasets": "pearl-myopro-2023,synthetic,folder"}


def seconds(datasets: str, cache: str) -> float:
    env = {**os.environ, "EXOGEN_CACHE_DIR": cache}
    run = subprocess.run(
        [sys.executable, "-c", TIMED, datasets], env=env, capture_output=True, text=True, check=True
    )
    return float(run.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    rounds = parser.parse_args().rounds
    for case, datasets in CASES.items():
        with tempfile.TemporaryDirectory() as cache:
            cold = seconds(datasets, cache)
            warm = [seconds(datasets, cache) for _ in range(rounds)]
        print(
            f"{case}: cold {cold:.3f} s; warm median {median(warm):.3f} s, "
            f"largest {max(warm):.3f} s ({rounds} processes)"
        )


if __name__ == "__main__":
    main()
