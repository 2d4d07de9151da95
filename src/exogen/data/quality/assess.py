"""The assessments: which checks run on what, and how a file that fails to load is told.

- ``assess_frame``: the checks on one loaded task frame (``checks.FRAME_CHECKS``);
- ``assess_participant``: cross-task checks on one participant's frames;
- ``assess_stream``: time gaps and interpolated IMU rows of a raw device stream
  (``stream``);
- ``assess_frames``: per file, then per participant, over frames already loaded (what a
  study calls on the frames it uses), each once per process (``once``);
- ``assess_dataset``: all of it over a dataset, a file that fails to load being an
  ``error`` finding rather than an exception;
- ``assess_files``: the same for files given by path, Processed or Model files.

Everything reads frames that are already in memory, so a dataset of 18 files is assessed
in about the time it takes to load it.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from functools import partial
from pathlib import Path

import pandas as pd

from exogen.data.continuity import RowsDoNotFollow
from exogen.data.digest import frame_digest
from exogen.data.folder.discovery import PROCESSED_FILE
from exogen.data.model_files import load_model_file, participant_from_path
from exogen.data.processed import load_processed
from exogen.data.quality.checks import FRAME_CHECKS, participant_checks, where_of
from exogen.data.quality.findings import Finding, Where
from exogen.data.quality.once import ASSESSED
from exogen.data.quality.stream import interpolated_imu, time_gaps
from exogen.data.quality_limits import QualityLimits, Severity
from exogen.data.registry import DatasetSource
from exogen.data.schema import TASK_CODES
from exogen.errors import ConfigError, DataError, not_a_file

DEFAULT_LIMITS = QualityLimits()


def assess_frame(frame: pd.DataFrame, limits: QualityLimits = DEFAULT_LIMITS) -> list[Finding]:
    """Every per-file check on one loaded task frame (``exogen.data.processed``)."""
    where = where_of(frame)
    return [finding for check in FRAME_CHECKS for finding in check(frame, where, limits)]


def assess_participant(
    frames: Mapping[str, pd.DataFrame], limits: QualityLimits = DEFAULT_LIMITS
) -> list[Finding]:
    """Cross-task checks of one participant: ``frames`` maps task code -> loaded frame."""
    return participant_checks(frames, limits)


def assess_stream(
    frame: pd.DataFrame,
    *,
    participant: int | None = None,
    task: str | None = None,
    file: str | None = None,
    limits: QualityLimits = DEFAULT_LIMITS,
) -> list[Finding]:
    """Time gaps and interpolated IMU rows of a device stream (``exogen.data.quality.stream``)."""
    where = Where(participant=participant, task=task, file=file)
    return time_gaps(frame, where, limits) + interpolated_imu(frame, where, limits)


def load_failure(error: DataError, where: Where) -> Finding:
    """The ``error`` finding of a file that cannot be loaded; a ``rows_follow`` warning
    at the first row where its rows stop following one another (a file decimated or
    cut: every value plausible, the loaders refuse it; issue 37 asks for a warning)."""
    follows = isinstance(error, RowsDoNotFollow)
    return Finding(
        severity=Severity.WARNING if follows else Severity.ERROR,
        check="rows_follow" if follows else "load_failed",
        participant=where.participant,
        task=where.task,
        file=error.file or where.file,
        column=error.column,
        row=error.row,
        value=None,
        message=(
            f"{error.reason}; every loader, exogen fit, predict and a study refuse the file "
            "until it holds its rows as recorded (its other checks did not run)"
            if follows
            else f"unusable: {error.reason}"
        ),
    )


def assess_frames(
    frames: Mapping[tuple[int, str], pd.DataFrame], limits: QualityLimits = DEFAULT_LIMITS
) -> list[Finding]:
    """Findings of loaded frames keyed by (participant, task): per file, then the
    cross-task checks of each participant (the study calls this on the frames it uses).
    Each frame, and each participant's frames, are assessed once per process
    (``once.ASSESSED``, by content digest): the studies of one run share the findings."""
    findings: list[Finding] = []
    by_participant: dict[int, dict[str, tuple[pd.DataFrame, str]]] = {}
    for (participant, task), frame in frames.items():
        digest = frame_digest(frame)
        findings += ASSESSED.findings((digest, limits), partial(assess_frame, frame, limits))
        by_participant.setdefault(participant, {})[task] = (frame, digest)
    for tasks in by_participant.values():
        key = (tuple((task, digest) for task, (_, digest) in tasks.items()), limits)
        own = {task: frame for task, (frame, _) in tasks.items()}
        findings += ASSESSED.findings(key, partial(assess_participant, own, limits))
    return findings


def assess_dataset(
    source: DatasetSource,
    participants: Sequence[int] | None = None,
    tasks: Sequence[str] | None = None,
    limits: QualityLimits = DEFAULT_LIMITS,
) -> list[Finding]:
    """Findings of every (participant, task) file of ``source``, then per participant; a
    file that fails to load is an ``error`` finding."""
    participants = _subset("participant", participants, source.participants())
    tasks = _subset("task", tasks, source.tasks())
    failures: list[Finding] = []
    frames: dict[tuple[int, str], pd.DataFrame] = {}
    for participant in participants:
        for task in tasks:
            try:
                frames[(participant, task)] = source.load_task(participant, task)
            except DataError as error:
                failures.append(load_failure(error, Where(participant=participant, task=task)))
    return failures + assess_frames(frames, limits)


def _subset(kind: str, requested, available: tuple):
    if requested is None:
        return available
    unknown = [value for value in requested if value not in available]
    if unknown:
        raise ConfigError(f"unknown {kind}(s) {unknown}; valid: {list(available)}")
    return tuple(requested)


MODEL_PREFIX = "Model_data_"


def identify_processed(path: Path) -> tuple[int, str]:
    """Participant and task of a Processed file named as published:
    ``participant<N>/Processed_data_<TASK>.csv``, any task code (a folder dataset's);
    a ``DataError`` otherwise."""
    name = PROCESSED_FILE.fullmatch(path.name)
    if name is None:
        raise DataError(
            "no task in the file name; a Processed file is named Processed_data_<TASK>.csv "
            "(TASK: letters, digits and dashes, e.g. one of PeARL's "
            f"{', '.join(TASK_CODES)})",
            file=path,
        )
    participant = participant_from_path(path)
    if participant is None:
        raise DataError(
            "cannot tell the participant from the path; expected it in a folder named "
            "participant<N>",
            file=path,
        )
    return participant, name["task"]


def assess_model_file(path: str | Path, limits: QualityLimits = DEFAULT_LIMITS) -> list[Finding]:
    """Stream checks of one Model file (``exogen.data.model_files``), and the trailing
    lines its loader dropped."""
    recording = load_model_file(path)
    where = Where(participant=recording.participant, task=recording.task, file=str(path))
    findings = assess_stream(
        recording.frame,
        participant=where.participant,
        task=where.task,
        file=where.file,
        limits=limits,
    )
    if recording.dropped:
        rows = [line.row for line in recording.dropped]
        findings.append(
            where.finding(
                Severity.INFO,
                "dropped_line",
                f"{len(rows)} trailing non-elbow line(s) dropped at row(s) {rows} (logging cut "
                "mid-write): harmless, the Processed file does not have them either",
                row=rows[0],
                value=len(rows),
            )
        )
    return findings


def assess_files(
    paths: Iterable[str | Path], limits: QualityLimits = DEFAULT_LIMITS
) -> list[Finding]:
    """Findings of files given by path: Processed files (``participant<N>/Processed_data_
    <task>.csv``, then cross-task per participant) and Model files (``Model_data_*.csv``).
    A file that cannot be loaded or identified is an ``error`` finding."""
    findings: list[Finding] = []
    by_participant: dict[int, dict[str, pd.DataFrame]] = {}
    for path in map(Path, paths):
        where = Where(file=str(path))
        try:
            if not path.is_file():  # named as such, not as a file name without a task
                raise DataError(not_a_file(path), file=path)
            if path.name.startswith(MODEL_PREFIX):
                findings += assess_model_file(path, limits)
                continue
            participant, task = identify_processed(path)
            where = Where(participant=participant, task=task, file=where.file)
            frame = load_processed(path, participant=participant, task=task, task_codes=(task,))
        except DataError as error:
            findings.append(load_failure(error, where))
            continue
        by_participant.setdefault(participant, {}).setdefault(task, frame)
        findings += assess_frame(frame, limits)
    for frames in by_participant.values():
        findings += assess_participant(frames, limits)
    return findings
