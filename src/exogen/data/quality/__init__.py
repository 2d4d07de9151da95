"""Data quality report: what is wrong with a recording before any model is fitted.

The PeARL recordings carry defects that silently decide a study's numbers: dead or
saturated sEMG channels, hand thresholds that copy the elbow ones, integrated angles that
drift by hundreds of degrees, recordings joined mid-file, incomplete or repeated threshold
sweeps. Each check turns one of them into ``Finding`` objects (the JSON schema is
documented in docs/data-quality.md). The package is split by job:

- ``findings``: what a check reports (``Finding``, ``Severity``, ``QualityLimits``) and its
  table and JSON forms;
- ``checks``: the checks on loaded task frames, one function each, and the cross-task ones;
- ``stream``: the checks on a raw device stream (time gaps, interpolated IMU rows);
- ``assess``: which checks run on a frame, a participant, a stream, a dataset or files;
- ``once``: the findings of each frame kept for the process, by its content digest.

Callers import from ``exogen.data.quality`` itself; the names below are its interface.
"""

from __future__ import annotations

from exogen.data.quality.assess import (
    DEFAULT_LIMITS,
    assess_dataset,
    assess_files,
    assess_frame,
    assess_frames,
    assess_model_file,
    assess_participant,
    assess_stream,
)
from exogen.data.quality.findings import (
    FINDING_FIELDS,
    Finding,
    Where,
    findings_to_frame,
    findings_to_json,
    worst_severity,
)
from exogen.data.quality_limits import QualityLimits, Severity

__all__ = [
    "DEFAULT_LIMITS",
    "FINDING_FIELDS",
    "Finding",
    "QualityLimits",
    "Severity",
    "Where",
    "assess_dataset",
    "assess_files",
    "assess_frame",
    "assess_frames",
    "assess_model_file",
    "assess_participant",
    "assess_stream",
    "findings_to_frame",
    "findings_to_json",
    "worst_severity",
]
