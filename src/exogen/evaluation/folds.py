"""How a home task is cut into cross-validation folds.

``contiguous`` (default) is scikit-learn's ``KFold(n, shuffle=False)``: blocks in time
order, so a held-out fold is not surrounded by its own 20 Hz neighbours in the training
set. ``shuffled`` is ``KFold(n, shuffle=True, random_state=seed)``, offered for
comparison: it leaks neighbouring samples into the test fold.
"""

from __future__ import annotations

import numpy as np
from sklearn.model_selection import KFold

from exogen.errors import ConfigError


def fold_indices(
    n_samples: int, n_folds: int, mode: str = "contiguous", seed: int = 0
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``(train, test)`` index arrays of each fold, in fold order."""
    if mode not in ("contiguous", "shuffled"):
        raise ConfigError(f"field 'folds': unknown fold mode {mode!r}; valid: contiguous, shuffled")
    if n_samples < n_folds:
        raise ConfigError(
            f"field 'n_folds': {n_folds} folds need at least {n_folds} samples, got {n_samples}"
        )
    shuffled = mode == "shuffled"
    splitter = KFold(n_folds, shuffle=shuffled, random_state=seed if shuffled else None)
    return list(splitter.split(np.zeros((n_samples, 1))))
