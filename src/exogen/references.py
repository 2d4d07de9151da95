"""The naive references: what a learned model must beat to be worth having.

Each predicts the change of the outputs ``horizon`` steps ahead from the last step of
each output, ``x[t] - x[t-1]`` (``Samples.last_step``), and nothing else:

- ``Persistence`` (``zero_delta``): nothing changes, ``x[t+h] - x[t] = 0``;
- ``ConstantVelocity`` (``same_step``): the last step repeats,
  ``x[t+h] - x[t] = h * (x[t] - x[t-1])``.

This is their one implementation: a study's skill (``exogen.evaluation.work``), a fitted
model's score (``exogen.score``), the references run as algorithms
(``exogen.models.references``) and the residual models built on them
(``exogen.models.residual``) all call ``predict``. A leaf module because the results
table's metric names (``skill_vs_<name>``), the config's ``references`` and the layers
that compute them all need the names.

A new reference is one subclass of ``NaiveReference`` added to ``REFERENCES``
(docs/architecture.md, "A naive reference").
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from exogen.errors import UnknownNameError


class OnePerClass:
    """An object of which a class needs one: equal to any other of its class (a copy
    sent to a worker or read back from a file included), and shown by its class."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self)

    def __hash__(self) -> int:
        return hash(type(self).__qualname__)


class NaiveReference(OnePerClass):
    """A prediction of the change ``horizon`` steps ahead from the last step alone."""

    #: how configs, results and messages name it
    name: ClassVar[str]
    #: what it is, in a word or two (the report: "persistence (zero_delta)")
    label: ClassVar[str]
    #: what it assumes, in words (``exogen models``)
    summary: ClassVar[str]
    #: whether ``predict`` reads the last step's values (a sample needs a predecessor)
    needs_last_step: ClassVar[bool]

    def predict(self, last_step: np.ndarray, horizon: int) -> np.ndarray:
        """The predicted change of each output (one row per row of ``last_step``, the
        last step of each output; a reference that does not read it takes its shape)."""
        raise NotImplementedError


class Persistence(NaiveReference):
    """Nothing changes: ``x[t+h] = x[t]``."""

    name = "zero_delta"
    label = "persistence"
    summary = "persistence, the state does not change (x[t+h] = x[t])"
    needs_last_step = False

    def predict(self, last_step: np.ndarray, horizon: int) -> np.ndarray:
        return np.zeros_like(np.asarray(last_step, dtype=np.float64))


class ConstantVelocity(NaiveReference):
    """The last step repeats: ``x[t+h] - x[t] = h * (x[t] - x[t-1])``."""

    name = "same_step"
    label = "constant velocity"
    summary = "constant velocity, x[t+h] - x[t] = h * (x[t] - x[t-1])"
    needs_last_step = True

    def predict(self, last_step: np.ndarray, horizon: int) -> np.ndarray:
        return horizon * np.asarray(last_step, dtype=np.float64)


#: every naive reference by name, in the order results and messages list them
REFERENCES: dict[str, NaiveReference] = {
    reference.name: reference for reference in (Persistence(), ConstantVelocity())
}
REFERENCE_NAMES: tuple[str, ...] = tuple(REFERENCES)


def reference_named(name: str) -> NaiveReference:
    """The naive reference ``name``; ``UnknownNameError`` lists the valid ones."""
    try:
        return REFERENCES[name]
    except KeyError:
        raise UnknownNameError("reference", name, REFERENCE_NAMES) from None
