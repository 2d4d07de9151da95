"""Rollout against the closed form of a linear system.

The recorded states follow ``x[t+1] = A0 x[t] + A1 x[t-1] + A2 x[t-2] + B0 u[t] + B1 u[t-1]``
with ``u`` the 8 recorded thresholds and efforts. With ``z[t] = (x[t], x[t-1], x[t-2])``
and ``w[t] = (u[t], u[t-1])`` this is ``z[t+1] = M z[t] + N w[t]``, so a rollout of the
exact one-step model from ``t0`` must give

    z[t0+h] = M^h z[t0] + sum_k M^(h-1-k) N w[t0+k]      (k = 0 .. h-1)

a matrix power computed here, not by stepping. History 0 is the first-order system
(``A1 = A2 = B1 = 0``), history 1 and 2 need the history rebuilt from the predicted
states at every step. Measured over 20 steps (states up to 8 in size): the exact model
matches the closed form to 5.3e-15, a ``LinearRegression`` fitted on the study's own
noise-free samples to 1.4e-14; the tolerance is 1e-12 (TOL) for both.
"""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.linear_model import LinearRegression

from exogen.data.schema import INPUTS, STATE
from exogen.evaluation.rollout import roll_out, rollout_targets
from exogen.models.recipe import ModelRecipe
from exogen.models.references import SameStepRegressor, ZeroDeltaRegressor
from exogen.samples import build_samples, rollout_windows
from tests.evaluation.forecast_fakes import blocks_of, canonical_frame


def recipe(history: int, form: str = "differences") -> ModelRecipe:
    """A one-step model of the state changes reading every input and its history."""
    return ModelRecipe(INPUTS, history=history, history_form=form)


N_STATE, N_EXO = len(STATE), len(INPUTS) - len(STATE)
#: blocks of these lengths: a 5-row block has no 20-step rollout, a 7-row block no 2-back
LENGTHS = [40, 5, 64, 7, 52]
STEPS = 20
TOL = 1e-12


def system(history: int, seed: int = 1) -> dict[str, np.ndarray]:
    """Random coefficients of the lags the history covers (the others zero), shrunk until
    the system is stable (spectral radius of M below 0.97)."""
    rng = np.random.default_rng([seed, history])
    lags = [rng.normal(size=(N_STATE, N_STATE)) * (j <= history) for j in range(3)]
    B = [rng.normal(size=(N_STATE, N_EXO)) * 0.1, rng.normal(size=(N_STATE, N_EXO)) * 0.1]
    B[1] = B[1] * (history >= 1)
    while np.abs(np.linalg.eigvals(companion(lags))).max() >= 0.97:
        lags = [0.9 * lag for lag in lags]
    return {"A": np.hstack(lags), "B": np.hstack(B)}


def companion(lags: list[np.ndarray]) -> np.ndarray:
    """M of the module docstring: z[t+1] = M z[t] (without the inputs)."""
    M = np.zeros((3 * N_STATE, 3 * N_STATE))
    M[:N_STATE] = np.hstack(lags)
    M[N_STATE : 2 * N_STATE, :N_STATE] = np.eye(N_STATE)
    M[2 * N_STATE :, N_STATE : 2 * N_STATE] = np.eye(N_STATE)
    return M


def recorded_frame(coefficients: dict[str, np.ndarray], noise: float = 0.0, seed: int = 2):
    """States simulated by the recursion from 3 rows before the frame (continuing across
    blocks, which only decide where rollouts may go), plus process noise of standard
    deviation ``noise``; thresholds constant per block, efforts random, all of order 1.
    With noise the recorded states after t0 differ from the closed form of the model: a
    rollout that read them would fail."""
    rng = np.random.default_rng(seed)
    block = blocks_of(LENGTHS)
    n = len(block) + 3
    thresholds = rng.integers(10, 50, size=(len(LENGTHS), 4)).astype(float)[np.r_[0, 0, 0, block]]
    exogenous = np.hstack([thresholds, rng.uniform(0, 100, size=(n, 4))]) / 50
    x = np.zeros((n, N_STATE))
    x[:3] = rng.normal(size=(3, N_STATE))
    for t in range(2, n - 1):
        lagged = np.r_[x[t], x[t - 1], x[t - 2]]
        now_and_before = np.r_[exogenous[t], exogenous[t - 1]]
        x[t + 1] = coefficients["A"] @ lagged + coefficients["B"] @ now_and_before
        x[t + 1] += noise * rng.standard_normal(N_STATE)
    return canonical_frame(x[3:], exogenous[3:], block)


