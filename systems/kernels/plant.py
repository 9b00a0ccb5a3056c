# cython: infer_types=True
"""The robot side of the loop: the contact plant's readout, the chassis wrench,
and the ideal plant's dynamics (eq. 8-9) and its fixed RK3 step.

:mod:`drake_wmr.systems.robot_state`, :mod:`drake_wmr.systems.disturbances`
and :mod:`drake_wmr.systems.ideal_plant` document these; their LeafSystems
and the fused loop call the functions here.
"""

import cython
from cython.cimports.libc.math import acos, atan2, cos, remainder, sin

COMPILED = cython.compiled

TWO_PI = cython.declare(cython.double, 2.0 * 3.141592653589793)


def yaw(qw, qx, qy, qz):
    """Yaw of a (not necessarily unit) quaternion [w, x, y, z], rad in (−π, π].

    Args:
        qw, qx, qy, qz: the quaternion's entries (any nonzero norm).
    """
    norm2 = qw * qw + qx * qx + qy * qy + qz * qz
    # atan2 is invariant to a common scale of its arguments except through
    # the "1" below, so normalize explicitly.
    return atan2(
        2.0 * (qw * qz + qx * qy) / norm2, 1.0 - 2.0 * (qy * qy + qz * qz) / norm2
    )


def planar_state(x, previous_heading, quaternion, velocity, right, left, r, R):
    """``(px, py, θ, v, w, slip_R, slip_L, height, tilt)`` from a plant state.

    Args:
        x: the plant's state ``[q_plant; v_plant]``.
        previous_heading: the heading branch held since the last sample [rad].
        quaternion: index of the base's quaternion [w, x, y, z] in ``x``
            (followed by its position).
        velocity: index of the base's angular velocity in ``x`` (followed by
            its translational velocity).
        right: index of the right wheel's rate in ``x``.
        left: index of the left wheel's rate in ``x``.
        r: wheel radius [m].
        R: half the wheel separation [m].

    Returns:
        The position [m, m], θ [rad] on the branch nearest
        ``previous_heading``, v along the heading [m/s], the yaw rate w
        [rad/s], the wheel slips [m/s], the axle height [m], the tilt [rad].
    """
    i = quaternion
    j = velocity
    qw = x[i]
    qx = x[i + 1]
    qy = x[i + 2]
    qz = x[i + 3]
    norm2 = qw * qw + qx * qx + qy * qy + qz * qz
    heading = yaw(qw, qx, qy, qz)
    theta = previous_heading + remainder(heading - previous_heading, TWO_PI)
    v = cos(heading) * x[j + 3] + sin(heading) * x[j + 4]
    w = x[j + 2]
    Rw = R * w
    cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy) / norm2
    tilt = acos(max(-1.0, min(1.0, cos_tilt)))
    return (
        x[i + 4],
        x[i + 5],
        theta,
        v,
        w,
        x[right] * r - (v + Rw),
        x[left] * r - (v - Rw),
        x[i + 6],
        tilt,
    )


def chassis_wrench(F_d, M_d, theta, v, w, b_v, b_w):
    """``−(τ̄_d + b V)`` along the heading: (yaw torque, f_x, f_y) in world.

    Args:
        F_d: disturbance force along the heading [N].
        M_d: disturbance yaw moment [N m].
        theta: heading [rad].
        v: forward speed [m/s].
        w: yaw rate [rad/s].
        b_v: viscous drag on v [N s/m].
        b_w: viscous drag on w [N m s/rad].

    Returns:
        ``(yaw torque [N m], f_x [N], f_y [N])``.
    """
    F = -(F_d + b_v * v)
    return -(M_d + b_w * w), F * cos(theta), F * sin(theta)


