"""State estimation: wheel encoders, an optional gyro and a position fix into q̂, V̂.

With ``encoders`` on, the controllers read the estimate of a discrete Kalman
filter instead of the raw count differences (``estimator.filter: none``
gives those). The model, per wheel, is a constant-acceleration one driven by
white jerk: the rim travel ρ = r φ of a wheel (φ its angle) and its first
two derivatives, sampled every h,

    x = [ρ, ρ̇, ρ̈],  x_k+1 = A x_k + w_k,  A = [[1, h, h²/2], [0, 1, h], [0, 0, 1]],
    W = E[w wᵀ] = q_j [[h⁵/20, h⁴/8, h³/6], [h⁴/8, h³/3, h²/2], [h³/6, h²/2, h]],

with q_j the jerk's spectral density (``jerk_density``, m²/s⁵), measured by
the counter: z = r Δ (n + 1/2) with n = floor(φ / Δ), Δ = 2π / counts, whose
error is uniform over one count, variance V = (r Δ)² / 12. A constant
acceleration model (rather than constant velocity plus a bias) because the
robot accelerates for seconds at a time (the transient, the turns under the
disturbance): a constant-velocity filter lags a ramp in speed by an amount
that grows with the acceleration, this one follows a ramp without lag.

The two wheels have equal, independent models, so the filter of the pair is
exactly that of the travel s = (ρ_R + ρ_L)/2 and the yaw angle
ψ = (ρ_R − ρ_L)/(2R) (each with the same A, W/2 and W/(2R²), V/2 and
V/(2R²), hence the same gain): v̂ = ṡ, ŵ = ψ̇. The gain is the steady-state
one, computed once at build time by Drake
(``DiscreteTimeSteadyStateKalmanFilter``, which gives the predictor gain
L = A P Cᵀ (C P Cᵀ + V)⁻¹ with P the prior covariance of
``DiscreteAlgebraicRiccatiEquation``; the filter runs the current-estimate
form x = x⁻ + K (z − C x⁻) with K = A⁻¹ L = P Cᵀ (C P Cᵀ + V)⁻¹).

With a gyro (:class:`GyroConfig`), the yaw channel has a fourth state, the
gyro's bias b (a random walk of density ``bias_walk``, rad/s/√s), and a
second measurement, the gyro's reading g = w + b + n_g (variance σ_g²) every
``gyro.period`` samples. For a period of one sample the model is LTI and the
gain is Drake's; for a longer one, the gain depends on the phase of the
gyro's period, and the periodic steady state is found by iterating the
Riccati recursion in numpy until it repeats (:func:`periodic_gains`).

The pose is dead reckoning from the estimated velocity,
x⁻ = x + h v̄ cos(θ + h w̄/2), y⁻ = y + h v̄ sin(θ + h w̄/2), θ⁻ = θ + h w̄ (v̄, w̄
the mean of the last and the new estimate), corrected by a position fix, the
true pose plus the scenario's pose noise (``sensor_noise.q``, a localisation
system: the noise's σ_q is the fix's standard deviation), with the
steady-state gain of a random walk per coordinate: process variance
Q = h² σ̂² (σ̂² the filter's variance of v̂ for x and y, of ŵ for θ),
K = P⁻ / (P⁻ + σ_q²), P⁻ = (Q + √(Q² + 4 Q σ_q²)) / 2. A σ_q of 0 is an exact
fix (K = 1: the controllers read the true pose, as without the estimator);
``position_fix: false`` is dead reckoning alone (K = 0).
"""

import dataclasses
import math
from typing import NamedTuple

import numpy as np
from pydrake.math import DiscreteAlgebraicRiccatiEquation
from pydrake.systems.estimators import DiscreteTimeSteadyStateKalmanFilter
from pydrake.systems.framework import LeafSystem

from drake_wmr.systems.kernels import estimator as _estimator
from drake_wmr.systems.kernels.sensors import OdometryKernel
from drake_wmr.systems.sensors import Odometry, initial_odometry
from drake_wmr.systems.validation import (
    require,
    require_choice,
    require_finite,
    require_nonnegative,
    require_positive,
)

#: The estimator's choices of ``estimator.filter``.
FILTERS = ("kalman", "none")
#: The longest gyro period, in control samples (each phase has its gain).
MAX_GYRO_PERIOD = 100

