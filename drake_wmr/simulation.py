"""Closed-loop diagrams of a scenario, and ``simulate(scenario, controller)``.

:func:`add_tracking_loop` adds one robot with its tracking controller (and
its disturbance) into a user's ``DiagramBuilder``, so the loop composes into
larger diagrams; :func:`build_tracking_diagram` builds a diagram of exactly
one loop with the signals to log; :func:`simulate` runs it and returns a
:class:`~drake_wmr.results.SimulationResult` of plain numpy arrays. It is a
pure function of plain, picklable configuration (no global state, no open
Meshcat), so runs can go to parallel processes.

A run that blows up (non-finite values, runaway state, the robot tipping over
or leaving the floor) is stopped by a :class:`FailureMonitor`, a Drake
``Simulator`` monitor that a user can also set on a simulator of their own;
:func:`simulate` then raises :class:`SimulationFailure` naming the time and
the signal, with the result up to that point (``error.result``).
"""

import dataclasses
import math
import sys
import time

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.geometry import MeshcatVisualizer
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus

from drake_wmr.controllers import ControllerEntry, controller_metadata
from drake_wmr.fast_loop import build_fused_diagram, fused_kernel
from drake_wmr.feasibility import check_reference
from drake_wmr.results import ASKED_SIGNALS, SIGNALS, SimulationResult
from drake_wmr.robot import Robot, add_robot, read_nominal_model
from drake_wmr.scenario import (
    FailureLimits,
    Scenario,
    check_run_length,
    controller_entry,
    validated,
)
from drake_wmr.signal_log import SignalLog
from drake_wmr.status import tracking_status
from drake_wmr.systems.actuation import inverse_input_matrix
from drake_wmr.systems.estimator import SIZE as ESTIMATOR_SIZE
from drake_wmr.systems.estimator import (
    DelayPrediction,
    Gyro,
    StateEstimator,
    estimate_errors,
)
from drake_wmr.systems.kernels.traction import rim_speeds
from drake_wmr.systems.robot_state import wheel_angle_indices
from drake_wmr.systems.sensors import (
    EncoderOdometry,
    MeasurementNoise,
    NoiseTable,
    SensorDelay,
)
from drake_wmr.systems.sliding_mode import fit_switching
from drake_wmr.systems.tracking import TrackingController
from drake_wmr.systems.traction import RimSpeed, TractionControl
from drake_wmr.systems.uncertainty import IdealPlantUncertainty, SteppedUncertainty
from drake_wmr.systems.validation import fail, require_choice
from drake_wmr.wmr_plant import WHEEL_JOINTS


class SimulationFailure(RuntimeError):
    """A run blew up; ``time``, ``signal`` and the partial ``result`` say how."""

    def __init__(self, message: str, time: float, signal: str, result=None):
        """
        Args:
            message: what went wrong, for a user (the result's ``failure``).
            time: simulated time of the failing check [s].
            signal: the signal whose limit broke (``"q"``, ``"V"``, ``"e"``,
                ``"chassis_tilt"``, ...), or ``"simulator"`` when Drake
                itself stopped.
            result: the partial :class:`~drake_wmr.results.SimulationResult`
                up to the failure, or None.
        """
        super().__init__(message)
        self.time = time
        self.signal = signal
        self.result = result


@dataclasses.dataclass
class TrackingLoop:
    """One robot and its controller inside a builder (see :func:`add_tracking_loop`).

    ``signals`` maps the names of :data:`drake_wmr.results.SIGNALS` that the
    diagram produces to their output ports; ``name`` is the controller entry's
    name and ``entry`` the entry.
    """

    robot: Robot
    controller: TrackingController
    scenario: Scenario
    signals: dict
    name: str
    entry: ControllerEntry
    #: the :class:`~drake_wmr.systems.estimator.StateEstimator`, or None.
    estimator: object = None
    #: The :class:`~drake_wmr.systems.traction.TractionControl` (None when off).
    traction: TractionControl | None = None

    def set_initial_state(self, root_context) -> None:
        """Put the robot at the scenario's q(0), V(0).

        Args:
            root_context: the context of the diagram that holds the loop.
        """
        initial = self.scenario.initial
        self.robot.set_initial_state(root_context, initial.q, initial.V)


