"""Benchmark: the system-identification field's own tools on exogen's forecasting protocol.

Does a dynamics model identified with the tools a researcher would reach for, SINDy with
control (pysindy) and polynomial NARX (sysidentpy), beat naive extrapolation on a task it
never saw? Run on PeARL with exogen's own protocol and exogen's own code for every step
but the models: the samples of preset ``forecast`` (every valid sample, its reach of 2
rows back and 20 ahead, so that the rows are those of an exogen forecast study), per
participant and home task 5 contiguous folds (``fold_indices``), each model fitted on the
training folds (a seeded subsample of at most ``--max-train`` samples, ``restrict``) and
scored on the held-out fold (within-task) and on every other task of the participant
whole (cross-task; direct test sets capped at the preset's max_test_samples by the seeded
subsample exogen uses). Horizon 1 (50 ms) is the one-step prediction of every test sample
(``direct``, as exogen's horizon-1 rows); every horizon is also scored by rollout
(``exogen.evaluation.rollout.roll_out``: the predicted states fed back, thresholds and
efforts as recorded, from every 20th row; at 10 steps, 500 ms, this is NARX free-run).
Skill = 1 - SSE_model / SSE_reference per output on the same samples, against
``zero_delta`` and ``same_step``, averaged over the outputs, one cell per (participant,
home, test task) as the fold mean: ``exogen.analysis.forecast.skill_table`` computes the
within-task and cross-task medians and the share of cross-task cells above 0.

Models and what was changed from the libraries' defaults (and why):

- ``sindy_map`` (pysindy ``DiscreteSINDy``, the one-step map x[k+1] = Theta(x[k], u[k]) xi):
  states = the 4 STATE columns, control = the 8 thresholds and efforts, the default
  ``PolynomialLibrary(degree=2)`` and ``STLSQ(threshold=0.1, alpha=0.05)``. Changed: every
  state and control is standardised on the training rows (and x[k+1] with the states'
  scaling), because the raw columns differ in scale by orders of magnitude (efforts
  0..100, integrated angles drifting to 740 deg) and one threshold on raw coefficients
  means nothing (raw, threshold 0.1 also cuts the 0.05 s factor from velocity to angle).
  Measured on participant 1, task H, fold 0: for thresholds 0.01 to 0.1 this map keeps
  x[k+1] = x[k] only (a one-step change is tiny against a state's spread), i.e. it is
  persistence; it is shown as the library's own formulation.
- ``sindy_delta``: the same, fitted to the increments x[k+1] - x[k] (each scaled by its
  own standard deviation), the form that lets the threshold keep terms of the dynamics
  (exogen's models predict the same forward delta). Same library and threshold.
- ``narx`` (sysidentpy ``FROLS``, polynomial NARX, degree 2, ylag = xlag = 2, AIC
  order selection with at most 15 terms: the library's defaults): one MISO model per
  state, its input the other 3 states and the 8 thresholds and efforts, its output the
  state's value (not its change), as NARX is written. Changed: parameters by
  ``LeastSquares`` instead of the default ``RecursiveLeastSquares`` (an online filter with
  forgetting factor 0.98 weights the last ~50 rows of a batch), and the information
  matrix built per sample with the library's own ``build_lagged_matrix`` and
  ``Polynomial`` from the sample's own 2 rows of history, because ``FROLS.fit`` takes one
  contiguous record and lags across PeARL's threshold-block and recording joins (steps
  of up to 166 deg there in participant 1, task V) would enter the fit; the structure
  selection (ERR, information criterion) and the estimate are the library's, run on
  those rows. At start the script checks that these rows reproduce
  ``FROLS.predict(steps_ahead=1)`` on a record.
- ``arx``: the same with ``Polynomial(degree=1)``, a linear ARX model: whether what the
  degree-2 model does in free-run comes from its quadratic terms.

A rollout whose predicted state becomes non-finite or exceeds ``DIVERGED_ABOVE`` in
magnitude (13 times the largest |state| in PeARL, 742 deg) is diverged: its prediction is
set to infinity, so its cell's skill is -inf and counts as below every reference; the
table reports how many scored test sets had a diverged rollout. BLAS runs on one thread.
Fit seconds are wall time (``time.perf_counter``) per fit.

Needs ``pip install exogen[sysid]`` (pysindy, sysidentpy). Run::

    EXOGEN_DATA_DIR=../shared/datasets python benchmarks/sysid_bench.py \\
        --participants 1 --tasks H,V

That subset (10 folds, each scored on 2 tasks) took 65-71 s of wall time on one core of
a shared 2-core machine (load average 2-3), 5 s per NARX fit of 4000 samples. Without
``--participants`` / ``--tasks`` it runs every participant and task (3 x 6: 90 folds,
each scored on 6 tasks); scaled from the subset, roughly 12-20 minutes of wall time
(an estimate, not a measurement). The rollout by exogen's loop of the map variant is
``DiscreteSINDy.simulate`` (which iterates ``predict`` with the recorded controls).
"""

