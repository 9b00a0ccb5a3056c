# cython: infer_types=True
"""The robot side of the loop: the contact plant's readout, the chassis wrench,
the ideal plant's dynamics (eq. 8-9) and its fixed RK3 step, and the true
lumped uncertainty f of eq. (26) on either plant.

:mod:`drake_wmr.systems.robot_state`, :mod:`drake_wmr.systems.disturbances`,
:mod:`drake_wmr.systems.ideal_plant` and :mod:`drake_wmr.systems.uncertainty`
document these; their LeafSystems and the fused loop call the functions here.
"""

import cython
from cython.cimports.drake_wmr.systems.kernels.bel import emotional_cue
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


#: Entries of :class:`UncertaintyKernel`'s memory (the contact plant's
#: previous sample): ``[v, w, F, M, has_previous]``.
UNCERTAINTY_MEMORY = 5


class UncertaintyKernel:
    """The true lumped uncertainty f of eq. (26), ``f = B̄ τ − M̄0 V̇``.

    What the plant does minus what the controllers' nominal model predicts
    for the same applied torque: the nominal model says ``M̄0 V̇ = B̄ τ``
    (eq. 26 with f = 0), so f is ``B̄ τ`` (the applied wheel torques τ, the
    commands after the limit, through the nominal B̄) minus ``M̄0`` times
    the acceleration V̇ the plant really has. It is eq. (33)'s EC
    (:func:`~drake_wmr.systems.kernels.bel.emotional_cue`) with the true V̇
    and the torque of the same instant instead of a difference of measured
    V and the last sample's torque.

    - Ideal plant, :meth:`instant`: V̇ from eq. (8) itself
      (:meth:`IdealDynamicsKernel.derivatives`) at the sample instant t_k,
      with the true state at t_k, the disturbance at t_k and the torque the
      plant held up to t_k (the logged ``wheel_torque``): f(t_k⁻).
    - Contact plant, :meth:`stepped`: the discrete plant's acceleration
      over the last control period, ``V̇ = (V_k − V_{k−1}) / h`` of the true
      V read off the plant's state, with the torque the plant held over that
      period (stored at t_{k−1}: :meth:`remember`). For a discrete plant this
      is its acceleration, not an approximation of it (with a plant step
      shorter than h, its mean over the period). 0 at the first sample.

    Args:
        M0: the nominal inertia M̄0, ``(m00, m01, m10, m11)`` row-major.
        B: the nominal input matrix B̄, ``(b00, b01, b10, b11)`` row-major.
        period: the control period h [s].
    """

    def __init__(self, M0, B, period):
        self.m00, self.m01, self.m10, self.m11 = (float(v) for v in M0)
        self.b00, self.b01, self.b10, self.b11 = (float(v) for v in B)
        self.period = float(period)

    def applied(self, tau_R, tau_L):
        """``B̄ τ``: the generalized force [F, M] of wheel torques [N, N m].

        Args:
            tau_R: right wheel torque [N m].
            tau_L: left wheel torque [N m].
        """
        return (
            self.b00 * tau_R + self.b01 * tau_L,
            self.b10 * tau_R + self.b11 * tau_L,
        )

    def instant(self, model, t, theta, v, w, tau_R, tau_L, F_d, M_d):
        """f on the ideal plant at an instant, ``(f_v, f_w)`` [N, N m].

        Args:
            model: the plant's :class:`IdealDynamicsKernel` (the true robot).
            t: the instant [s] (the true mass then: a payload loaded during
                the run, :meth:`IdealDynamicsKernel.mass_at`).
            theta: heading [rad].
            v: forward speed [m/s].
            w: yaw rate [rad/s].
            tau_R: right wheel torque the plant holds [N m].
            tau_L: left wheel torque the plant holds [N m].
            F_d: disturbance force [N].
            M_d: disturbance moment [N m].
        """
        d = model.derivatives_at(t, theta, v, w, tau_R, tau_L, F_d, M_d)
        return emotional_cue(
            self.applied(tau_R, tau_L),
            (self.m00, self.m01, self.m10, self.m11),
            (d[3], d[4]),
        )

    @cython.cdivision(True)  # period > 0 (validated where it is set)
    def stepped(self, memory, at, v, w):
        """f over the last period on the contact plant, ``(f_v, f_w)`` [N, N m].

        Args:
            memory: holds the previous sample, ``memory[at:at + 5]``
                (:data:`UNCERTAINTY_MEMORY`; written by :meth:`remember`).
            at: where it starts.
            v: forward speed now [m/s].
            w: yaw rate now [rad/s].
        """
        if memory[at + 4] <= 0.0:  # no period before the first sample
            return (0.0, 0.0)
        return emotional_cue(
            (memory[at + 2], memory[at + 3]),
            (self.m00, self.m01, self.m10, self.m11),
            ((v - memory[at]) / self.period, (w - memory[at + 1]) / self.period),
        )

    def remember(self, out, at, v, w, tau_R, tau_L):
        """Store this sample for the next :meth:`stepped`: V now, B̄ τ held next.

        Args:
            out: where the memory goes, ``out[at:at + 5]``.
            at: where it starts.
            v: forward speed now [m/s].
            w: yaw rate now [rad/s].
            tau_R: right wheel torque the plant holds over the next period [N m].
            tau_L: left wheel torque the plant holds over the next period [N m].
        """
        force = self.applied(tau_R, tau_L)
        out[at] = v
        out[at + 1] = w
        out[at + 2] = force[0]
        out[at + 3] = force[1]
        out[at + 4] = 1.0


__all__ = [
    "UNCERTAINTY_MEMORY",
    "IdealDynamicsKernel",
    "UncertaintyKernel",
    "chassis_wrench",
    "planar_state",
    "yaw",
]
