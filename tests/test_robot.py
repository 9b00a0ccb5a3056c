"""The Robot interface: either plant, coexisting robots, traction, bad configs."""

import math

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource
from robot_facts import I_BAR, M_BAR, G, M, R, r

from drake_wmr.robot import (
    ContactRobot,
    IdealPlant,
    IdealRobot,
    RobotModel,
    add_robot,
)
from drake_wmr.systems.validation import ConfigError, validate_tree
from drake_wmr.wmr_plant import (
    ContactPlant,
    add_wmr_plant,
    default_multibody_config,
)


def test_traction_limit_by_hand():
    # μ (m + (s − 1) m̄) g r / 2 = 0.8 × (10 + 0.2 × 10.5) × 9.81 × 0.05 / 2.
    builder = DiagramBuilder()
    contact = add_robot(
        builder, ContactPlant(friction=0.8), RobotModel(mass_scale=1.2), name="a"
    )
    ideal = add_robot(builder, IdealPlant(), name="b")
    expected = 0.8 * (M + 0.2 * M_BAR) * G * r / 2
    assert expected == pytest.approx(2.37402)
    assert contact.traction_limit() == pytest.approx(expected, rel=1e-12)
    assert ideal.traction_limit() is None


def drive_from_rest(builder, robots, torque, duration):
    """Drive every robot from rest at constant torque; return each q(T)."""
    source = builder.AddSystem(ConstantVectorSource(np.asarray(torque, float)))
    for robot in robots:
        builder.Connect(source.get_output_port(), robot.wheel_torque)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    for robot in robots:
        robot.set_initial_state(context, [0.0, 0.0, 0.0], [0.0, 0.0])
    Simulator(diagram, context).AdvanceTo(duration)
    return [
        robot.q.Eval(robot.q.get_system().GetMyContextFromRoot(context))
        for robot in robots
    ]


def test_contact_and_ideal_robots_coexist_in_one_diagram():
    builder = DiagramBuilder()
    a = add_robot(builder, name="a")
    b = add_robot(builder, ContactPlant(), RobotModel(mass_scale=1.2), name="b")
    c = add_robot(builder, IdealPlant(), name="c")
    assert (type(a), type(b), type(c)) == (ContactRobot, ContactRobot, IdealRobot)
    assert a.plant.get_name() == "a_plant" and b.plant.get_name() == "b_plant"
    assert a.plant is not b.plant
    assert c.ideal_plant.get_name() == "c"
    for robot in (a, b, c):
        np.testing.assert_allclose(robot.M0, np.diag([M_BAR, I_BAR]), atol=1e-12)
        np.testing.assert_allclose(robot.B, np.array([[1, 1], [R, -R]]) / r)
        assert robot.geometry.mass == pytest.approx(M)
    # Equal torques from rest: straight ahead at a = 2 τ / (r m̄), 1.2 m̄ for b.
    T, tau = 0.1, 0.2
    q_a, q_b, q_c = drive_from_rest(builder, (a, b, c), [tau, tau], T)
    x = 0.5 * (2 * tau / r / M_BAR) * T**2  # 3.81 mm
    np.testing.assert_allclose(q_c, [x, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(q_a, [x, 0.0, 0.0], rtol=0.05, atol=1e-4)
    np.testing.assert_allclose(q_b, [x / 1.2, 0.0, 0.0], rtol=0.05, atol=1e-4)
    assert q_b[0] < q_a[0] - 0.1 * x


def test_two_robots_in_one_existing_multibody_plant():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(default_multibody_config(), builder)
    shared = {"plant": plant, "scene_graph": scene_graph}
    add_wmr_plant(builder, **shared, model_name="a", finalize=False)
    add_wmr_plant(builder, **shared, model_name="b", add_floor=False)
    a = add_robot(builder, name="a", multibody_plant=plant, scene_graph=scene_graph)
    b = add_robot(builder, name="b", multibody_plant=plant, scene_graph=scene_graph)
    assert a.plant is b.plant is plant
    assert plant.num_actuators() == 4
    assert a.model_instance != b.model_instance
    # Each robot has its own actuation input: a drives at 0.2 N m along +x,
    # b at half of it along +y, so b covers half of a's x = τ T² / (r m̄).
    for robot, tau in ((a, 0.2), (b, 0.1)):
        source = builder.AddSystem(ConstantVectorSource(np.array([tau, tau])))
        builder.Connect(source.get_output_port(), robot.wheel_torque)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    a.set_initial_state(context, [0.0, 0.0, 0.0], [0.0, 0.0])
    b.set_initial_state(context, [0.0, 2.0, math.pi / 2], [0.0, 0.0])
    Simulator(diagram, context).AdvanceTo(0.1)
    x = 0.5 * (2 * 0.2 / r / M_BAR) * 0.1**2  # 3.81 mm
    q_a = a.q.Eval(a.reader.GetMyContextFromRoot(context))
    q_b = b.q.Eval(b.reader.GetMyContextFromRoot(context))
    np.testing.assert_allclose(q_a, [x, 0.0, 0.0], rtol=0.05, atol=1e-4)
    np.testing.assert_allclose(q_b - [0.0, 2.0, math.pi / 2], 0.0, atol=x)
    assert q_b[1] - 2.0 == pytest.approx(x / 2, rel=0.05)


def test_add_robot_into_a_plant_that_lacks_it_is_an_error():
    builder = DiagramBuilder()
    wmr = add_wmr_plant(builder, model_name="a")
    with pytest.raises(ConfigError, match="name must name a robot already in"):
        add_robot(
            builder,
            name="z",
            multibody_plant=wmr.plant,
            scene_graph=wmr.scene_graph,
        )
    with pytest.raises(ConfigError, match="multibody_plant must be None"):
        add_robot(builder, IdealPlant(), multibody_plant=wmr.plant)


def with_field(config, path, value):
    *parents, leaf = path.split(".")
    target = config
    for name in parents:
        target = getattr(target, name)
    setattr(target, leaf, value)
    return config


@pytest.mark.parametrize(
    "config_type, path, value, words",
    [
        (ContactPlant, "friction", -1.0, "friction must be positive"),
        (
            ContactPlant,
            "multibody.discrete_contact_approximation",
            "magic",
            "multibody.discrete_contact_approximation must be one of",
        ),
        (
            ContactPlant,
            "multibody.contact_model",
            "soft",
            "multibody.contact_model must be",
        ),
        (
            ContactPlant,
            "multibody.time_step",
            -0.001,
            "multibody.time_step must be non-neg",
        ),
        (ContactPlant, "actuator_effort_limit", 0.0, "actuator_effort_limit must be"),
        (RobotModel, "urdf", "/no/such/robot.urdf", "urdf must name an existing file"),
        (RobotModel, "mass_scale", 0.0, "mass_scale must be positive"),
        (RobotModel, "com_offset", math.inf, "com_offset must be a finite number"),
        (RobotModel, "viscous_friction", [-1.0, 0.0], "viscous_friction must be non"),
    ],
)
def test_bad_config_names_field_and_rule(config_type, path, value, words):
    head, _, rest = path.partition(".")
    if rest:
        kwargs = {head: with_field(default_multibody_config(), rest, value)}
    else:
        kwargs = {head: value}
    with pytest.raises(ConfigError, match=words):
        config_type(**kwargs)
    # The same rule after fields are set behind __init__ (as YAML loading does).
    config = with_field(config_type(), path, value)
    with pytest.raises(ConfigError, match=f"robot.{words}"):
        validate_tree(config, "robot")
