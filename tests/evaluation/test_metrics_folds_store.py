"""Scores from sufficient statistics, fold assignment, and the unit store."""

from __future__ import annotations

import json

import numpy as np
import pytest
from sklearn.linear_model import Ridge
from sklearn.metrics import mean_absolute_error, r2_score, root_mean_squared_error
from sklearn.model_selection import KFold

from exogen.errors import ConfigError
from exogen.evaluation.folds import fold_indices
from exogen.evaluation.metrics import ErrorStats
from exogen.store.unit_store import UnitStore, canonical, identity_key, unit_key


@pytest.fixture
def predictions() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(3)
    truth = rng.normal(size=(60, 3)) * np.array([1.0, 10.0, 0.1])
    predicted = truth + rng.normal(size=(60, 3)) * np.array([0.3, 12.0, 0.01])
    return truth, predicted


def test_scores_match_scikit_learn(predictions):
    truth, predicted = predictions
    stats = ErrorStats.from_dict(json.loads(json.dumps(ErrorStats.of(truth, predicted).to_dict())))
    np.testing.assert_allclose(
        stats.r2(), 100 * r2_score(truth, predicted, multioutput="raw_values"), rtol=1e-12
    )
    assert stats.r2_average("uniform") == pytest.approx(100 * r2_score(truth, predicted))
    assert stats.r2_average("variance_weighted") == pytest.approx(
        100 * r2_score(truth, predicted, multioutput="variance_weighted")
    )
    np.testing.assert_allclose(
        stats.rmse(), root_mean_squared_error(truth, predicted, multioutput="raw_values")
    )
    np.testing.assert_allclose(
        stats.mae(), mean_absolute_error(truth, predicted, multioutput="raw_values")
    )


def test_negative_r2_is_kept_and_constant_outputs_score_like_scikit_learn():
    truth = np.array([[1.0, 5.0], [2.0, 5.0], [3.0, 5.0]])
    predicted = np.array([[3.0, 5.0], [1.0, 5.0], [2.0, 6.0]])  # worse than the mean
    stats = ErrorStats.of(truth, predicted)
    expected = 100 * r2_score(truth, predicted, multioutput="raw_values")
    assert expected[0] == pytest.approx(-200.0)  # (1 - 6/2) * 100: not clipped
    np.testing.assert_allclose(stats.r2(), expected)
    assert stats.r2()[1] == 0.0  # constant truth, imperfect prediction
    assert ErrorStats.of(truth, truth).r2()[1] == 100.0


def test_contiguous_folds_are_kfold_without_shuffling():
    folds = fold_indices(23, 5, "contiguous")
    expected = list(KFold(5, shuffle=False).split(np.zeros((23, 1))))
    for (train, test), (train_ref, test_ref) in zip(folds, expected, strict=True):
        np.testing.assert_array_equal(test, test_ref)
        np.testing.assert_array_equal(train, train_ref)
        assert np.all(np.diff(test) == 1)  # a block in time


def test_shuffled_folds_partition_the_samples_by_seed():
    folds = fold_indices(40, 5, "shuffled", seed=7)
    tests = np.concatenate([test for _, test in folds])
    np.testing.assert_array_equal(np.sort(tests), np.arange(40))
    assert any(np.any(np.diff(test) > 1) for _, test in folds)
    again = fold_indices(40, 5, "shuffled", seed=7)
    other = fold_indices(40, 5, "shuffled", seed=8)
    assert all(np.array_equal(a[1], b[1]) for a, b in zip(folds, again, strict=True))
    assert not all(np.array_equal(a[1], b[1]) for a, b in zip(folds, other, strict=True))


def test_fold_errors_name_the_field():
    with pytest.raises(ConfigError, match=r"'folds'.*contiguous, shuffled"):
        fold_indices(10, 5, "random")
    with pytest.raises(ConfigError, match="'n_folds'"):
        fold_indices(3, 5)


def test_unit_key_depends_on_content_not_on_order_or_tuple_type():
    a = {"algorithm": "knn", "params": {"k": 5, "layers": (100,)}, "fold": 0}
    b = {"fold": 0, "params": {"layers": [100], "k": 5}, "algorithm": "knn"}
    assert unit_key(a) == unit_key(b)
    assert unit_key(a) != unit_key({**a, "fold": 1})
    assert canonical({"x": np.float64(0.5), "y": np.int64(3)}) == {"x": 0.5, "y": 3}


def module_function(x: float) -> float:
    return x


def test_canonical_describes_numbers_estimators_and_functions_exactly():
    values = {"f32": np.float32(0.1), "flag": np.bool_(True), "array": np.array([[1, 2]])}
    assert canonical(values) == {"array": [[1, 2]], "f32": 0.10000000149011612, "flag": True}
    assert json.loads(json.dumps(canonical(np.float32(0.1)))) == float(np.float32(0.1))
    assert canonical(Ridge(alpha=0.1)) == {
        "class": "sklearn.linear_model._ridge.Ridge",
        "params": Ridge(alpha=0.1).get_params(deep=False),
    }
    assert canonical([module_function, Ridge, np.sqrt]) == [
        {"callable": f"{__name__}.module_function"},
        {"callable": "sklearn.linear_model._ridge.Ridge"},
        {"callable": "numpy.sqrt"},
    ]


def test_canonical_refuses_what_it_cannot_describe_naming_where():
    def local(x):
        return x

    for value, why in (
        (lambda x: x, "no importable name"),
        (local, "no importable name"),
        (Ridge().fit, "no importable name"),  # a bound method hides its object's state
        (object(), "no get_params"),
    ):
        with pytest.raises(ConfigError, match=rf"^field 'algorithms\.m\.p\[1\]': .*{why}"):
            canonical({"p": [1, value]}, "algorithms.m")


def test_the_identity_index_finds_a_unit_computed_by_other_code(tmp_path):
    store = UnitStore(tmp_path / "units")
    old = {"fold": 0, "code": {"exogen": "0.1.0"}}
    new = {"fold": 0, "code": {"exogen": "0.2.0"}}
    assert identity_key(old) == identity_key(new) != identity_key({**old, "fold": 1})
    store.save({"key": unit_key(old), "description": old})
    assert store.previous_code(unit_key(new), new) == {"exogen": "0.1.0"}
    assert store.previous_code(unit_key(old), old) is None  # the same unit: not stale
    assert store.previous_code(unit_key({**new, "fold": 1}), {**new, "fold": 1}) is None
    assert store.finished() == {unit_key(old)}  # index entries are not units


def test_store_saves_atomically_and_ignores_incomplete_files(tmp_path):
    store = UnitStore(tmp_path / "units")
    key = unit_key({"unit": 1})
    assert store.load(key) is None
    candidates = [{"params": {"k": k}, "inner_r2": r2} for k, r2 in ((1, 0.1), (2, 1 / 3))]
    record = {"key": key, "kind": "tune", "description": {"unit": 1}, "seconds": -2.5e-17}
    record |= {"candidates": candidates, "chosen": {"k": 2}, "warnings": {}}
    path = store.save(record)
    assert store.load(key) == record  # floats round-trip exactly
    assert store.finished() == {key}
    assert not list(path.parent.glob("*.tmp"))
    # a truncated file (as a crash in a non-atomic write would leave) is not "done"
    path.write_text('{"key": "' + key + '", "val')
    assert store.load(key) is None
    # a stray temporary file is not a unit
    (path.parent / f".{path.name}.abc.tmp").write_text("{}")
    assert store.finished() == {key}
