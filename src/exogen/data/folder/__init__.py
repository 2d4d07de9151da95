"""A user's own recordings as a dataset: a folder of CSV files (docs/datasets.md)."""

from exogen.data.folder.dataset import (
    MODEL_CONVERTERS,
    NAME,
    FolderDataset,
    ModelConverter,
    register_model_converter,
)
from exogen.data.registry import register_dataset


@register_dataset(NAME)
def folder_dataset(path: str) -> FolderDataset:
    """The folder dataset at ``path`` (the ``dataset.params.path`` of a config)."""
    return FolderDataset(path)


__all__ = [
    "MODEL_CONVERTERS",
    "NAME",
    "FolderDataset",
    "ModelConverter",
    "folder_dataset",
    "register_model_converter",
]
