"""The LWPR kernels' shortcuts change nothing: the distance bound never skips a field that
matters, the packed field storage and its views stay one, and the cheap validation route
gives the model and the errors of scikit-learn's full validation."""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest

from exogen.models import lwpr_kernels as K
from exogen.models.lwpr import LWPR


@pytest.mark.parametrize("w", [0.001, 0.01, 0.5])
def test_distance_bound_is_tight_for_both_kernels(w: float) -> None:
    # exp(-q/2) = w at q = -2 ln w; (1 - q/4)^2 = w at q = 4 (1 - sqrt w); by hand
    for kernel, exact in ((K.GAUSSIAN, -2 * math.log(w)), (K.BISQUARE, 4 * (1 - math.sqrt(w)))):
        bound = K.distance_bound(w, kernel)
        assert exact < bound <= exact + 1e-8
        assert K.activation(bound, kernel)[0] <= w < K.activation(exact - 1e-6, kernel)[0]


def test_negligible_distance_takes_the_smallest_activation_that_matters() -> None:
    # min(0.001, 0.1 * w_gen, w_prune): the update threshold, the template test, pruning
    assert K.negligible_distance(0.2, 1.0, K.GAUSSIAN) == K.distance_bound(0.001, K.GAUSSIAN)
    assert K.negligible_distance(0.005, 1.0, K.GAUSSIAN) == K.distance_bound(5e-4, K.GAUSSIAN)
    assert K.negligible_distance(0.2, 1e-4, K.BISQUARE) == K.distance_bound(1e-4, K.BISQUARE)


def test_named_field_arrays_are_views_of_the_packed_rows() -> None:
    fields = K.empty_fields(4, 3)
    assert fields.buf.shape == (4, 9 * 9 + 13 * 3 + 3)
    fields.U[2, 1, 0] = 7.0
    fields.c[3] = [1.0, 2.0, 3.0]
    fields.SSp[1] = 5.0
    assert np.count_nonzero(fields.buf) == 5
    assert fields.buf[2, 7 * 9 + 1 * 3 + 0] == 7.0  # U is the 8th matrix
    np.testing.assert_array_equal(fields.buf[3, 9 * 9 : 9 * 9 + 3], [1.0, 2.0, 3.0])
    assert fields.buf[1, -1] == 5.0  # SSp is the last scalar


@pytest.mark.parametrize("duplicate", [lambda f: pickle.loads(pickle.dumps(f)), copy.deepcopy])
def test_copies_of_fields_keep_their_views_tied_to_the_rows(duplicate) -> None:
    fields = K.empty_fields(3, 2)
    fields.size[0] = 2
    fields.M[1] = [[1.0, 2.0], [0.0, 3.0]]
    twin = duplicate(fields)
    np.testing.assert_array_equal(twin.M[1], fields.M[1])
    twin.buf[1, 0] = -1.0  # M[1, 0, 0] is the first float of row 1
    assert twin.M[1, 0, 0] == -1.0 and fields.M[1, 0, 0] == 1.0
    assert int(twin.size[0]) == 2


def test_resize_and_remove_move_whole_fields() -> None:
    fields = K.empty_fields(2, 2)
    fields.size[0] = 2
    fields.c[:] = [[1.0, 1.0], [2.0, 2.0]]
    fields.n_reg[:] = [1, 2]
    fields.trustworthy[:] = [False, True]
    grown = K.resized(fields, 8)
    assert grown.c.shape[0] == 8
    np.testing.assert_array_equal(grown.c[:2], fields.c)
    K.remove_field(grown, 0)
    assert int(grown.size[0]) == 1
    np.testing.assert_array_equal(grown.c[0], [2.0, 2.0])
    assert grown.n_reg[0] == 2 and grown.trustworthy[0]


def _stream() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(11)
    X = rng.uniform(-1, 1, (600, 2))
    return X, np.sin(3 * X[:, 0]) * X[:, 1]


def test_cheap_validation_route_gives_the_full_routes_model() -> None:
    X, y = _stream()
    plain = LWPR(init_D=10.0, random_state=0).fit(X, y)  # float64 arrays: the cheap route
    lists = LWPR(init_D=10.0, random_state=0).fit(X.tolist(), y.tolist())  # validate_data
    np.testing.assert_array_equal(plain.fields_[0].buf, lists.fields_[0].buf)
    np.testing.assert_array_equal(plain.predict(X), lists.predict(X))


@pytest.mark.parametrize("bad", [np.nan, np.inf])
@pytest.mark.parametrize("where", ["X", "y"])
def test_cheap_validation_route_rejects_non_finite_values(bad: float, where: str) -> None:
    X, y = _stream()
    model = LWPR().partial_fit(X, y)
    X, y = X.copy(), y.copy()
    if where == "X":
        X[5, 1] = bad
    else:
        y[5] = bad
    with pytest.raises(ValueError, match=r"NaN|infinity"):
        model.partial_fit(X, y)


def test_cheap_validation_route_checks_features_and_lengths() -> None:
    X, y = _stream()
    model = LWPR().partial_fit(X, y)
    with pytest.raises(ValueError, match="features"):
        model.partial_fit(np.column_stack([X, X]), y)
    with pytest.raises(ValueError, match="inconsistent numbers of samples"):
        model.partial_fit(X, y[:-1])


def test_a_skops_round_trip_keeps_the_views_tied_and_the_model_exact() -> None:
    sio = pytest.importorskip("skops.io")
    X, y = _stream()
    model = LWPR(init_D=10.0, random_state=0).fit(X, y)
    data = sio.dumps(model)
    loaded = sio.loads(data, trusted=sio.get_untrusted_types(data=data))
    assert np.shares_memory(loaded.fields_[0].c, loaded.fields_[0].buf)
    np.testing.assert_array_equal(loaded.predict(X), model.predict(X))
    loaded.partial_fit(X[:100], y[:100])
    model.partial_fit(X[:100], y[:100])
    for name in ("buf", "c", "M", "beta0"):
        np.testing.assert_array_equal(
            getattr(loaded.fields_[0], name)[: loaded.n_receptive_fields_[0]],
            getattr(model.fields_[0], name)[: model.n_receptive_fields_[0]],
        )


def test_kernels_compile_one_signature_whatever_the_number_of_fields() -> None:
    # storage of 0, 1 and many fields (one-field views are C-contiguous, more are strided)
    # and a model copied by pickle must all reach the same compiled kernels: a second
    # signature is a second compile of about half a minute on a fresh install
    rng = np.random.default_rng(3)
    X = rng.normal(size=(200, 2))
    one_field = LWPR(init_D=1e-3).fit(X[:1], X[:1, 0])
    many = LWPR(init_D=10.0).fit(X, np.sin(3 * X[:, 0]))
    assert int(one_field.fields_[0].size[0]) == 1 and int(many.fields_[0].size[0]) > 1
    for model in (one_field, many, pickle.loads(pickle.dumps(many))):
        model.predict(X)
        model.partial_fit(X[:5], X[:5, 0])
    # a model memory-mapped read-only (scikit-learn's checks load one so) predicts
    # through a second, read-only signature: left out, it is not what a fit or a copy meets
    for kernel in (K.train, K.predict):
        writable = [s for s in kernel.signatures if "readonly" not in str(s)]
        assert len(writable) == 1, writable
