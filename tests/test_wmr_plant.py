"""The URDF robot in a MultibodyPlant: geometry, nominal model, true model, state."""

import logging
import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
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
    check_true_model,
    check_urdf,
    configure_parser,
    nominal_model,
    resolve_model_path,
    rest_height,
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
    # And before anything is built, from the URDF alone (what a scenario's
    # validation calls).
    with pytest.raises(ConfigError, match=r"robot\.mass_scale must leave the chassis"):
        check_true_model(model)


@pytest.mark.parametrize(
    "mass_scale, inertia_scale, com_offset",
    [(1.2, 1.1, 0.0), (0.8, 0.5, 0.02), (2.0, 3.0, -0.05), (1.0, 1.0, 0.1)],
)
def test_the_load_check_passes_what_the_plant_accepts(
    mass_scale, inertia_scale, com_offset
):
    # Whatever check_true_model lets through, the plant takes, and its M̄ is
    # diag(mass_scale m̄, inertia_scale Ī) (hand values of robot_facts).
    model = RobotModel(
        mass_scale=mass_scale, inertia_scale=inertia_scale, com_offset=com_offset
    )
    check_true_model(model)
    wmr, _ = build()
    context = wmr.plant.CreateDefaultContext()
    apply_true_model(wmr, context, model, robot_geometry(wmr))
    M0 = nominal_model(wmr, context)[0]
    np.testing.assert_allclose(
        np.diag(M0), [mass_scale * M_BAR, inertia_scale * I_BAR], rtol=1e-9
    )


def _shipped_urdf_with(tmp_path, old, new, name="robot.urdf"):
    with open(resolve_model_path(DEFAULT_URDF), encoding="utf-8") as handle:
        text = handle.read()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return str(path)


def test_a_urdf_drake_would_fix_up_is_refused_before_drake_reads_it(tmp_path, caplog):
    path = _shipped_urdf_with(tmp_path, '<mass value="9.0"/>', '<mass value="-9.0"/>')
    with caplog.at_level(logging.WARNING, logger="drake"):
        with pytest.raises(ConfigError, match=r"\(link 'base_link', line \d+\)"):
            add_wmr_plant(DiagramBuilder(), urdf=path)
    assert [r for r in caplog.records if r.name == "drake"] == []
    # Drake alone warns and simulates a chassis of 1 kg instead of -9 kg.
    plant = MultibodyPlant(time_step=1e-3)
    with caplog.at_level(logging.WARNING, logger="drake"):
        (instance,) = Parser(plant).AddModels(path)
    assert plant.GetBodyByName(BASE_LINK, instance).default_mass() == pytest.approx(1)
    assert any("mass > 0" in r.getMessage() for r in caplog.records)


def test_meshes_inside_the_package_are_accepted(tmp_path):
    # A mesh beside the URDF, and one in a subdirectory of the directory with
    # the package.xml above it, are inside the package.
    (tmp_path / "package.xml").write_text("<package/>")
    (tmp_path / "meshes").mkdir()
    (tmp_path / "urdf").mkdir()
    for name in ("meshes/chassis.obj", "urdf/chassis.obj"):
        (tmp_path / name).write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    box = '<geometry><box size="0.50 0.40 0.08"/></geometry>'
    for index, mesh in enumerate(("chassis.obj", "../meshes/chassis.obj")):
        path = _shipped_urdf_with(
            tmp_path / "urdf",
            box,
            f'<geometry><mesh filename="{mesh}"/></geometry>',
            name=f"robot_{index}.urdf",
        )
        check_urdf("urdf", path)
        add_wmr_plant(DiagramBuilder(), urdf=path)  # and Drake reads the mesh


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


def contact_forces(wmr, plant_context):
    """{geometry name: normal force [N]} of the plant's point contacts now."""
    results = wmr.plant.get_contact_results_output_port().Eval(plant_context)
    inspector = wmr.scene_graph.model_inspector()
    forces = {}
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        pair = info.point_pair()
        names = {inspector.GetName(pair.id_A), inspector.GetName(pair.id_B)}
        (name,) = {n.split("::")[-1] for n in names} - {"floor"}
        forces[name] = abs(float(info.contact_force()[2]))
    return forces


