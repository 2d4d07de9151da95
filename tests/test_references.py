"""The naive references predict what they say, and every place that names them takes the
names from ``exogen.references`` (so a new reference is one class there)."""

from __future__ import annotations

import typing
from pathlib import Path

import numpy as np
import pytest

from exogen import references
from exogen.analysis import forecast
from exogen.config.study import StudyConfig
from exogen.errors import UnknownNameError
from exogen.models.registry import MODELS
from exogen.references import ConstantVelocity, Persistence, reference_named
from exogen.results import METRICS, REFERENCES


@pytest.mark.parametrize("horizon", [1, 5, 20])
def test_constant_velocity_continues_a_constant_velocity_signal(horizon):
    # x[t] = 3 + 0.4 t: the change h steps ahead is 0.4 h, the last step 0.4
    last_step = np.full((7, 2), 0.4)
    np.testing.assert_allclose(ConstantVelocity().predict(last_step, horizon), 0.4 * horizon)


def test_persistence_predicts_no_change_of_the_last_steps_shape():
    predicted = Persistence().predict(np.full((3, 4), np.nan), horizon=9)
    np.testing.assert_array_equal(predicted, np.zeros((3, 4)))


def test_only_constant_velocity_reads_the_last_step():
    assert ConstantVelocity.needs_last_step and not Persistence.needs_last_step


def test_an_unknown_reference_lists_the_valid_ones():
    with pytest.raises(UnknownNameError, match="unknown reference 'mean'; valid: zero_delta"):
        reference_named("mean")


def test_every_list_of_references_is_the_modules():
    names = set(references.REFERENCE_NAMES)
    assert set(REFERENCES) == names
    assert {f"skill_vs_{name}" for name in names} <= set(METRICS)
    assert set(forecast.REFERENCES) == names == set(forecast.REFERENCE_NAMES)
    (accepted,) = typing.get_args(StudyConfig.model_fields["references"].annotation)
    assert set(typing.get_args(accepted)) == names
    # the references run as algorithms predict with the same objects
    for name in names:
        assert MODELS[name].factory.reference == references.REFERENCES[name]


class DampedVelocity(references.NaiveReference):
    """The example of docs/architecture.md ("A naive reference"), defined here."""

    name = "damped_velocity"
    label = "damped velocity"
    summary = "damped velocity, each step half the one before"
    needs_last_step = True

    def predict(self, last_step: np.ndarray, horizon: int) -> np.ndarray:
        return (1.0 - 0.5**horizon) * np.asarray(last_step, dtype=np.float64)


def test_the_documented_reference_is_what_its_diff_says():
    # after a last step of 1, steps of 0.5, 0.25, 0.125: 0.875 in 3 steps
    np.testing.assert_allclose(DampedVelocity().predict(np.ones((2, 4)), 3), 0.875)
    doc = (Path(__file__).parents[1] / "docs" / "architecture.md").read_text()
    assert "return (1.0 - 0.5**horizon) * np.asarray(last_step, dtype=np.float64)" in doc
