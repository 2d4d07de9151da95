"""A fake registry with a Gaussian process (whose kernel is a parameter object), and the
unit keys of a study on the fakes, importable by name from another process (the keys of
one config must be the same there)."""

from __future__ import annotations

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor

from exogen.config.study import build_config
from exogen.evaluation.resolved import resolve_study
from exogen.evaluation.units import fit_units
from exogen.models.kernels import paper_kernel
from tests.evaluation.study_fakes import FakeRegistry, FakeSpec, PairsSource

SOURCE = PairsSource(n_pairs=300)
GPR = FakeSpec("gpr", "Gaussian process", {"kernel": paper_kernel()}, GaussianProcessRegressor)


class KernelRegistry(FakeRegistry):
    """The fake registry with a Gaussian process, whose kernel is a parameter object."""

    def model_names(self) -> tuple[str, ...]:
        return (*super().model_names(), "gpr")

    def get_spec(self, name: str) -> FakeSpec:
        return GPR if name == "gpr" else super().get_spec(name)


REGISTRY = KernelRegistry()


def inverse_distance(distances: np.ndarray) -> np.ndarray:
    """A module-level weight function: a unit key can name it."""
    return 1.0 / (distances + 1e-9)


def units_of(algorithms: dict) -> list:
    config = build_config({"algorithms": algorithms, "selection": {"kind": "all"}})
    return fit_units(resolve_study(config, dataset=SOURCE, registry=REGISTRY), {})


def keys_of(algorithms: dict) -> set[str]:
    return {unit.key for unit in units_of(algorithms)}