#: The names of the estimator's state entries, in order (the fused loop's
#: ``estimator`` section and :class:`StateEstimator`'s state).
ESTIMATOR_STATE = (
    "count_R", "count_L", "angle_R", "angle_L", "v_true", "w_true",
    "s", "v", "a", "psi", "w", "w_dot", "gyro_bias", "x", "y", "theta",
    "gyro_phase", "gyro_yaw_rate", "rim_speed_R", "rim_speed_L",
    "samples", "sum_sq_error_v", "sum_sq_error_w", "sum_sq_raw_error_v",
    "sum_sq_raw_error_w",
)  # fmt: skip
SIZE = len(ESTIMATOR_STATE)


@dataclasses.dataclass
class EstimatorConfig:
    """The state estimator the controllers read with ``encoders`` on.

    ``filter: kalman`` (the default) runs the Kalman filter of the module
    docstring; ``none`` gives the raw count differences (what the
    controllers read before the estimator existed).
    """

    # "kalman" or "none".
    filter: str = "kalman"
    # q_j, the spectral density of each wheel's rim jerk [m²/s⁵]: the rim
    # acceleration changes over a time T by √(q_j T) (standard deviation),
    # here 0.7 m/s² over 1 ms and 7 m/s² over 0.1 s, about what the
    # traction-aware 1.7 N m limit gives the robot (F = 2 τ/r = 69 N on
    # 11 kg, 6 m/s²) within the sliding mode's switching time. It sets the
    # filter's bandwidth against the encoders' quantisation.
    jerk_density: float = 500.0
    # The filter's model of the gyro bias's drift, a random walk [rad/s/√s]
    # (with a gyro): what lets it learn a constant bias and follow a drift.
    bias_walk: float = 1e-3
    # Correct the dead-reckoned pose with the position fix (the true pose
    # plus sensor_noise.q); false: dead reckoning alone.
    position_fix: bool = True
    # With a sensor_delay, predict the delayed pose over the delay with the
    # delayed [v̂, ŵ] (the robot knows its latency); false: read it late.
    predict_delay: bool = True

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_choice("filter", self.filter, FILTERS)
        require_positive("jerk_density", self.jerk_density)
        require_positive("bias_walk", self.bias_walk)
        for name in ("position_fix", "predict_delay"):
            value = getattr(self, name)
            require(isinstance(value, bool), name, value, "be true or false")

    def active(self) -> bool:
        """Whether the Kalman filter runs (with encoders on)."""
        return self.filter == "kalman"


@dataclasses.dataclass
class GyroConfig:
    """A yaw-rate gyro on the chassis (off by default), fused by the estimator.

    Its reading at its k-th sample is g_k = w + b_0 + β_k + σ_g n_k: the true
    yaw rate, a constant bias, a random walk β (β_k+1 = β_k + σ_β √T n'_k,
    T its period, β_0 = 0) and white noise, n and n' standard normal, drawn
    from stream 1 of the scenario's random_seed (:class:`GyroTable`).
    """

    # Whether the robot has the gyro.
    enabled: bool = False
    # σ_g, the standard deviation of one reading [rad/s] (a MEMS gyro's
    # 0.014 °/s/√Hz over a 500 Hz bandwidth is 0.005 rad/s).
    noise: float = 0.005
    # b_0, the constant bias [rad/s].
    bias: float = 0.0
    # σ_β, the bias's random walk [rad/s/√s].
    bias_walk: float = 0.0
    # T / h, its sample period in control periods (a whole number).
    period: int = 1

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            isinstance(self.enabled, bool), "enabled", self.enabled, "be true or false"
        )
        require_positive("noise", self.noise)
        require_finite("bias", self.bias)
        require(abs(self.bias) <= 1.0, "bias", self.bias, "be within ±1 rad/s")
        require_nonnegative("bias_walk", self.bias_walk)
        require(
            isinstance(self.period, int)
            and not isinstance(self.period, bool)
            and 1 <= self.period <= MAX_GYRO_PERIOD,
            "period",
            self.period,
            f"be a whole number of control periods from 1 to {MAX_GYRO_PERIOD}",
        )


