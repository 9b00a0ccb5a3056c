"""Physics invariant: contact plant and ideal plant agree under gentle torques."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import VectorLogSink

from drake_wmr.robot import add_robot, plant_from_name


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
    robot = add_robot(builder, plant_from_name(kind))
    source = builder.AddSystem(SmoothTorque())
    builder.Connect(source.get_output_port(), robot.wheel_torque)
    logs = {}
    # Height and tilt every plant step, so that no hop between samples hides.
    for name, port in robot.output_ports().items():
        period = 1e-3 if name.startswith("chassis") else 0.01
        logs[name] = builder.AddSystem(VectorLogSink(port.size(), period))
        builder.Connect(port, logs[name].get_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    robot.set_initial_state(context, [0.5, -0.2, 0.3], [0.2, 0.1])
    Simulator(diagram, context).AdvanceTo(duration)
    return {name: log.FindLog(context).data().T for name, log in logs.items()}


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
    assert np.max(np.abs(contact["wheel_slip"])) < 0.02
    assert np.all(np.abs(contact["chassis_height"] - 0.05) < 1e-3)
    assert np.max(contact["chassis_tilt"]) < 0.02


def test_ideal_plant_has_no_slip_and_stays_level(runs):
    _, ideal = runs
    np.testing.assert_array_equal(ideal["wheel_slip"], 0.0)
    np.testing.assert_array_equal(ideal["chassis_height"], 0.05)
    np.testing.assert_array_equal(ideal["chassis_tilt"], 0.0)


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
