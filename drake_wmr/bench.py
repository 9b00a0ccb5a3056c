"""Speed benchmark: the closed loop against the plant alone, measured in one run.

``drake-wmr bench`` measures, for each plant (contact, ideal) and each
controller of the scenario (``field`` by default), the simulated-time cost
per 1 ms sample of:

- ``plant``: the plant alone, driven by **the closed loop's own wheel
  torques** (recorded from a fused run, replayed as a zero-order hold), so it
  does the same physical work (contacts, slip) as inside the loop. On the
  contact plant that is the MultibodyPlant stepping in C++. On the ideal plant
  it is the ``IdealWmrPlant`` stepped the way the fused loop steps it: Drake's
  RK3 with fixed steps of one sample (and the disturbance as a source).
- ``plant_callback``: (ideal plant only) the same RK3 step done in one Python
  callback per sample (:func:`~drake_wmr.systems.ideal_plant.rk3_step`), no
  controller: the floor of any loop that steps the ideal plant in Python.
- ``fused`` and ``modular``: :func:`~drake_wmr.simulation.simulate` with each
  structure, logging and failure checks on (what a user runs); the time is
  the simulation's own (``metadata["wall_time_s"]``), without building.
  ``fused`` runs the kernels as installed (compiled where built);
  ``fused_python`` the same loop with the interpreted kernels, in a fresh
  process (``DRAKE_WMR_FUSED_STEP=python`` is read once, when the kernels are
  first imported), timed the same way.

Repetitions are interleaved (plant, fused, modular, plant, ...) so a change
of the machine's load hits every path alike; the table gives the minimum and
the median of µs per sample, and the ratio plant / loop of the minima (1.0:
the controller costs nothing; the target is ≥ 0.8 for the fused loop).
Runs per minute with 1 and 2 workers (full runs, fused, on dask) are
``drake-wmr bench --sweep`` (:mod:`drake_wmr.sweep_bench`).

Ratios measured in the same run are what hold on a noisy shared machine; the
absolute figures depend on the machine and its load.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import pandas as pd
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import TrajectorySource, ZeroOrderHold
from pydrake.trajectories import PiecewisePolynomial

from drake_wmr.robot import add_robot, ideal_plant_parameters
from drake_wmr.scenario import dump_scenario, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems.ideal_plant import ideal_dynamics, rk3_step

PATHS = ("plant", "fused", "fused_python", "modular")


def replayed_torques(result, shift: int = 0) -> PiecewisePolynomial:
    """The wheel torques a loop applied, as a zero-order hold in time.

    The logged ``wheel_torque`` at t_k is the torque applied over
    [t_k, t_k+1) on the contact plant and over [t_k-1, t_k) on the ideal
    plant (``shift=1``).

    Args:
        result: a :class:`~drake_wmr.results.SimulationResult`.
        shift: samples to take the torque from ahead (0 or 1).
    """
    t = np.asarray(result.t)
    torque = np.asarray(result.signals["wheel_torque"])
    if shift:
        torque = np.vstack([torque[shift:], np.repeat(torque[-1:], shift, axis=0)])
    return PiecewisePolynomial.ZeroOrderHold(
        np.append(t, t[-1] + 1.0), np.vstack([torque, torque[-1:]]).T
    )


class _SteppedIdealPlant(LeafSystem):
    """The ideal plant stepped as in the fused loop, with replayed torques.

    One output, the state at the next sample: ``rk3_step`` of the held state
    with the torque of the next interval (a table lookup), held by a
    ZeroOrderHold; no controller.
    """

    def __init__(self, dynamics, force, torques, h):
        super().__init__()
        self.held = self.DeclareVectorInputPort("held", 5)
        eval_held = self.held.Eval
        table = torques.tolist()
        last = len(table) - 1

        def calc(context, output):
            t = context.get_time()
            k = min(int(round(t / h)) + 1, last)
            output.get_mutable_value()[:] = rk3_step(
                eval_held(context).tolist(), t, h, table[k], force, dynamics
            )

        self.DeclareVectorOutputPort("next", 5, calc)


def plant_only_time(scenario, result, duration: float) -> float:
    """Wall seconds the plant alone takes for ``duration`` under ``result``'s torques.

    The contact plant in C++; the ideal plant as one RK3 step per sample in
    one Python callback (``plant_callback``).

    Args:
        scenario: the scenario (its plant and true robot).
        result: the loop's result whose torques to replay.
        duration: simulated time [s].
    """
    builder = DiagramBuilder()
    initial = scenario.initial
    if scenario.plant_name == "ideal":
        h = scenario.control_period
        stepped = builder.AddSystem(
            _SteppedIdealPlant(
                ideal_dynamics(ideal_plant_parameters(scenario.robot)),
                scenario.disturbance.force,
                np.asarray(result.signals["wheel_torque"]),
                h,
            )
        )
        hold = builder.AddSystem(ZeroOrderHold(h, 5))
        builder.Connect(stepped.get_output_port(), hold.get_input_port())
        builder.Connect(hold.get_output_port(), stepped.get_input_port())
        diagram = builder.Build()
        context = diagram.CreateDefaultContext()
        hold.SetVectorState(
            hold.GetMyMutableContextFromRoot(context), [*initial.q, *initial.V]
        )
        simulator = Simulator(diagram, context)
    else:
        robot = add_robot(builder, scenario.plant, scenario.robot, readout=False)
        source = builder.AddSystem(TrajectorySource(replayed_torques(result)))
        builder.Connect(source.get_output_port(), robot.wheel_torque)
        diagram = builder.Build()
        context = diagram.CreateDefaultContext()
        robot.set_initial_state(context, initial.q, initial.V)
        simulator = Simulator(diagram, context)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    return time.perf_counter() - start


def fixed_step_ideal_time(scenario, result, duration: float) -> float:
    """Wall seconds of the ``IdealWmrPlant`` under Drake's fixed-step RK3.

    Steps of one control period, no error control: the arithmetic the fused
    loop does inside its callback, done by Drake's integrator.

    Args:
        scenario: an ideal-plant scenario.
        result: the loop's result whose torques to replay.
        duration: simulated time [s].
    """
    builder = DiagramBuilder()
    robot = add_robot(
        builder, scenario.plant, scenario.robot, disturbance=scenario.disturbance
    )
    source = builder.AddSystem(TrajectorySource(replayed_torques(result, shift=1)))
    builder.Connect(source.get_output_port(), robot.wheel_torque)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    robot.set_initial_state(context, scenario.initial.q, scenario.initial.V)
    simulator = Simulator(diagram, context)
    ApplySimulatorConfig(
        SimulatorConfig(
            integration_scheme="runge_kutta3",
            max_step_size=scenario.control_period,
            use_error_control=False,
        ),
        simulator,
    )
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    return time.perf_counter() - start


def loop_time(scenario, controller: str, duration: float, structure: str) -> float:
    """Wall seconds ``simulate`` spends simulating (logging and checks on).

    Args:
        scenario: the scenario.
        controller: one of its controller entries.
        duration: simulated time [s].
        structure: "fused", "fused_python" (its interpreted kernels, in a
            fresh process) or "modular".
    """
    if structure == "fused_python":
        return _interpreted_loop_time(scenario, controller, duration)
    result = simulate(
        scenario, controller, duration=duration, raise_on_failure=False,
        structure=structure,
    )  # fmt: skip
    return float(result.metadata["wall_time_s"])


#: Times one fused run in a process that loads the interpreted kernels.
_INTERPRETED = """
import sys
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate

