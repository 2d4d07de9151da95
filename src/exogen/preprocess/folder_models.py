"""Model files in a folder dataset, processed through the pipeline of this layer.

``exogen.data.folder`` sits below preprocessing, so it cannot run the pipeline itself:
``folder_dataset``, the built-in ``folder`` dataset of ``exogen.datasets``, gives it
``processed_from_model_files``. Its home is here so that the code of a folder dataset's
units (``exogen.store.identity``: the modules a dataset's factory imports) holds the
pipeline and the filter's defaults (``exogen.kalman_params``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from exogen.data.folder import FolderDataset
from exogen.data.model_files import load_model_file
from exogen.preprocess.pipeline import process_task


def processed_from_model_files(paths: Sequence[Path], task: str) -> pd.DataFrame:
    """One task's Model files (in any order) as the published Processed columns."""
    return process_task([load_model_file(path, task) for path in paths]).frame


def folder_dataset(path: str) -> FolderDataset:
    """The folder dataset at ``path`` (the ``dataset.params.path`` of a config), its Model
    files read through the pipeline."""
    return FolderDataset(path, model_converter=processed_from_model_files)