def add_tracking_loop(
    builder: DiagramBuilder,
    scenario: Scenario,
    controller: str,
    *,
    name: str = "wmr",
) -> TrackingLoop:
    """Add robot + reference + tracking controller + disturbance to ``builder``.

    Systems are named after ``name``: the robot's (see
    :func:`drake_wmr.robot.add_robot`) and ``<name>_controller`` (a
    :class:`TrackingController` with its internal reference).

    Args:
        builder: the user's builder.
        scenario: the scenario.
        controller: the name of one of the scenario's controller entries.
        name: the robot's name (distinct for several loops in one diagram).
    """
    scenario = validated(scenario)
    entry_name, entry = controller_entry(scenario, controller)
    robot = add_robot(
        builder,
        scenario.plant,
        scenario.robot,
        name=name,
        nominal=read_nominal_model(scenario.nominal.urdf),
        disturbance=scenario.disturbance,
    )
    system = entry.build(robot.M0, control_period=scenario.control_period)
    switching = scenario.switching_limit()
    if switching is not None and hasattr(system, "kernel"):
        fit_switching(system.kernel(), inverse_input_matrix(robot.B), switching)
    tracking = builder.AddNamedSystem(
        f"{name}_controller",
        TrackingController(
            system,
            robot.B,
            kinematic=scenario.kinematic_gains(),
            torque_limit=dataclasses.replace(
                scenario.torque_limit,
                limit=scenario.wheel_torque_limit(),
                traction_margin=None,
            ),
            reference=scenario.reference(),
            per_wheel_limit=scenario.traction_control.enabled,
        ),
    )
    wheel_V = robot.V  # the velocity the wheels' readings give
    q, V = robot.q, robot.V
    noise = None
    if scenario.sensor_noise.active():
        noise = NoiseTable(
            scenario.sensor_noise, scenario.random_seed, scenario.control_period
        )
    encoder = scenario.raw_odometry()
    design = scenario.estimator_design()
    estimator = None
    if design is not None:  # q̂, V̂ from the encoders (+ gyro, + the fix)
        estimator = _add_estimator(builder, scenario, robot, design, noise, name)
        q, V = estimator.GetOutputPort("q"), estimator.GetOutputPort("V")
    if encoder is not None:  # V from the wheel encoders
        if robot.plant_name == "contact":  # the wheel joints' angles
            mb = robot.plant
            wheels = [mb.GetJointByName(j, robot.model_instance) for j in WHEEL_JOINTS]
            odometry = EncoderOdometry(
                encoder,
                scenario.initial.V,
                mb.num_multibody_states(),
                wheel_angle_indices(wheels),
            )
        else:
            odometry = EncoderOdometry(encoder, scenario.initial.V)
        odometry = builder.AddNamedSystem(f"{name}_encoders", odometry)
        builder.Connect(V, odometry.GetInputPort("V"))
        if odometry.HasInputPort("plant_state"):
            builder.Connect(
                mb.get_state_output_port(), odometry.GetInputPort("plant_state")
            )
        V = odometry.GetOutputPort("V")
        wheel_V = V
    if scenario.sensor_delay:  # the controller reads q, V late
        delay = builder.AddNamedSystem(
            f"{name}_sensor_delay",
            SensorDelay(
                scenario.sensor_delay,
                scenario.control_period,
                scenario.initial.q,
                scenario.initial.V,
            ),
        )
        builder.Connect(q, delay.GetInputPort("q"))
        builder.Connect(V, delay.GetInputPort("V"))
        q, V = delay.GetOutputPort("q"), delay.GetOutputPort("V")
        if design is not None and design.lead > 0:  # predicted over the delay
            ahead = builder.AddNamedSystem(f"{name}_ahead", DelayPrediction(design))
            builder.Connect(q, ahead.GetInputPort("q"))
            builder.Connect(V, ahead.GetInputPort("V"))
            q = ahead.GetOutputPort("q")
    if noise is not None:  # what the controller reads
        sensor = builder.AddNamedSystem(f"{name}_sensor", MeasurementNoise(noise))
        builder.Connect(q, sensor.GetInputPort("q"))
        builder.Connect(V, sensor.GetInputPort("V"))
        if design is None:  # with the estimator, the pose noise is the fix's
            q = sensor.GetOutputPort("q")
        V = sensor.GetOutputPort("V")
    traction = scenario.traction_kernel()
    control = None
    if traction is not None:  # rim speeds against the V the controllers read
        v0, w0 = (float(x) for x in scenario.initial.V)
        control = builder.AddNamedSystem(
            f"{name}_traction_control",
            TractionControl(traction, rim_speeds(v0, w0, 0.0, 0.0, traction.half_axle)),
        )
        if estimator is not None:  # the encoders' own rim speeds, not V̂
            rim_speed = estimator.GetOutputPort("wheel_rim_speed")
        else:
            rim = builder.AddNamedSystem(
                f"{name}_rim_speed", RimSpeed(traction.half_axle, encoder is None)
            )
            builder.Connect(wheel_V, rim.GetInputPort("V"))
            if encoder is None:
                builder.Connect(robot.wheel_slip, rim.GetInputPort("wheel_slip"))
            rim_speed = rim.GetOutputPort("rim_speed")
        builder.Connect(rim_speed, control.GetInputPort("rim_speed"))
        builder.Connect(V, control.GetInputPort("V"))
        builder.Connect(
            tracking.get_wheel_torque_output_port(),
            control.GetInputPort("wheel_torque"),
        )
        builder.Connect(
            control.GetOutputPort("wheel_limit_factor"),
            tracking.GetInputPort("wheel_limit_factor"),
        )
    builder.Connect(q, tracking.get_q_input_port())
    builder.Connect(V, tracking.get_V_input_port())
    builder.Connect(tracking.get_wheel_torque_output_port(), robot.wheel_torque)
    signals = dict(robot.output_ports())
    outputs = tracking.output_names()
    for signal in SIGNALS:
        if signal in outputs:
            signals[signal] = tracking.GetOutputPort(signal)
    if scenario.log.f_true:
        signals["f_true"] = _add_true_uncertainty(builder, scenario, robot, tracking)
    return TrackingLoop(
        robot, tracking, scenario, signals, entry_name, entry, estimator, control
    )