scenario = load_scenario(sys.argv[3])
result = simulate(scenario, sys.argv[1], duration=float(sys.argv[2]),
                  raise_on_failure=False, structure="fused")
assert result.metadata["fused_step"] == "python", result.metadata
print(result.metadata["wall_time_s"])
"""


def _interpreted_loop_time(scenario, controller: str, duration: float) -> float:
    """:func:`loop_time` of the fused loop with the interpreted kernels."""
    with tempfile.TemporaryDirectory(prefix="drake_wmr_bench_") as directory:
        path = os.path.join(directory, "scenario.yaml")
        with open(path, "w", encoding="utf-8") as file:
            file.write(dump_scenario(scenario))
        done = subprocess.run(
            [sys.executable, "-c", _INTERPRETED, controller, repr(duration), path],
            env={**os.environ, "DRAKE_WMR_FUSED_STEP": "python"},
            capture_output=True,
            text=True,
            check=False,
        )
    if done.returncode != 0:
        raise RuntimeError(
            f"the interpreted run of {controller} failed: {done.stderr[-2000:]}"
        )
    return float(done.stdout.split()[-1])


def measure(scenario, controller: str, duration: float, repetitions: int) -> dict:
    """µs per sample of every path, ``repetitions`` interleaved times each.

    Args:
        scenario: the scenario (its plant).
        controller: one of its controller entries.
        duration: simulated time per repetition [s].
        repetitions: how many times each path runs.

    Returns:
        ``{path: [µs per sample, ...]}``.
    """
    reference = simulate(
        scenario, controller, duration=duration, raise_on_failure=False
    )
    duration = float(reference.t[-1])  # a failing run is measured as far as it went
    samples = duration / scenario.control_period
    paths = ("plant", "plant_callback", "fused", "fused_python", "modular")
    if scenario.plant_name != "ideal":
        paths = PATHS
    timings = {path: [] for path in paths}
    for rep in range(repetitions):
        order = list(timings)
        order = order[rep % len(order) :] + order[: rep % len(order)]
        for path in order:
            if path == "plant" and scenario.plant_name == "ideal":
                wall = fixed_step_ideal_time(scenario, reference, duration)
            elif path in ("plant", "plant_callback"):
                wall = plant_only_time(scenario, reference, duration)
            else:
                wall = loop_time(scenario, controller, duration, path)
            timings[path].append(wall / samples * 1e6)
    return timings


def run_bench(
    *,
    duration: float = 5.0,
    scenario: str = "field",
    repetitions: int = 3,
    plants=("contact", "ideal"),
    out=print,
) -> pd.DataFrame:
    """Measure and print; return one row per (plant, controller, path).

    Columns: ``plant``, ``controller``, ``path``, ``us_per_step_min``,
    ``us_per_step_median``, ``ratio_to_plant`` (plant minimum / this minimum).

    Args:
        duration: simulated time per run [s].
        scenario: the built-in scenario (or YAML file) whose controllers to run.
        repetitions: interleaved repetitions of each path.
        plants: which plants to measure.
        out: called with each printed line.
    """
    base = load_scenario(scenario)
    rows = []
    sample_ms = base.control_period * 1e3
    out(
        f"drake-wmr bench: scenario {scenario}, {duration:g} s per run, "
        f"{repetitions} interleaved repetitions; µs per {sample_ms:g} ms "
        "sample (min / median) and plant-alone / loop (of the minima)"
    )
    for plant in plants:
        sc = base.with_plant(plant)
        for controller in sc.controllers:
            timings = measure(sc, controller, duration, repetitions)
            floor = min(timings["plant"])
            for path, values in timings.items():
                best = min(values)
                rows.append(
                    {
                        "plant": plant,
                        "controller": controller,
                        "path": path,
                        "us_per_step_min": best,
                        "us_per_step_median": statistics.median(values),
                        "ratio_to_plant": floor / best,
                    }
                )
                out(
                    f"{plant:8s} {controller:9s} {path:9s} "
                    f"{best:8.1f} / {statistics.median(values):8.1f} µs   "
                    f"ratio {floor / best:5.2f}"
                )
    return pd.DataFrame(rows)