class ExactLinear(RegressorMixin, BaseEstimator):
    """The one-step model of the system, reading the study's inputs (the 12 paper inputs,
    then ``history`` blocks of 12, laid out as ``exogen.samples.history`` documents)."""

    def __init__(self, A=None, B=None, history: int = 0, form: str = "differences"):
        self.A, self.B, self.history, self.form = A, B, history, form

    def fit(self, X, y):
        return self

    def predict(self, X):
        width = len(INPUTS)
        blocks = [X[:, j * width : (j + 1) * width] for j in range(self.history + 1)]
        values = [blocks[0]]  # c[t], c[t-1], ...: rebuilt from the history blocks
        for j in range(1, self.history + 1):
            values.append(blocks[j] if self.form == "lagged" else values[-1] - blocks[j])
        while len(values) < 3:
            values.append(np.zeros_like(blocks[0]))
        states = np.hstack([v[:, :N_STATE] for v in values])
        inputs = np.hstack([values[0][:, N_STATE:], values[1][:, N_STATE:]])
        return states @ self.A.T + inputs @ self.B.T - values[0][:, :N_STATE]


def closed_form(coefficients, frame, start: int, steps: int) -> np.ndarray:
    """x[start + h] for h = 0..steps by the matrix power (rows of the frame)."""
    A, B = coefficients["A"], coefficients["B"]
    M = companion([A[:, j * N_STATE : (j + 1) * N_STATE] for j in range(3)])
    N = np.zeros((3 * N_STATE, 2 * N_EXO))
    N[:N_STATE] = B
    x = frame.loc[:, list(STATE)].to_numpy()
    u = frame.loc[:, list(INPUTS[N_STATE:])].to_numpy()
    # a lag before the frame has a zero coefficient (start >= history)
    z0 = np.concatenate([x[start - j] if start >= j else np.zeros(N_STATE) for j in range(3)])
    out = []
    for h in range(steps + 1):
        total = np.linalg.matrix_power(M, h) @ z0
        for k in range(h):
            w = np.r_[u[start + k], u[start + k - 1] if start + k >= 1 else np.zeros(N_EXO)]
            total = total + np.linalg.matrix_power(M, h - 1 - k) @ N @ w
        out.append(total[:N_STATE])
    return np.array(out)


def starts_by_hand(history: int, steps: int, stride: int) -> list[int]:
    """Every ``stride``-th row with ``history`` rows before and ``steps`` after it in its
    block, counted over the blocks one by one."""
    candidates, first = [], 0
    for length in LENGTHS:
        candidates += [first + i for i in range(length) if i >= history and length - 1 - i >= steps]
        first += length
    return candidates[::stride]


