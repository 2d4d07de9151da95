"""What the synthetic wearer is asked to do: the six task motions and the threshold sweep.

Each task is a reference trajectory of the elbow and the wrist in joint space (degrees
from the pose at the start of the recording): a sine around a centre, per joint. The
tasks are designed to cover different, known regions of the state space, so that the
order of cross-task transfer is known in advance (``docs/synthetic.md``):

- ``H`` is broad: its centre, amplitude and cycle wander slowly (incommensurate periods),
  so over the sweep it visits the angles and speeds of every other task;
- ``LR`` is narrow: a small movement around the middle of the range;
- ``V``, ``RL``, ``E`` and ``P`` are single movements in between, each with its own
  centre, size and speed.

The threshold sweep is the one of the real recordings (docs/protocol.md section 2.6): a 9 x 9 grid,
biceps threshold 50 -> 10 (outer loop), triceps 50 -> 10 (inner loop), steps of 5, the
hand's close/open pair copying the elbow's biceps/triceps pair on every row.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Slow:
    """A quantity that is constant (``swing`` 0) or drifts slowly around ``mean``:
    ``mean + swing * sin(2 pi t / period + phase)``."""

    mean: float
    swing: float = 0.0
    period: float = 1.0
    phase: float = 0.0

    def at(self, t: np.ndarray) -> np.ndarray:
        return self.mean + self.swing * np.sin(2.0 * np.pi * t / self.period + self.phase)


@dataclass(frozen=True)
class JointMotion:
    """A joint's reference, degrees from the start pose: a sine of (slowly varying)
    ``amplitude`` and ``cycle`` (period, s) around a (slowly varying) ``centre``."""

    centre: Slow
    amplitude: Slow
    cycle: Slow
    phase: float = 0.0


@dataclass(frozen=True)
class TaskMotion:
    elbow: JointMotion
    wrist: JointMotion


TASK_MOTIONS: dict[str, TaskMotion] = {
    # broad: centre, amplitude and speed wander (incommensurate periods of one to two
    # minutes) over ranges that contain every other task's
    "H": TaskMotion(
        elbow=JointMotion(
            Slow(45.0, 17.0, 97.0), Slow(24.0, 17.0, 61.0, 1.0), Slow(4.3, 1.9, 43.0)
        ),
        wrist=JointMotion(
            Slow(0.0, 14.0, 83.0, 2.0), Slow(17.0, 12.0, 53.0), Slow(4.3, 1.9, 37.0, 1.0)
        ),
    ),
    "V": TaskMotion(
        elbow=JointMotion(Slow(40.0), Slow(20.0), Slow(5.0)),
        wrist=JointMotion(Slow(-5.0), Slow(12.0), Slow(5.0)),
    ),
    # narrow: a small movement held near the top of the elbow's range (at the eye)
    "LR": TaskMotion(
        elbow=JointMotion(Slow(45.0), Slow(8.0), Slow(4.0)),
        wrist=JointMotion(Slow(0.0), Slow(6.0), Slow(4.0)),
    ),
    "RL": TaskMotion(
        elbow=JointMotion(Slow(50.0), Slow(30.0), Slow(4.0)),
        wrist=JointMotion(Slow(5.0), Slow(20.0), Slow(4.0), phase=1.6),
    ),
    "E": TaskMotion(
        elbow=JointMotion(Slow(55.0), Slow(25.0), Slow(4.5)),
        wrist=JointMotion(Slow(-10.0), Slow(15.0), Slow(4.5)),
    ),
    "P": TaskMotion(
        elbow=JointMotion(Slow(35.0), Slow(20.0), Slow(3.0)),
        wrist=JointMotion(Slow(5.0), Slow(12.0), Slow(3.0), phase=3.1),
    ),
}

#: the wearer starts at rest and reaches the task's motion over this time, s
RAMP_SECONDS = 3.0

#: the sweep: biceps (outer) and triceps (inner) thresholds, 50 -> 10 in steps of 5
SWEEP_LEVELS: tuple[int, ...] = tuple(range(50, 5, -5))
SWEEP_BLOCKS = len(SWEEP_LEVELS) ** 2


def reference(task: str, n: int, dt: float) -> np.ndarray:
    """The task's reference angles, (n, 2) for elbow and wrist, sampled every ``dt`` s.

    Centre and sines are faded in with a smoothstep over ``RAMP_SECONDS`` so that the
    wearer starts from rest at the pose where the recording starts (angle 0).
    """
    motion = TASK_MOTIONS[task]
    t = np.arange(n) * dt
    s = np.clip(t / RAMP_SECONDS, 0.0, 1.0)
    fade = s * s * (3.0 - 2.0 * s)

    def joint(m: JointMotion) -> np.ndarray:
        angle = 2.0 * np.pi * np.cumsum(dt / m.cycle.at(t)) + m.phase
        return fade * (m.centre.at(t) + m.amplitude.at(t) * np.sin(angle))

    return np.column_stack([joint(motion.elbow), joint(motion.wrist)])


def threshold_sweep(blocks: int, block_rows: int) -> np.ndarray:
    """Thresholds per row, (blocks * block_rows, 4) in ``schema.ROBOT_ACTION`` order: the
    first ``blocks`` settings of the 9 x 9 sweep, each held for ``block_rows`` rows."""
    grid = np.array([(b, t) for b in SWEEP_LEVELS for t in SWEEP_LEVELS], dtype=np.int64)
    pairs = np.repeat(grid[:blocks], block_rows, axis=0)
    return np.column_stack([pairs, pairs])  # hand close/open copy biceps/triceps