def _add_true_uncertainty(builder, scenario, robot, tracking):
    """Add ``<name>_f_true``, the true lumped uncertainty f of the robot's
    plant (:mod:`drake_wmr.systems.uncertainty`); its output port."""
    torque = tracking.get_wheel_torque_output_port()  # what the plant holds
    if robot.plant_name == "contact":
        system = builder.AddNamedSystem(
            f"{robot.name}_f_true",
            SteppedUncertainty(robot.M0, robot.B, scenario.control_period),
        )
    else:
        system = builder.AddNamedSystem(
            f"{robot.name}_f_true",
            IdealPlantUncertainty(robot.ideal_plant.dynamics, robot.M0, robot.B),
        )
        builder.Connect(robot.q, system.GetInputPort("q"))
        if robot.disturbance is not None:
            builder.Connect(robot.disturbance, system.GetInputPort("disturbance"))
    builder.Connect(robot.V, system.GetInputPort("V"))
    builder.Connect(torque, system.GetInputPort("wheel_torque"))
    return system.get_f_true_output_port()


def _add_estimator(builder, scenario, robot, design, noise, name):
    """Add ``<name>_estimator`` (and ``<name>_gyro``, ``<name>_fix``): the
    :class:`~drake_wmr.systems.estimator.StateEstimator` on the wheels, the
    gyro and the position fix (the true q plus the pose noise); the estimator."""
    initial = scenario.initial
    if robot.plant_name == "contact":  # the wheel joints' angles
        mb = robot.plant
        wheels = [mb.GetJointByName(j, robot.model_instance) for j in WHEEL_JOINTS]
        system = StateEstimator(
            design,
            initial.q,
            initial.V,
            mb.num_multibody_states(),
            wheel_angle_indices(wheels),
        )
    else:
        system = StateEstimator(design, initial.q, initial.V)
    estimator = builder.AddNamedSystem(f"{name}_estimator", system)
    builder.Connect(robot.V, estimator.GetInputPort("V"))
    if estimator.HasInputPort("plant_state"):
        builder.Connect(
            robot.plant.get_state_output_port(), estimator.GetInputPort("plant_state")
        )
    fix = robot.q
    if noise is not None:
        sensor = builder.AddNamedSystem(f"{name}_fix", MeasurementNoise(noise))
        builder.Connect(robot.q, sensor.GetInputPort("q"))
        builder.Connect(robot.V, sensor.GetInputPort("V"))
        fix = sensor.GetOutputPort("q")
    builder.Connect(fix, estimator.GetInputPort("q"))
    if design.gyro:
        gyro = builder.AddNamedSystem(f"{name}_gyro", Gyro(scenario.gyro_table()))
        builder.Connect(robot.V, gyro.GetInputPort("V"))
        builder.Connect(gyro.GetOutputPort("yaw_rate"), estimator.GetInputPort("gyro"))
    return estimator


