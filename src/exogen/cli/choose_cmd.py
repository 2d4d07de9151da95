"""``exogen choose``: a model chosen per held-out task without that task (training-domain
validation), scored once on it (``docs/forecasting.md``)."""

from __future__ import annotations

from pathlib import Path

import typer

from exogen.cli import common as flags
from exogen.cli.common import command, console, err_console, study_overrides
from exogen.cli.progress import NO_PROGRESS_FLAG, ProgressBars, announce


@command(resumable=True)
def choose(
    config: Path | None = typer.Option(
        None,
        "--config",
        "-c",
        metavar="FILE",
        help="Choice config (YAML or TOML) with its 'choice:' block (default: the default "
        "search on PeARL, docs/forecasting.md).",
    ),
    participants: list[str] | None = flags.PARTICIPANTS_FLAG,
    out: str | None = typer.Option(None, "--out", "-o", metavar="PATH", help="Output directory."),
    n_jobs: int | None = flags.N_JOBS_FLAG,
    no_progress: bool = NO_PROGRESS_FLAG,
) -> None:
    """Choose a model for each task nobody recorded, without that task: run each
    candidate's study (every subset of n-2 and n-1 tasks), choose per held-out task by
    inner leave-one-training-task-out on the training tasks, and score the choice once on
    the held-out task. Without --config, the default search on PeARL. Reruns compute only
    what is missing."""
    announce("choose")
    from exogen.config.choice import build_choice_config, default_choice_raw, load_choice_config
    from exogen.experiments.choice import run_choice

    overrides = study_overrides(
        dataset=None,
        algorithms=None,
        participants=participants,
        tasks=None,
        out=out,
        n_jobs=n_jobs,
    )
    if config is None:
        resolved = build_choice_config(default_choice_raw(), overrides, source="exogen choose")
    else:
        resolved = load_choice_config(str(config), overrides)
    with ProgressBars(err_console, not no_progress) as bars:
        outcome = run_choice(resolved, progress=bars)
    for sentence in outcome.conclusion:
        console.print(sentence, highlight=False, markup=False, soft_wrap=True)
    console.print(
        f"Choice in {outcome.folder.record}", highlight=False, markup=False, soft_wrap=True
    )
