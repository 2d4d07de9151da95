"""The synthetic MyoPro: two damped joints, a wearer who tracks a reference with sEMG
efforts, the device's threshold rule, and the gyro Kalman filter of the real pipeline.

One step of ``DT`` seconds, per joint (elbow: biceps/triceps; wrist: hand close/open), with
``theta`` the joint angle and ``omega`` the filtered rate the device logs (deg, deg/s):

    muscle   = muscle_gain * (e_flex - e_ext)
    assist   = clip(assist_gain * (max(0, e_flex - T_flex) - max(0, e_ext - T_ext)),
                    -assist_max, assist_max)
    passive  = gravity * sin(theta + gravity_offset) + stiffness * theta
    alpha    = muscle + assist - passive - damping * omega             (deg/s^2)
    rate     = omega + DT * alpha + rate_noise * N(0, 1)               (gyro reading, deg/s)

and the gyro reading goes through ``exogen.kalman.linear_kalman`` (published
parameters), which gives the logged angle ``psi`` and rate ``omega`` of the next row. In
the filter's steady state that is exactly

    psi[t+1]   = psi[t] + dt_kf * rate[t+1]
    omega[t+1] = omega[t] + gain * (rate[t+1] - omega[t])

with ``dt_kf = 1/128`` s and ``gain`` the filter's steady-state Kalman gain
(``steady_state_gain``). The joint's angle is ``theta = psi * DT / dt_kf``: the logged
angle is 0.156 of the simulated one, the quirk of the published recipe, which integrates
at 1/128 s rows that come every 50 ms.

Why the joint's velocity memory is the *filtered* rate: then the 12 logged inputs are the
complete state of the simulation, the assumption of the paper's model
``x[t+1] = x[t] + f(x, u, v)`` holds exactly, and ``f`` is known (``expected_delta``). A
limb whose own velocity is hidden behind the filter's lag would make the best possible
model depend on the past, and no ceiling could be computed.

The wearer (``_efforts``) is a PD tracker with feedforward through an exact model of the
limb, blind to the device's assistance; the net demand is split into an agonist effort
(positive part) and an antagonist effort, on top of a co-contraction level, with
multiplicative and additive sEMG noise, rounded to integers and saturated to 0..100. The
joint responds to the logged (noisy, rounded, saturated) efforts.
"""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass

import numba
import numpy as np

from exogen.kalman import linear_kalman
from exogen.kalman_params import KalmanParams

#: time step of the simulated dynamics, s (the devices log rows at about 20 Hz)
DT = 0.05
#: still samples fed to the filter before the first logged row, so that its gain has
#: reached its steady state (to machine precision) when logging starts
WARMUP = 256
EFFORT_MAX = 100


@dataclass(frozen=True)
class JointParams:
    """The limb and the device at one joint, in units of angular acceleration (deg/s^2)."""

    #: deg/s^2 per effort unit of (flexor - extensor) effort
    muscle_gain: float
    #: deg/s^2 per effort unit above the threshold
    assist_gain: float
    #: the motor's largest assistance, deg/s^2
    assist_max: float
    #: gravity's largest pull, deg/s^2
    gravity: float
    #: absolute joint angle at the start pose, deg (where theta = 0)
    gravity_offset: float
    #: passive stiffness, 1/s^2
    stiffness: float
    #: viscous damping, 1/s
    damping: float


@dataclass(frozen=True)
class WearerParams:
    """How the wearer drives one joint."""

    #: angle-error gain, 1/s^2
    kp: float
    #: velocity-error gain, 1/s
    kd: float
    #: co-contraction effort of both muscles, effort units
    cocontraction: float


@dataclass(frozen=True)
class Participant:
    """One simulated wearer: limbs, control and noise. Joint order: elbow, wrist."""

    joints: tuple[JointParams, JointParams]
    wearer: tuple[WearerParams, WearerParams]
    #: standard deviation of the gyro reading around the joint's rate, deg/s
    rate_noise: float
    #: relative and absolute (effort units) standard deviation of the sEMG efforts
    effort_noise_rel: float
    effort_noise_abs: float

    def plant_array(self) -> np.ndarray:
        return np.array([astuple(j) for j in self.joints], dtype=np.float64)

    def wearer_array(self) -> np.ndarray:
        return np.array([astuple(w) for w in self.wearer], dtype=np.float64)


#: participant parameters are drawn from this fixed stream (with the participant number),
#: not from the dataset's seed: the seed changes the noise, not the people
PARTICIPANT_STREAM = 20240627


