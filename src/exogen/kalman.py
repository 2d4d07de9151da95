"""The two-state gyro Kalman filter that turns an angular rate into the Processed state.

The published Processed columns ``psi_gyro_*`` (angle, deg) and ``filtered_gyro_z_*``
(rate, deg/s) are the state of a constant-velocity Kalman filter driven by the gyro rate
alone (docs/protocol.md section 2.7; reproduced to within 2e-10 on every available file):

- state ``[psi, omega]`` from ``[0, 0]`` with covariance ``P0 * I``;
- transition ``F = [[1, dt], [0, 1]]`` with a *constant* ``dt`` (the time column is not
  used), process noise ``Q = diag(Q_angle, Q_rate)``;
- measurement ``H = [0, 1]`` (the rate), noise ``R``;
- per sample: measurement update with the rate, then time update; the output is the state
  after the time update (the prediction for the next sample).

The model is linear, so an unscented filter on it gives the same numbers up to rounding;
the paper names an "Unscented Kalman filter", and ``unscented_kalman`` is that filter
(filterpy, Merwe sigma points). ``linear_kalman`` is the fast path used by the pipeline.
"""

from __future__ import annotations

import numba
import numpy as np

from exogen.errors import ExogenError
from exogen.kalman_params import KalmanParams


def _checked_rate(rate_deg_s: np.ndarray) -> np.ndarray:
    rate = np.asarray(rate_deg_s, dtype=np.float64)
    if rate.ndim != 1:
        raise ValueError(f"rate must be one-dimensional, got shape {rate.shape}")
    return np.ascontiguousarray(rate)


def linear_kalman(
    rate_deg_s: np.ndarray, params: KalmanParams = KalmanParams()
) -> tuple[np.ndarray, np.ndarray]:
    """Angle (deg) and filtered rate (deg/s): the state after each predict step."""
    rate = _checked_rate(rate_deg_s)
    return _linear_kalman_loop(rate, params.dt, params.R, params.Q_angle, params.Q_rate, params.P0)


@numba.njit(cache=True)
def _linear_kalman_loop(
    z: np.ndarray, dt: float, r: float, q_angle: float, q_rate: float, p0: float
) -> tuple[np.ndarray, np.ndarray]:
    # The 2x2 algebra written out by hand, in the same operation order as the matrix form
    # (update with H = [0, 1], then x <- F x, P <- F P F^T + Q).
    n = z.shape[0]
    angle = np.empty(n)
    rate = np.empty(n)
    psi = 0.0
    omega = 0.0
    p00, p01, p10, p11 = p0, 0.0, 0.0, p0
    for i in range(n):
        s = p11 + r
        k0 = p01 / s
        k1 = p11 / s
        innovation = z[i] - omega
        psi += k0 * innovation
        omega += k1 * innovation
        p00, p01, p10, p11 = (
            p00 - k0 * p10,
            p01 - k0 * p11,
            p10 - k1 * p10,
            p11 - k1 * p11,
        )
        psi = psi + dt * omega
        # F P F^T with F = [[1, dt], [0, 1]]
        a00 = p00 + dt * p10
        a01 = p01 + dt * p11
        p00 = a00 + dt * a01 + q_angle
        p01 = a01
        p10 = p10 + dt * p11
        p11 = p11 + q_rate
        angle[i] = psi
        rate[i] = omega
    return angle, rate


def unscented_kalman(
    rate_deg_s: np.ndarray,
    params: KalmanParams = KalmanParams(),
    *,
    alpha: float = 0.1,
    beta: float = 2.0,
    kappa: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """The same filter as an unscented Kalman filter (filterpy, Merwe scaled sigma points).

    filterpy's ``update`` reuses the sigma points of the last ``predict``, which carry
    neither the process noise nor (before the first predict) the initial state; the
    published recipe updates first. So the sigma points are redrawn from the current
    ``(x, P)`` before every update, which makes the unscented update exact for the linear
    measurement. Slow (pure Python, about 0.1 ms per sample); for checking, not for
    production.
    """
    try:
        from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter
    except ImportError:
        raise ExogenError(
            "the unscented filter needs filterpy: pip install 'exogen[unscented]'"
        ) from None

    rate = _checked_rate(rate_deg_s)
    transition = np.array([[1.0, params.dt], [0.0, 1.0]])

    def fx(x: np.ndarray, dt: float) -> np.ndarray:
        return transition @ x

    def hx(x: np.ndarray) -> np.ndarray:
        return x[1:2]

    def identity(x: np.ndarray, dt: float) -> np.ndarray:
        return x

    points = MerweScaledSigmaPoints(2, alpha=alpha, beta=beta, kappa=kappa)
    ukf = UnscentedKalmanFilter(dim_x=2, dim_z=1, dt=params.dt, hx=hx, fx=fx, points=points)
    ukf.x = np.zeros(2)
    ukf.P = np.eye(2) * params.P0
    ukf.R = np.array([[params.R]])
    ukf.Q = np.diag([params.Q_angle, params.Q_rate])
    angle = np.empty(len(rate))
    filtered = np.empty(len(rate))
    measurement = np.empty(1)
    for i, z in enumerate(rate):
        ukf.compute_process_sigmas(params.dt, fx=identity)
        measurement[0] = z
        ukf.update(measurement)
        ukf.predict()
        angle[i], filtered[i] = ukf.x
    return angle, filtered