from __future__ import annotations

import argparse
import time
import warnings
from collections import Counter, defaultdict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib.metadata import version
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pandas as pd
import pysindy as ps
from sysidentpy.basis_function import Polynomial
from sysidentpy.model_structure_selection import FROLS
from sysidentpy.model_structure_selection.ofr_base import get_min_info_value
from sysidentpy.parameter_estimation import LeastSquares
from sysidentpy.utils.information_matrix import build_lagged_matrix
from threadpoolctl import threadpool_limits

import exogen
from exogen.analysis.forecast import skill_table
from exogen.config.study import StudyConfig, build_config
from exogen.data.schema import INPUTS, ROW, STATE
from exogen.evaluation.folds import fold_indices
from exogen.evaluation.metrics import ErrorStats
from exogen.evaluation.rollout import STATE_COLUMNS, roll_out, rollout_targets
from exogen.evaluation.table import ResultRows
from exogen.evaluation.work import derived_seed, restrict
from exogen.models.recipe import ModelRecipe
from exogen.results import TRAINING_COLUMNS
from exogen.samples import Samples, Windows, build_samples, rollout_windows

N_STATES = len(STATE)
N_INPUTS = len(INPUTS)
#: every model reads the 12 inputs now and one step back (NARX lags 1 and 2)
HISTORY = 1
HISTORY_FORM = "lagged"
#: |state| (deg, deg/s) beyond which a rollout has diverged (PeARL's largest: 742 deg)
DIVERGED_ABOVE = 1e4
OUTPUTS = tuple(f"{name}_delta" for name in STATE)
NARX_LAGS = 2
DEFAULT_MAX_TRAIN = 4000


# ---- the models: exogen's interface (fit on samples X -> forward delta Y, predict) -------


class SindyControl:
    """SINDy with control (pysindy ``DiscreteSINDy``) on standardised states and controls;
    ``increments`` fits x[k+1] - x[k] instead of x[k+1] (see the module docstring)."""

    def __init__(self, increments: bool) -> None:
        self.increments = increments

    def fit(self, X: np.ndarray, Y: np.ndarray) -> SindyControl:
        now = X[:, :N_INPUTS]
        self.center = now.mean(axis=0)
        self.scale = np.where(now.std(axis=0) > 0, now.std(axis=0), 1.0)
        if self.increments:
            self.out_center = np.zeros(N_STATES)
            self.out_scale = np.where(Y.std(axis=0) > 0, Y.std(axis=0), 1.0)
        else:
            self.out_center, self.out_scale = self.center[:N_STATES], self.scale[:N_STATES]
        target = Y if self.increments else now[:, :N_STATES] + Y
        z = (now - self.center) / self.scale
        self.model = ps.DiscreteSINDy(
            optimizer=ps.STLSQ(threshold=0.1, alpha=0.05),
            feature_library=ps.PolynomialLibrary(degree=2),
        )
        x_next = (target - self.out_center) / self.out_scale
        self.model.fit(z[:, :N_STATES], t=1, x_next=x_next, u=z[:, N_STATES:])
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        z = (X[:, :N_INPUTS] - self.center) / self.scale
        out = self.model.predict(z[:, :N_STATES], u=z[:, N_STATES:])
        out = np.asarray(out) * self.out_scale + self.out_center
        return out if self.increments else out - X[:, :N_STATES]