class IdealDynamicsKernel:
    """Eq. (8)-(9) with the true robot's constants as doubles.

    The one object that carries them from the plant's parameters
    (:func:`~drake_wmr.systems.ideal_plant.ideal_dynamics`) to the
    ``IdealWmrPlant`` and the fused loop; ``IdealDynamics`` in
    :mod:`drake_wmr.systems.ideal_plant`.

    Args:
        m: the true mass seen by v, m̄ [kg].
        I: the true yaw inertia seen by w, Ī [kg m²].
        md: mass times the centre-of-mass offset [kg m].
        bv: viscous drag on v [N s/m].
        bw: viscous drag on w [N m s/rad].
        r: wheel radius [m].
        R: half the wheel separation [m].
        g_R: right motor gain [-].
        g_L: left motor gain [-].
        payload: mass added during the run, at the axle [kg] (0: none).
        payload_start: when it starts to be added [s].
        payload_duration: over how long, linearly [s] (0: at once).
    """

    def __init__(self, m, I, md, bv, bw, r, R, g_R=1.0, g_L=1.0,  # noqa: E741
                 payload=0.0, payload_start=0.0, payload_duration=0.0):  # fmt: skip
        self.m = m
        self.I = I
        self.md = md
        self.bv = bv
        self.bw = bw
        self.r = r
        self.R = R
        self.g_R = g_R
        self.g_L = g_L
        self.payload = payload
        self.payload_start = payload_start
        self.payload_duration = payload_duration

    def __repr__(self):
        names = ("m", "I", "md", "bv", "bw", "r", "R", "g_R", "g_L", "payload",
                 "payload_start", "payload_duration")  # fmt: skip
        values = (self.m, self.I, self.md, self.bv, self.bw, self.r, self.R,
                  self.g_R, self.g_L, self.payload, self.payload_start,
                  self.payload_duration)  # fmt: skip
        return (
            "IdealDynamics("
            + ", ".join(f"{n}={v!r}" for n, v in zip(names, values, strict=True))
            + ")"
        )

    def mass_at(self, t):
        """The mass seen by v at time t: m̄ plus the payload added by then [kg].

        ``m̄ + payload · clamp((t − payload_start) / payload_duration, 0, 1)``
        (a step at ``payload_start`` for a duration of 0); exactly m̄ without a
        payload. At the axle, the payload changes neither m d nor Ī.

        Args:
            t: time [s].
        """
        if self.payload == 0.0 or t < self.payload_start:
            return self.m
        end = self.payload_start + self.payload_duration
        if self.payload_duration <= 0.0 or t >= end:
            return self.m + self.payload
        return self.m + self.payload * (t - self.payload_start) / self.payload_duration

    def derivatives_at(self, t, theta, v, w, tau_R, tau_L, F_d, M_d):
        """:meth:`derivatives` with the mass at time t (:meth:`mass_at`).

        Args:
            t: time [s].
            theta, v, w, tau_R, tau_L, F_d, M_d: as :meth:`derivatives`.
        """
        return self.dynamics(self.mass_at(t), theta, v, w, tau_R, tau_L, F_d, M_d)

    def derivatives(self, theta, v, w, tau_R, tau_L, F_d, M_d):
        """``(ẋ, ẏ, θ̇, v̇, ẇ)`` for wheel torques and a disturbance (mass m̄).

        Args:
            theta: heading [rad].
            v: forward speed [m/s].
            w: yaw rate [rad/s].
            tau_R: right wheel torque [N m].
            tau_L: left wheel torque [N m].
            F_d: disturbance force [N].
            M_d: disturbance moment [N m].

        Returns:
            ``(ẋ, ẏ, θ̇, v̇, ẇ)`` [m/s, m/s, rad/s, m/s², rad/s²].
        """
        return self.dynamics(self.m, theta, v, w, tau_R, tau_L, F_d, M_d)

    def dynamics(self, m, theta, v, w, tau_R, tau_L, F_d, M_d):
        """Eq. (8)-(9) with the mass m seen by v: ``(ẋ, ẏ, θ̇, v̇, ẇ)``.

        Args:
            m: the mass seen by v [kg].
            theta, v, w, tau_R, tau_L, F_d, M_d: as :meth:`derivatives`.
        """
        tau_R = self.g_R * tau_R  # what the motors give
        tau_L = self.g_L * tau_L
        F = (tau_R + tau_L) / self.r
        M = self.R * (tau_R - tau_L) / self.r
        v_dot = (F + self.md * w * w - self.bv * v - F_d) / m
        w_dot = (M - self.md * v * w - self.bw * w - M_d) / self.I
        return v * cos(theta), v * sin(theta), w, v_dot, w_dot

    def rk3_step(self, state, at, t, h, tau_R, tau_L, forces, out, out_at):
        """One step of Drake's RK3 (Kutta's rule) over [t, t + h].

        The tableau of ``RungeKutta3Integrator``: ``k2`` at ``x + h/2 k1``,
        ``k3`` at ``x + h (−k1 + 2 k2)``, and ``x + h (k1 + 4 k2 + k3) / 6``;
        the wheel torque held over the step.

        Args:
            state: holds [x, y, θ, v, w] at t in ``state[at:at + 5]``.
            at: where that state starts in ``state``.
            t: the step's start [s] (the stages' masses are at t, t + h/2,
                t + h; ``forces`` holds the disturbance).
            h: the step [s].
            tau_R: right wheel torque, held over the step [N m].
            tau_L: left wheel torque, held over the step [N m].
            forces: (F_d, M_d) at t, t + h/2 and t + h, six doubles [N, N m].
            out: where the state at t + h goes, ``out[out_at:out_at + 5]``.
            out_at: where it starts in ``out``.
        """
        x0: cython.double = state[at]
        x1: cython.double = state[at + 1]
        x2: cython.double = state[at + 2]
        x3: cython.double = state[at + 3]
        x4: cython.double = state[at + 4]
        half = 0.5 * h
        k1 = self.derivatives_at(t, x2, x3, x4, tau_R, tau_L, forces[0], forces[1])
        # The stages need only θ, v, w (the dynamics do not depend on x, y).
        a2 = x2 + half * k1[2]
        a3 = x3 + half * k1[3]
        a4 = x4 + half * k1[4]
        k2 = self.derivatives_at(
            t + half, a2, a3, a4, tau_R, tau_L, forces[2], forces[3]
        )
        b2 = x2 + h * (2.0 * k2[2] - k1[2])
        b3 = x3 + h * (2.0 * k2[3] - k1[3])
        b4 = x4 + h * (2.0 * k2[4] - k1[4])
        k3 = self.derivatives_at(t + h, b2, b3, b4, tau_R, tau_L, forces[4], forces[5])
        sixth = h / 6.0
        out[out_at] = x0 + sixth * (k1[0] + 4.0 * k2[0] + k3[0])
        out[out_at + 1] = x1 + sixth * (k1[1] + 4.0 * k2[1] + k3[1])
        out[out_at + 2] = x2 + sixth * (k1[2] + 4.0 * k2[2] + k3[2])
        out[out_at + 3] = x3 + sixth * (k1[3] + 4.0 * k2[3] + k3[3])
        out[out_at + 4] = x4 + sixth * (k1[4] + 4.0 * k2[4] + k3[4])


__all__ = ["IdealDynamicsKernel", "chassis_wrench", "planar_state", "yaw"]
