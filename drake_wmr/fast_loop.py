"""The fused closed loop of a scenario: the default structure of ``simulate()``.

The modular diagram (:func:`drake_wmr.simulation.add_tracking_loop`) has one
LeafSystem per part (reference, kinematic law, controller, learner, torque
map, state reader, disturbance): right for composing and inspecting, but each
is a Python callback at every 1 ms step. The fused loop runs the same parts,
built from the same scenario and calling the same law functions, in one
callback per sample (:class:`~drake_wmr.systems.fused_loop.FusedTrackingStep`),
with the held values in a C++ ``ZeroOrderHold`` and the plumbing in C++
(a ``Demultiplexer`` gives each signal its named port, a ``MatrixGain`` puts the
chassis wrench on the plant's generalized-force input). On the contact plant
the MultibodyPlant steps outside the callback as before; the ideal plant is
stepped inside it by one fixed RK3 step per sample (no continuous state).

A controller entry takes part if the system it builds has a ``kernel()``
(all built-in entries do); :func:`fused_kernel` says whether one does.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.geometry import MeshcatVisualizer
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, MatrixGain, ZeroOrderHold

from drake_wmr.controllers import ControllerEntry
from drake_wmr.robot import (
    IdealPlant,
    Robot,
    add_robot,
    ideal_plant_parameters,
    ideal_robot_description,
    read_nominal_model,
)
from drake_wmr.scenario import Scenario, controller_entry, validated
from drake_wmr.signal_log import SignalLog
from drake_wmr.systems.actuation import inverse_input_matrix
from drake_wmr.systems.disturbances import NoDisturbance
from drake_wmr.systems.fused_loop import (
    F_TRUE,
    LOGGED,
    ContactReadout,
    FusedTrackingStep,
)
from drake_wmr.systems.ideal_plant import ideal_dynamics
from drake_wmr.systems.kernels.plant import UncertaintyKernel
from drake_wmr.systems.robot_state import state_indices, wheel_angle_indices
from drake_wmr.systems.sensors import NoiseTable
from drake_wmr.systems.sliding_mode import fit_switching
from drake_wmr.systems.validation import fail
from drake_wmr.wmr_plant import BASE_LINK, WHEEL_JOINTS


@dataclasses.dataclass
class FusedLoop:
    """One robot and its fused controller inside a builder (:func:`add_fused_loop`).

    ``signals`` maps each logged signal name to its (C++) output port;
    ``step`` is the :class:`FusedTrackingStep`, ``hold`` its ZeroOrderHold.
    """

    robot: Robot
    step: FusedTrackingStep
    hold: ZeroOrderHold
    scenario: Scenario
    signals: dict
    name: str
    entry: ControllerEntry

    def set_initial_state(self, root_context) -> None:
        """Put the robot at the scenario's q(0), V(0); fill the hold.

        Args:
            root_context: the context of the diagram that holds the loop.
        """
        initial = self.scenario.initial
        state = [*map(float, initial.q), *map(float, initial.V)]
        if self.step.contact:
            self.robot.set_initial_state(root_context, initial.q, initial.V)
            start = state[2]
        else:
            start = state
        context = self.hold.GetMyMutableContextFromRoot(root_context)
        self.hold.SetVectorState(context, self.step.initial_held(start, state))


def fused_kernel(entry: ControllerEntry, M0, control_period: float):
    """The sample kernel of ``entry``'s system, or None if it has none.

    Args:
        entry: a controller entry.
        M0: nominal inertia M̄0 (2x2).
        control_period: the sample period [s].
    """
    system = entry.build(M0, control_period=control_period)
    kernel = getattr(system, "kernel", None)
    return kernel() if callable(kernel) else None


def add_fused_loop(
    builder: DiagramBuilder,
    scenario: Scenario,
    controller: str,
    *,
    name: str = "wmr",
    kernel=None,
) -> FusedLoop:
    """Add the fused loop of ``scenario``'s entry ``controller`` to ``builder``.

    Systems are named after ``name``: the contact plant's (see
    :func:`drake_wmr.robot.add_robot`), ``<name>_step`` (the callback),
    ``<name>_hold``, ``<name>_signals`` (the Demultiplexer),
    ``<name>_wheel_torque`` and ``<name>_wrench`` (selections).

    Args:
        builder: the user's builder.
        scenario: the scenario.
        controller: the name of one of its controller entries; its system must
            have a ``kernel()`` (else use the modular loop).
        name: the robot's name (distinct for several loops in one diagram).
        kernel: the entry's kernel if the caller has built it already
            (:func:`fused_kernel`), so the controller is not built twice;
            None: built here.
    """
    scenario = validated(scenario)
    entry_name, entry = controller_entry(scenario, controller)
    nominal = read_nominal_model(scenario.nominal.urdf)
    h = scenario.control_period
    if kernel is None:
        kernel = fused_kernel(entry, nominal.M0, h)
    if kernel is None:
        fail(
            "controller",
            entry_name,
            "build a system with a kernel() for the fused loop (use "
            "structure='modular' for this entry)",
        )
    switching = scenario.switching_limit()
    if switching is not None:
        fit_switching(kernel, inverse_input_matrix(nominal.B), switching)
    disturbance = scenario.disturbance
    drag = tuple(float(b) for b in scenario.robot.viscous_friction)
    if isinstance(scenario.plant, IdealPlant):
        robot = ideal_robot_description(scenario.robot, nominal, name)
        plant = ideal_dynamics(ideal_plant_parameters(scenario.robot, scenario.plant))
        drag = (0.0, 0.0)  # inside the ideal dynamics
    else:
        robot = add_robot(
            builder,
            scenario.plant,
            scenario.robot,
            name=name,
            nominal=nominal,
            readout=False,
        )
        mb = robot.plant
        wheels = [mb.GetJointByName(j, robot.model_instance) for j in WHEEL_JOINTS]
        plant = ContactReadout(
            *state_indices(
                mb, mb.GetBodyByName(BASE_LINK, robot.model_instance), wheels
            ),
            mb.num_multibody_states(),
            robot.geometry.wheel_radius,
            robot.geometry.half_axle,
            wheel_angle_indices(wheels),
        )
    limit = scenario.torque_limit
    step = builder.AddNamedSystem(
        f"{name}_step",
        FusedTrackingStep(
            kernel,
            scenario.reference(),
            scenario.kinematic_gains(),
            nominal.B,
            scenario.wheel_torque_limit(),
            limit.mode,
            plant,
            disturbance,
            drag,
            control_period=h,
            noise=_noise(scenario),
            delay=scenario.sensor_delay,
            encoder=scenario.raw_odometry(),
            estimator=scenario.estimator_design(),
            gyro=scenario.gyro_table(),
            traction=scenario.traction_kernel(),
            uncertainty=_uncertainty(scenario, nominal),
        ),
    )
    hold = builder.AddNamedSystem(f"{name}_hold", ZeroOrderHold(h, step.size))
    builder.Connect(step.get_step_output_port(), hold.get_input_port())
    builder.Connect(hold.get_output_port(), step.get_held_input_port())
    # Every non-empty section (a Demultiplexer port has at least one entry).
    sections = [(n, s) for n, s in step.layout.items() if s.stop > s.start]
    demux = builder.AddNamedSystem(
        f"{name}_signals", Demultiplexer([s.stop - s.start for _, s in sections])
    )
    builder.Connect(step.get_step_output_port(), demux.get_input_port())
    ports = {
        section: demux.get_output_port(i) for i, (section, _) in enumerate(sections)
    }
    if step.contact:
        builder.Connect(
            robot.plant.get_state_output_port(), step.get_plant_state_input_port()
        )
        builder.Connect(ports["plant_torque"], robot.wheel_torque)
        if not isinstance(disturbance, NoDisturbance) or any(drag):
            nv = robot.plant.num_velocities()
            start = robot.base_body.floating_velocities_start_in_v()
            scatter = np.zeros((nv, 3))
            for row, column in ((start + 2, 0), (start + 3, 1), (start + 4, 2)):
                scatter[row, column] = 1.0
            wrench = builder.AddNamedSystem(f"{name}_wrench", MatrixGain(scatter))
            builder.Connect(ports["plant_wrench"], wrench.get_input_port())
            builder.Connect(
                wrench.get_output_port(),
                robot.plant.get_applied_generalized_force_input_port(),
            )
    signals = {signal: ports[signal] for signal, _ in _logged(step)}
    # The robot's outputs are the loop's signals, on either plant.
    for signal in robot.output_ports():
        setattr(robot, signal, signals[signal])
    return FusedLoop(robot, step, hold, scenario, signals, entry_name, entry)


def _logged(step: FusedTrackingStep):
    """The step's logged signals: :data:`LOGGED`, and ``f_true`` when asked."""
    return (*LOGGED, *((F_TRUE,) if "f_true" in step.layout else ()))


