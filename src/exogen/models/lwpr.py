"""Locally Weighted Projection Regression (LWPR) as a scikit-learn regressor.

LWPR (Vijayakumar, D'Souza & Schaal 2005) approximates a function by Gaussian receptive
fields, each with a local linear model fitted by incremental weighted partial least
squares, and adapts every field's size (its distance metric) online by gradient descent
on a leave-one-out cost. It learns incrementally, one sample at a time, which is why it
is in the study: the paper uses it as its online learner.

This is our own implementation of the algorithm as the reference C/Matlab library
(Klanke, Vijayakumar & Schaal 2008) documents it, with its parameter names and
defaults; the numerics are compiled with numba in :mod:`exogen.models.lwpr_kernels`.
``docs/lwpr.md`` lists the parameters, the defaults we chose where the library leaves
the choice to the user, the pitfalls and our measured figures.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from numbers import Integral, Real
from typing import Any, ClassVar

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils import assert_all_finite, check_random_state
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.validation import check_consistent_length, check_is_fitted, validate_data

from exogen.errors import ConfigError, NoPredictionWarning
from exogen.models import lwpr_kernels as K

KERNELS = {"gaussian": K.GAUSSIAN, "bisquare": K.BISQUARE}
#: ``predict`` warns when more than this share of the query points (of any output) has no
#: active field: with the class defaults (``init_D = 25``) on PeARL's 12 standardised
#: inputs that is every test point (docs/lwpr.md, "Pitfalls")
SILENT_SHARE = 0.5
#: fields allocated at the first update of an output; the storage doubles when full
_INITIAL_CAPACITY = 16


class NoActiveFieldWarning(NoPredictionWarning):
    """``LWPR.predict`` returned 0, which is no prediction, at most query points: no
    receptive field was active there (``init_D`` too large for the data: fields too
    narrow)."""


@dataclass(frozen=True)
class LWPRPrediction:
    """A prediction with what the plain ``predict`` leaves out.

    All arrays have the shape of ``predict``'s result: (n,) for a model fitted on a 1-D
    target, else (n, n_outputs). Where no trustworthy field is active above the cutoff
    (``no_active_field``), ``y`` is 0, as the reference library returns, and ``conf`` is
    inf: such a 0 is no prediction at all, and on a centred target it can look like a
    fair score.
    """

    y: np.ndarray  # prediction, in output units
    conf: np.ndarray  # confidence bound (one standard deviation, output units)
    max_activation: np.ndarray  # largest activation of any field (0 if below the cutoff)
    n_active: np.ndarray  # number of fields that contributed

    @property
    def no_active_field(self) -> np.ndarray:
        return self.n_active == 0

    @property
    def n_no_active_field(self) -> int | np.ndarray:
        """Query points without an active field: an int for a 1-D model, else per output."""
        counts = self.no_active_field.sum(axis=0)
        return int(counts) if np.ndim(counts) == 0 else counts


class LWPR(RegressorMixin, BaseEstimator):
    """Locally Weighted Projection Regression, incremental; one set of fields per output.

    Parameters (names and defaults of the reference library unless marked *ours*):

    init_D : float or (n_features, n_features) array, default 25
        Distance metric of a new field, in normalised input units; a float r means r * I.
        Larger values mean narrower fields (more of them). The main parameter to tune.
    init_alpha : float or array, default 50
        Learning rate(s) of the distance metric.
    w_gen : float, default 0.1
        A new field is centred on a sample that activates no field above w_gen.
    w_prune : float, default 1.0
        If two fields are both activated above w_prune, the narrower (larger trace of D)
        is removed. With the Gaussian kernel the default 1.0 never prunes.
    penalty : float, default 1e-6
        Weight of the smoothness penalty on D (divided by n_features, as the library does).
    init_lambda, final_lambda, tau_lambda : float, default 0.999, 0.99999, 0.9999
        Forgetting factor of the sufficient statistics, annealed from init to final:
        lambda <- tau * lambda + (1 - tau) * final, once per update of a field.
    add_threshold : float, default 0.5
        A PLS projection is added when the last one's CV error over the previous one's
        falls below this (and the projection has seen enough data).
    init_S2 : float, default 1e-10
        Initial sum of squared projections (numerical safety).
    diag_only : bool, default True
        Diagonal distance metrics (and the cheaper diagonal distance).
    update_D : bool, default True
        Adapt the distance metrics; False keeps every field at its initial metric.
    meta : bool, default False; meta_rate : float, default 250
        Second-order (IDBD) adaptation of the metric learning rates, and its rate.
    kernel : {"gaussian", "bisquare"}, default "gaussian"
    norm_in : "std", float or array, default "std" (*ours*)
        Inputs are divided by this before anything else. "std": each input's standard
        deviation on the data of the first fit / partial_fit call (1 where it is 0).
        The library's own default is 1 (no scaling); its manual advises the expected
        range of each input instead of the std, when that is known.
    norm_out : "std", float or array, default "std" (*ours*)
        Outputs are divided by this; "std" as for norm_in. It matters more than the
        library's manual suggests: the metric gradient scales with the squared output.
    cutoff : float, default 0.001 (*ours*; the library's predict argument)
        Fields with activation at or below this do not contribute to a prediction.
    n_passes : int, default 5 (*ours*)
        Passes of ``fit`` over the data.
    shuffle : bool, default True (*ours*)
        Reshuffle the samples before each pass of ``fit`` (with random_state); False
        keeps the given order. Time-ordered single passes give far worse models.
    random_state : int, RandomState or None, default None

    ``fit`` starts afresh; ``partial_fit`` continues online in the given order, keeping
    the normalisation and parameters of its first call (for a stream of small batches,
    give norm_in / norm_out explicitly). Fitted attributes: ``n_receptive_fields_`` (per
    output), ``n_pruned_``, ``n_data_`` (samples seen), ``norm_in_``, ``norm_out_``,
    ``n_outputs_``, ``n_features_in_``.
    """

    #: what each parameter accepts (scikit-learn's constraint language), checked when a
    #: study config is read; ``fit`` checks the same ranges (and the shapes of arrays)
    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {
        "init_D": [Interval(Real, 0, None, closed="neither"), "array-like"],
        "init_alpha": [Interval(Real, 0, None, closed="neither"), "array-like"],
        "w_gen": [Interval(Real, 0, 1, closed="neither")],
        "w_prune": [Interval(Real, 0, None, closed="neither")],
        "penalty": [Interval(Real, 0, None, closed="left")],
        **{
            name: [Interval(Real, 0, 1, closed="right")]
            for name in ("init_lambda", "final_lambda", "tau_lambda")
        },
        "add_threshold": [Interval(Real, 0, None, closed="neither")],
        "init_S2": [Interval(Real, 0, None, closed="neither")],
        "diag_only": ["boolean"],
        "update_D": ["boolean"],
        "meta": ["boolean"],
        "meta_rate": [Interval(Real, 0, None, closed="left")],
        "kernel": [StrOptions(set(KERNELS))],
        "norm_in": [StrOptions({"std"}), Interval(Real, 0, None, closed="neither"), "array-like"],
        "norm_out": [StrOptions({"std"}), Interval(Real, 0, None, closed="neither"), "array-like"],
        "cutoff": [Interval(Real, 0, 1, closed="left")],
        "n_passes": [Interval(Integral, 1, None, closed="left")],
        "shuffle": ["boolean"],
        "random_state": ["random_state"],
    }

    def __init__(
        self,
        *,
        init_D: Any = 25.0,
        init_alpha: Any = 50.0,
        w_gen: float = 0.1,
        w_prune: float = 1.0,
        penalty: float = 1e-6,
        init_lambda: float = 0.999,
        final_lambda: float = 0.99999,
        tau_lambda: float = 0.9999,
        add_threshold: float = 0.5,
        init_S2: float = 1e-10,
        diag_only: bool = True,
        update_D: bool = True,
        meta: bool = False,
        meta_rate: float = 250.0,
        kernel: str = "gaussian",
        norm_in: Any = "std",
        norm_out: Any = "std",
        cutoff: float = 0.001,
        n_passes: int = 5,
        shuffle: bool = True,
        random_state: Any = None,
    ) -> None:
        self.init_D = init_D
        self.init_alpha = init_alpha
        self.w_gen = w_gen
        self.w_prune = w_prune
        self.penalty = penalty
        self.init_lambda = init_lambda
        self.final_lambda = final_lambda
        self.tau_lambda = tau_lambda
        self.add_threshold = add_threshold
        self.init_S2 = init_S2
        self.diag_only = diag_only
        self.update_D = update_D
        self.meta = meta
        self.meta_rate = meta_rate
        self.kernel = kernel
        self.norm_in = norm_in
        self.norm_out = norm_out
        self.cutoff = cutoff
        self.n_passes = n_passes
        self.shuffle = shuffle
        self.random_state = random_state

    # ------------------------------------------------------------------ sklearn API

    def fit(self, X: Any, y: Any) -> LWPR:
        """Train afresh: n_passes over (X, y), reshuffled before each pass if shuffle."""
        X, y = self._validate(X, y, reset=True)
        passes = self.n_passes
        if not isinstance(passes, Integral) or isinstance(passes, bool) or passes < 1:
            raise ConfigError(f"LWPR parameter n_passes={passes!r}: must be an int >= 1")
        Y = self._start(X, y)
        rng = check_random_state(self.random_state)
        for _ in range(self.n_passes):
            order = rng.permutation(len(X)) if self.shuffle else np.arange(len(X))
            self._train(X[order], Y[order])
        return self

    def partial_fit(self, X: Any, y: Any) -> LWPR:
        """Continue training online on (X, y), once, in the given order."""
        first = not hasattr(self, "fields_")
        X, y = self._validate(X, y, reset=first)
        if first:
            Y = self._start(X, y)
        else:
            Y = y.reshape(len(y), -1)
            if (y.ndim == 1) != self._y_1d or Y.shape[1] != self.n_outputs_:
                raise ValueError(
                    f"y has shape {y.shape}, but LWPR was first fitted on "
                    f"{'a 1-D target' if self._y_1d else f'{self.n_outputs_} outputs'}"
                )
        self._train(X, Y)
        return self

    def predict(self, X: Any) -> np.ndarray:
        """Activation-weighted mean of the local models; 0 where no field is active, with
        a ``NoActiveFieldWarning`` when that is most query points (a model that predicts
        nothing must not pass unnoticed; ``predict_with_info`` counts them silently)."""
        prediction = self._predict(X, with_conf=False)
        _warn_when_mostly_silent(prediction.no_active_field, self.init_D)
        return prediction.y

    def predict_with_info(self, X: Any) -> LWPRPrediction:
        """Predictions with confidence bounds, activations and the no-active-field mask."""
        return self._predict(X, with_conf=True)

    @property
    def n_receptive_fields_(self) -> np.ndarray:
        """Number of receptive fields of each output, shape (n_outputs_,)."""
        return np.array([int(f.size[0]) for f in self.fields_], dtype=np.int64)

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        tags.target_tags.single_output = True
        # With the library's defaults (init_D = 25 I on std-normalised inputs) the fields
        # are narrow: on the checks' 200-sample, 10-D data set almost no field sees the
        # 2 N samples it needs to be trusted, so R^2 > 0.5 is not reached. LWPR is meant
        # for large data sets; docs/lwpr.md.
        tags.regressor_tags.poor_score = True
        return tags

    def __getstate__(self) -> dict[str, Any]:
        """Pickle only the fields in use, not the spare capacity."""
        state = super().__getstate__()
        if "fields_" in state:
            state["fields_"] = [K.resized(f, int(f.size[0])) for f in state["fields_"]]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Tie the named arrays of the fields to their rows again.

        skops rebuilds a Fields tuple member by member, so its views come back as
        copies; the kernels read ``buf`` alone, but the named arrays would go stale.
        """
        if "fields_" in state:
            state = {**state, "fields_": [_tied(f) for f in state["fields_"]]}
        super().__setstate__(state)

    # ------------------------------------------------------------------ internals

    def _validate(self, X: Any, y: Any, *, reset: bool) -> tuple[np.ndarray, np.ndarray]:
        """scikit-learn's validation of (X, y), with a cheaper route for plain arrays.

        For non-empty float64 ndarrays of the right dimensions, check_array would return
        them unchanged after checks that cost about 0.2 ms a call (most of it looking for
        dataframes), a fifth of an online partial_fit of 1000 samples; there, the same
        checks are made one by one with scikit-learn's own functions. Anything else
        goes through validate_data, which converts it or raises its usual errors.
        """
        if _plain(X, (2,)) and _plain(y, (1, 2)):
            validate_data(self, X, y, reset=reset, skip_check_array=True)
            assert_all_finite(X, input_name="X")
            assert_all_finite(y, input_name="y")
            check_consistent_length(X, y)
            return X, y
        return validate_data(
            self, X, y, reset=reset, multi_output=True, y_numeric=True, dtype=np.float64
        )

    def _start(self, X: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Fresh model state for data like (X, y); returns y as a 2-D array."""
        Y = y.reshape(len(y), -1)
        n_in = X.shape[1]
        self._y_1d = y.ndim == 1
        self.n_outputs_ = Y.shape[1]
        self.norm_in_ = _norm("norm_in", self.norm_in, X)
        self.norm_out_ = _norm("norm_out", self.norm_out, Y)
        self.params_ = self._learning_params(n_in)
        init_D = _matrix("init_D", self.init_D, n_in, self.diag_only)
        try:
            if not np.allclose(init_D, init_D.T):
                raise np.linalg.LinAlgError
            init_M = np.linalg.cholesky(init_D).T.copy()  # upper triangular, D = M'M
        except np.linalg.LinAlgError:
            raise ConfigError(
                f"LWPR parameter init_D: must be symmetric positive definite, got {init_D!r}"
            ) from None
        self.init_D_, self.init_M_ = init_D, init_M
        self.init_alpha_ = _matrix("init_alpha", self.init_alpha, n_in, self.diag_only)
        self.fields_ = [K.empty_fields(0, n_in) for _ in range(self.n_outputs_)]
        self.n_pruned_ = np.zeros(self.n_outputs_, dtype=np.int64)
        self.n_data_ = 0
        return Y

    def _learning_params(self, n_in: int) -> K.Params:
        """The parameters the kernels read, validated (penalty divided by n_in, as the library)."""
        if self.kernel not in KERNELS:
            raise ConfigError(f"LWPR parameter kernel={self.kernel!r}: valid: {', '.join(KERNELS)}")
        _check_range("w_gen", self.w_gen, 0.0, 1.0, low_open=True, high_open=True)
        _check_range("w_prune", self.w_prune, 0.0, np.inf, low_open=True)
        _check_range("penalty", self.penalty, 0.0, np.inf)
        for name in ("init_lambda", "final_lambda", "tau_lambda"):
            _check_range(name, getattr(self, name), 0.0, 1.0, low_open=True)
        _check_range("add_threshold", self.add_threshold, 0.0, np.inf, low_open=True)
        _check_range("init_S2", self.init_S2, 0.0, np.inf, low_open=True)
        _check_range("meta_rate", self.meta_rate, 0.0, np.inf)
        return K.Params(
            w_gen=float(self.w_gen),
            w_prune=float(self.w_prune),
            penalty=float(self.penalty) / n_in,
            init_lambda=float(self.init_lambda),
            final_lambda=float(self.final_lambda),
            tau_lambda=float(self.tau_lambda),
            init_S2=float(self.init_S2),
            add_threshold=float(self.add_threshold),
            meta_rate=float(self.meta_rate),
            kernel=KERNELS[self.kernel],
            diag_only=bool(self.diag_only),
            update_D=bool(self.update_D),
            meta=bool(self.meta),
            q_negligible=K.negligible_distance(self.w_gen, self.w_prune, KERNELS[self.kernel]),
        )

    def _train(self, X: np.ndarray, Y: np.ndarray) -> None:
        """One pass in the given order; outputs are independent, so one output at a time."""
        Xn = np.ascontiguousarray(X / self.norm_in_)
        Yn = Y / self.norm_out_
        for j in range(self.n_outputs_):
            yj = np.ascontiguousarray(Yn[:, j])
            start = 0
            while True:
                ws = K.workspace(X.shape[1], self.fields_[j].c.shape[0])
                status, start, prune = K.train(
                    self.fields_[j].slots(),
                    Xn,
                    yj,
                    start,
                    self.params_,
                    self.init_M_,
                    self.init_D_,
                    self.init_alpha_,
                    ws,
                )
                if status == K.NEED_CAPACITY:
                    capacity = self.fields_[j].c.shape[0]
                    self.fields_[j] = K.resized(
                        self.fields_[j], max(_INITIAL_CAPACITY, 2 * capacity)
                    )
                elif status == K.PRUNE:
                    K.remove_field(self.fields_[j], prune)
                    self.n_pruned_[j] += 1
                else:
                    break
        self.n_data_ += len(X)

    def _predict(self, X: Any, *, with_conf: bool) -> LWPRPrediction:
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        _check_range("cutoff", self.cutoff, 0.0, 1.0, high_open=True)
        Xn = np.ascontiguousarray(X / self.norm_in_)
        shape = (len(X), self.n_outputs_)
        y, conf, max_w = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        n_active = np.zeros(shape, dtype=np.int64)
        outs = (np.zeros(len(X)), np.zeros(len(X)), np.zeros(len(X)), np.zeros(len(X), np.int64))
        for j, fields in enumerate(self.fields_):
            ws = K.workspace(X.shape[1], fields.c.shape[0])
            K.predict(
                fields.slots(),
                Xn,
                float(self.cutoff),
                self.params_.diag_only,
                self.params_.kernel,
                with_conf,
                *outs,
                ws,
            )
            y[:, j], conf[:, j], max_w[:, j], n_active[:, j] = outs
        y *= self.norm_out_
        conf *= self.norm_out_
        if self._y_1d:
            y, conf, max_w, n_active = y[:, 0], conf[:, 0], max_w[:, 0], n_active[:, 0]
        return LWPRPrediction(y=y, conf=conf, max_activation=max_w, n_active=n_active)


def _warn_when_mostly_silent(no_active: np.ndarray, init_D: Any) -> None:
    """A ``NoActiveFieldWarning`` if more than ``SILENT_SHARE`` of the query points of
    some output have no active field (``no_active``: (n,) or (n, n_outputs))."""
    mask = no_active.reshape(len(no_active), -1)
    if not mask.size or mask.sum(axis=0).max() <= SILENT_SHARE * len(mask):
        return
    given = f"init_D={init_D!r}" if np.ndim(init_D) == 0 else "this init_D"
    # one message per init_D, without the counts, so that a study that meets it in many
    # units lists it once (with its count); predict_with_info gives the counts
    warnings.warn(
        f"LWPR with {given}: more than half of the query points activate no receptive "
        "field, and predict returns 0 there, which is no prediction; a smaller init_D "
        "widens the fields (docs/lwpr.md); predict_with_info(X).n_no_active_field "
        "counts such points",
        NoActiveFieldWarning,
        stacklevel=3,
    )


def _tied(fields: K.Fields) -> K.Fields:
    """``fields`` with its named arrays made views of its ``buf`` again (buf not copied)."""
    n_in, used = fields.c.shape[1], int(fields.size[0])
    return K.fields_over(fields.buf, fields.n_reg, fields.trustworthy, n_in, used)


def _plain(array: Any, ndims: tuple[int, ...]) -> bool:
    """A float64 ndarray (not a subclass) with one of ``ndims`` dimensions, none empty."""
    return (
        type(array) is np.ndarray
        and array.dtype == np.float64
        and array.ndim in ndims
        and all(array.shape)
    )


def _check_range(
    name: str,
    value: Any,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> None:
    ok = isinstance(value, Real) and not isinstance(value, bool)
    if ok:
        ok = (value > low if low_open else value >= low) and (
            value < high if high_open else value <= high
        )
    if not ok:
        interval = f"{'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
        raise ConfigError(f"LWPR parameter {name}={value!r}: must be a number in {interval}")


def _norm(name: str, value: Any, data: np.ndarray) -> np.ndarray:
    """Per-column divisors: "std" of the data (1 where it is 0), a float, or an array."""
    n = data.shape[1]
    if isinstance(value, str):
        if value != "std":
            raise ConfigError(f"LWPR parameter {name}={value!r}: valid: 'std', a number, an array")
        std = data.std(axis=0)
        return np.where(np.isfinite(std) & (std > 0), std, 1.0)
    norm = (
        np.broadcast_to(np.asarray(value, dtype=np.float64), (n,))
        if np.ndim(value) == 0
        else (np.asarray(value, dtype=np.float64))
    )
    if norm.shape != (n,) or not np.all(np.isfinite(norm) & (norm > 0)):
        raise ConfigError(
            f"LWPR parameter {name}={value!r}: must be 'std', a positive number or "
            f"{n} positive numbers (one per column)"
        )
    return norm.copy()


def _matrix(name: str, value: Any, n: int, diag_only: bool) -> np.ndarray:
    """An (n, n) matrix from a scalar r (r * I for init_D, all r for init_alpha) or an array."""
    if np.ndim(value) == 0:
        # compared as a float: numbers.Real defines < and <= but no >
        if not isinstance(value, Real) or isinstance(value, bool) or not float(value) > 0:
            raise ConfigError(f"LWPR parameter {name}={value!r}: must be positive")
        scalar = float(value)
        return scalar * np.eye(n) if name == "init_D" else np.full((n, n), scalar)
    matrix = np.array(value, dtype=np.float64)
    if matrix.shape != (n, n) or not np.all(np.isfinite(matrix)):
        raise ConfigError(
            f"LWPR parameter {name}: must be a number or a finite ({n}, {n}) matrix, "
            f"got shape {matrix.shape}"
        )
    if name == "init_alpha" and not np.all(matrix > 0):
        raise ConfigError("LWPR parameter init_alpha: all learning rates must be positive")
    if name == "init_D" and diag_only and np.any(matrix[~np.eye(n, dtype=bool)] != 0):
        raise ConfigError("LWPR parameter init_D: must be diagonal when diag_only=True")
    return matrix
