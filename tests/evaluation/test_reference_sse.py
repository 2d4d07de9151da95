"""The squared error of the naive references, as a study and ``exogen.score`` measure
skill against it, computed here by hand."""

from __future__ import annotations

import numpy as np
import pytest

from exogen.errors import ExogenError
from exogen.evaluation.metrics import reference_sse


def test_the_references_errors_are_the_hand_sums():
    rng = np.random.default_rng(1)
    truth, last = rng.normal(size=(40, 3)), rng.normal(size=(40, 3))
    sums = reference_sse(["zero_delta", "same_step"], truth, last, horizon=4)
    np.testing.assert_array_equal(sums["zero_delta"], (truth**2).sum(axis=0))
    np.testing.assert_allclose(sums["same_step"], ((truth - 4 * last) ** 2).sum(axis=0))


def test_persistence_needs_no_last_step_and_constant_velocity_does():
    truth = np.ones((5, 2))
    assert reference_sse(["zero_delta"], truth, None, horizon=1) == {"zero_delta": [5.0, 5.0]}
    with pytest.raises(ExogenError, match="'same_step' needs the last step"):
        reference_sse(["same_step"], truth, None, horizon=1)
