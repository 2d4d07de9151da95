"""The paper's KNN weights w = (1/(1+d))^p, checked by hand and against scikit-learn."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from sklearn.neighbors import KNeighborsRegressor

from exogen.models import WeightedKNNRegressor

# 1-D training points and targets small enough to work out by hand.
X_TRAIN = np.array([[0.0], [1.0], [3.0], [6.0]])
Y_TRAIN = np.array([0.0, 10.0, 20.0, 40.0])


def test_weights_and_prediction_by_hand_p1():
    # Query 2: neighbours 1 (d=1), 3 (d=1), 0 (d=2); raw weights 1/2, 1/2, 1/3, sum 4/3,
    # normalised 3/8, 3/8, 1/4; prediction 3/8*10 + 3/8*20 + 1/4*0 = 11.25.
    model = WeightedKNNRegressor(n_neighbors=3, weight_power=1.0).fit(X_TRAIN, Y_TRAIN)
    weights, indices = model.neighbor_weights([[2.0]])
    by_index = dict(zip(indices[0].tolist(), weights[0].tolist(), strict=True))
    assert by_index == pytest.approx({1: 3 / 8, 2: 3 / 8, 0: 1 / 4})
    assert model.predict([[2.0]]) == pytest.approx([11.25])


def test_prediction_by_hand_p2():
    # Raw weights 1/4, 1/4, 1/9, sum 11/18 -> 9/22, 9/22, 2/11; prediction 9/22 * 30.
    model = WeightedKNNRegressor(n_neighbors=3, weight_power=2.0).fit(X_TRAIN, Y_TRAIN)
    assert model.predict([[2.0]]) == pytest.approx([270 / 22])


def test_query_on_a_training_point_has_weight_one_before_normalising():
    # Query 6, k=2: itself (d=0, raw 1) and 3 (d=3, raw 1/4) -> 4/5, 1/5; 0.8*40 + 0.2*20.
    model = WeightedKNNRegressor(n_neighbors=2).fit(X_TRAIN, Y_TRAIN)
    assert model.predict([[6.0]]) == pytest.approx([36.0])


def _paper_weights(distances: np.ndarray, p: float) -> np.ndarray:
    return (1.0 / (1.0 + distances)) ** p


@pytest.mark.parametrize(("k", "p"), [(5, 1.0), (3, 2.5), (8, 0.5)])
def test_matches_scikit_learn_with_the_same_weight_function(k, p):
    rng = np.random.default_rng(0)
    X, Y, Xq = rng.normal(size=(300, 4)), rng.normal(size=(300, 2)), rng.normal(size=(50, 4))
    ours = WeightedKNNRegressor(n_neighbors=k, weight_power=p).fit(X, Y).predict(Xq)
    reference = KNeighborsRegressor(
        n_neighbors=k, weights=functools.partial(_paper_weights, p=p)
    ).fit(X, Y)
    np.testing.assert_allclose(ours, reference.predict(Xq), rtol=1e-12, atol=1e-12)


def test_power_zero_is_the_plain_mean():
    rng = np.random.default_rng(1)
    X, y, Xq = rng.normal(size=(200, 3)), rng.normal(size=200), rng.normal(size=(40, 3))
    mean_of_5 = KNeighborsRegressor(n_neighbors=5).fit(X, y).predict(Xq)
    np.testing.assert_allclose(
        WeightedKNNRegressor(weight_power=0.0).fit(X, y).predict(Xq), mean_of_5
    )


def test_huge_power_gives_the_nearest_neighbour_without_underflow():
    # Training points 0..9, queries 0.25 past each: nearest at d=0.25, next at d=0.75.
    # (1/1.25)^5000 underflows to 0.0 for every neighbour, so naive weights give 0/0; the
    # normalised weights are 1 for the nearest and (1.25/1.75)^5000 = 0 for the others.
    X, y = np.arange(10.0)[:, None], np.arange(10.0) ** 2
    assert (1 / 1.25) ** 5000 == 0.0
    huge = WeightedKNNRegressor(weight_power=5000.0).fit(X, y).predict(X[:-1] + 0.25)
    np.testing.assert_array_equal(huge, y[:-1])


def test_one_and_several_outputs():
    rng = np.random.default_rng(2)
    X, y, Xq = rng.normal(size=(100, 12)), rng.normal(size=100), rng.normal(size=(7, 12))
    single = WeightedKNNRegressor().fit(X, y).predict(Xq)
    multi = WeightedKNNRegressor().fit(X, np.column_stack([y, -2 * y])).predict(Xq)
    assert single.shape == (7,)
    assert multi.shape == (7, 2)
    np.testing.assert_allclose(multi[:, 0], single)
    np.testing.assert_allclose(multi[:, 1], -2 * single)


def test_more_neighbours_than_samples_is_an_error_that_says_so():
    with pytest.raises(ValueError, match="n_neighbors=5 is more than the n_samples=4"):
        WeightedKNNRegressor().fit(X_TRAIN, Y_TRAIN)
