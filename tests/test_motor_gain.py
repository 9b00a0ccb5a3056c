"""A per-wheel motor gain on the true robot (``robot.motor_gain``), on both plants."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink

from drake_wmr.robot import (
    RobotModel,
    add_robot,
    ideal_plant_parameters,
    plant_from_name,
)
from drake_wmr.scenario import apply_overrides, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.sweep_spec import expand, load_sweep_spec
from drake_wmr.systems.validation import ConfigError

GAIN = [1.2, 0.8]
TORQUE = 0.2  # per wheel [N m], well inside traction


def drive(plant, gain, duration=0.3):
    """Equal wheel torques from rest: the final (θ, v, w)."""
    builder = DiagramBuilder()
    robot = add_robot(builder, plant_from_name(plant), RobotModel(motor_gain=gain))
    source = builder.AddSystem(ConstantVectorSource(np.full(2, TORQUE)))
    builder.Connect(source.get_output_port(), robot.wheel_torque)
    sinks = {}
    for name in ("q", "V"):
        port = robot.output_ports()[name]
        sinks[name] = builder.AddSystem(VectorLogSink(port.size(), 0.01))
        builder.Connect(port, sinks[name].get_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    robot.set_initial_state(context, [0.0, 0.0, 0.0], [0.0, 0.0])
    Simulator(diagram, context).AdvanceTo(duration)
    q = sinks["q"].FindLog(context).data()[:, -1]
    V = sinks["V"].FindLog(context).data()[:, -1]
    return q[2], V[0], V[1]


@pytest.mark.parametrize("plant", ["ideal", "contact"])
def test_unequal_motors_turn_a_robot_driven_straight(plant):
    # F = (g_R + g_L) τ / r, M = R (g_R − g_L) τ / r; from rest with no offset
    # or drag: v = F t / m̄, w = M t / Ī, θ = M t² / (2 Ī).
    parameters = ideal_plant_parameters(RobotModel())
    m, inertia = parameters.inertia()
    r, R, t = parameters.wheel_radius, parameters.half_axle, 0.3
    F = (GAIN[0] + GAIN[1]) * TORQUE / r
    M = R * (GAIN[0] - GAIN[1]) * TORQUE / r
    theta, v, w = drive(plant, GAIN, t)
    tolerance = 1e-9 if plant == "ideal" else 0.03  # contact: compliance, casters
    assert v == pytest.approx(F * t / m, rel=tolerance)
    assert w == pytest.approx(M * t / inertia, rel=tolerance)
    assert theta == pytest.approx(M * t * t / (2 * inertia), rel=max(tolerance, 1e-6))
    # Equal gains drive straight.
    assert drive(plant, [1.0, 1.0], t)[0] == pytest.approx(0.0, abs=1e-6)


def test_the_gain_is_checked_and_counts_as_model_error():
    with pytest.raises(ConfigError, match="motor_gain must be positive"):
        RobotModel(motor_gain=[1.0, 0.0])
    with pytest.raises(ConfigError, match="motor_gain"):
        RobotModel(motor_gain=[1.0])
    assert RobotModel(motor_gain=[1.0, 0.9]).has_model_error()
    assert not RobotModel().has_model_error()


def test_the_fused_and_modular_loops_see_the_same_motors():
    scenario = apply_overrides(
        load_scenario("field"), ["robot.motor_gain=[1.15, 0.85]"]
    )
    fused = simulate(scenario, "TSMC", duration=1.0, raise_on_failure=False)
    modular = simulate(
        scenario, "TSMC", duration=1.0, raise_on_failure=False, structure="modular"
    )
    assert np.array_equal(fused.signals["q"], modular.signals["q"])
    straight = simulate(load_scenario("field"), "TSMC", duration=1.0)
    assert not np.array_equal(
        fused.signals["wheel_torque"], straight.signals["wheel_torque"]
    )


def test_it_is_sweepable(tmp_path):
    path = tmp_path / "spec.yaml"
    path.write_text(
        "name: motors\nbase: field\nset: [duration=0.5]\ncontrollers: [TSMC]\n"
        "parts:\n  grid:\n    grid:\n"
        "      - {path: robot.motor_gain, values: [[1.0, 1.0], [1.1, 0.9]]}\n"
    )
    spec, _ = load_sweep_spec(str(path))
    tasks = expand(spec)
    assert [t.scenario.robot.motor_gain for t in tasks] == [[1.0, 1.0], [1.1, 0.9]]