class GyroTable:
    """The gyro's error b_0 + β_k + σ_g n_k of every sample (seeded, a memo).

    Args:
        config: the :class:`GyroConfig`.
        seed: the scenario's random seed (stream 1 of it).
        period: the control period h [s]; the gyro samples every
            ``config.period`` of them.
        block: gyro samples drawn at a time.
    """

    def __init__(self, config: GyroConfig, seed: int, period: float, block=4096):
        config.validate()
        self.config = config
        self.period = float(period)
        sequence = np.random.SeedSequence([int(seed), 1])
        self._generator = np.random.Generator(np.random.PCG64(sequence))
        self._block = int(block)
        self._errors: list[float] = []
        self._walk = 0.0

    def error(self, t) -> float:
        """The error of the gyro's reading of the sample at or before ``t`` [rad/s].

        Args:
            t: the time [s] (rounded to the nearest control sample).
        """
        k = max(0, math.floor(t / self.period + 0.5)) // self.config.period
        c = self.config
        step = c.bias_walk * math.sqrt(c.period * self.period)
        while k >= len(self._errors):
            draws = self._generator.standard_normal((self._block, 2)).tolist()
            for noise, walk in draws:
                self._errors.append(c.bias + self._walk + c.noise * noise)
                self._walk += step * walk
        return self._errors[k]


def constant_acceleration_model(h: float, jerk_density: float):
    """``(A, W)`` of the constant-acceleration model (module docstring).

    Args:
        h: the sample period [s].
        jerk_density: q_j [m²/s⁵ or rad²/s⁵].
    """
    A = np.array([[1.0, h, h * h / 2], [0.0, 1.0, h], [0.0, 0.0, 1.0]])
    W = jerk_density * np.array(
        [
            [h**5 / 20, h**4 / 8, h**3 / 6],
            [h**4 / 8, h**3 / 3, h**2 / 2],
            [h**3 / 6, h**2 / 2, h],
        ]
    )
    return A, W


def steady_state_filter(A, C, W, V):
    """The steady-state Kalman filter of an LTI model, by Drake.

    Args:
        A: the state matrix (n x n, invertible).
        C: the measurement matrix (m x n).
        W: the process noise covariance (n x n).
        V: the measurement noise covariance (m x m, positive definite).

    Returns:
        ``(K, P_prior, P_post)``: the current-estimate gain K = A⁻¹ L (L
        Drake's predictor gain), the prior covariance (Drake's DARE) and the
        posterior (I − K C) P_prior.
    """
    A, C, W, V = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (A, C, W, V))
    L = DiscreteTimeSteadyStateKalmanFilter(A, C, W, V)
    P = DiscreteAlgebraicRiccatiEquation(A.T, C.T, W, V)
    K = np.linalg.solve(A, L)
    return K, P, (np.eye(len(A)) - K @ C) @ P


def periodic_gains(A, W, measurements, tolerance=1e-13, max_periods=100000):
    """The gains of a Kalman filter whose measurements repeat with a period.

    Iterates P⁻ ← A (I − K C_j) P⁻ Aᵀ + W, K = P⁻ C_jᵀ (C_j P⁻ C_jᵀ + V_j)⁻¹ over
    the phases j until P⁻ at phase 0 repeats to ``tolerance`` (relative).

    Args:
        A: the state matrix (n x n).
        W: the process noise covariance.
        measurements: one ``(C_j, V_j)`` per phase.
        tolerance: the relative change of P⁻ over a period that stops it.
        max_periods: the most periods iterated (then RuntimeError).

    Returns:
        ``(gains, posteriors)``: the current-estimate gain of each phase and
        its posterior covariance.
    """
    A = np.asarray(A, dtype=float)
    P = np.asarray(W, dtype=float).copy()
    n = len(A)
    for _ in range(max_periods):
        start = P
        gains, posteriors = [], []
        for C, V in measurements:
            C, V = np.atleast_2d(C), np.atleast_2d(V)
            K = P @ C.T @ np.linalg.inv(C @ P @ C.T + V)
            post = (np.eye(n) - K @ C) @ P
            gains.append(K)
            posteriors.append(post)
            P = A @ post @ A.T + W
        if np.max(np.abs(P - start)) <= tolerance * np.max(np.abs(P)):
            return gains, posteriors
    raise RuntimeError("the periodic Riccati recursion did not settle")


def random_walk_fix_gain(process: float, measurement: float) -> float:
    """The steady-state gain of a random walk measured directly (the position fix).

    x_k+1 = x_k + w (variance ``process``), z = x + v (``measurement``):
    K = P⁻ / (P⁻ + R), with P⁻ from Drake (1 for an exact fix, R = 0).

    Args:
        process: Q [m² or rad²].
        measurement: R, the fix's variance [m² or rad²].
    """
    if measurement == 0.0:
        return 1.0
    L = DiscreteTimeSteadyStateKalmanFilter(
        np.eye(1), np.eye(1), np.array([[process]]), np.array([[measurement]])
    )
    return float(L[0, 0])


