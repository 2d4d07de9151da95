"""Skill on the task a model never saw, task by task: the cells behind the unseen-task
headline, for the report's first figure.

A *cell* is one participant's skill against constant velocity on one held-out task at
one horizon and prediction kind, for one model. Two sources give them:

- a study whose training sets pool several tasks (``leave_one_task_out``): the fold mean
  of each algorithm's skill on the task its training set left out (``study_cells``);
- a choice made without the held-out task (``exogen choose``, or the main job's answer in
  ``OUT/unseen``): the chosen candidate's and the baseline's score on each held-out task
  (``choice_cells``).

``per_task`` then gives, per model, horizon, prediction and task, the median over the
participants and their range, which the figure draws beside the overall median.
"""

from __future__ import annotations

import pandas as pd

from exogen.analysis.forecast import is_learned, skill_cells

CELL_COLUMNS = ["model", "participant", "task", "horizon", "prediction", "skill"]
#: the model name of the candidates chosen per held-out task
CHOSEN = "chosen without the task"


def study_cells(results: pd.DataFrame, reference: str = "same_step") -> pd.DataFrame:
    """The unseen cells of the learned models trained on several tasks of the scored
    participant (no shots), against ``reference``; no rows without them."""
    cells = skill_cells(results, reference)
    if cells.empty:
        return pd.DataFrame(columns=CELL_COLUMNS)
    pooled = cells["n_train_tasks"] > 1
    own = ~cells["other_participants"].astype(bool)
    keep = cells["unseen"].astype(bool) & pooled & own & (cells["shots"] == 0)
    keep &= cells["algorithm"].map(is_learned).astype(bool)
    chosen = cells[keep].rename(columns={"algorithm": "model", "test_task": "task"})
    return chosen.rename(columns={"value": "skill"})[CELL_COLUMNS].reset_index(drop=True)


def choice_cells(choice: pd.DataFrame, baseline: str) -> pd.DataFrame:
    """The chosen candidates' and ``baseline``'s score on every held-out task of a choice
    table (``exogen.analysis.choice.training_domain_choice``)."""
    renamed = choice.rename(columns={"held_out": "task", "score": "skill"})
    chosen = renamed[renamed["chosen"].astype(bool)].assign(model=CHOSEN)
    base = renamed[renamed["candidate"] == baseline].assign(model=baseline)
    return pd.concat([chosen, base], ignore_index=True)[CELL_COLUMNS]


def per_task(cells: pd.DataFrame) -> pd.DataFrame:
    """Per model, horizon, prediction and task: the median skill over the participants,
    its lowest and highest, and how many participants."""
    keys = ["model", "horizon", "prediction", "task"]
    grouped = cells.groupby(keys, sort=False)["skill"]
    return grouped.agg(median="median", low="min", high="max", participants="count").reset_index()
