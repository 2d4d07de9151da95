"""How fast the ``exogen`` command starts: wall time to exit of ``exogen --version`` and
``exogen --help`` (goal: under 0.5 s), of each command's ``--help``, and to the first line
of output of commands that work (goal: under 1 s): ``exogen models`` and a small study on
the synthetic dataset (``exogen study -d synthetic``), on a pseudo-terminal as a user's
shell is (a command that loads its libraries first says so on a terminal at once).

Each figure is the median of ``--rounds`` runs (default 5) of a fresh process, wall time
(``time.perf_counter`` around ``subprocess``), with the interpreter's own start included
(``python -c pass`` is printed as the floor). Run: ``python benchmarks/startup_bench.py``
from the repository root, with exogen installed (``.venv/bin/exogen`` on the PATH or in
``.venv``).
"""

from __future__ import annotations

import argparse
import os
import pty
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from statistics import median

COMMANDS = ("study", "report", "sensitivity", "fit", "predict", "plan", "data", "models")


def exogen() -> list[str]:
    """The console script next to this interpreter, or ``python -m exogen``."""
    script = Path(sys.executable).with_name("exogen")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "exogen"]


def to_exit(argv: list[str]) -> float:
    started = time.perf_counter()
    subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    return time.perf_counter() - started


def to_first_line(argv: list[str]) -> float:
    """Seconds until the process writes its first line on a terminal (a pseudo-terminal
    as stdout and stderr, as a user at a shell sees it)."""
    main, terminal = pty.openpty()
    started = time.perf_counter()
    process = subprocess.Popen(argv, stdout=terminal, stderr=terminal, stdin=subprocess.DEVNULL)
    os.close(terminal)
    seen = b""
    while b"\n" not in seen:
        try:
            chunk = os.read(main, 1024)
        except OSError:  # the process ended and closed the terminal
            break
        if not chunk:
            break
        seen += chunk
    seconds = time.perf_counter() - started
    process.kill()
    process.wait()
    os.close(main)
    return seconds


def report(name: str, measure, argv: list[str], rounds: int) -> None:
    runs = [measure(argv) for _ in range(rounds)]
    print(f"{name:<40} median {median(runs):.3f} s  (min {min(runs):.3f}, max {max(runs):.3f})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    rounds = parser.parse_args().rounds
    command = exogen()
    report("python -c pass (the floor)", to_exit, [sys.executable, "-c", "pass"], rounds)
    report("exogen --version", to_exit, [*command, "--version"], rounds)
    report("exogen --help", to_exit, [*command, "--help"], rounds)
    for name in COMMANDS:
        report(f"exogen {name} --help", to_exit, [*command, name, "--help"], rounds)
    report("exogen models: first line", to_first_line, [*command, "models"], rounds)
    report("exogen data info: first line", to_first_line, [*command, "data", "info"], rounds)
    scratch = Path(tempfile.mkdtemp())
    try:
        study = [*command, "study", "-d", "synthetic", "-a", "ridge", "-j", "1"]
        for round_ in range(rounds):
            study_argv = [*study, "--out", str(scratch / str(round_))]
            report(f"exogen study: first line (round {round_ + 1})", to_first_line, study_argv, 1)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