def build_tracking_diagram(scenario: Scenario, controller: str, meshcat=None):
    """Build the diagram of one closed loop, with one logger of every signal.

    Args:
        scenario: the scenario.
        controller: the name of one of the scenario's controller entries.
        meshcat: an optional ``pydrake.geometry.Meshcat`` to draw the contact
            plant's scene in while simulating (the ideal plant has no
            geometry: use :mod:`drake_wmr.replay` on its result instead).

    Returns:
        (diagram, loop, log): the built Diagram, the :class:`TrackingLoop` and
        a :class:`SignalLog` of every signal.
    """
    builder = DiagramBuilder()
    loop = add_tracking_loop(builder, scenario, controller)
    log = SignalLog(builder, loop.signals, scenario.logged_period)
    scene_graph = getattr(loop.robot, "scene_graph", None)
    if meshcat is not None and scene_graph is not None:
        # The scene graph of the robot's own plant (pydrake.visualization's
        # helpers look for a system called "plant", and cost ~40 MB to import).
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}_{scenario.plant_name}_{loop.name}")
    return diagram, loop, log


class FailureMonitor:
    """A ``Simulator`` monitor that stops a run once it breaks its limits.

    Every ``limits.check_period`` of simulated time (on the grid k ·
    check_period) it checks the signals and stops the simulation
    (``EventStatus.ReachedTermination``) when one is non-finite, the position
    error, the speed or a wheel runs away, the integrated error winds up, the
    demanded wheel torque passes the motors' hardware clip, or the robot tips
    over or leaves the floor. With ``log`` it checks every sample logged since
    the last check, vectorised, and dates the failure to the first bad
    sample; without, it evaluates the ports at the check. At every step it
    checks the wall time. ``failure`` then holds ``(time, signal, message)``.
    Set it with ``simulator.set_monitor(monitor)``, or check the limits
    yourself between advances (:meth:`poll`, what :func:`simulate` does) and
    set only the cheap :meth:`watch_wall_time` as the monitor.

    Args:
        system: the diagram being simulated (named in the termination status).
        signals: output ports of the diagram by signal name; ``q``, ``q_r``,
            ``V``, ``chassis_height`` and ``chassis_tilt`` are required,
            ``e``, ``wheel_slip``, ``wheel_torque_demand``, ``tau_bar``,
            ``G_A`` and ``G_OC`` are checked if present.
        limits: the :class:`~drake_wmr.scenario.FailureLimits`.
        rest_height: the axle height at rest (the wheel radius) [m].
        progress: called with the simulated time at every check (for a
            progress display), or None.
        log: the :class:`SignalLog` of these signals, to check every logged
            sample (each check drains the samples since the last one); None
            to evaluate the ports at each check instead.
        half_axle: R [m], for the wheels' rim speed from V and the slip.
        torque_clip: the motors' hardware clip [N m] (the contact plant's
            effort limit), or None (the ideal plant has none).
    """

    REQUIRED = ("q", "q_r", "V", "chassis_height", "chassis_tilt")
    OPTIONAL = ("e", "wheel_slip", "wheel_torque_demand", "tau_bar", "G_A", "G_OC")

    def __init__(
        self,
        system,
        signals: dict,
        limits: FailureLimits,
        rest_height,
        progress=None,
        log=None,
        half_axle: float = 0.25,
        torque_clip: float | None = None,
    ):
        limits.validate()
        for name in self.REQUIRED:
            if name not in signals:
                fail("signals", sorted(signals), f"include {name!r}")
        self.system = system
        self.limits = limits
        self.rest_height = float(rest_height)
        self.half_axle = float(half_axle)
        self.torque_clip = None if torque_clip is None else float(torque_clip)
        self.ports = {
            name: signals[name]
            for name in (*self.REQUIRED, *self.OPTIONAL)
            if name in signals
        }
        self.log = log
        self.failure = None
        self.progress = progress
        self._next = 0
        self._wall_start = time.perf_counter()
        # No wall-time check is due before this perf_counter() (the limit at
        # the simulated time last seen; simulated time only grows).
        self._wall_deadline = self._wall_start + limits.wall_time_grace

    def __call__(self, root_context) -> EventStatus:
        """Check the limits if a check is due at this time; Drake calls this."""
        now = root_context.get_time()
        self.failure = self.wall_time_failure(now)
        if self.failure is not None:
            return EventStatus.ReachedTermination(self.system, self.failure[2])
        period = self.limits.check_period
        if now < self._next * period - 1e-9 * period:
            return EventStatus.DidNothing()
        self._next = math.floor(now / period + 1e-9) + 1
        self.failure = self.poll(root_context)
        if self.failure is None:
            return EventStatus.Succeeded()
        return EventStatus.ReachedTermination(self.system, self.failure[2])

    def watch_wall_time(self, root_context) -> EventStatus:
        """A ``Simulator`` monitor that stops the run past its wall-time limit.

        Checked at every step, whatever simulated time it reaches (a run
        whose steps barely advance it, e.g. ``control_period=1e-7``, is
        stopped within a step of its limit): one clock read and a compare
        until the limit at the simulated time last seen has passed (1.3 µs
        a step here with Drake's call into Python, against 20-300 µs a
        sample of the loops).

        Args:
            root_context: the simulated diagram's context.
        """
        if time.perf_counter() < self._wall_deadline:
            return _DID_NOTHING
        now = root_context.get_time()
        failure = self.wall_time_failure(now)
        if failure is None:
            limits = self.limits
            self._wall_deadline = (
                self._wall_start
                + limits.wall_time_grace
                + limits.max_wall_time_rate * now
            )
            return _DID_NOTHING
        self.failure = failure
        return EventStatus.ReachedTermination(self.system, failure[2])

    def poll(self, root_context):
        """Check now (wall time, then the signals); None or the failure.

        What :func:`simulate` calls between its on-grid advances (no
        per-step callback); ``failure`` is set too.

        Args:
            root_context: the simulated diagram's context.
        """
        now = root_context.get_time()
        self.failure = self.wall_time_failure(now)
        if self.failure is None:
            if self.progress is not None:
                self.progress(now)
            self.failure = self.check(root_context)
        return self.failure

    def wall_time_failure(self, now: float):
        """None, or the wall-time failure if the run has taken too long by now.

        Args:
            now: the simulated time reached [s].
        """
        limits = self.limits
        wall = time.perf_counter() - self._wall_start
        if wall <= limits.wall_time_grace + limits.max_wall_time_rate * now:
            return None
        return (
            now,
            "wall_time",
            f"the run took {wall:.0f} s of wall time for {now:.3f} s simulated "
            f"(limit {limits.wall_time_grace:g} s + "
            f"{limits.max_wall_time_rate:g} s per simulated second)",
        )

    def check(self, root_context):
        """None, or (time, signal, message) for the first limit broken.

        Args:
            root_context: the simulated diagram's context.
        """
        if self.log is not None:
            t, values = self.log.drain(root_context)
            if not len(t):
                return None
        else:
            t = np.array([root_context.get_time()])
            values = {
                name: np.atleast_2d(
                    port.Eval(port.get_system().GetMyContextFromRoot(root_context))
                )
                for name, port in self.ports.items()
            }
        return self.first_violation(t, values)

    def first_violation(self, t, values: dict):
        """(time, signal, message) of the earliest broken limit in a block, or None.

        Args:
            t: sample times (n,) [s].
            values: signal name -> samples (n, width).
        """
        limits = self.limits
        found = []  # (sample index, signal, message builder)

        def first(mask, name, message):
            hits = np.flatnonzero(mask)
            if len(hits):
                found.append((int(hits[0]), name, message))

        rows = {name: np.all(np.isfinite(v), axis=1) for name, v in values.items()}
        for name, ok in rows.items():
            first(
                ~ok,
                name,
                lambda k, n=name: f"{n} became non-finite at t = {t[k]:.3f} s",
            )
        finite = np.logical_and.reduce(list(rows.values()))
        with np.errstate(invalid="ignore", over="ignore"):
            q, q_r, V = values["q"], values["q_r"], values["V"]
            error = np.hypot(q_r[:, 0] - q[:, 0], q_r[:, 1] - q[:, 1])
            first(
                finite & (error > limits.max_position_error),
                "q",
                lambda k: (
                    f"position error {error[k]:.1f} m exceeded "
                    f"{limits.max_position_error:g} m at t = {t[k]:.3f} s (runaway)"
                ),
            )
            speed = np.abs(V[:, 0])
            first(
                finite & (speed > limits.max_speed),
                "V",
                lambda k: (
                    f"speed |v| = {speed[k]:.1f} m/s exceeded "
                    f"{limits.max_speed:g} m/s at t = {t[k]:.3f} s (runaway)"
                ),
            )
            slip = values.get("wheel_slip")
            if slip is not None:
                R = self.half_axle
                ground = np.stack([V[:, 0] + R * V[:, 1], V[:, 0] - R * V[:, 1]], 1)
                rim = np.max(np.abs(slip + ground), axis=1)
                first(
                    finite & (rim > limits.max_wheel_speed),
                    "wheel_slip",
                    lambda k: (
                        f"a wheel ran away: rim speed {rim[k]:.1f} m/s exceeded "
                        f"{limits.max_wheel_speed:g} m/s at t = {t[k]:.3f} s"
                    ),
                )
            demand = values.get("wheel_torque_demand")
            if demand is not None and self.torque_clip is not None:
                peak = np.max(np.abs(demand), axis=1)
                first(
                    finite & (peak > self.torque_clip),
                    "wheel_torque_demand",
                    lambda k: (
                        f"the controller demanded {peak[k]:.3g} N m per wheel at "
                        f"t = {t[k]:.3f} s, beyond the motors' hardware clip of "
                        f"{self.torque_clip:g} N m (the plant would clip it "
                        "without a word)"
                    ),
                )
            e = values.get("e")
            if e is not None:
                wound = np.max(np.abs(e), axis=1)
                first(
                    finite & (wound > limits.max_integrated_error),
                    "e",
                    lambda k: (
                        f"integrated error |e| = {wound[k]:.3g} exceeded "
                        f"{limits.max_integrated_error:g} at t = {t[k]:.3f} s (wind-up)"
                    ),
                )
            tilt = values["chassis_tilt"][:, 0]
            first(
                finite & (tilt > limits.max_tilt),
                "chassis_tilt",
                lambda k: (
                    f"the robot tipped over: tilt {math.degrees(tilt[k]):.0f}° at "
                    f"t = {t[k]:.3f} s"
                ),
            )
            lift = values["chassis_height"][:, 0] - self.rest_height
            first(
                finite & (lift > limits.max_lift),
                "chassis_height",
                lambda k: (
                    f"the robot left the floor: axle {lift[k] * 100:.1f} cm "
                    f"above rest at t = {t[k]:.3f} s"
                ),
            )
        if not found:
            return None
        k, name, message = min(found, key=lambda item: item[0])
        return float(t[k]), name, message(k)


