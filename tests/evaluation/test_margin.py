"""The rows every sample of a study needs around it follow from its models' recipes and
its references: the history and longest horizon, and one row back wherever the last step
is read: a real one for a residual of constant velocity; for constant velocity as an
algorithm or a yardstick, unless its start is ``at_rest`` (a step of 0 at a segment's
first row)."""

from __future__ import annotations

import pytest

from exogen.config.study import build_config
from exogen.errors import ConfigError
from exogen.evaluation.resolved import resolve_study

SYNTHETIC = {"name": "synthetic", "params": {"participants": 1, "blocks": 2}}


@pytest.mark.parametrize(
    ("fields", "margin"),
    [
        ({"preset": "forecast"}, (2, 20)),
        ({"algorithms": ["ridge"]}, (0, 1)),
        ({"algorithms": ["ridge"], "references": ["zero_delta"]}, (0, 1)),
        ({"algorithms": ["ridge"], "references": ["same_step"]}, (1, 1)),
        ({"algorithms": ["same_step"], "horizons": [3]}, (1, 3)),
        ({"algorithms": ["knn"], "residual_of": "same_step"}, (1, 1)),
        ({"algorithms": ["ridge"], "residual_of": "same_step"}, (1, 1)),  # as if knn ran
        ({"algorithms": ["knn"], "residual_of": "ridge", "history": 2}, (2, 1)),
        ({"target": "backward_delta", "algorithms": ["ridge"]}, (1, 0)),
        ({"algorithms": ["same_step"], "reference_start": "at_rest"}, (0, 1)),
        ({"references": ["same_step"], "reference_start": "at_rest"}, (0, 1)),
        ({"residual_of": "same_step", "reference_start": "at_rest"}, (1, 1)),  # a real step
        ({"preset": "paper", "algorithms": ["knn", "same_step"]}, (0, 1)),  # at rest
    ],
)
def test_the_margin_is_what_the_models_and_references_read(fields, margin):
    # a case that names a preset takes its references; the others measure none, skipping
    base = {} if "preset" in fields else {"references": [], "reference_start": "skip"}
    config = build_config({"dataset": SYNTHETIC, "selection": {"kind": "all"}, **base, **fields})
    plan = resolve_study(config)
    assert (plan.margin.before, plan.margin.after) == margin


def test_an_unknown_residual_base_is_refused_when_the_study_is_resolved():
    config = build_config({"dataset": SYNTHETIC, "residual_of": "lasso"})
    with pytest.raises(ConfigError, match="field 'residual_of': unknown residual base 'lasso'"):
        resolve_study(config)


def test_constant_velocity_as_a_base_needs_a_target_of_changes():
    config = build_config(
        {"dataset": SYNTHETIC, "residual_of": "same_step", "target": "next_state"}
    )
    with pytest.raises(ConfigError, match="field 'residual_of': 'same_step' extrapolates"):
        resolve_study(config)
