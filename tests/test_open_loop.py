"""Physics invariant: contact plant and ideal plant agree under gentle torques."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import VectorLogSink

from drake_wmr.robot import RobotConfig, add_robot


class SmoothTorque(LeafSystem):
    """τ_R, τ_L: small smooth sinusoids, well below traction (2.45 N m)."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorOutputPort("wheel_torque", 2, self._calc)

    def _calc(self, context, output):
        t = context.get_time()
        output.SetFromVector(
            [0.3 * math.sin(0.8 * t) + 0.2, 0.3 * math.sin(0.5 * t) + 0.15]
        )


def run_open_loop(kind, duration=4.0):
    builder = DiagramBuilder()
    robot = add_robot(builder, RobotConfig(plant=kind))
    source = builder.AddSystem(SmoothTorque())
    builder.Connect(source.get_output_port(), robot.wheel_torque)
    logs = {}
    for name, port in (("q", robot.q), ("V", robot.V), ("slip", robot.wheel_slip)):
        logs[name] = builder.AddSystem(VectorLogSink(port.size(), 0.01))
        builder.Connect(port, logs[name].get_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    robot.set_initial_state(context, [0.5, -0.2, 0.3], [0.2, 0.1])
    extra = {}
    if kind == "contact":
        plant_context = robot.plant.GetMyContextFromRoot(context)
        base = robot.plant.GetBodyByName("base_link")
        heights, tilts = [], []

        def monitor(root_context):
            X = robot.plant.EvalBodyPoseInWorld(plant_context, base)
            heights.append(X.translation()[2])
            tilts.append(math.acos(min(1.0, X.rotation().matrix()[2, 2])))
            from pydrake.systems.framework import EventStatus

            return EventStatus.Succeeded()

        simulator = Simulator(diagram, context)
        simulator.set_monitor(monitor)
        extra = {"heights": heights, "tilts": tilts}
    else:
        simulator = Simulator(diagram, context)
    simulator.AdvanceTo(duration)
    data = {name: log.FindLog(context).data().T for name, log in logs.items()}
    data.update(extra)
    return data


@pytest.fixture(scope="module")
def runs():
    return run_open_loop("contact"), run_open_loop("ideal")


def test_contact_and_ideal_end_close(runs):
    contact, ideal = runs
    travelled = np.sum(np.linalg.norm(np.diff(ideal["q"][:, :2], axis=0), axis=1))
    assert travelled > 5.0  # a real drive, not a robot standing still
    end_gap = np.linalg.norm(contact["q"][-1, :2] - ideal["q"][-1, :2])
    assert end_gap < 0.03
    assert abs(contact["q"][-1, 2] - ideal["q"][-1, 2]) < 0.01


def test_contact_rolls_without_slip_and_stays_down(runs):
    contact, _ = runs
    assert np.max(np.abs(contact["slip"])) < 0.02
    heights = np.array(contact["heights"])
    assert np.all(np.abs(heights - 0.05) < 1e-3)
    assert max(contact["tilts"]) < 0.02


def test_ideal_plant_has_no_slip(runs):
    _, ideal = runs
    np.testing.assert_array_equal(ideal["slip"], 0.0)


def test_controller_sees_the_current_state_not_the_last_sample():
    # With sampled plant output ports the controller would see the previous
    # step's state and track v_r h = 2 mm behind the reference at 2 m/s and
    # 1 ms (measured before the fix); with the current state the along-track
    # error e1 settles two orders of magnitude lower.
    from drake_wmr.scenario import load_scenario
    from drake_wmr.simulation import simulate

    result = simulate(load_scenario("field"), "bel_tsmc", duration=3.0)
    steady = result.t >= 2.5
    assert abs(np.mean(result.pose_error[steady, 0])) < 2e-4
    # And what the log shows is what the controller acted on: V_d − V ≈ 0.
    assert np.all(np.abs(np.mean((result.V_d - result.V)[steady], axis=0)) < 1e-3)