def narx_series(X: np.ndarray, next_states: np.ndarray | None = None) -> np.ndarray:
    """Each sample as its own 3-row record (S, 3, 12): the inputs one step back, now, and
    the next states (zeros when predicting). A NARX regressor row of the last row reads
    lags 1 and 2 of this record only, never a row of another segment."""
    series = np.zeros((len(X), NARX_LAGS + 1, N_INPUTS))
    series[:, 0] = X[:, N_INPUTS : 2 * N_INPUTS]
    series[:, 1] = X[:, :N_INPUTS]
    if next_states is not None:
        series[:, 2, :N_STATES] = next_states
    return series


def narx_regressors(
    model: FROLS, series: np.ndarray, output: int, chosen: np.ndarray | None = None
) -> np.ndarray:
    """The candidate (or ``chosen``) regressors of state ``output`` at the last row of
    each record, built by sysidentpy from the record's own rows."""
    others = [j for j in range(N_INPUTS) if j != output]
    y = series[:, :, output].reshape(-1, 1)
    x = series[:, :, others].reshape(-1, N_INPUTS - 1)
    lagged = build_lagged_matrix(x, y, model.xlag, model.ylag, model.model_type)
    last_rows = lagged[NARX_LAGS :: NARX_LAGS + 1]
    return model.basis_function.fit(
        last_rows, 0, model.ylag, model.xlag, model.model_type, predefined_regressors=chosen
    )


def new_frols(degree: int) -> FROLS:
    """FROLS with the library's defaults, least-squares estimates (module docstring)."""
    return FROLS(
        ylag=NARX_LAGS,
        xlag=[list(range(1, NARX_LAGS + 1))] * (N_INPUTS - 1),
        estimator=LeastSquares(),
        basis_function=Polynomial(degree=degree),
    )


def fit_frols(psi: np.ndarray, target: np.ndarray, degree: int) -> FROLS:
    """``FROLS.fit`` from its information matrix on: order selection by the information
    criterion, ERR structure selection, parameter estimate (all the library's)."""
    model = new_frols(degree)
    y = np.vstack([np.zeros((model.max_lag, 1)), target.reshape(-1, 1)])
    model.n_inputs = N_INPUTS - 1
    model.regressor_code = model.regressor_space(model.n_inputs)
    model.info_values = model.information_criterion(psi, y)
    model.n_terms = int(get_min_info_value(model.info_values))
    selected = model.run_mss_algorithm(psi, y, model.n_terms)
    model.err, pivots, chosen, estimation_target = model._unpack_mss_output(selected, y)
    model.pivv = np.asarray(pivots, dtype=np.intp).reshape(-1)
    model.final_model = model.regressor_code[model.pivv[: model.n_terms]].copy()
    model.theta = model.estimator.optimize(chosen, estimation_target)
    return model


class PolynomialNarx:
    """Polynomial NARX by FROLS (sysidentpy), one MISO model per state; degree 1 is a
    linear ARX model."""

    def __init__(self, degree: int = 2) -> None:
        self.degree = degree

    def fit(self, X: np.ndarray, Y: np.ndarray) -> PolynomialNarx:
        series = narx_series(X, X[:, :N_STATES] + Y)
        template = new_frols(self.degree)
        self.models = [
            fit_frols(narx_regressors(template, series, i), series[:, -1, i], self.degree)
            for i in range(N_STATES)
        ]
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        series = narx_series(X)
        levels = [
            narx_regressors(m, series, i, m.pivv[: m.n_terms]) @ m.theta
            for i, m in enumerate(self.models)
        ]
        return np.column_stack([np.ravel(v) for v in levels]) - X[:, :N_STATES]


