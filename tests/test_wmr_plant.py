"""The URDF robot in a MultibodyPlant: geometry, nominal model, true model, state."""

import math

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from robot_facts import I_BAR, I_WHEEL, M_BAR, G, I, M, R, r

from drake_wmr.robot import (
    RobotModel,
    add_robot,
    read_nominal_model,
)
from drake_wmr.systems.validation import ConfigError
from drake_wmr.wmr_plant import (
    BASE_LINK,
    DEFAULT_URDF,
    ContactPlant,
    add_wmr_plant,
    apply_true_model,
    configure_parser,
    nominal_model,
    resolve_model_path,
    robot_geometry,
    set_initial_state,
)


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
    assert plant.get_name() == "wmr_plant"
    assert wmr.scene_graph.get_name() == "wmr_scene_graph"


def test_nominal_model_matches_closed_form():
    wmr, _ = build()
    M0, B = nominal_model(wmr)
    expected_M0 = np.diag([M_BAR, I_BAR])
    np.testing.assert_allclose(M0, expected_M0, atol=1e-12)
    np.testing.assert_allclose(B, np.array([[1, 1], [R, -R]]) / r, atol=1e-12)
    nominal = read_nominal_model()
    np.testing.assert_allclose(nominal.M0, expected_M0, atol=1e-12)
    np.testing.assert_allclose(nominal.B, B, atol=1e-12)
    assert nominal.geometry == robot_geometry(wmr)
    # Fresh arrays each call: a caller's edit does not leak into the cache.
    nominal.M0[0, 0] = 0.0
    assert read_nominal_model().M0[0, 0] == pytest.approx(M_BAR)


def test_true_model_scales_the_projected_inertia_and_moves_the_com():
    wmr, _ = build()
    model = RobotModel(mass_scale=1.2, inertia_scale=1.1, com_offset=0.02)
    context = wmr.plant.CreateDefaultContext()
    apply_true_model(wmr, context, model, robot_geometry(wmr))
    M_true, B = nominal_model(wmr, context)
    expected = np.diag([1.2 * M_BAR, 1.1 * I_BAR])  # diag(12.6, 5.534375)
    np.testing.assert_allclose(np.diag(M_true), np.diag(expected), rtol=1e-9)
    assert abs(M_true[0, 1]) < 1e-9 * M_true[0, 0]
    np.testing.assert_allclose(B, np.array([[1, 1], [R, -R]]) / r, atol=1e-12)
    # The robot at the origin heading +x: its centre of mass is 2 cm ahead of
    # the axle midpoint, on the centre line, at axle height.
    set_initial_state(wmr, context, [0.0, 0.0, 0.0], [0.0, 0.0])
    com = wmr.plant.CalcCenterOfMassPositionInWorld(context, [wmr.model_instance])
    np.testing.assert_allclose(com, [0.02, 0.0, r], atol=1e-12)
    # The plant's default parameters stay the URDF's.
    np.testing.assert_allclose(
        nominal_model(wmr)[0], np.diag([M_BAR, I_BAR]), atol=1e-12
    )


def test_no_model_error_leaves_the_plant_as_described():
    wmr, _ = build()
    context = wmr.plant.CreateDefaultContext()
    apply_true_model(wmr, context, RobotModel(), robot_geometry(wmr))
    np.testing.assert_allclose(
        nominal_model(wmr, context)[0], np.diag([M_BAR, I_BAR]), atol=1e-12
    )


def test_impossible_mass_scale_names_the_field():
    # The chassis is 9 kg: mass_scale 0.1 takes 0.9 × 10.5 = 9.45 kg off it.
    wmr, _ = build()
    model = RobotModel(mass_scale=0.1)
    context = wmr.plant.CreateDefaultContext()
    with pytest.raises(ConfigError, match=r"robot\.mass_scale must leave the chassis"):
        apply_true_model(wmr, context, model, robot_geometry(wmr))
    # The same error from the Robot interface, when the true model is applied.
    builder = DiagramBuilder()
    robot = add_robot(builder, ContactPlant(), model)
    diagram = builder.Build()
    with pytest.raises(ConfigError, match=r"robot\.mass_scale=0\.1"):
        robot.set_initial_state(diagram.CreateDefaultContext(), [0, 0, 0], [0, 0])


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
    config = ContactPlant(friction=friction)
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
    assert traction_test_acceleration(1.0, torque) == pytest.approx(
        2 * torque / r / M_BAR, rel=0.02
    )
    # μ = 0.2: traction μ N r per wheel (0.49 N m) is below the torque, the
    # wheels spin and the chassis accelerates at most μ g.
    a = traction_test_acceleration(0.2, torque)
    assert a < 0.2 * G * 1.02
    assert a > 0.2 * G * 0.8