def participant_params(participant: int, noise: float = 1.0) -> Participant:
    """Participant ``participant`` (1, 2, ...): each gain drawn within +-20% of a nominal
    value; noise levels 0.7, 1.05, 1.4 times nominal for participants 1, 2, 3 (then
    repeating), all scaled by ``noise`` (0 gives a deterministic simulation)."""
    rng = np.random.default_rng([PARTICIPANT_STREAM, participant])
    level = noise * (0.7 + 0.35 * ((participant - 1) % 3))

    def vary(value: float) -> float:
        return float(value * rng.uniform(0.8, 1.2))

    elbow = JointParams(
        muscle_gain=vary(9.0),
        assist_gain=vary(8.0),
        assist_max=vary(450.0),
        gravity=vary(220.0),
        gravity_offset=vary(30.0),
        stiffness=vary(0.5),
        damping=vary(2.0),
    )
    wrist = JointParams(
        muscle_gain=vary(10.0),
        assist_gain=vary(9.0),
        assist_max=vary(400.0),
        gravity=0.0,
        gravity_offset=0.0,
        stiffness=vary(4.0),
        damping=vary(2.5),
    )
    elbow_wearer = WearerParams(kp=vary(6.0), kd=vary(3.0), cocontraction=vary(6.0))
    wrist_wearer = WearerParams(kp=vary(6.0), kd=vary(3.0), cocontraction=vary(6.0))
    return Participant(
        joints=(elbow, wrist),
        wearer=(elbow_wearer, wrist_wearer),
        rate_noise=level * 2.0,
        effort_noise_rel=level * 0.08,
        effort_noise_abs=level * 2.0,
    )


def steady_state_gain(params: KalmanParams = KalmanParams()) -> float:
    """The rate gain of the gyro filter once its covariance has converged.

    The rate part of the filter is a scalar random-walk filter: the prior variance ``p``
    solves ``p = p * R / (p + R) + Q_rate``, so ``p = (Q + sqrt(Q^2 + 4 Q R)) / 2`` and the
    gain is ``p / (p + R)`` (about 0.095 with the published parameters). The angle's gain
    then converges to ``dt * (1 - gain)``, which makes the angle the plain integral of
    the gyro reading.
    """
    q, r = params.Q_rate, params.R
    prior = (q + math.sqrt(q * q + 4.0 * q * r)) / 2.0
    return prior / (prior + r)


@numba.njit(cache=True)
def _acceleration(
    theta: float, omega: float, e_flex: float, e_ext: float, t_flex: float, t_ext: float, joint
) -> float:
    """``alpha`` of the module docstring; ``joint`` is a ``JointParams`` row."""
    muscle_gain, assist_gain, assist_max, gravity, offset, stiffness, damping = (
        joint[0],
        joint[1],
        joint[2],
        joint[3],
        joint[4],
        joint[5],
        joint[6],
    )
    assist = assist_gain * (max(0.0, e_flex - t_flex) - max(0.0, e_ext - t_ext))
    assist = min(max(assist, -assist_max), assist_max)
    passive = gravity * math.sin(math.radians(theta + offset)) + stiffness * theta
    return muscle_gain * (e_flex - e_ext) + assist - passive - damping * omega


@numba.njit(cache=True)
def _efforts(
    theta: float,
    omega: float,
    ref: float,
    ref_rate: float,
    ref_accel: float,
    gain: float,
    joint,
    wearer,
    noise_flex: float,
    noise_ext: float,
    scale_flex: float,
    scale_ext: float,
) -> tuple[float, float]:
    """The wearer's (flexor, extensor) efforts: integers 0..100 stored as floats."""
    muscle_gain, gravity, offset, stiffness, damping = (
        joint[0],
        joint[3],
        joint[4],
        joint[5],
        joint[6],
    )
    kp, kd, cocontraction = wearer[0], wearer[1], wearer[2]
    # the filtered rate moves by gain * DT * alpha per step: the wearer asks for the
    # acceleration that makes it follow the reference
    wanted = (ref_accel + kp * (ref - theta) + kd * (ref_rate - omega)) / gain
    passive = gravity * math.sin(math.radians(theta + offset)) + stiffness * theta
    demand = (wanted + passive + damping * omega) / muscle_gain
    flex = (cocontraction + max(demand, 0.0)) * scale_flex + noise_flex
    ext = (cocontraction + max(-demand, 0.0)) * scale_ext + noise_ext
    flex = min(max(round(flex), 0.0), EFFORT_MAX)
    ext = min(max(round(ext), 0.0), EFFORT_MAX)
    return flex, ext