@pytest.mark.parametrize(
    ("history", "form"), [(0, "differences"), (1, "differences"), (2, "differences"), (2, "lagged")]
)
def test_rollout_of_the_exact_model_is_the_matrix_power(history, form):
    coefficients = system(history)
    frame = recorded_frame(coefficients, noise=0.1)
    windows = rollout_windows(frame, before=history, steps=STEPS, stride=3)
    assert windows.rows.tolist() == starts_by_hand(history, STEPS, 3)
    model = ExactLinear(coefficients["A"], coefficients["B"], history, form)
    trajectory = roll_out(model, windows, recipe(history, form))
    assert INPUTS[:N_STATE] == STATE
    for s, start in enumerate(windows.rows):
        expected = closed_form(coefficients, frame, start, STEPS)
        np.testing.assert_allclose(trajectory[s, history:, :N_STATE], expected, rtol=0, atol=TOL)
    # the thresholds, efforts and the history before t0 stay as recorded
    np.testing.assert_array_equal(trajectory[:, :, N_STATE:], windows.values[:, :, N_STATE:])
    np.testing.assert_array_equal(trajectory[:, : history + 1], windows.values[:, : history + 1])


@pytest.mark.parametrize("history", [1, 2])
def test_a_model_fitted_on_the_study_samples_rolls_out_the_matrix_power(history):
    """A least-squares fit on ``build_samples`` (noise-free: the exact map) rolled out on
    inputs rebuilt by ``roll_out``: the features of training and rollout agree."""
    coefficients = system(history)
    frame = recorded_frame(coefficients)
    samples = build_samples(frame, history=history)
    model = LinearRegression().fit(samples.X, samples.Y)
    windows = rollout_windows(frame, before=history, steps=STEPS, stride=5)
    trajectory = roll_out(model, windows, recipe(history))
    for s, start in enumerate(windows.rows):
        expected = closed_form(coefficients, frame, start, STEPS)
        np.testing.assert_allclose(trajectory[s, history:, :N_STATE], expected, rtol=0, atol=TOL)
    truth, guess, last = rollout_targets(windows, trajectory, STEPS)
    x = frame.loc[:, list(STATE)].to_numpy()
    np.testing.assert_array_equal(truth, x[windows.rows + STEPS] - x[windows.rows])
    np.testing.assert_allclose(guess, truth, rtol=0, atol=TOL)  # the recorded ones, simulated
    np.testing.assert_array_equal(last, x[windows.rows] - x[windows.rows - 1])


def test_rollout_never_reads_a_recorded_state_after_the_start():
    coefficients = system(2)
    frame = recorded_frame(coefficients)
    windows = rollout_windows(frame, before=2, steps=STEPS, stride=4)
    model = ExactLinear(coefficients["A"], coefficients["B"], 2)
    honest = roll_out(model, windows, recipe(2))
    windows.values[:, 3:, :N_STATE] = np.nan  # every recorded state after t0 unknown
    blind = roll_out(model, windows, recipe(2))
    np.testing.assert_array_equal(blind[:, 3:, :N_STATE], honest[:, 3:, :N_STATE])


def test_naive_references_rolled_out_extrapolate_the_last_step_and_stay():
    """Constant velocity fed its own steps repeats the last recorded step h times;
    persistence stays at x[t0]: their rollouts equal their direct predictions."""
    frame = recorded_frame(system(1))
    windows = rollout_windows(frame, before=1, steps=STEPS, stride=2)
    x = frame.loc[:, list(STATE)].to_numpy()
    step = x[windows.rows] - x[windows.rows - 1]
    dummy = np.zeros((2, N_STATE))
    same = SameStepRegressor(horizon=1).fit(dummy, dummy)
    extrapolated = roll_out(
        same, windows, ModelRecipe(INPUTS, reads_inputs=False, reads_last_step=True)
    )
    zero = ZeroDeltaRegressor().fit(np.zeros((2, len(INPUTS))), dummy)
    stayed = roll_out(zero, windows, recipe(0))
    for h in range(STEPS + 1):
        expected = x[windows.rows] + h * step
        np.testing.assert_allclose(extrapolated[:, 1 + h, :N_STATE], expected, rtol=0, atol=TOL)
        np.testing.assert_array_equal(stayed[:, 1 + h, :N_STATE], x[windows.rows])
        if h:
            _, guess, last = rollout_targets(windows, extrapolated, h)
            np.testing.assert_allclose(guess, h * last, rtol=0, atol=TOL)