class EstimatorDesign(NamedTuple):
    """The estimator's gains (what :class:`~.kernels.estimator.EstimatorKernel`
    takes) and the steady-state covariances behind them.

    ``travel_covariance`` (3 x 3, [m, m/s, m/s²]) and ``yaw_covariance``
    (4 x 4, [rad, rad/s, rad/s², rad/s], at the gyro's phase 0) are
    posterior covariances; ``V_sigma`` the predicted standard deviations of
    v̂ and ŵ [m/s, rad/s].
    """

    odometry: Odometry
    travel_gain: tuple
    yaw_gains: tuple
    phases: int
    gyro: bool
    fix_gain: float
    heading_gain: float
    lead: float
    travel_covariance: np.ndarray
    yaw_covariance: np.ndarray
    V_sigma: tuple


def design_estimator(
    config: EstimatorConfig,
    odometry: Odometry,
    gyro: GyroConfig,
    pose_sigma,
    delay: int = 0,
) -> EstimatorDesign:
    """The gains of the estimator (module docstring).

    Args:
        config: the :class:`EstimatorConfig` (``filter: kalman``).
        odometry: the encoders' parameters (counts, h, nominal r, R).
        gyro: the :class:`GyroConfig` (fused if enabled).
        pose_sigma: σ_q of the position fix [m, m, rad] (``sensor_noise.q``).
        delay: the sensor delay in samples (predicted over if
            ``config.predict_delay``).
    """
    config.validate()
    n, h, r, R = odometry
    wheel = (r * 2.0 * math.pi / n) ** 2 / 12.0  # one wheel's travel, m²
    A, W = constant_acceleration_model(h, config.jerk_density / 2.0)
    C = np.array([[1.0, 0.0, 0.0]])
    K, _, travel = steady_state_filter(A, C, W, [[wheel / 2.0]])
    scale = 1.0 / R**2  # the yaw channel: ψ = (ρ_R − ρ_L) / (2R)
    A4 = np.eye(4)
    A4[:3, :3] = A
    W4 = np.zeros((4, 4))
    W4[:3, :3] = W * scale
    wheels_only = np.array([[1.0, 0.0, 0.0, 0.0]])
    if gyro.enabled:
        W4[3, 3] = config.bias_walk**2 * h
        both = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 1.0]])
        noise = np.diag([wheel / 2.0 * scale, gyro.noise**2])
        if gyro.period == 1:
            K4, _, post = steady_state_filter(A4, both, W4, noise)
            gains, posts = [K4], [post]
        else:
            phases = [(both, noise)] + [(wheels_only, [[wheel / 2.0 * scale]])] * (
                gyro.period - 1
            )
            gains, posts = periodic_gains(A4, W4, phases)
            gains = [
                g if g.shape[1] == 2 else np.hstack([g, np.zeros((4, 1))])
                for g in gains
            ]
        yaw_cov = posts[0]
        phases = gyro.period
    else:
        K3, _, post = steady_state_filter(A, C, W4[:3, :3], [[wheel / 2.0 * scale]])
        gains = [np.zeros((4, 2))]
        gains[0][:3, 0] = K3[:, 0]
        yaw_cov = np.zeros((4, 4))
        yaw_cov[:3, :3] = post
        phases = 1
    sigma_v = math.sqrt(travel[1, 1])
    sigma_w = math.sqrt(yaw_cov[1, 1])
    if config.position_fix:
        s_x, s_y, s_theta = (float(s) for s in pose_sigma)
        fix = random_walk_fix_gain((h * sigma_v) ** 2, max(s_x, s_y) ** 2)
        heading = random_walk_fix_gain((h * sigma_w) ** 2, s_theta**2)
    else:
        fix = heading = 0.0
    return EstimatorDesign(
        odometry,
        tuple(float(k) for k in K[:, 0]),
        tuple(float(k) for g in gains for k in np.asarray(g).ravel()),
        phases,
        bool(gyro.enabled),
        fix,
        heading,
        delay * h if config.predict_delay else 0.0,
        travel,
        yaw_cov,
        (sigma_v, sigma_w),
    )


def estimator_kernel(design: EstimatorDesign):
    """The :class:`~.kernels.estimator.EstimatorKernel` of ``design``.

    Args:
        design: the :class:`EstimatorDesign`.
    """
    return _estimator.EstimatorKernel(
        OdometryKernel(design.odometry),
        design.travel_gain,
        design.yaw_gains,
        design.phases,
        design.gyro,
        design.fix_gain,
        design.heading_gain,
        design.lead,
    )