def simulate(
    scenario: Scenario,
    controller: str,
    *,
    duration: float | None = None,
    raise_on_failure: bool = True,
    meshcat=None,
    realtime_rate: float = 0.0,
    progress=None,
    structure: str | None = None,
) -> SimulationResult:
    """Run the controller entry ``controller`` on ``scenario``; return the result.

    Args:
        scenario: the scenario (its ``plant`` is the plant used).
        controller: the name of one of the scenario's controller entries
            (``controllers`` or ``ablation``), matched case-insensitively.
        duration: run length [s]; default ``scenario.duration``.
        raise_on_failure: raise :class:`SimulationFailure` (with the partial
            result attached) when the run blows up; otherwise return the
            result with ``status == "failed"``.
        meshcat: optional live visualization (see build_tracking_diagram).
        realtime_rate: pace the simulation to this multiple of real time
            (0: as fast as possible), e.g. 1.0 to watch it live.
        progress: called with the simulated time every
            ``scenario.failure.check_period`` (for a progress display).
        structure: ``"fused"`` (one callback per sample,
            :mod:`drake_wmr.fast_loop`; the ideal plant stepped by fixed RK3
            steps inside it), ``"modular"`` (one system per part,
            :func:`build_tracking_diagram`; the continuous ideal plant), or
            None (default): fused if the entry's system has a ``kernel()``,
            else modular. The result's ``metadata["structure"]`` says which
            (and ``metadata["fused_step"]`` whether the fused loop's kernels
            ran compiled or interpreted, ``metadata["fused_step_reason"]``
            why interpreted; see :mod:`drake_wmr.systems.kernels`).

    A :class:`FailureMonitor` checks the limits every
    ``scenario.failure.check_period``, and the wall time at every step; the
    result holds the samples up to the first failing check (and never a
    non-finite sample).
    """
    scenario = validated(scenario)
    if duration is None:
        duration = scenario.duration
    else:
        check_run_length("duration", duration, scenario)
        duration = float(duration)
    structure, kernel = _structure(scenario, controller, structure)
    if structure == "fused":  # with the kernel _structure built (not twice)
        diagram, loop, log = build_fused_diagram(
            scenario, controller, meshcat, kernel=kernel
        )
    else:
        diagram, loop, log = build_tracking_diagram(scenario, controller, meshcat)
    log.reserve(duration)
    context = diagram.CreateDefaultContext()
    diagram.SetRandomContext(context, RandomGenerator(scenario.random_seed))
    loop.set_initial_state(context)
    simulator = Simulator(diagram, context)
    ApplySimulatorConfig(scenario.simulator, simulator)
    simulator.set_target_realtime_rate(realtime_rate)
    monitor = FailureMonitor(
        diagram,
        loop.signals,
        scenario.failure,
        loop.robot.geometry.wheel_radius,
        progress=progress,
        log=log,
        half_axle=loop.robot.geometry.half_axle,
        torque_clip=loop.robot.torque_clip(),
    )
    # The wall time at every step, until the first check interval shows the
    # checks between advances come often enough (see _UNWATCHED_STEPS).
    simulator.set_monitor(monitor.watch_wall_time)
    discrete = context.num_continuous_states() == 0
    wall_start = time.perf_counter()
    failure = None
    try:
        for index, end in enumerate(
            check_times(
                duration, scenario.failure.check_period, h=scenario.control_period
            )
        ):
            simulator.AdvanceTo(end)
            failure = monitor.poll(context)
            if failure is not None:
                break
            if index == 0 and discrete:
                if simulator.get_num_steps_taken() <= _UNWATCHED_STEPS:
                    simulator.clear_monitor()
    except RuntimeError as error:  # Drake refuses to go on (e.g. a NaN)
        # The samples logged before Drake stopped may already show why.
        failure = monitor.check(context)
        if failure is None:
            now = context.get_time()
            failure = (
                now,
                "simulator",
                f"the simulator stopped at t = {now:.3f} s: {error}",
            )
    wall = time.perf_counter() - wall_start
    result = _collect(scenario, loop, log, context, failure)
    result.metadata["wall_time_s"] = wall
    result.metadata["feasibility"] = check_reference(scenario, duration).as_dict()
    result.metadata["friction_estimate"] = friction_estimate(loop, context)
    result.metadata["structure"] = structure
    state = _estimator_state(loop, context)
    if state is not None:  # the RMS errors of the estimate, over the run
        result.metadata["estimate_rms_error"] = estimate_errors(state)
    if structure == "fused":
        result.metadata["fused_step"] = loop.step.implementation
        result.metadata["fused_step_reason"] = loop.step.implementation_reason
        _say_why_interpreted(loop.step.implementation_reason)
    if scenario.log_period is None and scenario.logged_period > scenario.control_period:
        _say_once(f"drake-wmr: {scenario.duration:g} s runs: {scenario.logging()}")
    result.metadata["real_time_factor"] = (
        float(result.t[-1]) / wall if len(result.t) and wall > 0 else math.nan
    )
    if failure is not None and raise_on_failure:
        raise SimulationFailure(result.failure, failure[0], failure[1], result)
    return result


