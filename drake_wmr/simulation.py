"""Closed-loop diagrams of a scenario, and ``simulate(scenario, controller)``.

:func:`add_tracking_loop` adds one robot with its tracking controller (and
its disturbance) into a user's ``DiagramBuilder``, so the loop composes into
larger diagrams; :func:`build_tracking_diagram` builds a diagram of exactly
one loop with the signals to log; :func:`simulate` runs it and returns a
:class:`~drake_wmr.results.SimulationResult` of plain numpy arrays. It is a
pure function of plain, picklable configuration (no global state, no open
Meshcat), so runs can go to parallel processes.

A run that blows up (non-finite values, runaway state, the robot tipping over
or leaving the floor) stops at the first check that sees it, with a
:class:`SimulationFailure` naming the time and the signal; the result up to
that point is kept (``error.result``).
"""

import dataclasses
import math
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, Multiplexer

from drake_wmr.results import SIGNALS, SimulationResult
from drake_wmr.robot import BASE_LINK, Robot, add_robot
from drake_wmr.scenario import Scenario, validated
from drake_wmr.systems.actuation import wheel_torques
from drake_wmr.systems.disturbances import (
    ChassisDisturbance,
    DisturbanceSource,
    NoDisturbance,
)
from drake_wmr.systems.tracking import CONTROLLER_KINDS, TrackingController
from drake_wmr.systems.validation import require_choice


class SimulationFailure(RuntimeError):
    """A run blew up; ``time``, ``signal`` and the partial ``result`` say how."""

    def __init__(self, message: str, time: float, signal: str, result=None):
        super().__init__(message)
        self.time = time
        self.signal = signal
        self.result = result


