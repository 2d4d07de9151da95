"""Model files in a folder dataset, processed through the pipeline of this layer.

``exogen.data.folder`` sits below preprocessing, so it cannot run the pipeline itself:
``exogen.datasets`` gives ``processed_from_model_files`` to every folder dataset it opens.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from exogen.data.model_files import load_model_file
from exogen.preprocess.pipeline import process_task


def processed_from_model_files(paths: Sequence[Path], task: str) -> pd.DataFrame:
    """One task's Model files (in any order) as the published Processed columns."""
    return process_task([load_model_file(path, task) for path in paths]).frame
