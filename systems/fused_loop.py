"""The whole digital tracking controller as one function per sample (the fast path).

:class:`FusedTrackingStep` is one LeafSystem with one output, ``step``, a pure
function of the time, the plant's state and the vector a C++
``ZeroOrderHold`` holds since the last sample (``held``)::

    plant_state ──►┌───────────────────┐ step ──► ZeroOrderHold (h) ──► held ─┐
    held ─────────►│ FusedTrackingStep │                                      │
                   └───────────────────┘◄─────────────────────────────────────┘
                            step ──► wheel torque, chassis wrench ──► plant
                            step ──► one VectorLogSink (the logged signals)

Evaluated once per control sample (Drake caches it: the plant's step, the
hold's sample and the logger all read the same value), it does, on plain
floats and with the same pure functions the modular systems call:

1. the readout of the robot (:func:`~drake_wmr.systems.robot_state.planar_state`),
2. the reference (the shape's kernel,
   :mod:`drake_wmr.systems.kernels.reference`),
3. the sensors (:func:`~drake_wmr.systems.sensors.odometry`, ``delayed``, the
   noise), then the kinematic law
   (:func:`~drake_wmr.systems.kinematics.kinematic_law` and its derivative;
   the paper's or the bounded one),
4. the torque map of the held τ̄ (:func:`~drake_wmr.systems.actuation.torque_map`),
5. the controller's sample (its kernel, a
   :class:`~drake_wmr.systems.kernels.controller.ControllerKernel`),
6. the chassis disturbance (the profile's kernel,
   :mod:`drake_wmr.systems.kernels.disturbance`, and
   :func:`~drake_wmr.systems.disturbances.chassis_wrench`),
7. on the ideal plant, one fixed step of Drake's RK3 over the sample period
   (:func:`~drake_wmr.systems.ideal_plant.rk3_step`): the plant lives in the
   held vector and there is no continuous state.

Timing is that of the modular diagram (every part reads the values held
before the instant): the contact plant steps with the torque held since the
previous sample and the disturbance of this instant; the ideal plant is
integrated over the next period with the torque computed now. The logged
section is what the modular diagram's logger records at the instant, so the
two give equal signals (bit-equal on the contact plant; on the ideal plant
the fixed RK3 step agrees with Drake's error-controlled RK3 to round-off while
that takes full steps).

The ``step`` vector is laid out in named sections (:attr:`FusedTrackingStep.layout`):
``plant_torque`` (2, the wheel torques to the plant), ``plant_wrench`` (3:
yaw torque, f_x, f_y on the chassis), ``plant_state`` (contact: the heading
branch, 1; ideal: [x, y, θ, v, w] at the next sample, 5), ``sensor_buffer``
(the delay line, 5 per sample of delay), ``encoder`` (the wheel encoders'
readings, wheel angles and the last true V, 6, with encoders and no
estimator), ``estimator`` (the state estimator's state, 25, with it:
:data:`~drake_wmr.systems.estimator.ESTIMATOR_STATE`; the raw per-wheel rim
speeds at ``rim_speed_R``/``rim_speed_L``, the estimated [v, w] at
``v``/``w``, the gyro's last reading at ``gyro_yaw_rate``),
``traction`` (traction control's state, with it on), ``f_true_memory``
(the contact plant's previous sample for the true f, 5, when f is logged),
``controller`` (the kernel's state) and then one section per logged signal
(:data:`LOGGED`), then ``f_true`` (2) when the true lumped uncertainty is
logged (:data:`F_TRUE`).

Steps 1-7 are the loop's kernels (:mod:`drake_wmr.systems.kernels`),
composed by :class:`~drake_wmr.systems.kernels.loop.FusedStep`: the same
kernels the modular LeafSystems call, compiled by Cython from the same
source at install time, or interpreted where they were not built (same
results, slower). :attr:`FusedTrackingStep.implementation` says which form
runs; a part added to the loop is a kernel, written once. Only the sensor
noise of the instant is drawn in Python (a table of seeded draws,
:class:`~drake_wmr.systems.sensors.NoiseTable`) and passed to the step.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_wmr.systems import kernels
from drake_wmr.systems.actuation import inverse_input_matrix
from drake_wmr.systems.disturbances import disturbance_kernel
from drake_wmr.systems.estimator import SIZE as ESTIMATOR_SIZE
from drake_wmr.systems.estimator import (
    EstimatorDesign,
    GyroTable,
    estimator_kernel,
    initial_estimate,
)
from drake_wmr.systems.ideal_plant import IdealDynamics
from drake_wmr.systems.kernels import loop
from drake_wmr.systems.kernels.actuation import TorqueMapKernel
from drake_wmr.systems.kernels.controller import ControllerKernel, PythonKernel
from drake_wmr.systems.kernels.kinematics import KinematicLawKernel
from drake_wmr.systems.kernels.loop import FusedStep
from drake_wmr.systems.kernels.plant import UNCERTAINTY_MEMORY, UncertaintyKernel
from drake_wmr.systems.kernels.sensors import OdometryKernel
from drake_wmr.systems.kernels.traction import rim_speeds
from drake_wmr.systems.kinematics import KinematicGains
from drake_wmr.systems.sensors import ODOMETRY_SIZE, Odometry, initial_odometry
from drake_wmr.systems.trajectories import reference_kernel
from drake_wmr.systems.validation import fail, require_positive

#: The logged signals, in order, with their widths (those of
#: ``drake_wmr.results.SIGNALS``).
LOGGED = (
    ("q", 3),
    ("q_r", 3),
    ("V", 2),
    ("V_d", 2),
    ("pose_error", 3),
    ("e", 2),
    ("s", 2),
    ("tau_bar", 2),
    ("wheel_torque_demand", 2),
    ("wheel_torque", 2),
    ("saturated", 1),
    ("wheel_slip", 2),
    ("mo", 2),
    ("ec", 2),
    ("G_A", 4),
    ("G_OC", 4),
    ("chassis_height", 1),
    ("chassis_tilt", 1),
)

#: The logged signal of the true lumped uncertainty f (eq. 26), after
#: :data:`LOGGED` when asked (``uncertainty``).
F_TRUE = ("f_true", 2)


class ContactReadout(NamedTuple):
    """Where the robot is in a MultibodyPlant's state, and its wheel geometry.

    ``quaternion``, ``velocity``, ``wheel_rates``: indices of
    :func:`~drake_wmr.systems.robot_state.state_indices`; ``size``: the
    length of the plant's state; ``r``, ``R``: wheel radius and half axle [m];
    ``wheel_angles``: the (right, left) wheel angles' indices (for the
    encoders; None without them).
    """

    quaternion: int
    velocity: int
    wheel_rates: tuple[int, int]
    size: int
    r: float
    R: float
    wheel_angles: tuple[int, int] | None = None


class FusedTrackingStep(LeafSystem):
    """Reference, kinematic law, controller, torque map, disturbance: one callback.

    Input ports:
        held (N): the ``step`` vector held by a ZeroOrderHold since the last
            sample (N = :attr:`size`).
        plant_state (contact plant only): the MultibodyPlant's state.

    Output ports:
        step (N): the sections of :attr:`layout` (module docstring).

    Args:
        kernel: the controller's kernel (a
            :class:`~drake_wmr.systems.kernels.controller.ControllerKernel`;
            its state's first two entries are the held τ̄), e.g.
            ``TerminalSlidingModeController(...).kernel()``.
        reference: a trajectory shape (``evaluate(t) -> (q_r, V_r, V_r_dot)``;
            a built-in one runs as its kernel, one of yours through
            :class:`~drake_wmr.systems.kernels.reference.PythonReference`),
            or a reference kernel.
        kinematic: the kinematic law's gains.
        B: the nominal input matrix B̄ (2x2).
        torque_limit: per-wheel motor limit [N m] or None.
        saturation_mode: "scale" or "clip".
        plant: a :class:`ContactReadout` (the contact plant steps outside) or
            the :class:`~drake_wmr.systems.ideal_plant.IdealDynamics` of the
            ideal plant (stepped inside).
        disturbance: the chassis disturbance: a profile (``force(t) -> (F_d,
            M_d)``; a built-in one runs as its kernel, one of yours through
            :class:`~drake_wmr.systems.kernels.disturbance.PythonDisturbance`)
            or a disturbance kernel.
        viscous_friction: (b_v, b_w) of the chassis drag on the contact
            plant (the ideal plant's is in its dynamics).
        control_period: the sample period h [s].
        noise: the :class:`~drake_wmr.systems.sensors.NoiseTable` of what
            the controller reads, or None for the true state; the logged q
            and V stay true.
        delay: the controller reads q and V this many samples late
            (:func:`~drake_wmr.systems.sensors.delayed`, then the noise).
        encoder: the wheel encoders' :class:`~drake_wmr.systems.sensors.Odometry`
            as the velocity source (before the delay and the noise), or None
            for the true V. On the contact plant ``plant.wheel_angles`` says
            where the wheel angles are.
        estimator: the state estimator's
            :class:`~drake_wmr.systems.estimator.EstimatorDesign` on the
            encoders (its own; ``encoder`` is then None), or None. The
            controller reads its q̂ and V̂ (then the delay, then the V noise;
            the pose noise is the position fix's).
        gyro: the gyro's :class:`~drake_wmr.systems.estimator.GyroTable`
            (with an estimator that fuses a gyro), or None.
        traction: traction control's kernel
            (:class:`~drake_wmr.systems.kernels.traction.TractionControlKernel`,
            needs a ``torque_limit``), or None.
        uncertainty: the
            :class:`~drake_wmr.systems.kernels.plant.UncertaintyKernel` of
            the nominal model, to log the true lumped uncertainty f as
            ``f_true`` (:data:`F_TRUE`); None: not logged.
    """

    def __init__(
        self,
        kernel,
        reference,
        kinematic: KinematicGains,
        B,
        torque_limit,
        saturation_mode,
        plant,
        disturbance,
        viscous_friction=(0.0, 0.0),
        *,
        control_period: float,
        noise=None,
        delay: int = 0,
        encoder: Odometry | None = None,
        estimator: EstimatorDesign | None = None,
        gyro: GyroTable | None = None,
        traction=None,
        uncertainty: UncertaintyKernel | None = None,
    ):
        super().__init__()
        require_positive("control_period", control_period)
        kinematic.validate()
        python_kernel = not isinstance(kernel, ControllerKernel)
        if python_kernel:  # a kernel of the user's, in Python
            kernel = PythonKernel(kernel, control_period)
        if not isinstance(plant, (ContactReadout, IdealDynamics)):
            fail("plant", plant, "be a ContactReadout or an IdealDynamics")
        if encoder is not None and estimator is not None:
            fail("encoder", encoder, "be None with an estimator (it has its own)")
        if (gyro is not None) != (estimator is not None and estimator.gyro):
            fail("gyro", gyro, "be given exactly when the estimator fuses a gyro")
        sensed = encoder if estimator is None else estimator.odometry
        if sensed is not None and isinstance(plant, ContactReadout):
            if plant.wheel_angles is None:
                fail("plant", plant, "give wheel_angles with the encoders")
        if traction is not None and torque_limit is None:
            fail("traction", traction, "have a torque_limit to lower")
        self.kernel = kernel
        #: traction control's kernel, or None.
        self.traction = traction
        #: the encoders' Odometry parameters, or None (true V).
        self.encoder = encoder
        #: the estimator's design, or None.
        self.estimator = estimator
        self.contact = isinstance(plant, ContactReadout)
        sizes = [
            ("plant_torque", 2),
            ("plant_wrench", 3),
            ("plant_state", 1 if self.contact else 5),
            ("sensor_buffer", 5 * int(delay)),
            ("encoder", 0 if encoder is None else ODOMETRY_SIZE),
            ("estimator", 0 if estimator is None else ESTIMATOR_SIZE),
            ("traction", 0 if traction is None else int(traction.size)),
            (
                "f_true_memory",
                UNCERTAINTY_MEMORY if uncertainty is not None and self.contact else 0,
            ),
            ("controller", int(kernel.size)),
            *LOGGED,
            *(() if uncertainty is None else (F_TRUE,)),
        ]
        bounds = np.cumsum([0] + [n for _, n in sizes]).tolist()
        #: name -> slice of the step vector.
        self.layout = {
            name: slice(bounds[i], bounds[i + 1]) for i, (name, _) in enumerate(sizes)
        }
        self.size = bounds[-1]
        self.held_input = self.DeclareVectorInputPort("held", self.size)
        if self.contact:
            self.plant_state_input = self.DeclareVectorInputPort(
                "plant_state", plant.size
            )
        else:
            self.plant_state_input = None
        B = np.asarray(B, dtype=float)
        if self.contact:
            readout = (
                plant.quaternion,
                plant.velocity,
                *plant.wheel_rates,
                *(plant.wheel_angles or (0, 0)),
                plant.r,
                plant.R,
            )
            ideal = None
        else:
            readout = None
            ideal = plant
            viscous_friction = (0.0, 0.0)  # inside the ideal dynamics
        #: The composed kernels (:class:`~drake_wmr.systems.kernels.loop.FusedStep`).
        self.fused = FusedStep(
            kernel,
            reference_kernel(reference),
            disturbance_kernel(disturbance),
            KinematicLawKernel(kinematic),
            TorqueMapKernel(B.ravel(), inverse_input_matrix(B), torque_limit,
                            saturation_mode),
            self.layout,
            readout,
            ideal,
            None if encoder is None else OdometryKernel(encoder),
            None if estimator is None else estimator_kernel(estimator),
            viscous_friction,
            control_period,
            noise is not None,
            traction,
            uncertainty,
        )  # fmt: skip
        fused = self.fused
        form, reason = kernels.implementation(
            fused, fused.controller, getattr(kernel, "tsmc", None), fused.reference,
            fused.disturbance, fused.law, fused.torques, fused.ideal, fused.odometry,
            fused.estimator,
            fused.traction, fused.uncertainty,
        )  # fmt: skip
        if python_kernel:
            form = "python"
            reason = (
                f"the controller's kernel ({type(kernel.kernel).__name__}) is Python"
            )
        #: "compiled" or "python": which form of the kernels this system runs.
        self.implementation = form
        #: Why the interpreted form runs ("" when compiled).
        self.implementation_reason = reason
        calc = _make_calc(self, noise, gyro)
        self.step_output = self.DeclareVectorOutputPort("step", self.size, calc)

    def get_held_input_port(self):
        return self.held_input

    def get_plant_state_input_port(self):
        """The plant-state input (contact plant only; None on the ideal plant)."""
        return self.plant_state_input

    def get_step_output_port(self):
        return self.step_output

    def initial_held(self, heading_or_state, initial=None) -> np.ndarray:
        """The held vector before the first sample.

        Args:
            heading_or_state: the initial heading θ(0) [rad] on the contact
                plant; ``[x, y, θ, v, w]`` at t = 0 on the ideal plant.
            initial: ``[x, y, θ, v, w]`` at t = 0, which a sensor delay gives
                out until it has samples of its own, the encoders and traction
                control start from (needed with any of them).
        """
        held = np.zeros(self.size)
        held[self.layout["plant_state"]] = heading_or_state
        buffer = self.layout["sensor_buffer"]
        if buffer.stop > buffer.start:
            if initial is None:
                fail("initial", initial, "be the state at t = 0 with a sensor delay")
            n = (buffer.stop - buffer.start) // 5
            held[buffer] = list(initial) * n
        encoder = self.layout["encoder"]
        if encoder.stop > encoder.start:
            if initial is None:
                fail("initial", initial, "be the state at t = 0 with the encoders")
            held[encoder] = initial_odometry(initial[3:5], self.encoder)
        section = self.layout["estimator"]
        if section.stop > section.start:
            if initial is None:
                fail("initial", initial, "be the state at t = 0 with an estimator")
            held[section] = initial_estimate(
                initial[0:3], initial[3:5], self.estimator.odometry
            )
        traction = self.layout["traction"]
        if traction.stop > traction.start:
            if initial is None:
                fail("initial", initial, "be the state at t = 0 with traction control")
            rim = rim_speeds(
                float(initial[3]), float(initial[4]), 0.0, 0.0, self.traction.half_axle
            )
            held[traction] = self.traction.initial_state(*rim)
        held[self.layout["controller"]] = self.kernel.initial_state()
        return held


def _make_calc(system, noise, gyro):
    """The ``step`` callback: the noise of the instant (Python), then the
    composed kernels (the ideal plant's state is in ``held``)."""
    eval_held = system.held_input.Eval
    contact = system.contact
    eval_plant = system.plant_state_input.Eval if contact else None
    step = system.fused.step
    compiled = loop.COMPILED  # the compiled step takes arrays, the .py lists
    offsets = (lambda t: (0.0,) * 5) if noise is None else noise.offsets
    gyro_error = (lambda t: 0.0) if gyro is None else gyro.error

    def calc(context, output):
        t = context.get_time()
        held = eval_held(context)
        x = eval_plant(context) if contact else held
        if compiled:
            step(t, held, x, output.get_mutable_value(), *offsets(t), gyro_error(t))
        else:
            out = [0.0] * system.size
            step(t, held.tolist(), x.tolist(), out, *offsets(t), gyro_error(t))
            output.get_mutable_value()[:] = out

    return calc


__all__ = ["F_TRUE", "LOGGED", "ContactReadout", "FusedTrackingStep"]