def initial_estimate(q0, V0, odometry: Odometry) -> list[float]:
    """The estimator's state before the first sample (t = −h).

    The robot has been moving at V(0) (the encoders' :func:`initial_odometry`):
    the travel and yaw angle were −h v and −h w, the rates v and w, no
    acceleration or bias; the pose q(0) less h times V(0); the gyro read w.

    Args:
        q0: the pose at t = 0.
        V0: the velocity at t = 0.
        odometry: the encoders' parameters.
    """
    x, y, theta = (float(c) for c in q0)
    v, w = (float(c) for c in V0)
    h, R = odometry.period, odometry.R
    return [
        *initial_odometry(V0, odometry),
        -h * v, v, 0.0,
        -h * w, w, 0.0, 0.0,
        x - h * v * math.cos(theta), y - h * v * math.sin(theta), theta - h * w,
        0.0, w, v + R * w, v - R * w,
        0.0, 0.0, 0.0, 0.0, 0.0,
    ]  # fmt: skip


def estimate_errors(state) -> dict:
    """The RMS errors of the estimate and of the raw differences over a run.

    Args:
        state: the estimator's state at the end of the run
            (:data:`ESTIMATOR_STATE`, whose sums cover every sample).

    Returns:
        ``{"samples", "v_m_s", "w_rad_s", "raw_v_m_s", "raw_w_rad_s"}``: the
        number of samples and the RMS of v̂ − v, ŵ − w and of the raw count
        differences' v and w minus the true ones.
    """
    at = ESTIMATOR_STATE.index
    n = float(state[at("samples")])
    if n <= 0:
        return {"samples": 0}
    rms = {
        key: math.sqrt(float(state[at(name)]) / n)
        for key, name in (
            ("v_m_s", "sum_sq_error_v"),
            ("w_rad_s", "sum_sq_error_w"),
            ("raw_v_m_s", "sum_sq_raw_error_v"),
            ("raw_w_rad_s", "sum_sq_raw_error_w"),
        )
    }
    return {"samples": int(n), **rms}


def estimate(kernel, held, q_fix, V, angles=None, gyro=0.0):
    """One sample of the estimator: ``(q̂, V̂, next_state)``.

    Args:
        kernel: the :class:`~.kernels.estimator.EstimatorKernel`.
        held: the state of the last sample (:data:`SIZE` floats).
        q_fix: the position fix now (three floats).
        V: the true [v, w] now.
        angles: the wheel angles (right, left) [rad], or None to integrate
            them from V (the ideal plant).
        gyro: the gyro's reading now [rad/s] (ignored without a gyro).
    """
    state = np.asarray(held, dtype=float)
    new = np.empty(SIZE)
    integrate = angles is None
    angle_R, angle_L = (0.0, 0.0) if integrate else angles
    x, y, theta, v, w = kernel.sample(
        state, 0, integrate, angle_R, angle_L, float(V[0]), float(V[1]),
        float(gyro), float(q_fix[0]), float(q_fix[1]), float(q_fix[2]), new, 0,
    )  # fmt: skip
    return (x, y, theta), (v, w), new.tolist()


class DelayPrediction(LeafSystem):
    """The delayed estimate's pose predicted over the delay (``predict_delay``).

    Input ports: q (3), V (2), as read through the delay. Output port: q (3),
    :meth:`~.kernels.estimator.EstimatorKernel.ahead` of them.

    Args:
        design: the :class:`EstimatorDesign` (its ``lead`` is the delay [s]).
    """

    def __init__(self, design: EstimatorDesign):
        super().__init__()
        kernel = estimator_kernel(design)
        q_in = self.DeclareVectorInputPort("q", 3)
        V_in = self.DeclareVectorInputPort("V", 2)

        def calc(context, output):
            x, y, theta = (float(c) for c in q_in.Eval(context))
            v, w = (float(c) for c in V_in.Eval(context))
            output.get_mutable_value()[:] = kernel.ahead(x, y, theta, v, w)

        self.DeclareVectorOutputPort("q", 3, calc)


