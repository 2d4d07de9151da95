"""Model files in a folder dataset, processed through the pipeline of this layer.

``exogen.data.folder`` sits below preprocessing, so it cannot run the pipeline itself:
importing this module registers ``processed_from_model_files`` as the converter folder
datasets use for files of ``format: model``. Everything that builds a study imports it
(``exogen.evaluation.plan``, the CLI); ``load_dataset`` is ``open_dataset`` with it loaded.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from exogen.data.folder import register_model_converter
from exogen.data.model_files import load_model_file
from exogen.data.registry import DatasetSource, open_dataset
from exogen.preprocess.pipeline import process_task


@register_model_converter
def processed_from_model_files(paths: Sequence[Path], task: str) -> pd.DataFrame:
    """One task's Model files (in any order) as the published Processed columns."""
    return process_task([load_model_file(path, task) for path in paths]).frame


def load_dataset(name_or_path: str | Path, **params: Any) -> DatasetSource:
    """``exogen.data.registry.open_dataset``, able to read Model files (the Python API's
    ``exogen.load_dataset``)."""
    return open_dataset(name_or_path, **params)
