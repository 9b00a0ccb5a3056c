# cython: infer_types=True
"""The fused loop's sample: the loop's kernels composed, in the modular diagram's order.

:class:`FusedStep` is what :class:`~drake_wmr.systems.fused_loop.FusedTrackingStep`
runs at every control sample, on the held vector (``held``), the plant's state
and the sensor noise of the instant (drawn in Python before it), writing the
``step`` vector (``out``):

0. the reference (any :class:`~.reference.ReferenceKernel`) and the
   disturbance (any :class:`~.disturbance.DisturbanceKernel`) at the instant
   (and, on the ideal plant, at the RK3 stages t + h/2 and t + h),
1. the robot's readout (:func:`~drake_wmr.systems.kernels.plant.planar_state`,
   or the ideal plant's state held in ``held``),
2. the sensors: encoders (:class:`~.sensors.OdometryKernel`) or the state
   estimator on them (:class:`~.estimator.EstimatorKernel`: encoders, gyro,
   position fix), the delay line (:func:`~.sensors.delayed`), the noise,
3. the kinematic law and its derivative
   (:class:`~drake_wmr.systems.kernels.kinematics.KinematicLawKernel`),
4. traction control (:class:`~.traction.TractionControlKernel`, if on): the
   wheels' rim speeds against the V read; the torque map of the held τ̄
   (:class:`~.actuation.TorqueMapKernel`) under the limit factors held,
5. the controller's sample (any :class:`~.controller.ControllerKernel`),
6. the chassis wrench (contact plant) or one RK3 step of the ideal plant
   (:class:`~drake_wmr.systems.kernels.plant.IdealDynamicsKernel`),
7. when asked, the true lumped uncertainty f of eq. (26)
   (:class:`~drake_wmr.systems.kernels.plant.UncertaintyKernel`): on the
   ideal plant at the instant, with the torque held up to it; on the
   contact plant over the last period, from the memory in ``held``.

The layout of ``held`` and ``out`` (offsets of their sections) is the
:class:`~drake_wmr.systems.fused_loop.FusedTrackingStep`'s.
"""

import cython
from cython.cimports.drake_wmr.systems.kernels.kinematics import pose_error
from cython.cimports.drake_wmr.systems.kernels.plant import (
    chassis_wrench,
    planar_state,
)
from cython.cimports.drake_wmr.systems.kernels.sensors import delayed
from cython.cimports.drake_wmr.systems.kernels.traction import rim_speeds

COMPILED = cython.compiled


