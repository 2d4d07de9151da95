"""``synthetic``: a simulated MyoPro with a wearer in it, generated from a seed in seconds.

It has the shape of the PeARL recordings (3 participants x 6 tasks, the 9 x 9 threshold
sweep in blocks of 196 rows at 20 Hz, the published Processed columns, passed through
``canonical_from_processed``) and known dynamics: ``true_dynamics`` is the expected
one-step forward delta of the logged state given the 12 logged inputs, so that the R^2 it
reaches on a task is the ceiling of every model on that task. The simulation is in
``model``, the tasks and the sweep in ``tasks``, the dataset that lays them out in
``dataset``; ``docs/synthetic.md`` describes them. It needs no network and stores nothing
but this code. Importing the package registers the dataset.
"""

from __future__ import annotations

from exogen.data.synthetic.dataset import (
    BLOCK_ROWS,
    GENERATOR_VERSION,
    NAME,
    Dynamics,
    SyntheticDataset,
    delta_noise,
    true_dynamics,
)

__all__ = [
    "BLOCK_ROWS",
    "GENERATOR_VERSION",
    "NAME",
    "Dynamics",
    "SyntheticDataset",
    "delta_noise",
    "true_dynamics",
]
