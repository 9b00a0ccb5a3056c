# cython: infer_types=True
"""The state estimator: wheel encoders (and a gyro) into the q and V read.

:mod:`drake_wmr.systems.estimator` documents the filter and computes its
gains once at build time; this is its per-sample law on flat doubles, so the
modular :class:`~drake_wmr.systems.estimator.StateEstimator` and the fused loop
call the same code. One sample:

1. the encoders (:class:`~.sensors.OdometryKernel`): the quantised wheel
   angles, read as the rim travel of each wheel at the middle of its count,
   ρ = r Δ (n + 1/2), Δ = 2π / counts;
2. the travel channel s = (ρ_R + ρ_L)/2 and the yaw channel
   ψ = (ρ_R − ρ_L)/(2R), each a constant-acceleration Kalman filter with its
   steady-state gain (predict x⁻ = A x, update x = x⁻ + K (z − C x⁻)); the
   yaw channel has a fourth state, the gyro's bias b, and a second
   measurement, the gyro's reading g = w + b, at the samples the gyro gives
   one (its gain depends on the phase of the gyro's sample period);
3. the pose: dead reckoning with the mean of the last and the new estimate
   of [v, w], then a position fix x = x⁻ + K_p (x_fix − x⁻) per coordinate
   (a gain of 1: the fix itself).

State (:data:`SIZE` doubles from an offset; the names are
``drake_wmr.systems.estimator.ESTIMATOR_STATE``): the encoders' six
(:data:`ODOMETRY`), travel [s, v, a] (:data:`TRAVEL`), yaw [ψ, w, ẇ, b]
(:data:`YAW`), pose [x, y, θ] (:data:`POSE`), the gyro's phase
(:data:`PHASE`), its last reading (:data:`GYRO`) and the two wheels' raw rim
speeds, count differences over one period (:data:`RIM`), then the sums of
the run so far (:data:`SUMS`): the samples and the squared errors of v̂, ŵ
and of the raw differences' v, w against the true V.
"""

import array

import cython
from cython.cimports.libc.math import cos, sin

COMPILED = cython.compiled

PI = cython.declare(cython.double, 3.141592653589793)

ODOMETRY = cython.declare(cython.Py_ssize_t, 0)
TRAVEL = cython.declare(cython.Py_ssize_t, 6)
YAW = cython.declare(cython.Py_ssize_t, 9)
POSE = cython.declare(cython.Py_ssize_t, 13)
PHASE = cython.declare(cython.Py_ssize_t, 16)
GYRO = cython.declare(cython.Py_ssize_t, 17)
RIM = cython.declare(cython.Py_ssize_t, 18)
SUMS = cython.declare(cython.Py_ssize_t, 20)
SIZE = cython.declare(cython.Py_ssize_t, 25)