@dataclasses.dataclass
class TrackingLoop:
    """One robot and its controller inside a builder (see :func:`add_tracking_loop`).

    ``signals`` maps the names of :data:`drake_wmr.results.SIGNALS` that the
    diagram produces to their output ports; ``plant_state`` is the contact
    plant's state port (None for the ideal plant).
    """

    robot: Robot
    controller: TrackingController
    scenario: Scenario
    signals: dict
    plant_state: object = None

    def set_initial_state(self, root_context) -> None:
        """Put the robot at the scenario's q(0), V(0)."""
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

    Systems are named ``<name>`` (robot), ``<name>_state`` (its state reader
    on the contact plant), ``<name>_controller`` (a :class:`TrackingController`
    with its internal reference) and ``<name>_disturbance``.
    """
    scenario = validated(scenario)
    require_choice("controller", controller, CONTROLLER_KINDS)
    robot = add_robot(builder, scenario.robot, name=name)
    config = scenario.controllers.with_kind(controller)
    shape = scenario.trajectory
    tracking = builder.AddNamedSystem(
        f"{name}_controller", TrackingController(config, robot.M0, robot.B, shape)
    )
    builder.Connect(robot.q, tracking.get_q_input_port())
    builder.Connect(robot.V, tracking.get_V_input_port())
    builder.Connect(tracking.get_wheel_torque_output_port(), robot.wheel_torque)
    if not isinstance(scenario.disturbance, NoDisturbance):
        if robot.kind == "ideal":
            source = builder.AddNamedSystem(
                f"{name}_disturbance", DisturbanceSource(scenario.disturbance)
            )
            builder.Connect(
                source.get_tau_d_output_port(),
                robot.ideal_plant.get_disturbance_input_port(),
            )
        else:
            applier = builder.AddNamedSystem(
                f"{name}_disturbance",
                ChassisDisturbance(
                    robot.plant,
                    robot.plant.GetBodyByName(BASE_LINK, robot.model_instance),
                    scenario.disturbance,
                ),
            )
            builder.Connect(robot.q, applier.get_q_input_port())
            builder.Connect(robot.V, applier.get_V_input_port())
            builder.Connect(
                applier.get_generalized_force_output_port(),
                robot.plant.get_applied_generalized_force_input_port(),
            )
    signals = {"q": robot.q, "V": robot.V, "wheel_slip": robot.wheel_slip}
    outputs = tracking.output_names()
    for signal in SIGNALS:
        if signal in outputs:
            signals[signal] = tracking.GetOutputPort(signal)
    plant_state = None
    if robot.kind == "contact":
        plant_state = robot.plant.get_state_output_port()
    return TrackingLoop(robot, tracking, scenario, signals, plant_state)


def build_tracking_diagram(scenario: Scenario, controller: str, meshcat=None):
    """Build the diagram of one closed loop, with loggers on every signal.

    Args:
        scenario: the scenario.
        controller: "smc", "tsmc" or "bel_tsmc".
        meshcat: an optional ``pydrake.geometry.Meshcat`` to draw the contact
            plant's scene in while simulating (the ideal plant has no
            geometry: use :mod:`drake_wmr.replay` on its result instead).

    Returns:
        (diagram, loop, log): the built Diagram, the :class:`TrackingLoop` and
        a :class:`SignalLog` of every signal (plus ``plant_state`` on the
        contact plant).
    """
    builder = DiagramBuilder()
    loop = add_tracking_loop(builder, scenario, controller)
    ports = dict(loop.signals)
    if loop.plant_state is not None:
        ports["plant_state"] = loop.plant_state
    log = SignalLog(builder, ports, scenario.log_period)
    if meshcat is not None and loop.robot.kind == "contact":
        from pydrake.visualization import AddDefaultVisualization

        AddDefaultVisualization(builder, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}_{loop.robot.kind}_{controller}")
    return diagram, loop, log


class SignalLog:
    """All signals of a loop into one logger, through one Multiplexer.

    One VectorLogSink instead of one per signal: a single publish event per
    sample, which costs much less per step than twenty.
    """

    def __init__(self, builder, ports: dict, period: float):
        self.names = list(ports)
        sizes = [ports[name].size() for name in self.names]
        mux = builder.AddNamedSystem("signal_log_mux", Multiplexer(sizes))
        for index, name in enumerate(self.names):
            builder.Connect(ports[name], mux.get_input_port(index))
        self.logger = LogVectorOutput(
            mux.get_output_port(), builder, publish_period=period
        )
        self.logger.set_name("signal_log")
        bounds = np.cumsum([0, *sizes])
        self.slices = {
            name: slice(int(bounds[i]), int(bounds[i + 1]))
            for i, name in enumerate(self.names)
        }

    def read(self, root_context) -> tuple[np.ndarray, dict]:
        """(sample times, {name: array (N, size)}) logged so far."""
        log = self.logger.FindLog(root_context)
        data = log.data()
        return log.sample_times().copy(), {
            name: data[rows].T.copy() for name, rows in self.slices.items()
        }


def simulate(
    scenario: Scenario,
    controller: str,
    *,
    duration: float | None = None,
    raise_on_failure: bool = True,
    meshcat=None,
) -> SimulationResult:
    """Run ``controller`` on ``scenario``; return the logged result.

    Args:
        scenario: the scenario (its robot's plant kind is the plant used).
        controller: "smc", "tsmc" or "bel_tsmc".
        duration: run length [s]; default ``scenario.duration``.
        raise_on_failure: raise :class:`SimulationFailure` (with the partial
            result attached) when the run blows up; otherwise return the
            result with ``status == "failed"``.
        meshcat: optional live visualization (see build_tracking_diagram).

    Every ``scenario.failure.check_period`` the latest state is checked
    against the failure limits; the result holds the samples up to the first
    failing check (and never a non-finite sample).
    """
    scenario = validated(scenario)
    duration = scenario.duration if duration is None else float(duration)
    diagram, loop, log = build_tracking_diagram(scenario, controller, meshcat)
    context = diagram.CreateDefaultContext()
    loop.set_initial_state(context)
    simulator = Simulator(diagram, context)
    checker = _FailureChecker(scenario, loop, context)
    wall_start = time.perf_counter()
    simulator.Initialize()
    failure = checker.check()
    t = 0.0
    step = scenario.failure.check_period
    while failure is None and t < duration - 1e-12:
        t = min(duration, t + step)
        try:
            simulator.AdvanceTo(t)
        except RuntimeError as error:  # Drake refuses to go on (e.g. a NaN)
            now = context.get_time()
            failure = (
                now,
                "simulator",
                f"the simulator stopped at t = {now:.3f} s: {error}",
            )
            break
        failure = checker.check()
    wall = time.perf_counter() - wall_start
    result = _collect(scenario, controller, loop, log, context, failure)
    result.metadata["wall_time_s"] = wall
    result.metadata["real_time_factor"] = (
        float(result.t[-1]) / wall if len(result.t) and wall > 0 else math.nan
    )
    if failure is not None and raise_on_failure:
        raise SimulationFailure(result.failure, failure[0], failure[1], result)
    return result


class _FailureChecker:
    """Checks the latest state of a running loop against the failure limits."""

    def __init__(self, scenario, loop, context):
        self.limits = scenario.failure
        self.loop = loop
        self.context = context
        # (port, its system's context) pairs: a port evaluates in its own context.
        self.ports = {
            name: self._bind(loop.signals[name], context)
            for name in ("q", "q_r", "V", "e", "tau_bar", "G_A", "G_OC")
            if name in loop.signals
        }
        self.rest_height = loop.robot.geometry.wheel_radius
        if loop.robot.kind == "contact":
            plant = loop.robot.plant
            self.plant = plant
            self.plant_context = plant.GetMyContextFromRoot(context)
            self.base = plant.GetBodyByName("base_link", loop.robot.model_instance)
        else:
            self.plant = None

    @staticmethod
    def _bind(port, root_context):
        return port, port.get_system().GetMyContextFromRoot(root_context)

    def check(self):
        """None, or (time, signal, message) for the first limit broken."""
        now = self.context.get_time()
        values = {}
        for name, (port, context) in self.ports.items():
            value = port.Eval(context)
            if not np.all(np.isfinite(value)):
                return now, name, f"{name} became non-finite at t = {now:.3f} s"
            values[name] = value
        limits = self.limits
        q, V, q_r = values["q"], values["V"], values["q_r"]
        error = math.hypot(q_r[0] - q[0], q_r[1] - q[1])
        if error > limits.max_position_error:
            return (
                now,
                "q",
                (
                    f"position error {error:.1f} m exceeded "
                    f"{limits.max_position_error:g} m at t = {now:.3f} s (runaway)"
                ),
            )
        if abs(V[0]) > limits.max_speed:
            return (
                now,
                "V",
                (
                    f"speed |v| = {abs(V[0]):.1f} m/s exceeded "
                    f"{limits.max_speed:g} m/s at t = {now:.3f} s (runaway)"
                ),
            )
        e = values.get("e")
        if e is not None and max(abs(e[0]), abs(e[1])) > limits.max_integrated_error:
            return (
                now,
                "e",
                (
                    f"integrated error |e| = {max(abs(e[0]), abs(e[1])):.3g} exceeded "
                    f"{limits.max_integrated_error:g} at t = {now:.3f} s (wind-up)"
                ),
            )
        if self.plant is not None:
            X = self.plant.EvalBodyPoseInWorld(self.plant_context, self.base)
            tilt = math.acos(max(-1.0, min(1.0, X.rotation().matrix()[2, 2])))
            if tilt > limits.max_tilt:
                return (
                    now,
                    "chassis_tilt",
                    (
                        f"the robot tipped over: tilt {math.degrees(tilt):.0f}° at "
                        f"t = {now:.3f} s"
                    ),
                )
            lift = X.translation()[2] - self.rest_height
            if lift > limits.max_lift:
                return (
                    now,
                    "chassis_height",
                    (
                        f"the robot left the floor: axle {lift * 100:.1f} cm "
                        f"above rest at t = {now:.3f} s"
                    ),
                )
        return None


def _collect(scenario, controller, loop, log, context, failure):
    """Turn the logged data into a SimulationResult on one time base."""
    t, logs = log.read(context)
    n = len(t)
    signals = {}
    for name, (width, _, _) in SIGNALS.items():
        data = logs[name] if name in logs else np.zeros((n, width))
        signals[name] = data[:, 0] if width == 1 else data
    geometry = loop.robot.geometry
    signals["wheel_torque_demand"] = wheel_torques(
        signals["tau_bar"], geometry.wheel_radius, geometry.half_axle
    ).reshape(n, 2)
    if "plant_state" in logs:
        height, tilt = _chassis_height_and_tilt(logs["plant_state"], loop)
        signals["chassis_height"], signals["chassis_tilt"] = height, tilt
    else:
        signals["chassis_height"] = np.full(n, geometry.wheel_radius)
        signals["chassis_tilt"] = np.zeros(n)
    # Never keep a non-finite sample; never keep samples past the failure.
    finite = np.ones(n, dtype=bool)
    for value in signals.values():
        finite &= np.all(np.isfinite(value.reshape(n, -1)), axis=1)
    keep = n if finite.all() else int(np.argmin(finite))
    if failure is not None:
        keep = min(keep, int(np.searchsorted(t, failure[0], side="right")))
    t = t[:keep]
    signals = {name: value[:keep] for name, value in signals.items()}
    limit = scenario.controllers.torque_limit
    contact = scenario.robot.contact
    metadata = {
        "duration_requested_s": scenario.duration,
        "torque_limit": limit.limit,
        "saturation_mode": limit.mode,
        "M0": np.asarray(loop.robot.M0).tolist(),
        "B": np.asarray(loop.robot.B).tolist(),
    }
    if loop.robot.kind == "contact":
        # Wheel-floor traction per wheel with the weight on the two wheels,
        # with the plant's own gravity.
        g = -float(loop.robot.plant.gravity_field().gravity_vector()[2])
        metadata["traction_limit_Nm"] = (
            contact.friction * geometry.mass * g / 2.0 * geometry.wheel_radius
        )
        metadata["friction"] = contact.friction
    result = SimulationResult(
        scenario=scenario.name,
        plant=loop.robot.kind,
        controller=controller,
        t=t,
        signals=signals,
        metadata=metadata,
    )
    if failure is not None:
        result.status = "failed"
        result.failure_time = float(failure[0])
        result.failure = failure[2]
        result.metadata["failure_signal"] = failure[1]
    return result


def _chassis_height_and_tilt(states: np.ndarray, loop: TrackingLoop):
    """Axle height and chassis tilt from logged plant states (quaternion, xyz)."""
    base = loop.robot.plant.GetBodyByName("base_link", loop.robot.model_instance)
    i = base.floating_positions_start()
    quaternion = states[:, i : i + 4]
    norm = np.linalg.norm(quaternion, axis=1, keepdims=True)
    qw, qx, qy, qz = (quaternion / np.where(norm > 0, norm, 1.0)).T
    # R[2, 2] of the rotation matrix of a unit quaternion.
    cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)
    tilt = np.arccos(np.clip(cos_tilt, -1.0, 1.0))
    return states[:, i + 6].copy(), tilt


__all__ = [
    "SimulationFailure",
    "TrackingLoop",
    "add_tracking_loop",
    "build_tracking_diagram",
    "simulate",
]