def check_narx_rows(frame: pd.DataFrame, training: Samples, samples: Samples) -> float:
    """max |difference| between the one-step predictions of the first state by a
    ``PolynomialNarx`` fitted on ``training`` and by ``FROLS.predict(steps_ahead=1)`` of
    its model on the record of the first segment of ``samples`` (consecutive rows)."""
    narx = PolynomialNarx().fit(training.X, training.Y)
    first = samples.segment == samples.segment[0]
    rows = samples.row[first]
    position = np.flatnonzero(np.isin(frame[ROW].to_numpy(), rows))
    values = frame.loc[:, list(INPUTS)].to_numpy()[position[0] - 1 : position[-1] + 2]
    library = narx.models[0].predict(X=values[:, 1:], y=values[:, :1], steps_ahead=1)
    ours = narx.predict(samples.X[first])[:, 0] + samples.X[first, 0]
    return float(np.max(np.abs(np.ravel(library)[NARX_LAGS:] - ours)))


@dataclass(frozen=True)
class Contender:
    library: str
    name: str
    label: str
    build: Callable[[], Any]


CONTENDERS: tuple[Contender, ...] = (
    Contender("pysindy", "sindy_map", "SINDy-c, map x[k+1]", lambda: SindyControl(False)),
    Contender("pysindy", "sindy_delta", "SINDy-c, increments", lambda: SindyControl(True)),
    Contender("sysidentpy", "narx", "NARX FROLS deg 2", PolynomialNarx),
    Contender("sysidentpy", "arx", "ARX FROLS deg 1", lambda: PolynomialNarx(degree=1)),
)


# ---- scoring: exogen's statistics on exogen's samples -----------------------------------


