"""exogen's own part of a streamed step (``FittedModel.step``): the history buffer, the
features and the row checks, with the model's prediction replaced by a constant, so that
what is timed is what exogen adds to a model's ``predict`` in a 20 Hz loop.

Run from the repository root: ``taskset -c 1 python benchmarks/stream_overhead.py``
(synthetic MyoPro, history 2, the rows of task E). Prints the best of 7 runs of 2000
steps, per step. With ``PYTHONPATH`` at an earlier commit's ``src`` it times that code
(whose ``Stream`` took the model's metadata instead of its recipe).
"""

from __future__ import annotations

import timeit

import numpy as np

import exogen
from exogen.data.schema import STATE
from exogen.experiments import streaming

STEPS = 2000


def main() -> None:
    config = exogen.build_config(
        {"dataset": {"name": "synthetic", "params": {"participants": 1}}, "history": 2}
    )
    model = exogen.fit_model("ridge", participant=1, tasks=["H"], config=config)
    frame = exogen.get_dataset("synthetic", participants=1).load_task(1, "E")
    rows = frame[[*STATE, *streaming.ACTIONS]].to_numpy()[:STEPS]
    constant = np.zeros((1, len(STATE)))
    fed = getattr(model, "recipe", None) or model.metadata
    stream = streaming.Stream(lambda values: constant, fed)

    def run() -> None:
        for row in rows:
            stream.step(row[: len(STATE)], row[len(STATE) :])

    best = min(timeit.repeat(run, number=1, repeat=7))
    print(f"{1e6 * best / len(rows):.1f} us per step (best of 7 runs of {len(rows)} steps)")


if __name__ == "__main__":
    main()
