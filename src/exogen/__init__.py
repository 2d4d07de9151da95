"""exogen: learn exoskeleton dynamics models and measure how they generalize across tasks.

The Python face of what the ``exogen`` command does::

    import exogen

    config = exogen.load_config("examples/paper.yaml")        # or exogen.build_config({...})
    outcome = exogen.run_study(config, exogen.RunOptions(out="runs/paper", n_jobs=2))
    outcome.results                                           # the tidy results table
    exogen.write_report(outcome.out)                          # runs/paper/report/index.html
    model = exogen.fit_model("knn", participant=1, tasks=["H", "RL"], config=config)
    model.save("knn.skops")                                   # exogen.load_model("knn.skops")

Names are imported on first use, so that ``import exogen`` (and the command line's start)
stays fast.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from exogen.version import __version__

#: module -> the public names it defines
_MODULES: dict[str, tuple[str, ...]] = {
    "exogen.config.study": ("StudyConfig", "build_config", "load_config", "load_run_options"),
    "exogen.config.run_options": ("RunOptions",),
    "exogen.experiments.study": ("run_study", "StudyOutcome"),
    "exogen.experiments.sensitivity": ("run_sensitivity",),
    "exogen.config.sensitivity": ("load_sensitivity_config",),
    "exogen.experiments.fitted": ("fit_model", "load_model", "FittedModel"),
    "exogen.experiments.applied": ("score",),
    "exogen.datasets": (
        "get_dataset",
        "dataset_names",
        "load_dataset",
        "register_dataset",
        "unregister_dataset",
    ),
    "exogen.models.registry": ("build_model", "model_names", "register_model", "unregister_model"),
    "exogen.training.registry": ("register_training_kind", "unregister_training_kind"),
    "exogen.results": ("read_results",),
    "exogen.layout": ("StudyDir",),
    "exogen.report": ("write_report",),
}
_EXPORTS = {name: module for module, names in _MODULES.items() for name in names}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str) -> Any:
    """Import a public name's module on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'exogen' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


if TYPE_CHECKING:
    from exogen.config.run_options import RunOptions
    from exogen.config.sensitivity import load_sensitivity_config
    from exogen.config.study import StudyConfig, build_config, load_config, load_run_options
    from exogen.datasets import (
        dataset_names,
        get_dataset,
        load_dataset,
        register_dataset,
        unregister_dataset,
    )
    from exogen.experiments.applied import score
    from exogen.experiments.fitted import FittedModel, fit_model, load_model
    from exogen.experiments.sensitivity import run_sensitivity
    from exogen.experiments.study import StudyOutcome, run_study
    from exogen.layout import StudyDir
    from exogen.models.registry import build_model, model_names, register_model, unregister_model
    from exogen.report import write_report
    from exogen.results import read_results
    from exogen.training.registry import register_training_kind, unregister_training_kind
