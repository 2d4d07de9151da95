"""Samples of several tasks (or participants) pooled into one training set."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from exogen.samples.build import Samples


def pool_samples(parts: Sequence[Samples], *, participant: int, task: str) -> Samples:
    """``parts`` one after the other, as one set named ``task`` of ``participant``.

    Segment ids are shifted so that no segment spans two parts (a part is one recording's
    selection); ``row`` keeps each part's own file rows. A single part is returned as it
    is, so a one-task training set is exactly the task's samples."""
    if len(parts) == 1:
        return parts[0]
    first = parts[0]
    if any(
        p.input_names != first.input_names or p.output_names != first.output_names for p in parts
    ):
        raise ValueError("pool_samples: parts must have the same inputs and outputs")
    offsets = np.cumsum([0, *(int(p.segment.max(initial=-1)) + 1 for p in parts[:-1])])
    steps = [p.last_step for p in parts]
    return replace(
        first,
        X=np.concatenate([p.X for p in parts]),
        Y=np.concatenate([p.Y for p in parts]),
        segment=np.concatenate([p.segment + o for p, o in zip(parts, offsets, strict=True)]),
        row=np.concatenate([p.row for p in parts]),
        participant=participant,
        task=task,
        notes=tuple(dict.fromkeys(note for p in parts for note in p.notes)),
        last_step=None if any(s is None for s in steps) else np.concatenate(steps),  # type: ignore[arg-type]
    )
