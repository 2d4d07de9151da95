"""Benchmark of the default choice's cost: ``exogen choose`` with its defaults on PeARL.

The goal (issue "The best model for a task never seen"): the default choice, three
participants, horizons 5 and 20 (250 ms and 1 s), within 15 minutes of wall time on 2
cores. It runs the default choice (``exogen.config.choice.default_choice_raw``: every
valid sample, history 2, the default candidates, whole training sets, the median rule)
on a fresh unit store in a temporary folder (nothing reused) with ``n_jobs`` 2, then the
same choice again on the store it filled (every unit reused). Prints both wall times
(``time.perf_counter``), the first one's ratio to the goal, and what the choice bought:
per horizon, the chosen models' and ridge's median unseen-task skill against constant
velocity with their intervals and the difference of medians.

Run: ``python benchmarks/choice_bench.py`` with ``$EXOGEN_DATA_DIR`` set to the directory
that holds ``pearl-myopro-2023/`` (``--participants 1`` for a shorter run). Say in any
figure quoted whether the machine was busy.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from exogen.config.choice import build_choice_config, default_choice_raw
from exogen.experiments.choice import ChoiceOutcome, run_choice

#: wall-time goal in seconds, 2 cores
GOAL = 15 * 60


def timed_choice(out: Path, participants: list[int]) -> tuple[float, ChoiceOutcome]:
    """Wall seconds of the default choice written to ``out`` and its outcome."""
    raw = {**default_choice_raw(), "participants": participants, "out": str(out), "n_jobs": 2}
    started = time.perf_counter()
    outcome = run_choice(build_choice_config(raw, source="benchmark"))
    return time.perf_counter() - started, outcome


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", default="1,2,3")
    args = parser.parse_args()
    participants = [int(p) for p in args.participants.split(",")]
    with tempfile.TemporaryDirectory() as folder:
        first, outcome = timed_choice(Path(folder) / "choice", participants)
        again, _ = timed_choice(Path(folder) / "choice", participants)
    print(f"default choice, participants {participants}: {first:.0f} s wall")
    print(f"  goal {GOAL} s: {first / GOAL:.2f} of it; rerun with every unit reused {again:.1f} s")
    for row in outcome.summary.itertuples():
        print(
            f"  horizon {row.horizon} ({row.prediction}): chosen {row.chosen_median:+.3f} "
            f"[{row.chosen_low:+.3f}, {row.chosen_high:+.3f}], {row.baseline} "
            f"{row.baseline_median:+.3f} [{row.baseline_low:+.3f}, {row.baseline_high:+.3f}], "
            f"difference {row.difference_median:+.3f} [{row.difference_low:+.3f}, "
            f"{row.difference_high:+.3f}]; chosen: {row.chosen_counts}"
        )


if __name__ == "__main__":
    main()