class Gyro(LeafSystem):
    """The gyro as a system: the true V in, its reading out.

    Input port: V (2). Output port: ``yaw_rate`` (1), w plus the error of the
    gyro's sample at or before the context's time (:class:`GyroTable`); the
    estimator reads it at the gyro's samples.

    Args:
        table: the :class:`GyroTable`.
    """

    def __init__(self, table: GyroTable):
        super().__init__()
        V_in = self.DeclareVectorInputPort("V", 2)

        def calc(context, output):
            w = float(V_in.Eval(context)[1])
            output.get_mutable_value()[0] = w + table.error(context.get_time())

        self.DeclareVectorOutputPort("yaw_rate", 1, calc)


class StateEstimator(LeafSystem):
    """The estimator as a system: encoders, gyro and fix in; q̂, V̂ out.

    Input ports: ``V`` (2, the true velocity; the ideal plant integrates it
    into the wheel angles), ``q`` (3, the position fix), ``plant_state``
    (contact plant: the MultibodyPlant's state, for the wheel angles),
    ``gyro`` (1, with a gyro: :class:`Gyro`'s reading).

    Output ports: ``q`` (3) and ``V`` (2), the estimate;
    ``wheel_rim_speed`` (2, the raw rim speeds r Δ (n_k − n_k−1)/h of the
    right and left wheel [m/s]); ``gyro_yaw_rate`` (1, the gyro's last
    reading [rad/s]).

    State: :data:`ESTIMATOR_STATE`, then the last sample's time; updated every
    period from t = 0. At a sample, before the update, the outputs are what
    the update is about to store (as :class:`~.sensors.EncoderOdometry`).

    Args:
        design: the :class:`EstimatorDesign`.
        q0: the pose at t = 0.
        V0: the velocity at t = 0.
        plant_state_size: the plant's state size (contact), or None (ideal).
        angle_indices: the (right, left) wheel angles' indices in the plant's
            state (contact).
    """

    def __init__(self, design, q0, V0, plant_state_size=None, angle_indices=None):
        super().__init__()
        kernel = estimator_kernel(design)
        h = float(design.odometry.period)
        contact = plant_state_size is not None
        V_in = self.DeclareVectorInputPort("V", 2)
        q_in = self.DeclareVectorInputPort("q", 3)
        if contact:
            x_in = self.DeclareVectorInputPort("plant_state", int(plant_state_size))
            i_R, i_L = (int(i) for i in angle_indices)
        gyro_in = self.DeclareVectorInputPort("gyro", 1) if design.gyro else None
        self.DeclareDiscreteState([*initial_estimate(q0, V0, design.odometry), -1.0])

        def sample(context):
            held = context.get_discrete_state_vector().get_value()[:SIZE]
            angles = None
            if contact:
                x = x_in.Eval(context)
                angles = (float(x[i_R]), float(x[i_L]))
            gyro = float(gyro_in.Eval(context)[0]) if gyro_in is not None else 0.0
            return estimate(
                kernel, held, q_in.Eval(context), V_in.Eval(context), angles, gyro
            )[2]

        def update(context, discrete_state):
            discrete_state.get_mutable_value()[:] = [
                *sample(context),
                context.get_time(),
            ]

        self.DeclarePeriodicDiscreteUpdateEvent(h, 0.0, update)

        def current(context):
            held = context.get_discrete_state_vector().get_value()
            if context.get_time() < held[SIZE] + 0.5 * h:  # this sample's, stored
                return held
            return sample(context)  # a new sample: what the update will store

        def output(entries):
            def calc(context, out):
                state = current(context)
                out.get_mutable_value()[:] = [state[i] for i in entries]

            return calc

        at = ESTIMATOR_STATE.index
        self.DeclareVectorOutputPort("q", 3, output([at("x"), at("y"), at("theta")]))
        self.DeclareVectorOutputPort("V", 2, output([at("v"), at("w")]))
        self.DeclareVectorOutputPort(
            "wheel_rim_speed", 2, output([at("rim_speed_R"), at("rim_speed_L")])
        )
        self.DeclareVectorOutputPort("gyro_yaw_rate", 1, output([at("gyro_yaw_rate")]))


__all__ = [
    "DelayPrediction",
    "ESTIMATOR_STATE",
    "EstimatorConfig",
    "EstimatorDesign",
    "FILTERS",
    "Gyro",
    "GyroConfig",
    "GyroTable",
    "MAX_GYRO_PERIOD",
    "SIZE",
    "StateEstimator",
    "constant_acceleration_model",
    "design_estimator",
    "estimate",
    "estimate_errors",
    "estimator_kernel",
    "initial_estimate",
    "periodic_gains",
    "random_walk_fix_gain",
    "steady_state_filter",
]