def guarded(predict: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
    """``predict``, but a row whose inputs are non-finite or whose states exceed
    ``DIVERGED_ABOVE`` (a diverged rollout) is predicted as infinity, without calling
    the model on it."""

    def safe(X: np.ndarray) -> np.ndarray:
        bad = ~np.isfinite(X).all(axis=1) | (np.abs(X[:, :N_STATES]) > DIVERGED_ABOVE).any(1)
        out = np.full((len(X), N_STATES), np.inf)
        if (~bad).any():
            with np.errstate(over="ignore", invalid="ignore"):
                out[~bad] = predict(X[~bad])
        return out

    return safe


def diverged(guess: np.ndarray) -> np.ndarray:
    """The rows whose prediction is non-finite or beyond ``DIVERGED_ABOVE``."""
    return ~np.isfinite(guess).all(axis=1) | (np.abs(guess) > DIVERGED_ABOVE).any(axis=1)


def scores(truth: np.ndarray, guess: np.ndarray, last: np.ndarray, horizon: int) -> dict:
    """ErrorStats of the guess and the references' SSE on the same rows: persistence
    predicts 0, constant velocity ``horizon * last``."""
    with np.errstate(invalid="ignore", over="ignore"):
        stats = ErrorStats.of(truth, guess).to_dict()
    stats["reference_sse"] = {
        "zero_delta": np.sum(truth**2, axis=0).tolist(),
        "same_step": np.sum((truth - horizon * last) ** 2, axis=0).tolist(),
    }
    return stats


def rollouts(predict: Callable, windows: Windows, horizons: Sequence[int]) -> list[tuple]:
    """(horizon, truth, guess, last) of the rollouts of ``windows`` at each horizon
    (exogen's rollout loop); a window whose states diverged by then is guessed as inf."""
    model = SimpleNamespace(predict=predict)
    with np.errstate(over="ignore", invalid="ignore"):
        recipe = ModelRecipe(INPUTS, history=HISTORY, history_form=HISTORY_FORM)
        trajectory = roll_out(model, windows, recipe)
    out = []
    for horizon in horizons:
        truth, guess, last = rollout_targets(windows, trajectory, horizon)
        ahead = trajectory[:, windows.before : windows.before + horizon + 1, STATE_COLUMNS]
        guess = np.where(diverged(ahead.reshape(len(guess), -1))[:, None], np.inf, guess)
        out.append((horizon, truth, guess, last))
    return out


# ---- the protocol -----------------------------------------------------------------------


@dataclass
class TaskData:
    samples: Samples
    windows: Windows


@dataclass
class Outcome:
    rows: ResultRows = field(default_factory=lambda: ResultRows("uniform"))
    fit_seconds: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    #: per (model, prediction, horizon): test sets with a diverged row, test sets,
    #: diverged rows, rows
    diverged_sets: Counter = field(default_factory=Counter)
    sets: Counter = field(default_factory=Counter)
    diverged_rows: Counter = field(default_factory=Counter)
    scored_rows: Counter = field(default_factory=Counter)
    warnings: Counter = field(default_factory=Counter)

    def add(self, head: tuple, kind: str, horizon: int, arrays: tuple) -> None:
        """exogen's result rows of one scored test set (diverged rows as infinity);
        a rollout is also scored on its non-diverged windows alone (``rollout_finite``)."""
        truth, guess, last = arrays
        bad = diverged(guess)
        key = (head[1], kind, horizon)
        self.sets[key] += 1
        self.diverged_sets[key] += int(bad.any())
        self.diverged_rows[key] += int(bad.sum())
        self.scored_rows[key] += len(bad)
        stats = scores(truth, np.where(bad[:, None], np.inf, guess), last, horizon)
        participant, name, home, fold, task = head
        key = (participant, name, str(participant), home, home, fold, task, 0, horizon, kind)
        self.rows.add_scores(key, OUTPUTS, stats)
        if kind == "rollout" and (~bad).any():  # when every window diverged, none is left
            finite = (truth[~bad], guess[~bad], last[~bad])
            self.add(head, "rollout_finite", horizon, finite)


def study_config(horizons: Sequence[int]) -> StudyConfig:
    """Preset ``forecast``, its horizons widened to ``horizons`` (its reach decides the
    samples, so that they are those of an exogen forecast study)."""
    preset = build_config({"preset": "forecast"})
    wanted = sorted(set(preset.horizons) | set(horizons))
    return build_config({"preset": "forecast", "horizons": wanted})


def load_participant(config: StudyConfig, participant: int, tasks: Sequence[str]) -> dict:
    """Each task's samples (horizon 1, the study's reach) and rollout windows."""
    dataset = exogen.get_dataset(config.dataset.name)
    reach = config.reach()
    data = {}
    for task in tasks:
        frame = dataset.load_task(participant, task)
        data[task] = TaskData(
            samples=build_samples(
                frame, history=HISTORY, history_form=HISTORY_FORM, horizon=1, reach=reach
            ),
            windows=rollout_windows(
                frame, before=reach.before, steps=reach.after, stride=config.rollout_stride
            ),
        )
    return data


def score_fold(
    config: StudyConfig,
    contender: Contender,
    where: tuple[int, str, int],
    fitted: Any,
    tests: dict[str, tuple[Samples, Windows]],
    horizons: Sequence[int],
    outcome: Outcome,
) -> None:
    """Score one fitted fold model on every test set; append exogen's result rows."""
    participant, home, fold = where
    predict = guarded(fitted.predict)
    for task, (samples, windows) in tests.items():
        head = (participant, contender.name, home, fold, task)
        if 1 in horizons:
            seed = derived_seed(config.seed, participant, task, "test")
            target = restrict(samples, config.max_test_samples, seed)
            assert target.last_step is not None  # the study's reach has a row back
            outcome.add(head, "direct", 1, (target.Y, predict(target.X), target.last_step))
        for horizon, *arrays in rollouts(predict, windows, horizons):
            outcome.add(head, "rollout", horizon, tuple(arrays))


def run_home(
    config: StudyConfig,
    participant: int,
    home: str,
    data: dict[str, TaskData],
    args: argparse.Namespace,
    outcome: Outcome,
) -> None:
    """Every contender on every fold of one home task."""
    samples = data[home].samples
    for fold, (train, test) in enumerate(fold_indices(len(samples), config.n_folds)):
        seed = derived_seed(config.seed, participant, home, fold)
        training = restrict(samples.take(train), args.max_train, seed)
        held_out = samples.take(test)
        tests = {
            task: (held_out, data[task].windows.within(held_out.row))
            if task == home
            else (data[task].samples, data[task].windows)
            for task in data
        }
        for contender in CONTENDERS:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                started = time.perf_counter()
                fitted = contender.build().fit(training.X, training.Y)
                outcome.fit_seconds[contender.name].append(time.perf_counter() - started)
                where = (participant, home, fold)
                score_fold(config, contender, where, fitted, tests, args.horizons, outcome)
            for item in caught:
                text = " ".join(str(item.message).split())[:120]
                outcome.warnings[f"{contender.name}: {item.category.__name__}: {text}"] += 1


# ---- the table --------------------------------------------------------------------------


def summary(outcome: Outcome) -> pd.DataFrame:
    """One row per (contender, prediction, horizon): skill medians, share, divergence,
    fit time."""
    results = outcome.rows.table().drop(columns=list(TRAINING_COLUMNS))
    table = skill_table(results)
    wide = table.pivot_table(
        index=["algorithm", "prediction", "horizon"],
        columns="reference",
        values=["within_median", "cross_median", "cross_positive_share", "cross_cells"],
    )
    wide.columns = [f"{stat}:{reference}" for stat, reference in wide.columns]
    wide = wide.reset_index()
    keys = list(zip(wide["algorithm"], wide["prediction"], wide["horizon"], strict=True))
    rollout = [(k[0], "rollout", k[2]) if k[1] == "rollout_finite" else k for k in keys]
    wide["diverged"] = [
        f"{outcome.diverged_sets[k]}/{outcome.sets[k]} "
        f"({outcome.diverged_rows[k] / max(outcome.scored_rows[k], 1):.1%})"
        for k in rollout
    ]
    wide["fit_wall_s"] = [float(np.median(outcome.fit_seconds[k[0]])) for k in keys]
    order = {c.name: i for i, c in enumerate(CONTENDERS)}
    wide = wide.sort_values(["algorithm", "prediction", "horizon"], key=_order_key(order))
    return wide.reset_index(drop=True)


def _order_key(order: dict[str, int]) -> Callable[[pd.Series], pd.Series]:
    def key(column: pd.Series) -> pd.Series:
        return column.map(order) if column.name == "algorithm" else column

    return key


PREDICTIONS = {
    "direct": "one-step",
    "rollout": "rollout",
    "rollout_finite": "rollout, finite",
}
COLUMNS = (
    f"{'library':<11}{'model':<21}{'prediction':<16}{'horizon':<13}{'within median':>18}"
    f"{'cross median':>18}{'cross cells > 0':>18}{'diverged':>14}{'fit s':>7}"
)
PAIR = "vs zero  vs same"
SUBHEAD = f"{'':<61}{PAIR:>18}{PAIR:>18}{PAIR:>18}{'sets (rows)':>14}{'wall':>7}"


def skill_text(value: float) -> str:
    """A skill in 9 characters: 3 decimals near the references, fewer far below them."""
    if not np.isfinite(value) or abs(value) < 100:
        return f"{value:>+9.3f}"
    return f"{value:>+9.0f}" if abs(value) < 1e6 else f"{value:>+9.1e}"


def print_table(wide: pd.DataFrame) -> None:
    """The summary, one line per (model, prediction, horizon)."""
    by_name = {c.name: c for c in CONTENDERS}
    print(COLUMNS)
    print(SUBHEAD)
    for values in wide.to_dict("records"):
        if values["prediction"] == "rollout_finite" and values["diverged"].startswith("0/"):
            continue  # nothing diverged: the same numbers as the rollout line
        contender = by_name[values["algorithm"]]
        pairs = [
            skill_text(values[f"{stat}:zero_delta"]) + skill_text(values[f"{stat}:same_step"])
            for stat in ("within_median", "cross_median")
        ]
        share = [values[f"cross_positive_share:{ref}"] for ref in ("zero_delta", "same_step")]
        horizon = f"{values['horizon']} ({50 * values['horizon']} ms)"
        print(
            f"{contender.library:<11}{contender.label:<21}"
            f"{PREDICTIONS[values['prediction']]:<16}{horizon:<13}{pairs[0]:>18}{pairs[1]:>18}"
            f"{share[0]:>9.0%}{share[1]:>9.0%}{values['diverged']:>14}{values['fit_wall_s']:>7.2f}"
        )
    print(
        "skill = 1 - MSE_model / MSE_reference (zero_delta, same_step), mean over the 4 "
        "outputs, cell = fold mean per (participant, home, test task); a diverged row counts "
        "as infinite error (-inf); 'rollout, finite' scores only the rollouts that did not "
        "diverge, against the references on those same windows (shown when some "
        "diverged; diverged = its rollout's); fit s = median wall seconds per fit"
    )


def parse_args() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", default=None, help="e.g. 1,2 (default: all)")
    parser.add_argument("--tasks", default=None, help="e.g. H,V (default: all)")
    parser.add_argument("--horizons", default="1,10", help="steps of 50 ms (default 1,10)")
    parser.add_argument(
        "--max-train",
        type=int,
        default=DEFAULT_MAX_TRAIN,
        help=f"training samples per fold, seeded subsample (default {DEFAULT_MAX_TRAIN})",
    )
    parser.add_argument("--csv", type=Path, default=None, help="write the summary table here")
    args = parser.parse_args()
    args.horizons = sorted({int(h) for h in args.horizons.split(",")})
    return args


def main() -> None:
    args = parse_args()
    started = time.perf_counter()
    config = study_config(args.horizons)
    dataset = exogen.get_dataset(config.dataset.name)
    participants = (
        [int(p) for p in args.participants.split(",")]
        if args.participants
        else list(dataset.participants())
    )
    tasks = args.tasks.split(",") if args.tasks else list(dataset.tasks())
    print(
        f"pysindy {version('pysindy')}, sysidentpy {version('sysidentpy')}, "
        f"numpy {version('numpy')}; participants {participants}, tasks {tasks}, "
        f"horizons {args.horizons}, max train {args.max_train}, reach {config.reach()}, "
        f"direct test sets capped at {config.max_test_samples}, rollout stride "
        f"{config.rollout_stride}"
    )
    outcome = Outcome()
    with threadpool_limits(1):
        for participant in participants:
            data = load_participant(config, participant, tasks)
            if participant == participants[0]:
                first = data[tasks[0]].samples
                frame = dataset.load_task(participant, tasks[0])
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # the same as the fits' (counted there)
                    gap = check_narx_rows(frame, restrict(first, args.max_train, 0), first)
                print(f"NARX rows vs FROLS.predict(steps_ahead=1): max |difference| {gap:.2e}")
            for home in tasks:
                run_home(config, participant, home, data, args, outcome)
    wide = summary(outcome)
    print_table(wide)
    if args.csv is not None:
        wide.to_csv(args.csv, index=False)
    for message, count in outcome.warnings.most_common(5):
        print(f"warning x{count}: {message}")
    print(f"total wall time {time.perf_counter() - started:.1f} s")


if __name__ == "__main__":
    main()
