"""The numbers the paper publishes, each with where in the paper it stands.

Source: H. Osooli, C. Coco, J. Spanos, A. Majdi and R. Azadeh, "Investigating the
Generalizability of Assistive Robots Models over Various Tasks", UR 2024 (section
"Results & Discussion"). Only numbers the text states are kept here; the paper's figures
and appendix tables carry no numbers in its source.
"""

from __future__ import annotations

from dataclasses import dataclass

PAPER = (
    "Osooli, Coco, Spanos, Majdi and Azadeh, 'Investigating the Generalizability of "
    "Assistive Robots Models over Various Tasks', UR 2024"
)


@dataclass(frozen=True)
class PublishedNumbers:
    """A set of published values and the passage of the paper they come from."""

    values: dict[str, float]
    source: str


#: per algorithm, as the text states them: the mean off-diagonal R^2 (percent) of its
#: generalizability graph (Fig. 4), and its mean seconds per fit over 5 folds, six tasks
#: and three participants
_PER_ALGORITHM: dict[str, tuple[float, float]] = {
    "XGBoost": (84.93, 0.147),
    "GPR": (82.31, 0.243),
    "KNN": (76.79, 0.034),
    "LWPR": (69.31, 0.003),
    "SVR": (63.31, 0.005),
    "MLP": (55.65, 0.247),
}
ALGORITHM_SCORES = PublishedNumbers(
    values={name: score for name, (score, _) in _PER_ALGORITHM.items()},
    source=f"{PAPER}, Results & Discussion, paragraph introducing Fig. 4 (graph scores)",
)
FIT_SECONDS = PublishedNumbers(
    values={name: seconds for name, (_, seconds) in _PER_ALGORITHM.items()},
    source=f"{PAPER}, Results & Discussion, last paragraph (average training times)",
)

#: G(home) values the text states as absolute numbers (algorithm, task) -> percent
STATED_G = PublishedNumbers(
    values={"SVR/P": 16.11, "XGBoost/H": 86.90},
    source=f"{PAPER}, Results & Discussion, paragraphs on Fig. 5 (80% threshold)",
)

#: the algorithm-agnostic task order, most generalizable first (Fig. 6)
TASK_ORDER: tuple[str, ...] = ("H", "RL", "E", "P", "V", "LR")
TASK_ORDER_SOURCE = f"{PAPER}, Results & Discussion, paragraph on Fig. 6"

#: the R^2 threshold (percent) of the paper's threshold analysis
THRESHOLD = 80.0

#: the algorithms in the order the paper presents them (its sections and tables)
ALGORITHM_ORDER: tuple[str, ...] = ("LWPR", "KNN", "SVR", "XGBoost", "MLP", "GPR")

_BY_FOLDED_NAME = {name.casefold(): name for name in ALGORITHM_ORDER}


def paper_name(algorithm: str) -> str | None:
    """The paper's spelling of an algorithm name (``xgboost`` -> ``XGBoost``), or None.

    The results table may spell names as the model registry does; the comparison matches
    them to the paper's without regard to case.
    """
    return _BY_FOLDED_NAME.get(algorithm.casefold())
