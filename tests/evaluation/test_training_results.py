"""The results-table contract of training sets: old tables read as one-task training."""

from __future__ import annotations

import pandas as pd

from exogen.results import (
    RESULT_COLUMNS,
    TRAINING_COLUMNS,
    headline_rows,
    one_task_rows,
    validate_results,
)

OLD_COLUMNS = ["participant", "algorithm", "home_task", "fold", "test_task", "output", "metric"]


def old_table() -> pd.DataFrame:
    """A table as exogen wrote it before horizons and training sets existed."""
    rows = [
        (2, "knn", "H", 0, "V", "all", "r2", 10.0),
        (3, "knn", "LR", 1, "LR", "all", "r2", 20.0),
    ]
    return pd.DataFrame(rows, columns=[*OLD_COLUMNS, "value"])


def test_old_table_reads_as_one_task_training():
    table = validate_results(old_table())
    assert tuple(table.columns) == RESULT_COLUMNS
    assert list(table["train_tasks"]) == ["H", "LR"]
    assert list(table["train_participants"]) == ["2", "3"]
    assert list(table["shots"]) == [0, 0]
    assert list(table["horizon"]) == [1, 1]


def test_pooled_rows_keep_their_training_set():
    table = old_table().assign(train_tasks="H+RL", home_task="H+RL", train_participants="1+2")
    typed = validate_results(table)
    assert list(typed["train_tasks"]) == ["H+RL", "H+RL"]
    assert list(typed["train_participants"]) == ["1+2", "1+2"]


def test_headline_rows_leave_out_few_shot_and_adapted_rows():
    table = validate_results(old_table())
    more = table.assign(shots=50, value=-1.0)
    adapted = table.assign(prediction="adapted", value=-2.0)
    headline = headline_rows(pd.concat([table, more, adapted], ignore_index=True))
    assert list(headline["value"]) == [10.0, 20.0]
    assert set(TRAINING_COLUMNS) <= set(RESULT_COLUMNS)


def test_one_task_rows_are_the_participants_own_single_tasks_without_shots():
    table = validate_results(old_table())
    pooled = table.assign(train_tasks="H+V", home_task="H+V", value=1.0)
    other = table.assign(train_participants="1", value=2.0)  # participants 2 and 3 scored
    shots = table.assign(shots=50, value=3.0)
    mixed = pd.concat([table, pooled, other, shots], ignore_index=True)
    assert list(one_task_rows(mixed)["value"]) == [10.0, 20.0]
    assert one_task_rows(old_table()).equals(old_table())
