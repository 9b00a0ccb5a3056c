"""The URDF robot on the contact plant: model facts, nominal model, initial state."""

import math

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_wmr.robot import (
    BASE_LINK,
    DEFAULT_URDF,
    PlantConfig,
    add_wmr_plant,
    configure_parser,
    nominal_model,
    resolve_model_path,
    robot_geometry,
    set_initial_state,
)
from drake_wmr.systems.validation import ConfigError, validate_tree

# The paper's robot (section 5) and the wheels of the URDF (0.5 kg solid
# cylinders of radius r): the closed form the plant must reproduce.
M, I, R, r = 10.0, 5.0, 0.25, 0.05
I_WHEEL = 0.5 * 0.5 * r**2


def build(config=None):
    builder = DiagramBuilder()
    wmr = add_wmr_plant(builder, config)
    diagram = builder.Build()
    return wmr, diagram


def test_model_facts_read_from_plant():
    wmr, _ = build()
    geometry = robot_geometry(wmr)
    assert geometry.mass == pytest.approx(M)
    assert geometry.yaw_inertia == pytest.approx(I)
    assert geometry.wheel_radius == pytest.approx(r)
    assert geometry.half_axle == pytest.approx(R)
    assert geometry.wheel_spin_inertia == pytest.approx(I_WHEEL)
    plant = wmr.plant
    assert plant.num_actuators() == 2
    names = [
        plant.get_joint_actuator(i).joint().name()
        for i in plant.GetJointActuatorIndices(wmr.model_instance)
    ]
    assert names == ["wheel_right_joint", "wheel_left_joint"]


def test_nominal_model_matches_closed_form():
    wmr, _ = build()
    M0, B = nominal_model(wmr)
    expected_M0 = np.diag([M + 2 * I_WHEEL / r**2, I + 2 * I_WHEEL * R**2 / r**2])
    np.testing.assert_allclose(M0, expected_M0, atol=1e-12)
    np.testing.assert_allclose(B, np.array([[1, 1], [R, -R]]) / r, atol=1e-12)


def test_package_url_resolves_through_parser():
    plant = MultibodyPlant(time_step=1e-3)
    parser = configure_parser(Parser(plant))
    (instance,) = parser.AddModels(url=DEFAULT_URDF)
    assert plant.HasBodyNamed(BASE_LINK, instance)
    assert resolve_model_path(DEFAULT_URDF).endswith("wmr.urdf")


def test_two_robots_compose_in_one_plant():
    builder = DiagramBuilder()
    first = add_wmr_plant(builder, model_name="first", finalize=False)
    second = add_wmr_plant(
        builder,
        plant=first.plant,
        scene_graph=first.scene_graph,
        model_name="second",
        add_floor=False,
    )
    assert first.plant is second.plant
    assert first.plant.num_actuators() == 4
    assert first.plant.is_finalized()


@pytest.mark.parametrize(
    "q0, V0", [([1.0, 1.0, math.pi / 6], [0.5, 0.5]), ([-2.0, 0.5, 3.0], [0.0, -1.0])]
)
def test_initial_state_rolls_and_rests(q0, V0):
    wmr, diagram = build()
    context = diagram.CreateDefaultContext()
    plant_context = wmr.plant.GetMyMutableContextFromRoot(context)
    set_initial_state(wmr, plant_context, q0, V0)
    base = wmr.plant.GetBodyByName(BASE_LINK)
    X = wmr.plant.EvalBodyPoseInWorld(plant_context, base)
    np.testing.assert_allclose(X.translation(), [q0[0], q0[1], r], atol=1e-12)
    yaw = math.atan2(X.rotation().matrix()[1, 0], X.rotation().matrix()[0, 0])
    assert yaw == pytest.approx(q0[2])
    rates = [
        wmr.plant.GetJointByName(name).get_angular_rate(plant_context)
        for name in ("wheel_right_joint", "wheel_left_joint")
    ]
    v, w = V0
    np.testing.assert_allclose(rates, [(v + R * w) / r, (v - R * w) / r])
    # Zero torque: it coasts with almost no drop (contact settles < 0.2 mm).
    wmr.plant.get_actuation_input_port().FixValue(plant_context, [0.0, 0.0])
    simulator = Simulator(diagram, context)
    heights = []
    for t in np.arange(0.005, 0.2, 0.005):
        simulator.AdvanceTo(t)
        heights.append(wmr.plant.EvalBodyPoseInWorld(plant_context, base).translation())
    heights = np.array(heights)[:, 2]
    assert np.all(np.abs(heights - r) < 2e-4)


def traction_test_acceleration(friction, torque):
    config = PlantConfig(friction=friction)
    wmr, diagram = build(config)
    context = diagram.CreateDefaultContext()
    plant_context = wmr.plant.GetMyMutableContextFromRoot(context)
    set_initial_state(wmr, plant_context, [0, 0, 0], [0, 0])
    wmr.plant.get_actuation_input_port().FixValue(plant_context, [torque, torque])
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(0.5)
    base = wmr.plant.GetBodyByName(BASE_LINK)
    v = wmr.plant.EvalBodySpatialVelocityInWorld(plant_context, base).translational()
    return v[0] / 0.5


def test_friction_setting_limits_traction():
    # Below traction: a = F / m̄ with F = 2 τ / r (rolling).
    torque = 1.0
    m_bar = M + 2 * I_WHEEL / r**2
    assert traction_test_acceleration(1.0, torque) == pytest.approx(
        2 * torque / r / m_bar, rel=0.02
    )
    # μ = 0.2: traction μ N r per wheel (0.49 N m) is below the torque, the
    # wheels spin and the chassis accelerates at most μ g.
    a = traction_test_acceleration(0.2, torque)
    assert a < 0.2 * 9.81 * 1.02
    assert a > 0.2 * 9.81 * 0.8


@pytest.mark.parametrize(
    "field, value, words",
    [
        ("friction", -1.0, "friction must be positive"),
        ("contact_approximation", "magic", "contact_approximation must be one of"),
        ("urdf", "/no/such/robot.urdf", "urdf must name an existing file"),
        ("time_step", -0.001, "time_step must be non-negative"),
        ("actuator_effort_limit", 0.0, "actuator_effort_limit must be positive"),
    ],
)
def test_bad_plant_config_names_field_and_rule(field, value, words):
    with pytest.raises(ConfigError, match=words):
        PlantConfig(**{field: value})
    # The same rule after fields are set behind __init__ (as YAML loading does).
    config = PlantConfig()
    setattr(config, field, value)
    with pytest.raises(ConfigError, match=f"plant.{words}"):
        validate_tree(config, "plant")