@numba.njit(cache=True)
def _closed_loop(
    ref: np.ndarray,
    ref_rate: np.ndarray,
    ref_accel: np.ndarray,
    thresholds: np.ndarray,
    plant: np.ndarray,
    wearer: np.ndarray,
    effort_noise: np.ndarray,
    effort_scale: np.ndarray,
    rate_noise: np.ndarray,
    gain: float,
    dt: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Gyro readings (n, 2) and efforts (n, 4) of one recording, starting at rest.

    The filter's steady-state recursion stands in for the filter while the loop runs;
    the logged columns are then computed by the filter itself from the readings.
    """
    n = ref.shape[0]
    rates = np.empty((n, 2))
    efforts = np.empty((n, 4))
    theta = np.zeros(2)
    omega = np.zeros(2)
    for t in range(n):
        for j in range(2):
            if t == 0:
                rates[0, j] = rate_noise[0, j]  # at rest before the first row
            else:
                flex, ext = efforts[t - 1, 2 * j], efforts[t - 1, 2 * j + 1]
                alpha = _acceleration(
                    theta[j],
                    omega[j],
                    flex,
                    ext,
                    thresholds[t - 1, 2 * j],
                    thresholds[t - 1, 2 * j + 1],
                    plant[j],
                )
                rates[t, j] = omega[j] + dt * alpha + rate_noise[t, j]
            theta[j] += dt * rates[t, j]
            omega[j] += gain * (rates[t, j] - omega[j])
            efforts[t, 2 * j], efforts[t, 2 * j + 1] = _efforts(
                theta[j],
                omega[j],
                ref[t, j],
                ref_rate[t, j],
                ref_accel[t, j],
                gain,
                plant[j],
                wearer[j],
                effort_noise[t, 2 * j],
                effort_noise[t, 2 * j + 1],
                effort_scale[t, 2 * j],
                effort_scale[t, 2 * j + 1],
            )
    return rates, efforts


def simulate(
    participant: Participant,
    ref: np.ndarray,
    thresholds: np.ndarray,
    rng: np.random.Generator,
    kalman: KalmanParams = KalmanParams(),
) -> tuple[np.ndarray, np.ndarray]:
    """Simulate one recording: logged states (n, 4) in ``schema.STATE`` order and efforts
    (n, 4) in ``schema.USER_ACTION`` order, for reference angles ``ref`` (n, 2, deg) and
    thresholds (n, 4) in ``schema.ROBOT_ACTION`` order."""
    n = len(ref)
    ref_rate = np.gradient(ref, DT, axis=0)
    ref_accel = np.gradient(ref_rate, DT, axis=0)
    effort_noise = participant.effort_noise_abs * rng.standard_normal((n, 4))
    effort_scale = 1.0 + participant.effort_noise_rel * rng.standard_normal((n, 4))
    rate_noise = participant.rate_noise * rng.standard_normal((n, 2))
    rates, efforts = _closed_loop(
        np.ascontiguousarray(ref, dtype=np.float64),
        ref_rate,
        ref_accel,
        thresholds.astype(np.float64),
        participant.plant_array(),
        participant.wearer_array(),
        effort_noise,
        effort_scale,
        rate_noise,
        steady_state_gain(kalman),
        DT,
    )
    states = np.empty((n, 4))
    for j in range(2):
        angle, rate = linear_kalman(np.concatenate([np.zeros(WARMUP), rates[:, j]]), kalman)
        states[:, 2 * j] = angle[WARMUP:]
        states[:, 2 * j + 1] = rate[WARMUP:]
    return states, efforts


@numba.njit(cache=True)
def _expected_delta_loop(
    X: np.ndarray, plant: np.ndarray, gain: float, dt: float, dt_kf: float
) -> np.ndarray:
    out = np.empty((X.shape[0], 4))
    for i in range(X.shape[0]):
        for j in range(2):
            psi, omega = X[i, 2 * j], X[i, 2 * j + 1]
            alpha = _acceleration(
                psi * dt / dt_kf,
                omega,
                X[i, 8 + 2 * j],
                X[i, 9 + 2 * j],
                X[i, 4 + 2 * j],
                X[i, 5 + 2 * j],
                plant[j],
            )
            rate = omega + dt * alpha
            out[i, 2 * j] = dt_kf * rate
            out[i, 2 * j + 1] = gain * dt * alpha
    return out


def expected_delta(
    participant: Participant, X: np.ndarray, kalman: KalmanParams = KalmanParams()
) -> np.ndarray:
    """E[x[t+1] - x[t] | inputs at t]: (n, 4) in ``schema.STATE`` order, for ``X`` (n, 12)
    in ``schema.INPUTS`` order."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    if X.ndim != 2 or X.shape[1] != 12:
        raise ValueError(f"X must have shape (n, 12) in schema.INPUTS order, got {X.shape}")
    return _expected_delta_loop(
        X, participant.plant_array(), steady_state_gain(kalman), DT, kalman.dt
    )


def delta_noise_std(participant: Participant, kalman: KalmanParams = KalmanParams()) -> np.ndarray:
    """Standard deviation of ``x[t+1] - x[t] - expected_delta``, (4,) in ``schema.STATE``
    order: the gyro noise as the filter passes it on (``dt_kf`` to the angle, the gain to
    the rate)."""
    gain = steady_state_gain(kalman)
    per_joint = [kalman.dt * participant.rate_noise, gain * participant.rate_noise]
    return np.array(per_joint * 2)