@pytest.mark.parametrize(
    "model",
    [RobotModel(), RobotModel(mass_scale=1.1, inertia_scale=1.1, com_offset=0.02)],
)
def test_at_its_rest_height_the_robot_carries_its_weight_from_the_first_step(model):
    config = ContactPlant()
    height = rest_height(config, DEFAULT_URDF, model)
    wmr, diagram = build(config)
    context = diagram.CreateDefaultContext()
    plant_context = wmr.plant.GetMyMutableContextFromRoot(context)
    geometry = robot_geometry(wmr)
    apply_true_model(wmr, plant_context, model, geometry)
    set_initial_state(wmr, plant_context, [0, 0, 0], [0, 0], geometry, height)
    wmr.plant.get_actuation_input_port().FixValue(plant_context, [0.0, 0.0])
    # The payload adds (mass_scale − 1) m̄ to the chassis (apply_true_model).
    weight = (M + (model.mass_scale - 1.0) * M_BAR) * G
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(0.001)  # one step: the contact already carries the robot
    forces = contact_forces(wmr, plant_context)
    assert sum(forces.values()) == pytest.approx(weight, rel=0.02)
    # The sinkage is small (0.1 mm): the wheels sit on a stiff contact.
    assert 0.0 < r - height < 2e-4
    # Left alone, the axle stays at its rest height (within 10 µm).
    for t in np.arange(0.005, 0.1, 0.005):
        simulator.AdvanceTo(t)
        base = wmr.plant.GetBodyByName(BASE_LINK)
        z = wmr.plant.EvalBodyPoseInWorld(plant_context, base).translation()[2]
        assert abs(z - height) < 1e-5


def test_the_casters_are_sprung_tip_stops():
    # Level and with no centre-of-mass offset the wheels carry everything; the
    # chassis tipped onto a caster compresses it softly: a 2e4 N/m spring in
    # series with the floor (a rigid stop would take its load in a few µm).
    wmr, diagram = build()
    context = diagram.CreateDefaultContext()
    plant_context = wmr.plant.GetMyMutableContextFromRoot(context)
    height = rest_height(ContactPlant(), DEFAULT_URDF)
    set_initial_state(wmr, plant_context, [0, 0, 0], [0, 0], height=height)
    assert set(contact_forces(wmr, plant_context)) == {
        "wheel_right_collision",
        "wheel_left_collision",
    }
    inspector = wmr.scene_graph.model_inspector()
    stiffness = {}
    for geometry_id in inspector.GetAllGeometryIds():
        properties = inspector.GetProximityProperties(geometry_id)
        name = inspector.GetName(geometry_id).split("::")[-1]
        if properties is not None and properties.HasProperty(
            "material", "point_contact_stiffness"
        ):
            stiffness[name] = properties.GetProperty(
                "material", "point_contact_stiffness"
            )
    assert stiffness == {"front_caster": 2e4, "rear_caster": 2e4}
    # Pitched nose down until the front caster is 1 mm into the floor: it
    # pushes back like a 2e4 N/m spring in series with the floor's 1e6 N/m,
    # about 1.96e4 N/m x 1 mm = 19.6 N (a rigid stop pushed back with 190 N).
    tilt = 0.01
    for _ in range(50):  # 0.05 − 0.2 sin t − 0.029 cos t − 0.02 = −0.001
        f = 0.05 - 0.2 * math.sin(tilt) - 0.029 * math.cos(tilt) - 0.02 + 0.001
        tilt -= f / (-0.2 * math.cos(tilt) + 0.029 * math.sin(tilt))
    base = wmr.plant.GetBodyByName(BASE_LINK)
    pose = RigidTransform(RotationMatrix.MakeYRotation(tilt), [0.0, 0.0, r])
    wmr.plant.SetFreeBodyPose(plant_context, base, pose)
    wmr.plant.get_actuation_input_port().FixValue(plant_context, [0.0, 0.0])
    caster = contact_forces(wmr, plant_context)["front_caster"]
    assert 19.6 / 1.5 < caster < 19.6 * 1.5
