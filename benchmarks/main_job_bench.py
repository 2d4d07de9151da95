"""Benchmark of the main job: ``exogen study --out DIR`` as the README's Quickstart runs it.

The goal (issue "The main job answers the question"): the main job (preset ``paper`` on
PeARL, every available algorithm, three participants, with its unseen-task answer) within
2 minutes of wall time on a quiet 2-core machine, and its rerun on the finished folder
(every unit reused) within 5% of that and within 3 s.

It runs the command line itself in a child process (``python -m exogen study --out DIR
--no-progress``, as a user does, imports and all) into a fresh temporary folder, then
the same command again on the folder it filled (the job finished already:
``OUT/finished.json``), then once more without that record (a rerun that loads the data
and reads every unit, as after a change that keeps every unit's key), and prints the
three wall times (``time.perf_counter`` around each child), the first one's ratio to the
goal and the reruns' ratios to the first. Every figure is wall time; it measures no CPU time (``time
-v`` on the command does).

Run: ``python benchmarks/main_job_bench.py`` with ``$EXOGEN_DATA_DIR`` set to the
directory that holds ``pearl-myopro-2023/`` (``-j N`` to change the workers, default the
command's). Say in any figure quoted whether the machine was busy.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: wall-time goals in seconds, 2 cores, quiet
GOAL = 120
RERUN_GOAL = 3.0
RERUN_SHARE = 0.05


def timed_main_job(out: Path, extra: list[str]) -> float:
    """Wall seconds of ``exogen study --out OUT`` in a child process (failing loudly)."""
    command = [sys.executable, "-m", "exogen", "study", "--out", str(out), "--no-progress"]
    started = time.perf_counter()
    subprocess.run([*command, *extra], check=True, capture_output=True)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-j", "--n-jobs", type=int, default=None)
    args = parser.parse_args()
    extra = [] if args.n_jobs is None else ["-j", str(args.n_jobs)]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "paper"
        first = timed_main_job(out, extra)
        rerun = timed_main_job(out, extra)
        (out / "finished.json").unlink()
        reread = timed_main_job(out, extra)
    print(f"main job: {first:.1f} s wall ({first / GOAL:.2f} of the {GOAL} s goal)")
    print(
        f"rerun: {rerun:.2f} s wall ({rerun / first:.1%} of the first run; goals "
        f"{RERUN_SHARE:.0%} and {RERUN_GOAL:.0f} s)"
    )
    print(f"rerun reading every unit: {reread:.2f} s wall ({reread / first:.1%}; no finished.json)")


if __name__ == "__main__":
    main()
