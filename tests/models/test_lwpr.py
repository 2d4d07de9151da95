"""LWPR against known answers: exact functions, the library's cross example, equivalences
that must hold to the last bit (stream vs batch, pickling, independent outputs), and the
scikit-learn estimator checks."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.utils import check_random_state
from sklearn.utils.estimator_checks import parametrize_with_checks

from exogen.errors import ConfigError
from exogen.models.lwpr import LWPR, NoActiveFieldWarning

# The reference library's cross example (example_c/cross.c), with its settings, run the way
# the reference driver does (/work/shared/reference/lwpr-c/cross_ref.c; docs/lwpr.md): 20
# epochs of 1000 fresh uniform samples with U(-0.05, 0.05) noise, nMSE on the 41 x 41 grid.
CROSS = {"init_D": 50.0, "init_alpha": 250.0, "w_gen": 0.2, "norm_in": 1.0, "norm_out": 1.0}
REFERENCE_EPOCHS = 20


def cross(X: np.ndarray) -> np.ndarray:
    x1, x2 = X[:, 0], X[:, 1]
    return np.maximum.reduce(
        [np.exp(-10 * x1**2), np.exp(-50 * x2**2), 1.25 * np.exp(-5 * (x1**2 + x2**2))]
    )


def cross_grid() -> np.ndarray:
    g = np.linspace(-1.0, 1.0, 41)
    return np.array([(a, b) for b in g for a in g])


def cross_stream(seed: int, epochs: int, n: int = 1000) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    batches = []
    for _ in range(epochs):
        X = rng.uniform(-1, 1, (n, 2))
        batches.append((X, cross(X) + rng.uniform(-0.05, 0.05, n)))
    return batches


def cross_nmse(model: LWPR) -> float:
    G = cross_grid()
    truth = cross(G)
    return float(np.mean((model.predict(G) - truth) ** 2) / np.var(truth))


def train_cross(epochs: int = REFERENCE_EPOCHS, seed: int = 0, **params) -> LWPR:
    model = LWPR(**{**CROSS, **params})
    for X, y in cross_stream(seed, epochs):
        model.partial_fit(X, y)
    return model


def fields_equal(a: LWPR, b: LWPR) -> None:
    for fa, fb in zip(a.fields_, b.fields_, strict=True):
        n = int(fa.size[0])
        assert n == int(fb.size[0])
        for name in fa._fields[1:]:
            np.testing.assert_array_equal(getattr(fa, name)[:n], getattr(fb, name)[:n], name)


@pytest.fixture(scope="module")
def cross_model() -> LWPR:
    return train_cross()


# ----------------------------------------------------------------------------- accuracy


def test_global_linear_function_is_fitted_to_r2_above_0999() -> None:
    rng = np.random.default_rng(1)
    X = rng.uniform(-1, 1, (3000, 3))
    y = 2.0 * X[:, 0] - 3.0 * X[:, 1] + 0.5 * X[:, 2] + 1.0
    model = LWPR(init_D=1.0, random_state=0).fit(X, y)
    X_test = rng.uniform(-0.9, 0.9, (500, 3))
    y_test = 2.0 * X_test[:, 0] - 3.0 * X_test[:, 1] + 0.5 * X_test[:, 2] + 1.0
    assert model.score(X_test, y_test) > 0.999
    assert model.predict_with_info(X_test).n_no_active_field == 0


def test_cross_2d_reaches_the_reference_accuracy() -> None:
    # The reference library, 5 seeds: median nMSE 0.023 (0.020 to 0.025), 51 to 59 fields.
    # Ours measured 0.0203 to 0.0243 (median 0.0232) with 54 to 58 fields; 0.1 s a seed.
    models = [train_cross(seed=seed) for seed in range(5)]
    nmse = [cross_nmse(model) for model in models]
    assert max(nmse) <= 0.03, nmse
    assert np.median(nmse) <= 0.025, nmse
    for model in models:
        assert 51 <= model.n_receptive_fields_[0] <= 59


@pytest.mark.parametrize(
    "params",
    [{"meta": True}, {"kernel": "bisquare"}, {"diag_only": False}, {"update_D": False}],
    ids=["meta", "bisquare", "full-metric", "fixed-metric"],
)
def test_cross_2d_variants_learn(params: dict) -> None:
    assert cross_nmse(train_cross(epochs=5, **params)) <= 0.1


def test_metric_adaptation_improves_on_fixed_metric(cross_model: LWPR) -> None:
    fixed = train_cross(update_D=False)
    assert cross_nmse(cross_model) < 0.8 * cross_nmse(fixed)


# ----------------------------------------------------------------------------- equivalences


def test_partial_fit_stream_equals_one_ordered_pass_of_fit() -> None:
    batches = cross_stream(3, 3)
    X = np.concatenate([X for X, _ in batches])
    y = np.concatenate([y for _, y in batches])
    batch = LWPR(**CROSS, n_passes=1, shuffle=False).fit(X, y)
    stream = LWPR(**CROSS)
    for start in range(0, len(X), 37):
        stream.partial_fit(X[start : start + 37], y[start : start + 37])
    fields_equal(batch, stream)
    G = cross_grid()
    np.testing.assert_array_equal(batch.predict(G), stream.predict(G))
    assert stream.n_data_ == batch.n_data_ == len(X)


def test_fit_reshuffles_each_pass_with_random_state() -> None:
    X, y = cross_stream(4, 1)[0]
    fitted = LWPR(**CROSS, n_passes=3, random_state=7).fit(X, y)
    manual = LWPR(**CROSS)
    rng = check_random_state(7)
    for _ in range(3):
        order = rng.permutation(len(X))
        manual.partial_fit(X[order], y[order])
    fields_equal(fitted, manual)
    refit = clone(fitted).fit(X, y)
    np.testing.assert_array_equal(fitted.predict(X), refit.predict(X))


def test_outputs_are_learned_independently() -> None:
    X, y = cross_stream(5, 2)[0]
    y2 = np.column_stack([y, np.sin(3 * X[:, 0])])
    joint = LWPR(init_D=10.0, random_state=0).fit(X, y2)
    assert joint.predict(X).shape == (len(X), 2)
    for j in range(2):
        alone = LWPR(init_D=10.0, random_state=0).fit(X, y2[:, j])
        assert alone.predict(X).shape == (len(X),)
        np.testing.assert_array_equal(joint.predict(X)[:, j], alone.predict(X))
        assert joint.n_receptive_fields_[j] == alone.n_receptive_fields_[0]


def test_pickled_model_predicts_and_continues_identically(cross_model: LWPR) -> None:
    copy = pickle.loads(pickle.dumps(cross_model))
    G = cross_grid()
    np.testing.assert_array_equal(copy.predict(G), cross_model.predict(G))
    original = pickle.loads(pickle.dumps(cross_model))  # do not mutate the fixture
    X, y = cross_stream(9, 1)[0]
    copy.partial_fit(X, y)
    original.partial_fit(X, y)
    np.testing.assert_array_equal(copy.predict(G), original.predict(G))
    # pickles keep only the fields in use
    assert copy.fields_[0].c.shape[0] >= copy.n_receptive_fields_[0]
    assert pickle.loads(pickle.dumps(copy)).fields_[0].c.shape[0] == copy.n_receptive_fields_[0]


def test_diagonal_distance_equals_full_distance_for_a_diagonal_metric() -> None:
    X, y = cross_stream(6, 2)[0]
    init_D = np.diag([30.0, 60.0])
    diag = LWPR(**{**CROSS, "init_D": init_D}, update_D=False, random_state=0).fit(X, y)
    full = LWPR(**{**CROSS, "init_D": init_D}, update_D=False, diag_only=False, random_state=0)
    full.fit(X, y)
    np.testing.assert_allclose(diag.predict(cross_grid()), full.predict(cross_grid()), atol=1e-12)
    assert diag.n_receptive_fields_[0] == full.n_receptive_fields_[0]


def test_scalar_init_D_means_r_times_identity() -> None:
    X, y = cross_stream(7, 1)[0]
    scalar = LWPR(**CROSS, random_state=0).fit(X, y)
    matrix = LWPR(**{**CROSS, "init_D": 50.0 * np.eye(2)}, random_state=0).fit(X, y)
    fields_equal(scalar, matrix)


# ----------------------------------------------------------------------------- behaviour


def test_points_without_an_active_field_predict_zero_and_are_counted(cross_model: LWPR) -> None:
    X = np.array([[0.0, 0.0], [5.0, 5.0], [-4.0, 0.0]])
    info = cross_model.predict_with_info(X)
    np.testing.assert_array_equal(info.no_active_field, [False, True, True])
    assert info.n_no_active_field == 2
    assert info.y[1] == 0.0 and info.y[2] == 0.0
    assert np.isinf(info.conf[1]) and np.isfinite(info.conf[0]) and info.conf[0] > 0
    assert info.n_active[0] > 0 and 0 < info.max_activation[0] <= 1
    np.testing.assert_array_equal(info.y, cross_model.predict(X))


def test_a_model_that_predicts_nothing_says_so(cross_model: LWPR) -> None:
    # [0, 0] lies amid the cross's fields, [5, 5] far from all (the test above): 3 of 5
    # query points without an active field is most of them, 2 of 4 is not
    near, far = [[0.0, 0.0]], [[5.0, 5.0]]
    with pytest.warns(NoActiveFieldWarning, match="more than half of the query") as caught:
        y = cross_model.predict(np.array(near * 2 + far * 3))
    assert len(caught) == 1 and "LWPR with init_D=50.0" in str(caught[0].message)
    np.testing.assert_array_equal(y[2:], 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", NoActiveFieldWarning)
        cross_model.predict(np.array(near * 2 + far * 2))
        cross_model.predict_with_info(np.array(far * 5))  # counts them, without a warning


def test_fields_too_narrow_for_the_data_warn_on_every_output() -> None:
    # init_D = 1e4 on standardised inputs: a field's activation falls below the cutoff
    # 0.001 at a distance of sqrt(2 ln(1000) / 1e4) = 0.037 std from its centre, so
    # points 10 units (about 35 std) away from every training sample activate none
    X = np.random.default_rng(0).uniform(size=(40, 2))
    Y = np.column_stack([X.sum(axis=1), X[:, 0] - X[:, 1]])
    model = LWPR(init_D=1e4, update_D=False, random_state=0).fit(X, Y)
    with pytest.warns(NoActiveFieldWarning, match="init_D=10000.0"):
        y = model.predict(X + 10.0)
    np.testing.assert_array_equal(y, 0.0)
    assert (model.predict_with_info(X + 10.0).n_no_active_field == [40, 40]).all()


def test_cutoff_decides_which_fields_count(cross_model: LWPR) -> None:
    G = cross_grid()
    loose = cross_model.predict_with_info(G)
    strict = pickle.loads(pickle.dumps(cross_model)).set_params(cutoff=0.5)
    tight = strict.predict_with_info(G)
    assert np.all(tight.n_active <= loose.n_active)
    assert tight.n_no_active_field > loose.n_no_active_field


def test_pruning_removes_overlapping_fields() -> None:
    default = train_cross(epochs=3, w_gen=0.6)
    pruned = train_cross(epochs=3, w_gen=0.6, w_prune=0.7)
    assert default.n_pruned_[0] == 0  # w_prune = 1 never prunes a Gaussian field
    assert pruned.n_pruned_[0] > 0
    assert pruned.n_receptive_fields_[0] < default.n_receptive_fields_[0]
    assert cross_nmse(pruned) < 0.1


def test_norm_std_uses_the_training_std() -> None:
    rng = np.random.default_rng(8)
    X = rng.normal(0, [1.0, 10.0], (500, 2))
    y = np.column_stack([X[:, 0], 100 * X[:, 1]])
    model = LWPR(n_passes=1).fit(X, y)
    np.testing.assert_allclose(model.norm_in_, X.std(axis=0))
    np.testing.assert_allclose(model.norm_out_, y.std(axis=0))
    given = LWPR(norm_in=[2.0, 3.0], norm_out=4.0, n_passes=1).fit(X, y)
    np.testing.assert_array_equal(given.norm_in_, [2.0, 3.0])
    np.testing.assert_array_equal(given.norm_out_, [4.0, 4.0])


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"kernel": "triangle"}, "kernel"),
        ({"init_D": np.array([[1.0, 2.0], [2.0, 1.0]]), "diag_only": False}, "positive definite"),
        ({"init_D": np.array([[1.0, 0.1], [0.1, 1.0]])}, "diagonal when diag_only"),
        ({"init_D": np.eye(3)}, "init_D"),
        ({"w_gen": 1.5}, "w_gen"),
        ({"n_passes": 0}, "n_passes"),
        ({"norm_in": "range"}, "norm_in"),
        ({"norm_out": [1.0, -1.0]}, "norm_out"),
    ],
)
def test_invalid_parameters_are_named(params: dict, message: str) -> None:
    X = np.random.default_rng(0).uniform(size=(20, 2))
    with pytest.raises(ConfigError, match=message):
        LWPR(**params).fit(X, X.sum(axis=1))


def test_partial_fit_rejects_a_different_target_shape() -> None:
    X = np.random.default_rng(0).uniform(size=(20, 2))
    model = LWPR().partial_fit(X, X.sum(axis=1))
    with pytest.raises(ValueError, match="1-D target"):
        model.partial_fit(X, X)


@parametrize_with_checks([LWPR(), LWPR(init_D=1.0, n_passes=2, diag_only=False)])
def test_sklearn_estimator_checks(estimator, check) -> None:
    check(estimator)
