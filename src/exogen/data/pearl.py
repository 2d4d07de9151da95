"""The PeARL MyoPro 2023 recordings: where they are published, how they are fetched and
verified, and which file holds which participant and task.

Files come from the authors' public repository at a pinned commit, through pooch into a
per-user cache, each checked against its sha256. ``EXOGEN_DATA_DIR`` short-circuits the
download: when it names a directory holding ``pearl-myopro-2023/``, those files are used
after their checksums are verified.
"""

from __future__ import annotations

import hashlib
import os
from functools import cache
from pathlib import Path
from typing import Any

import pandas as pd

from exogen.data.pearl_files import FILES
from exogen.data.processed import load_processed
from exogen.data.schema import TASK_CODES, task
from exogen.errors import DataError, ExogenError

NAME = "pearl-myopro-2023"
REPOSITORY = "cjcocokrisp/m3x"
COMMIT = "51d60ecb3619dd6a3c632a3367d6dae2db5fea60"
SOURCE_FOLDER = "datasets/data_Hamid_dec_2023"
BASE_URL = f"https://raw.githubusercontent.com/{REPOSITORY}/{COMMIT}/{SOURCE_FOLDER}/"
PARTICIPANTS: tuple[int, ...] = (1, 2, 3)

#: environment variables a user (or CI) can set
DATA_DIR_ENV = "EXOGEN_DATA_DIR"  # a directory holding the dataset folder: no download
CACHE_DIR_ENV = "EXOGEN_CACHE_DIR"  # where downloads are cached (default: per-user cache)
BASE_URL_ENV = "EXOGEN_PEARL_BASE_URL"  # a mirror of the upstream folder (tests use one)

CHECKSUMS: dict[str, str] = {path: sha for path, _size, sha in FILES}

CITATION = (
    'H. Osooli, C. Coco, J. Spanos, A. Majdi and R. Azadeh, "Investigating the '
    'Generalizability of Assistive Robots Models over Various Tasks", 21st International '
    "Conference on Ubiquitous Robots (UR), 2024."
)
DATA_CITATION = (
    f"PeARL MyoPro recordings, December 2023: https://github.com/{REPOSITORY}, folder "
    f"{SOURCE_FOLDER}, commit {COMMIT}."
)


class DownloadError(ExogenError):
    """The dataset could not be downloaded (typically: no network)."""


def processed_path(participant: int, task_code: str) -> str:
    """Dataset-relative path of the Processed file of one participant and task."""
    task(task_code)  # validates the code
    return f"participant{participant}/Processed_data_{task_code}.csv"


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for chunk in iter(lambda: handle.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


@cache
def _verified(path: Path, size: int, mtime_ns: int, expected: str) -> None:
    # Cached on (path, size, mtime) so that a file is hashed once per process, and again
    # if it changes on disk.
    actual = sha256_of(path)
    if actual != expected:
        raise DataError(
            f"checksum mismatch: sha256 {actual}, expected {expected}; the file is corrupt "
            "or not the published version",
            file=path,
        )


def verify_file(path: Path, relative: str) -> Path:
    """Raise a ``DataError`` naming ``path`` unless its sha256 is the registered one."""
    try:
        expected = CHECKSUMS[relative]
    except KeyError:
        raise DataError(f"not a file of {NAME}", file=relative) from None
    if not path.is_file():
        raise DataError(f"missing from {path.parent}", file=path)
    stat = path.stat()
    _verified(path.resolve(), stat.st_size, stat.st_mtime_ns, expected)
    return path


def cache_dir() -> Path:
    import pooch

    override = os.environ.get(CACHE_DIR_ENV)
    return Path(override) if override else Path(pooch.os_cache("exogen")) / NAME


def _local_root() -> Path | None:
    data_dir = os.environ.get(DATA_DIR_ENV)
    if not data_dir:
        return None
    root = Path(data_dir) / NAME
    if not root.is_dir():
        raise DataError(f"{DATA_DIR_ENV}={data_dir} does not hold a {NAME}/ folder", file=root)
    return root


def _fetcher() -> Any:
    import pooch

    return pooch.create(
        path=cache_dir(),
        base_url=os.environ.get(BASE_URL_ENV, BASE_URL),
        registry={path: f"sha256:{sha}" for path, sha in CHECKSUMS.items()},
        retry_if_failed=1,
    )


def fetch_file(relative: str) -> Path:
    """Local, verified path of one dataset file: from ``EXOGEN_DATA_DIR`` or downloaded."""
    root = _local_root()
    if root is not None:
        return verify_file(root / relative, relative)
    if relative not in CHECKSUMS:
        raise DataError(f"not a file of {NAME}", file=relative)
    cache = cache_dir()
    existed = {folder for folder in (cache, *cache.parents) if folder.is_dir()}
    try:
        path = Path(_fetcher().fetch(relative, progressbar=False))
    except ValueError as exc:  # pooch: hash mismatch after download
        _remove_empty_folders(cache, existed)
        raise DataError(f"downloaded file failed its checksum: {exc}", file=relative) from None
    except Exception as exc:  # network failures come in many types (requests, OSError)
        _remove_empty_folders(cache, existed)
        raise DownloadError(
            f"could not download {relative} of {NAME} ({type(exc).__name__}: {exc}). "
            f"Offline? Use `--dataset synthetic`, or set {DATA_DIR_ENV} to a directory "
            f"holding a copy of {NAME}/."
        ) from None
    return path


def _remove_empty_folders(cache: Path, existed: set[Path]) -> None:
    """After a failed download: the folders pooch created for it and left empty (the
    cache, a participant's folder), so that nothing of a failed fetch is left behind."""
    if not cache.is_dir():
        return
    for folder in sorted((p for p in cache.rglob("*") if p.is_dir()), reverse=True):
        if not any(folder.iterdir()):
            folder.rmdir()
    for folder in (cache, *cache.parents):
        if folder in existed or any(folder.iterdir()):
            break
        folder.rmdir()


def fetch_all(relatives: list[str] | None = None) -> list[Path]:
    """Fetch (or verify locally) every listed file; all registered files by default."""
    return [fetch_file(relative) for relative in (relatives or list(CHECKSUMS))]


class PearlDataset:
    """The PeARL MyoPro 2023 Processed files: 3 participants x 6 tasks."""

    name = NAME

    def participants(self) -> tuple[int, ...]:
        return PARTICIPANTS

    def tasks(self) -> tuple[str, ...]:
        return TASK_CODES

    def load_task(self, participant: int, task: str) -> pd.DataFrame:
        if participant not in PARTICIPANTS:
            raise DataError(
                f"participant {participant} is not in {NAME}; valid: {list(PARTICIPANTS)}"
            )
        relative = processed_path(participant, task)
        return load_processed(fetch_file(relative), participant=participant, task=task)

    def provenance(self) -> dict[str, Any]:
        files = {
            processed_path(p, t): CHECKSUMS[processed_path(p, t)]
            for p in PARTICIPANTS
            for t in TASK_CODES
        }
        return {"dataset": NAME, "source": BASE_URL, "sha256": files}


def pearl_dataset() -> PearlDataset:
    return PearlDataset()