def _uncertainty(scenario, nominal):
    """The true f's kernel when ``scenario.log.f_true``, else None."""
    if not scenario.log.f_true:
        return None
    return UncertaintyKernel(
        np.ravel(nominal.M0), np.ravel(nominal.B), scenario.control_period
    )


def _noise(scenario):
    """The noise of the controllers' q and V (None: the true state)."""
    if not scenario.sensor_noise.active():
        return None
    return NoiseTable(
        scenario.sensor_noise, scenario.random_seed, scenario.control_period
    )


def build_fused_diagram(
    scenario: Scenario, controller: str, meshcat=None, *, kernel=None
):
    """Build the diagram of one fused loop, with one logger of every signal.

    Each logged signal is also an output port of the diagram, by name.

    Args:
        scenario: the scenario.
        controller: the name of one of the scenario's controller entries.
        meshcat: an optional ``pydrake.geometry.Meshcat`` to draw the contact
            plant's scene in while simulating.
        kernel: the entry's kernel if already built (see :func:`add_fused_loop`).

    Returns:
        (diagram, loop, log): the Diagram, the :class:`FusedLoop` and a
        :class:`~drake_wmr.signal_log.SignalLog` of every signal.
    """
    builder = DiagramBuilder()
    loop = add_fused_loop(builder, scenario, controller, kernel=kernel)
    layout = loop.step.layout
    log = SignalLog.of_vector(
        builder,
        loop.step.get_step_output_port(),
        {signal: layout[signal] for signal, _ in _logged(loop.step)},
        scenario.logged_period,
    )
    for signal, port in loop.signals.items():
        builder.ExportOutput(port, signal)
    scene_graph = getattr(loop.robot, "scene_graph", None)
    if meshcat is not None and scene_graph is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name}_{scenario.plant_name}_{loop.name}_fused")
    return diagram, loop, log


__all__ = ["FusedLoop", "add_fused_loop", "build_fused_diagram", "fused_kernel"]