def friction_estimate(loop, root_context) -> float | None:
    """Traction control's μ̂ in ``root_context`` (None when it is off).

    The floor's friction estimated from the slip onsets
    (:mod:`drake_wmr.systems.traction`): the μ̂ told until a wheel slips.

    Args:
        loop: a :class:`TrackingLoop` or a fused loop.
        root_context: the context of the diagram that holds it.
    """
    if isinstance(loop, TrackingLoop):
        if loop.traction is None:
            return None
        state = loop.traction.GetMyContextFromRoot(root_context)
        return float(state.get_discrete_state_vector()[4])
    section = loop.step.layout["traction"]
    if section.stop == section.start:
        return None
    held = loop.hold.GetMyContextFromRoot(root_context).get_discrete_state_vector()
    return float(held[section.start + 4])


STRUCTURES = ("fused", "modular")


def _estimator_state(loop, context):
    """The estimator's state now (either structure), or None without one."""
    estimator = getattr(loop, "estimator", None)
    if estimator is not None:  # modular
        own = estimator.GetMyContextFromRoot(context)
        return own.get_discrete_state_vector().get_value()[:ESTIMATOR_SIZE]
    step = getattr(loop, "step", None)
    section = getattr(step, "layout", {}).get("estimator")
    if section is None or section.stop == section.start:
        return None
    held = loop.hold.GetMyContextFromRoot(context).get_discrete_state_vector()
    return held.get_value()[section]