class EstimatorKernel:
    """One sample of the estimator (module docstring).

    Args:
        odometry: the encoders' :class:`~.sensors.OdometryKernel`.
        travel_gain: the travel channel's gain K (3 doubles, for [s, v, a]).
        yaw_gains: the yaw channel's gains, one 4 x 2 matrix per phase of the
            gyro's period (row-major: [ψ, w, ẇ, b] by [ψ measured, gyro]),
            flat, 8 × ``phases`` doubles.
        phases: the gyro's period in samples (1 without a gyro).
        gyro: whether a gyro reading is fused (at phase 0).
        fix_gain: the position fix's gain on x and y (1: the fix itself;
            0: dead reckoning alone).
        heading_gain: the same on θ.
        lead: the sensor delay the controllers read the estimate with [s]
            (:meth:`ahead` predicts over it; 0: no prediction).
    """

    def __init__(self, odometry, travel_gain, yaw_gains, phases, gyro, fix_gain,
                 heading_gain, lead=0.0):  # fmt: skip
        self.odometry = odometry
        self.h = odometry.h
        self.r = odometry.r
        self.R = odometry.R
        self.count = 2.0 * PI / odometry.counts  # Δ [rad]
        self.k_s, self.k_v, self.k_a = (float(k) for k in travel_gain)
        self.yaw_gains = array.array("d", [float(k) for k in yaw_gains])
        self.phases = int(phases)
        self.gyro = bool(gyro)
        self.fix_gain = float(fix_gain)
        self.heading_gain = float(heading_gain)
        self.lead = float(lead)

    def ahead(self, x, y, theta, v, w):
        """The delayed pose predicted over the delay ``lead`` = D at its [v, w].

        x + D v cos(θ + D w/2), y + D v sin(θ + D w/2), θ + D w (the pose
        unchanged when D = 0).

        Args:
            x, y, theta: the pose read, D late [m, m, rad].
            v, w: the velocity read with it [m/s, rad/s].
        """
        D = self.lead
        if D == 0.0:
            return x, y, theta
        heading = theta + 0.5 * D * w
        return x + D * v * cos(heading), y + D * v * sin(heading), theta + D * w

    def sample(self, held, at, integrate, angle_R, angle_L, v, w, gyro, fix_x,
               fix_y, fix_theta, out, out_at):  # fmt: skip
        """The estimate ``(x, y, θ, v, w)``; the next state into ``out[out_at:]``.

        Args:
            held: holds the state of the last sample at ``held[at:at + SIZE]``.
            at: where that state starts in ``held``.
            integrate: the wheel angles are integrated from the true V (the
                ideal plant; :meth:`~.sensors.OdometryKernel.sample`).
            angle_R: the right wheel's angle now [rad] (unless ``integrate``).
            angle_L: the left wheel's angle now [rad] (unless ``integrate``).
            v: the true forward speed now [m/s].
            w: the true yaw rate now [rad/s].
            gyro: the gyro's reading now [rad/s] (used at phase 0, if a gyro).
            fix_x, fix_y, fix_theta: the position fix now [m, m, rad].
            out: where the next state goes, ``out[out_at:out_at + SIZE]``.
            out_at: where it starts in ``out``.

        Returns:
            The estimated pose and velocity [m, m, rad, m/s, rad/s].
        """
        h = self.h
        r = self.r
        v_raw, w_raw = self.odometry.sample(
            held, at, integrate, angle_R, angle_L, v, w, out, out_at
        )
        count_R = out[out_at]
        count_L = out[out_at + 1]
        travel = r * self.count
        rho_R = travel * (count_R + 0.5)
        rho_L = travel * (count_L + 0.5)
        out[out_at + RIM] = (count_R - held[at]) * travel / h
        out[out_at + RIM + 1] = (count_L - held[at + 1]) * travel / h
        # Travel: predict (constant acceleration), then update.
        i = at + TRAVEL
        a = held[i + 2]
        s_p = held[i] + h * held[i + 1] + 0.5 * h * h * a
        v_p = held[i + 1] + h * a
        innovation = 0.5 * (rho_R + rho_L) - s_p
        o = out_at + TRAVEL
        out[o] = s_p + self.k_s * innovation
        v_new = v_p + self.k_v * innovation
        out[o + 1] = v_new
        out[o + 2] = a + self.k_a * innovation
        # Yaw: predict, update with the wheels' ψ and (at its samples) the gyro.
        i = at + YAW
        alpha = held[i + 2]
        bias = held[i + 3]
        psi_p = held[i] + h * held[i + 1] + 0.5 * h * h * alpha
        w_p = held[i + 1] + h * alpha
        first = (rho_R - rho_L) / (2.0 * self.R) - psi_p
        phase: cython.Py_ssize_t = int(held[at + PHASE])
        second = 0.0
        out[out_at + GYRO] = held[at + GYRO]
        if self.gyro and phase == 0:
            second = gyro - (w_p + bias)
            out[out_at + GYRO] = gyro
        g: cython.Py_ssize_t = 8 * phase
        K = self.yaw_gains
        o = out_at + YAW
        out[o] = psi_p + K[g] * first + K[g + 1] * second
        w_new = w_p + K[g + 2] * first + K[g + 3] * second
        out[o + 1] = w_new
        out[o + 2] = alpha + K[g + 4] * first + K[g + 5] * second
        out[o + 3] = bias + K[g + 6] * first + K[g + 7] * second
        out[out_at + PHASE] = float((phase + 1) % self.phases)
        # Pose: dead reckoning with the mean velocity, then the fix.
        i = at + POSE
        v_mean = 0.5 * (held[at + TRAVEL + 1] + v_new)
        w_mean = 0.5 * (held[at + YAW + 1] + w_new)
        theta0 = held[i + 2]
        heading = theta0 + 0.5 * h * w_mean
        x = held[i] + h * v_mean * cos(heading)
        y = held[i + 1] + h * v_mean * sin(heading)
        theta = theta0 + h * w_mean
        if self.fix_gain == 1.0:
            x = fix_x
            y = fix_y
        else:
            x = x + self.fix_gain * (fix_x - x)
            y = y + self.fix_gain * (fix_y - y)
        if self.heading_gain == 1.0:
            theta = fix_theta
        else:
            theta = theta + self.heading_gain * (fix_theta - theta)
        o = out_at + POSE
        out[o] = x
        out[o + 1] = y
        out[o + 2] = theta
        i = at + SUMS
        o = out_at + SUMS
        out[o] = held[i] + 1.0
        out[o + 1] = held[i + 1] + (v_new - v) * (v_new - v)
        out[o + 2] = held[i + 2] + (w_new - w) * (w_new - w)
        out[o + 3] = held[i + 3] + (v_raw - v) * (v_raw - v)
        out[o + 4] = held[i + 4] + (w_raw - w) * (w_raw - w)
        return x, y, theta, v_new, w_new


__all__ = ["GYRO", "ODOMETRY", "PHASE", "POSE", "RIM", "SIZE", "SUMS", "TRAVEL", "YAW",
           "EstimatorKernel"]  # fmt: skip
