"""Disturbance sources, and the chassis force on the contact robot."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_wmr.robot import RobotConfig, add_robot
from drake_wmr.systems.disturbances import (
    ChassisDisturbance,
    DisturbanceConfig,
    DisturbanceSource,
)
from drake_wmr.systems.ideal_plant import IdealPlantParameters

M_BAR = 10.0 + 2 * 6.25e-4 / 0.05**2  # rolling inertia of the URDF robot [kg]


def test_source_follows_profile():
    source = DisturbanceSource(
        DisturbanceConfig(kind="sinusoid", magnitude=[2.0, -1.0], frequency=0.25)
    )
    context = source.CreateDefaultContext()
    context.SetTime(1.0)  # sin(2π · 0.25 · 1) = 1
    np.testing.assert_allclose(source.get_tau_d_output_port().Eval(context), [2, -1])


@pytest.mark.parametrize("kind", ["contact", "ideal"])
def test_constant_push_decelerates_both_plants_alike(kind):
    # Eq. (8) with τ = 0: m̄ v̇ = −F_d, so the robot rolls backwards along its
    # heading θ at F_d / m̄ (rolling, wheels included), and Ī ẇ = −M_d.
    F_d, theta, T = 3.0, 0.6, 0.5
    builder = DiagramBuilder()
    robot = add_robot(builder, RobotConfig(plant=kind, ideal=IdealPlantParameters()))
    push = DisturbanceConfig(kind="constant", magnitude=[F_d, 0.0])
    if kind == "ideal":
        source = builder.AddSystem(DisturbanceSource(push))
        builder.Connect(
            source.get_tau_d_output_port(),
            robot.ideal_plant.get_disturbance_input_port(),
        )
    else:
        applier = builder.AddSystem(
            ChassisDisturbance(robot.plant, robot.model_instance, push)
        )
        builder.Connect(robot.q, applier.get_q_input_port())
        builder.Connect(
            applier.get_generalized_force_output_port(),
            robot.plant.get_applied_generalized_force_input_port(),
        )
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    robot.wheel_torque.FixValue(
        robot.wheel_torque.get_system().GetMyContextFromRoot(context), [0.0, 0.0]
    )
    robot.set_initial_state(context, [0.0, 0.0, theta], [0.0, 0.0])
    Simulator(diagram, context).AdvanceTo(T)
    q = robot.q.Eval(robot.q.get_system().GetMyContextFromRoot(context))
    travelled = -0.5 * F_d / M_BAR * T**2
    np.testing.assert_allclose(
        q[:2], [travelled * math.cos(theta), travelled * math.sin(theta)], atol=2e-3
    )
    assert q[2] == pytest.approx(theta, abs=1e-3)


def test_chassis_disturbance_from_config_is_the_generalized_force():
    builder = DiagramBuilder()
    robot = add_robot(builder, RobotConfig(plant="contact"))
    config = DisturbanceConfig(kind="sinusoid", magnitude=[4.0, 1.5], frequency=0.25)
    applier = ChassisDisturbance(robot.plant, robot.model_instance, config)
    context = applier.CreateDefaultContext()
    context.SetTime(1.0)  # sin(π/2) = 1: τ̄_d = [4, 1.5]
    theta = 2.0
    applier.get_q_input_port().FixValue(context, [0.0, 0.0, theta])
    force = applier.get_generalized_force_output_port().Eval(context)
    i = robot.plant.GetBodyByName("base_link").floating_velocities_start_in_v()
    expected = np.zeros(robot.plant.num_velocities())
    expected[i : i + 6] = [0, 0, -1.5, -4 * math.cos(theta), -4 * math.sin(theta), 0]
    np.testing.assert_allclose(force, expected)
