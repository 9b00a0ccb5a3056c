"""Speed benchmark: real-time factors measured in one run on this machine.

``drake-wmr bench`` prints, for the contact and the ideal plant:

- plant only: the robot (plant and, on the contact plant, its state reader)
  driven by a constant wheel torque, no controller; the ideal plant with
  integration steps of at most 1 ms, as inside the 1 kHz loop;
- closed loop: :func:`drake_wmr.simulation.simulate` of each controller on the
  ``field`` scenario (logging and failure checks included: what a user runs);
- their ratio, closed-loop RTF / plant-only RTF. The target on the contact
  plant is ≥ 0.5: the three controllers together cost no more than the plant.

Ratios measured in the same run are what hold on a noisy shared machine; the
absolute figures depend on the machine and its load.
"""

import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_wmr.robot import add_robot
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate


def plant_only_rtf(scenario, duration: float, max_step: float = 1e-3) -> float:
    """Real-time factor of the scenario's robot alone under a constant torque.

    The ideal (continuous) plant is integrated with steps of at most
    ``max_step`` (the controllers' period): under a constant torque its
    error-controlled integrator would otherwise take steps of seconds, which
    says nothing about its cost inside a 1 kHz loop.

    Args:
        scenario: the scenario whose plant and true robot to run.
        duration: simulated time [s].
        max_step: largest integration step of the ideal plant [s].
    """
    builder = DiagramBuilder()
    robot = add_robot(builder, scenario.plant, scenario.robot)
    source = builder.AddSystem(ConstantVectorSource(np.array([0.3, 0.25])))
    builder.Connect(source.get_output_port(), robot.wheel_torque)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    robot.set_initial_state(context, [0.0, 0.0, 0.0], [0.5, 0.1])
    simulator = Simulator(diagram, context)
    simulator.get_mutable_integrator().set_maximum_step_size(max_step)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    return duration / (time.perf_counter() - start)


def closed_loop_rtf(scenario, controller: str, duration: float) -> tuple[float, str]:
    """Real-time factor of simulate() for one controller, and the run's status.

    Args:
        scenario: the scenario.
        controller: the name of one of its controller entries.
        duration: simulated time [s].
    """
    start = time.perf_counter()
    result = simulate(scenario, controller, duration=duration, raise_on_failure=False)
    simulated = float(result.t[-1]) if len(result.t) else 0.0
    return simulated / (time.perf_counter() - start), result.status


def run_bench(*, duration: float = 5.0, scenario: str = "field", out=print) -> dict:
    """Measure and print; return {plant: {"plant_only": rtf, controller: rtf}}.

    Args:
        duration: simulated time per run [s].
        scenario: the built-in scenario (or YAML file) whose controllers to run.
        out: called with each printed line.
    """
    base = load_scenario(scenario)
    figures = {}
    out(f"drake-wmr bench: {duration:g} s simulated per run, scenario {scenario}")
    for plant in ("contact", "ideal"):
        sc = base.with_plant(plant)
        plant_rtf = plant_only_rtf(sc, duration)
        row = {"plant_only": plant_rtf}
        out(f"{plant:8s} plant only               RTF {plant_rtf:7.2f}")
        for controller in sc.controllers:
            rtf, status = closed_loop_rtf(sc, controller, duration)
            row[controller] = rtf
            note = "" if status == "ok" else f"  (run {status})"
            out(
                f"{plant:8s} closed loop {controller:9s}     RTF {rtf:7.2f}   "
                f"ratio to plant only {rtf / plant_rtf:5.2f}{note}"
            )
        figures[plant] = row
    return figures
