"""A user's own recordings as a dataset: a folder of CSV files (docs/datasets.md)."""

from exogen.data.folder.dataset import NAME, FolderDataset, ModelConverter

__all__ = ["NAME", "FolderDataset", "ModelConverter"]
