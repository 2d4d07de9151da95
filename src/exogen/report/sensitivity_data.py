"""The output of ``exogen sensitivity`` in a study folder (``DIR/sensitivity/``), read
once for the report's sensitivity section.

Every file is named by ``exogen.layout.SensitivityDir``, the same names the grid writes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from exogen.config.identity import check_derived
from exogen.layout import StudyDir
from exogen.parquet import read_parquet
from exogen.report.labels import label


@dataclass(frozen=True)
class SensitivityOutputs:
    """The tables ``exogen sensitivity`` wrote under ``DIR/sensitivity``."""

    table: pd.DataFrame
    variants: pd.DataFrame
    effects: pd.DataFrame
    output_r2: pd.DataFrame
    shift: pd.DataFrame
    correlation: pd.DataFrame
    record: dict[str, Any]

    @property
    def default(self) -> pd.Series:
        """The default variant's row of the variants table (the study itself)."""
        return self.variants[self.variants["default"]].iloc[0]


def load_sensitivity(study_dir: Path) -> SensitivityOutputs | None:
    """The sensitivity outputs of a study directory, or None if it has none (or the run
    is not complete: its record file is written last)."""
    folder = StudyDir(study_dir).sensitivity
    record = folder.read_record()
    if record is None:
        return None
    default = [v for v in record.get("variants", []) if isinstance(v, dict) and v.get("default")]
    if default:
        check_derived(StudyDir(study_dir), folder.record, default[0].get("study_id"))
    return SensitivityOutputs(
        table=read_parquet(folder.table),
        variants=pd.read_csv(folder.variants_csv),
        effects=pd.read_csv(folder.effects_csv),
        output_r2=pd.read_csv(folder.output_summary_csv),
        shift=read_parquet(folder.shift),
        correlation=pd.read_csv(folder.correlation_csv),
        record=record,
    )


def score_matrix(table: pd.DataFrame, column: str) -> pd.DataFrame:
    """Variant (rows, table order) x algorithm (columns, paper spelling) of one score."""
    wide = table.pivot(index="variant", columns="algorithm", values=column)
    wide = wide.reindex(index=pd.unique(table["variant"]), columns=pd.unique(table["algorithm"]))
    return wide.rename(columns=label)
