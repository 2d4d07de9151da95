"""The folds of a training set of several tasks of unequal lengths, against indices built
by hand (contiguous) and against each member's own ``KFold`` (shuffled).

Every study fixture's tasks have the same length, so an offset computed from the wrong
member's length would pass them all; here the members have 7, 12 and 5 samples.
"""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.model_selection import KFold

from exogen.evaluation.folds import pooled_fold_indices

#: 7 samples in 3 contiguous folds: 3, 2, 2; 12: 4, 4, 4; 5: 2, 2, 1 (KFold's sizes)
SEVEN = [[0, 1, 2], [3, 4], [5, 6]]
TWELVE = [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11]]
FIVE = [[0, 1], [2, 3], [4]]


def shifted(folds: list[list[int]], offset: int) -> list[list[int]]:
    return [[i + offset for i in fold] for fold in folds]


@pytest.mark.parametrize(
    ("lengths", "members"),
    [
        ((7, 12), [SEVEN, shifted(TWELVE, 7)]),
        ((12, 7), [TWELVE, shifted(SEVEN, 12)]),
        ((7, 12, 5), [SEVEN, shifted(TWELVE, 7), shifted(FIVE, 19)]),
    ],
)
def test_contiguous_folds_of_unequal_members_are_each_members_own_blocks(lengths, members):
    folds = pooled_fold_indices(list(lengths), 3)
    everything = set(range(sum(lengths)))
    assert len(folds) == 3
    for k, (train, test) in enumerate(folds):
        expected = [i for member in members for i in member[k]]
        assert test.tolist() == expected
        assert sorted(train.tolist()) == sorted(everything - set(expected))


def test_shuffled_folds_of_unequal_members_are_each_members_own_kfold():
    lengths, seed = [7, 12, 5], 3
    starts = [0, 7, 19]
    own = [list(KFold(3, shuffle=True, random_state=seed).split(np.zeros((n, 1)))) for n in lengths]
    for k, (train, test) in enumerate(pooled_fold_indices(lengths, 3, "shuffled", seed)):
        expected_test = [i + s for folds, s in zip(own, starts, strict=True) for i in folds[k][1]]
        expected_train = [i + s for folds, s in zip(own, starts, strict=True) for i in folds[k][0]]
        assert test.tolist() == expected_test
        assert train.tolist() == expected_train


def test_every_sample_is_held_out_exactly_once_and_never_across_a_member_boundary():
    lengths = [7, 12, 5]
    member_of = np.repeat(np.arange(3), lengths)
    held_out = np.concatenate([test for _, test in pooled_fold_indices(lengths, 3)])
    assert sorted(held_out.tolist()) == list(range(24))
    for _, test in pooled_fold_indices(lengths, 3):
        # each member contributes one contiguous block to a contiguous fold
        for member in range(3):
            block = test[member_of[test] == member]
            assert (np.diff(block) == 1).all()


def test_whole_is_one_fold_that_trains_on_every_sample_and_holds_none_out():
    ((train, test),) = pooled_fold_indices([7, 12, 5], 5, "whole")
    assert train.tolist() == list(range(24)) and test.size == 0