class FusedStep:
    """The loop's kernels and where their sections are (see the module docstring).

    Args:
        controller: a controller kernel.
        reference: the reference's kernel.
        disturbance: the disturbance's kernel.
        law: the kinematic law's kernel.
        torques: the torque map's kernel.
        layout: name -> slice of the step vector (``plant_state``,
            ``sensor_buffer``, ``encoder``, ``traction``, ``controller``,
            ``q``: the first logged section).
        readout: the contact plant's indices and geometry
            ``(quaternion, velocity, right, left, angle_R, angle_L, r, R)``, or
            None for the ideal plant.
        ideal: the ideal plant's kernel (None on the contact plant).
        odometry: the encoders' kernel, or None (true V, or the estimator).
        estimator: the state estimator's kernel, or None (then the
            controller reads the true state, or the encoders' raw V).
        drag: (b_v, b_w) of the contact plant's chassis drag.
        h: the sample period [s].
        noisy: whether ``noise`` is added to what the controller reads.
        traction: the traction control's kernel, or None (the limit alone).
        uncertainty: the true f's kernel, or None (f not logged); with it
            the layout has ``f_true`` (the logged f) and, on the contact
            plant, ``f_true_memory`` (the previous sample).
    """

    def __init__(self, controller, reference, disturbance, law, torques, layout,
                 readout, ideal, odometry, estimator, drag, h, noisy,
                 traction=None, uncertainty=None):  # fmt: skip
        self.controller = controller
        self.reference = reference
        self.disturbance = disturbance
        self.law = law
        self.torques = torques
        self.contact = readout is not None
        if readout is None:
            readout = (0, 0, 0, 0, 0, 0, ideal.r, 0.0)
        (self.quaternion, self.velocity, self.right, self.left, self.angle_R,
         self.angle_L, self.wheel_r, self.half_axle) = readout  # fmt: skip
        self.ideal = ideal
        self.odometry = odometry
        self.has_encoder = odometry is not None
        self.estimator = estimator
        self.has_estimator = estimator is not None
        self.estimator_at = layout["estimator"].start
        self.drag_v, self.drag_w = (float(b) for b in drag)
        self.h = float(h)
        self.noisy = bool(noisy)
        self.traction = traction
        self.has_traction = traction is not None
        self.traction_at = layout["traction"].start
        self.plant_at = layout["plant_state"].start
        self.buffer_at = layout["sensor_buffer"].start
        self.buffer_size = layout["sensor_buffer"].stop - self.buffer_at
        self.encoder_at = layout["encoder"].start
        self.c0 = layout["controller"].start
        self.c1 = layout["controller"].stop
        self.log_at = layout["q"].start
        self.uncertainty = uncertainty
        self.has_uncertainty = uncertainty is not None
        self.f_at = layout["f_true"].start if self.has_uncertainty else 0
        self.f_memory_at = layout["f_true_memory"].start if self.has_uncertainty else 0

    def step(self, t, held, plant, out, n0, n1, n2, n3, n4, g):
        """One sample (module docstring) from ``held`` into ``out``.

        Args:
            t: the time [s].
            held: the held vector.
            plant: the contact plant's state (ignored on the ideal plant).
            out: the step vector to write (every entry is written).
            n0, n1, n2, n3, n4: the noise added to [x, y, θ, v, w] as read
                (if ``noisy``; with the estimator, n0-n2 are the position
                fix's, added to the true pose it reads).
            g: the gyro's error (its reading is the true w plus g; used by
                the estimator with a gyro).
        """
        if cython.compiled:
            ref = cython.declare(cython.double[7])
        else:
            ref = [0.0] * 7
        self.reference.sample(t, ref)
        F_d, M_d = self.disturbance.force(t)
        pa = self.plant_at
        if self.contact:
            px, py, theta, v, w, slip_R, slip_L, height, tilt = planar_state(
                plant, held[pa], self.quaternion, self.velocity, self.right,
                self.left, self.wheel_r, self.half_axle,
            )  # fmt: skip
        else:
            px = held[pa]
            py = held[pa + 1]
            theta = held[pa + 2]
            v = held[pa + 3]
            w = held[pa + 4]
            slip_R = 0.0
            slip_L = 0.0
            height = self.wheel_r  # the axle at r, no tilt
            tilt = 0.0
        # What the controller reads; the log keeps the true q and V.
        q0 = px
        q1 = py
        q2 = theta
        v_c = v
        w_c = w
        slip_rim_R = slip_R  # the rim speeds are v ± R w plus these
        slip_rim_L = slip_L
        if self.has_encoder or self.has_estimator:
            if self.contact:
                angle_R = plant[self.angle_R]
                angle_L = plant[self.angle_L]
            else:
                angle_R = 0.0
                angle_L = 0.0
        if self.has_estimator:
            q0, q1, q2, v_c, w_c = self.estimator.sample(
                held, self.estimator_at, not self.contact, angle_R, angle_L, v, w,
                w + g, px + n0, py + n1, theta + n2, out, self.estimator_at,
            )  # fmt: skip
        elif self.has_encoder:
            v_c, w_c = self.odometry.sample(
                held, self.encoder_at, not self.contact, angle_R, angle_L, v, w,
                out, self.encoder_at,
            )  # fmt: skip
            slip_rim_R = 0.0  # the encoders' reading is per wheel already
            slip_rim_L = 0.0
        if self.has_estimator and self.has_traction:
            # Traction control compares the encoders' own rim speeds (not the
            # estimate made from them) with the V read: as slips on top of it.
            ea = self.estimator_at
            Rw = self.traction.half_axle * w_c
            slip_rim_R = out[ea + 18] - (v_c + Rw)  # 18: estimator.RIM
            slip_rim_L = out[ea + 19] - (v_c - Rw)
        v_w = v_c  # the velocity the wheels' readings give, before delay/noise
        w_w = w_c
        if self.buffer_size > 0:
            q0, q1, q2, v_c, w_c = delayed(
                held, self.buffer_at, self.buffer_size, q0, q1, q2, v_c, w_c, out,
                self.buffer_at,
            )  # fmt: skip
        if self.has_estimator:  # the robot knows its latency: predict over it
            q0, q1, q2 = self.estimator.ahead(q0, q1, q2, v_c, w_c)
        if self.noisy:
            if not self.has_estimator:  # else the fix's noise
                q0 = q0 + n0
                q1 = q1 + n1
                q2 = q2 + n2
            v_c = v_c + n3
            w_c = w_c + n4
        e_q = pose_error((ref[0], ref[1], ref[2]), (q0, q1, q2))
        v_d, w_d = self.law.command(e_q, (ref[3], ref[4]))
        v_d_dot, w_d_dot = self.law.command_rate(
            e_q, (ref[3], ref[4]), (ref[5], ref[6]), (v_c, w_c)
        )
        c0 = self.c0
        k_R = 1.0
        k_L = 1.0
        if self.has_traction:
            ta = self.traction_at
            d0, d1, t0, t1, saturated, f_a, m_a = self.torques.map_limited(
                held[c0], held[c0 + 1], held[ta], held[ta + 1]
            )
            rim_R, rim_L = rim_speeds(
                v_w, w_w, slip_rim_R, slip_rim_L, self.traction.half_axle
            )
            k_R, k_L, _, _ = self.traction.sample(
                held, ta, rim_R, rim_L, v_c, w_c, t0, t1, out, ta
            )
        else:
            d0, d1, t0, t1, saturated, f_a, m_a = self.torques.map(
                held[c0], held[c0 + 1]
            )
        self.sample_controller(
            held, out, v_d, w_d, v_d_dot, w_d_dot, v_c, w_c, saturated, f_a, m_a
        )
        at = self.log_at
        write_log(
            out, at, px, py, theta, ref[0], ref[1], ref[2], v, w, v_d, w_d, e_q[0],
            e_q[1], e_q[2],
        )  # fmt: skip
        # e, s, τ̄ (6) were written by sample_controller at at + 13; then:
        out[at + 19] = d0
        out[at + 20] = d1
        out[at + 21] = t0
        out[at + 22] = t1
        out[at + 23] = saturated
        out[at + 24] = slip_R
        out[at + 25] = slip_L
        # mo, ec, G_A, G_OC (12) at at + 26
        out[at + 38] = height
        out[at + 39] = tilt
        if self.has_uncertainty:
            if self.contact:  # over the period that ends now; then remember
                f_true = self.uncertainty.stepped(held, self.f_memory_at, v, w)
                self.uncertainty.remember(out, self.f_memory_at, v, w, t0, t1)
            else:  # the torque held up to now (t0, t1) on the state now
                f_true = self.uncertainty.instant(
                    self.ideal, t, theta, v, w, t0, t1, F_d, M_d
                )
            out[self.f_at] = f_true[0]
            out[self.f_at + 1] = f_true[1]
        if self.contact:
            out[0] = t0
            out[1] = t1
            wrench = chassis_wrench(F_d, M_d, theta, v, w, self.drag_v, self.drag_w)
            out[2] = wrench[0]
            out[3] = wrench[1]
            out[4] = wrench[2]
            out[pa] = theta
        else:
            # The continuous plant integrates over the next period with the
            # torque computed now (the hold's new value).
            if self.has_traction:
                nt = self.torques.map_limited(out[c0], out[c0 + 1], k_R, k_L)
            else:
                nt = self.torques.map(out[c0], out[c0 + 1])
            out[0] = nt[2]
            out[1] = nt[3]
            out[2] = 0.0
            out[3] = 0.0
            out[4] = 0.0
            # The disturbance at RK3's other stages, t + h/2 and t + h.
            mid = self.disturbance.force(t + 0.5 * self.h)
            end = self.disturbance.force(t + self.h)
            forces = (F_d, M_d, mid[0], mid[1], end[0], end[1])
            self.ideal.rk3_step(held, pa, t, self.h, nt[2], nt[3], forces, out, pa)

    def sample_controller(self, held, out, v_d, w_d, v_d_dot, w_d_dot, v_c, w_c,
                          saturated, f_a, m_a):  # fmt: skip
        """The controller's sample: its new state and its logged values into ``out``.

        Args:
            held: the held vector (the controller's state in its section).
            out: the step vector (its new state into the same section, its
                logged e, s, τ̄, mo, ec, G_A, G_OC into the log).
            v_d, w_d: the command V_d [m/s, rad/s].
            v_d_dot, w_d_dot: its derivative V̇_d [m/s², rad/s²].
            v_c, w_c: the velocity the controller reads [m/s, rad/s].
            saturated: 1.0 if the held τ̄'s wheel torques were limited, else 0.0.
            f_a, m_a: the applied generalized force B̄ τ [N, N m].
        """
        c0 = self.c0
        at = self.log_at
        if cython.compiled:
            u = cython.declare(cython.double[11])
            y = cython.declare(cython.double[18])
            u[0] = v_d
            u[1] = w_d
            u[2] = v_d_dot
            u[3] = w_d_dot
            u[4] = v_c
            u[5] = w_c
            u[6] = saturated
            u[7] = f_a
            u[8] = m_a
            u[9] = 0.0
            u[10] = 0.0
            self.controller.sample(
                cython.address(held[c0]), u, cython.address(out[c0]), y
            )
        else:
            u = [v_d, w_d, v_d_dot, w_d_dot, v_c, w_c, saturated, f_a, m_a, 0.0, 0.0]
            y = [0.0] * 18
            xn = [0.0] * (self.c1 - c0)
            self.controller.sample(held[c0 : self.c1], u, xn, y)
            out[c0 : self.c1] = xn
        for i in range(6):
            out[at + 13 + i] = y[i]
        for i in range(12):
            out[at + 26 + i] = y[6 + i]


def write_log(out, at, px, py, theta, x_r, y_r, theta_r, v, w, v_d, w_d, e1, e2, e3):
    """The logged q, q_r, V, V_d and pose error (13 doubles from ``at``).

    Args:
        out: the step vector.
        at: where the log starts in ``out``.
        px, py, theta: the true pose q [m, m, rad].
        x_r, y_r, theta_r: the reference pose q_r [m, m, rad].
        v, w: the true velocity V [m/s, rad/s].
        v_d, w_d: the command V_d [m/s, rad/s].
        e1, e2, e3: the pose error e_q [m, m, rad].
    """
    out[at] = px
    out[at + 1] = py
    out[at + 2] = theta
    out[at + 3] = x_r
    out[at + 4] = y_r
    out[at + 5] = theta_r
    out[at + 6] = v
    out[at + 7] = w
    out[at + 8] = v_d
    out[at + 9] = w_d
    out[at + 10] = e1
    out[at + 11] = e2
    out[at + 12] = e3


__all__ = ["FusedStep"]