#: What the wall-time monitor returns at almost every step (made once).
_DID_NOTHING = EventStatus.DidNothing()

#: A diagram without continuous state takes the same steps in every check
#: interval (those of its periodic events); when the first interval took at
#: most this many, the wall-time checks between advances come within a
#: second or so (10^4 steps of the contact plant's 110 µs) and the per-step
#: monitor (1.3 µs a step, 5 % of the fused ideal loop's) is cleared.
_UNWATCHED_STEPS = 10_000

#: Why the interpreted kernels ran, each said once per process.
_SAID: set[str] = set()


def _say_why_interpreted(reason: str) -> None:
    """One line on stderr the first time a run falls back to interpreted kernels."""
    if reason:
        _say_once(f"drake-wmr: the fused loop runs interpreted: {reason}")


def _say_once(line: str) -> None:
    """``line`` on stderr, the first time this process says it."""
    if line not in _SAID:
        _SAID.add(line)
        print(line, file=sys.stderr)


def _structure(scenario, controller, structure):
    """``(structure, kernel)``: the one asked for or the entry's default, and
    the entry's kernel when fused (built once, here)."""
    if structure is not None:
        require_choice("structure", structure, STRUCTURES)
        if structure == "modular":
            return structure, None
    name, entry = controller_entry(scenario, controller)
    h = scenario.control_period
    kernel = fused_kernel(entry, read_nominal_model(scenario.nominal.urdf).M0, h)
    if kernel is None:
        if structure == "fused":
            fail(
                "structure",
                structure,
                f"be 'modular' for {name!r}: its system has no kernel()",
            )
        return "modular", None
    return "fused", kernel


