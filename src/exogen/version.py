"""exogen's version, and the one list of the packages whose versions exogen records.

A leaf module, so that every layer can name the version without importing the package
root. ``PACKAGES`` is what a study's provenance and a model file record; of them,
``NUMBER_LIBRARIES`` decide a unit's numbers, so their versions are in every unit key
(``exogen.store.identity``).
"""

from __future__ import annotations

from collections.abc import Sequence

__version__ = "0.1.0"

#: every package whose version a study's provenance or a model file records
PACKAGES: tuple[str, ...] = (
    "exogen",
    "numpy",
    "scipy",
    "pandas",
    "fastparquet",
    "scikit-learn",
    "xgboost",
    "numba",
    "joblib",
    "threadpoolctl",
    "pydantic",
    "skops",
)
#: the packages of ``PACKAGES`` that decide a unit's numbers
NUMBER_LIBRARIES: tuple[str, ...] = ("numpy", "scipy", "scikit-learn", "xgboost", "numba", "pandas")
#: packages published under more than one distribution name (the CPU-only xgboost wheel)
ALIASES: dict[str, tuple[str, ...]] = {"xgboost": ("xgboost", "xgboost-cpu")}


def package_versions(names: Sequence[str] = PACKAGES) -> dict[str, str]:
    """The installed version of each package (``"not installed"`` if absent; exogen's
    own from this module when it runs from a source tree without metadata)."""
    return {name: _installed_version(name) for name in names}


def _installed_version(name: str) -> str:
    from importlib import metadata  # 0.07 s: only when versions are recorded

    for distribution in ALIASES.get(name, (name,)):
        try:
            return metadata.version(distribution)
        except metadata.PackageNotFoundError:
            continue
    return __version__ if name == "exogen" else "not installed"
