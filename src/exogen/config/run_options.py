"""How a study runs and where it writes (``RunOptions``): workers, backend, output
folder, unit store, CSV copy.

None of it is in a unit key: changing a run option never changes a number. One config
file holds these fields beside the study config's; ``exogen.config.study`` splits the two
(``build_run_options``, ``load_run_options``) and so imports this module, which reads of a
study config only its preset (``HasPreset``: the default output folder's name).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal, Protocol

from pydantic import Field, field_validator

from exogen.strict import Strict


class HasPreset(Protocol):
    """What the run options read of a study config (``StudyConfig``): its preset, the
    name of the default output folder."""

    @property
    def preset(self) -> str: ...


class RunOptions(Strict):
    """How a study runs and where it writes; none of it is in a unit key.

    Examples
    --------
    >>> import exogen
    >>> options = exogen.RunOptions(out="runs/quick", n_jobs=2)
    >>> options.backend, str(options.unit_store_dir(exogen.build_config({})))
    ('joblib', 'runs/quick/units')
    """

    n_jobs: int = Field(-1, strict=True)
    #: joblib (loky's local worker processes) or a dask cluster; ``processes``, the own
    #: pool of earlier versions, reads as joblib
    backend: Literal["joblib", "dask"] = "joblib"
    dask_address: str | None = None
    out: Path | None = None
    unit_store: Path | None = None
    csv: bool = False
    #: replace a finished study of another config in ``out`` (its tables and report)
    force: bool = False

    @field_validator("out", "unit_store", mode="before")
    @classmethod
    def _named(cls, value: Any) -> Any:
        # Path("") is Path("."): an empty name would quietly write into the working folder
        if isinstance(value, str | Path) and str(value).strip() == "":
            raise ValueError("an empty path; name a folder")
        return value

    @field_validator("backend", mode="before")
    @classmethod
    def _former_pool(cls, value: Any) -> Any:
        return "joblib" if value == "processes" else value

    @field_validator("n_jobs")
    @classmethod
    def _jobs(cls, value: int) -> int:
        if value == 0 or value < -1:
            raise ValueError("n_jobs is a positive number of workers, or -1 for every CPU")
        return value

    def output_dir(self, config: HasPreset) -> Path:
        """``out``, or ``runs/<preset>``."""
        return self.out if self.out is not None else Path("runs") / config.preset

    def unit_store_dir(self, config: HasPreset) -> Path:
        """``unit_store``, or the study folder's ``units``."""
        if self.unit_store is not None:
            return self.unit_store
        return self.output_dir(config) / "units"


RUN_FIELDS: tuple[str, ...] = tuple(RunOptions.model_fields)