def check_times(duration: float, period: float, *, h: float) -> list[float]:
    """The times ``simulate`` advances to and checks at: ``k · period``, then
    ``duration``.

    When ``period`` is a whole number n of samples h, the k-th time is
    computed as ``(k n) · h``, exactly as Drake computes the sample instants,
    so no advance ends between two samples (where a continuous plant would
    take an extra, short integration step).

    Args:
        duration: the run length [s].
        period: the check period [s].
        h: the control period [s].
    """
    n = round(period / h)
    grid = h if n >= 1 and abs(n * h - period) <= 1e-9 * period else period
    step = n if grid == h else 1
    times = []
    k = 1
    while (k * step) * grid < duration * (1 - 1e-12):
        times.append((k * step) * grid)
        k += 1
    times.append(duration)
    return times


def _collect(scenario, loop, log, context, failure):
    """Turn the logged data into a SimulationResult on one time base."""
    t, logs = log.read(context)
    n = len(t)
    signals = {}
    for name, (width, _, _) in SIGNALS.items():
        # A signal this controller does not have reads as zeros, held as one
        # broadcast zero (no memory), not an array the length of the run.
        data = logs[name] if name in logs else np.broadcast_to(0.0, (n, width))
        signals[name] = data[:, 0] if width == 1 else data
    for name in ASKED_SIGNALS:  # only when logged (absent is honest, not zero)
        if name in logs:
            signals[name] = logs[name]
    # Never keep a non-finite sample; never keep samples past the failure.
    finite = np.ones(n, dtype=bool)
    for value in signals.values():
        finite &= np.all(np.isfinite(value.reshape(n, -1)), axis=1)
    keep = n if finite.all() else int(np.argmin(finite))
    if failure is not None:
        keep = min(keep, int(np.searchsorted(t, failure[0], side="right")))
    t = t[:keep]
    signals = {name: value[:keep] for name, value in signals.items()}
    limit = scenario.torque_limit
    metadata = {
        "duration_requested_s": scenario.duration,
        **controller_metadata(scenario.all_controllers(), loop.name),
        "measures_slip": loop.robot.measures_slip,
        "random_seed": scenario.random_seed,
        "log_period_s": scenario.logged_period,
        "logging": scenario.logging(),
        "torque_limit": scenario.wheel_torque_limit(),
        "motor_limit": limit.limit,
        "saturation_mode": limit.mode,
        "traction_control": scenario.traction_control.enabled,
        "switching_limit_Nm": scenario.switching_limit(),
        "M0": np.asarray(loop.robot.M0).tolist(),
        "B": np.asarray(loop.robot.B).tolist(),
    }
    traction = loop.robot.traction_limit()
    if traction is not None:
        metadata["traction_limit_Nm"] = traction
        metadata["friction"] = scenario.plant.friction
    result = SimulationResult(
        scenario=scenario.name,
        plant=scenario.plant_name,
        controller=loop.name,
        t=t,
        signals=signals,
        metadata=metadata,
    )
    if failure is not None:
        result.status = "failed"
        result.failure_time = float(failure[0])
        result.failure = failure[2]
        result.reason = failure[2]
        result.metadata["failure_signal"] = failure[1]
    else:
        s = result.signals
        result.status, result.reason = tracking_status(
            t, s["q"], s["q_r"], s["saturated"], s["wheel_slip"], scenario.tracking
        )
    return result


__all__ = [
    "FailureMonitor",
    "SignalLog",
    "SimulationFailure",
    "TrackingLoop",
    "add_tracking_loop",
    "build_tracking_diagram",
    "controller_entry",
    "friction_estimate",
    "simulate",
]
