"""The two-state gyro Kalman filter against hand-computed values, an independent matrix
implementation, known limits, and its unscented twin."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from exogen.errors import ConfigError
from exogen.kalman import linear_kalman, unscented_kalman
from exogen.kalman_params import KalmanParams


def matrix_kalman(z: np.ndarray, p: KalmanParams) -> tuple[np.ndarray, np.ndarray]:
    """The textbook filter in matrix form (update, then predict), as a reference."""
    F = np.array([[1.0, p.dt], [0.0, 1.0]])
    H = np.array([[0.0, 1.0]])
    Q = np.diag([p.Q_angle, p.Q_rate])
    x, P = np.zeros((2, 1)), p.P0 * np.eye(2)
    out = np.empty((len(z), 2))
    for i, zi in enumerate(z):
        S = H @ P @ H.T + p.R
        K = P @ H.T / S
        x = x + K * (zi - (H @ x))
        P = (np.eye(2) - K @ H) @ P
        x, P = F @ x, F @ P @ F.T + Q
        out[i] = x[:, 0]
    return out[:, 0], out[:, 1]


OTHER = KalmanParams(dt=0.05, R=2.0, Q_angle=0.01, Q_rate=0.3, P0=5.0)


def random_rate(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(0.0, 3.0, n)) + rng.normal(0.0, 1.0, n)


def test_first_step_by_hand() -> None:
    # P = I, x = 0: gain on the rate 1 / (1 + R) = 1 / 1.1, so z = 1.1 gives rate 1 exactly
    # and the angle one step of it: dt * 1.
    angle, rate = linear_kalman(np.array([1.1]))
    assert rate[0] == pytest.approx(1.0, abs=1e-15)
    assert angle[0] == pytest.approx(1 / 128, abs=1e-15)


def test_second_step_by_hand() -> None:
    # after step 1: P_rate = 0.1/1.1 + 0.001, P_angle,rate = dt * 0.1/1.1; with z1 = 1 (the
    # predicted rate) the innovation is 0 and the state moves by one more step of dt * 1.
    angle, rate = linear_kalman(np.array([1.1, 1.0]))
    assert rate[1] == pytest.approx(1.0, abs=1e-15)
    assert angle[1] == pytest.approx(2 / 128, abs=1e-15)


@pytest.mark.parametrize("params", [KalmanParams(), OTHER], ids=["defaults", "other"])
def test_matches_the_matrix_form(params: KalmanParams) -> None:
    z = random_rate(3000, seed=1)
    angle, rate = linear_kalman(z, params)
    ref_angle, ref_rate = matrix_kalman(z, params)
    np.testing.assert_allclose(rate, ref_rate, rtol=0, atol=1e-9)
    np.testing.assert_allclose(angle, ref_angle, rtol=0, atol=1e-9)


def test_constant_rate_is_tracked_and_integrated() -> None:
    angle, rate = linear_kalman(np.full(3000, 30.0))
    assert rate[-1] == pytest.approx(30.0, abs=1e-9)
    assert np.diff(angle)[-100:] == pytest.approx(np.full(100, 30.0 / 128), abs=1e-9)


def test_zero_rate_stays_at_rest() -> None:
    angle, rate = linear_kalman(np.zeros(50))
    assert not angle.any() and not rate.any()


@pytest.mark.parametrize("params", [KalmanParams(), OTHER], ids=["defaults", "other"])
def test_unscented_filter_gives_the_same_numbers(params: KalmanParams) -> None:
    z = random_rate(1500, seed=2)
    angle, rate = linear_kalman(z, params)
    u_angle, u_rate = unscented_kalman(z, params)
    # the angle integrates to ~1000 deg: rounding is relative there
    np.testing.assert_allclose(u_rate, rate, rtol=1e-11, atol=1e-9)
    np.testing.assert_allclose(u_angle, angle, rtol=1e-11, atol=1e-9)


@pytest.mark.parametrize("field", ["dt", "R", "P0"])
def test_non_positive_parameter_is_a_config_error(field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        KalmanParams(**{field: 0.0})


def test_negative_process_noise_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="Q_rate"):
        KalmanParams(Q_rate=-1e-3)


def test_rate_must_be_one_dimensional() -> None:
    with pytest.raises(ValueError, match="one-dimensional"):
        linear_kalman(np.zeros((3, 2)))


def test_the_module_imports_and_filters_without_filterpy():
    # filterpy serves the unscented filter only; with it unimportable (None in sys.modules)
    # the module still imports and the linear filter runs. A subprocess, so this session
    # keeps its filterpy.
    code = (
        "import sys; sys.modules['filterpy'] = None\n"
        "from exogen.kalman import linear_kalman\n"
        "angle, rate = linear_kalman([1.0, 1.0, 1.0])\n"
        "print(len(angle), 'filterpy' in sys.modules and sys.modules['filterpy'] is not None)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["3", "False"]
