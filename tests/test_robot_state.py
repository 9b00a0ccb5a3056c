"""RobotStateReader on hand-set plant states."""

import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.systems.framework import DiagramBuilder

from drake_wmr.systems.robot_state import RobotStateReader
from drake_wmr.wmr_plant import BASE_LINK, WHEEL_JOINTS, add_wmr_plant

R, r = 0.25, 0.05


@pytest.fixture(scope="module")
def reader_and_state():
    builder = DiagramBuilder()
    wmr = add_wmr_plant(builder)
    builder.Build()
    plant = wmr.plant
    base = plant.GetBodyByName(BASE_LINK)
    joints = [plant.GetJointByName(name) for name in WHEEL_JOINTS]
    reader = RobotStateReader(plant, base, joints, wheel_radius=r, half_axle=R)
    layout = {
        "quat": base.floating_positions_start(),
        "vel": plant.num_positions() + base.floating_velocities_start_in_v(),
        "wheels": [
            plant.num_positions() + plant.GetJointByName(n).velocity_start()
            for n in WHEEL_JOINTS
        ],
    }
    return reader, plant.num_multibody_states(), layout


def make_state(
    n,
    layout,
    yaw,
    scale=1.0,
    xy=(0.0, 0.0),
    vw=(0.0, 0.0),
    wheel=(0, 0),
    roll=0.0,
    pitch=0.0,
    z=r,
):
    x = np.zeros(n)
    i = layout["quat"]
    rotation = RotationMatrix(RollPitchYaw(roll, pitch, yaw))
    x[i : i + 4] = scale * rotation.ToQuaternion().wxyz()
    x[i + 4 : i + 7] = [xy[0], xy[1], z]
    j = layout["vel"]
    v, w = vw
    x[j : j + 6] = [0, 0, w, v * math.cos(yaw), v * math.sin(yaw), 0]
    x[layout["wheels"][0]] = wheel[0]
    x[layout["wheels"][1]] = wheel[1]
    return x


def outputs(reader, context):
    return (
        reader.get_q_output_port().Eval(context),
        reader.get_V_output_port().Eval(context),
        reader.get_wheel_slip_output_port().Eval(context),
    )


def test_ports(reader_and_state):
    reader, n, _ = reader_and_state
    assert reader.get_plant_state_input_port().size() == n
    assert reader.get_q_output_port().get_name() == "q"
    assert reader.get_V_output_port().size() == 2
    assert reader.get_wheel_slip_output_port().get_name() == "wheel_slip"
    assert reader.get_chassis_height_output_port().get_name() == "chassis_height"
    assert reader.get_chassis_tilt_output_port().get_name() == "chassis_tilt"
    assert reader.get_chassis_height_output_port().size() == 1
    assert reader.get_chassis_tilt_output_port().size() == 1


def test_period_must_be_positive():
    builder = DiagramBuilder()
    wmr = add_wmr_plant(builder)
    plant = wmr.plant
    base = plant.GetBodyByName(BASE_LINK)
    joints = [plant.GetJointByName(name) for name in WHEEL_JOINTS]
    with pytest.raises(ValueError, match="period must be positive, got period=0"):
        RobotStateReader(plant, base, joints, r, R, period=0.0)


def test_pose_velocity_and_slip_with_unnormalized_quaternion(reader_and_state):
    reader, n, layout = reader_and_state
    context = reader.CreateDefaultContext()
    yaw, v, w = 0.7, 1.2, -0.4
    # Wheel rates: right rolls, left spins 0.1 m/s faster at the rim than rolling.
    wheel = ((v + R * w) / r, (v - R * w + 0.1) / r)
    x = make_state(n, layout, yaw, scale=1.3, xy=(2.0, -1.0), vw=(v, w), wheel=wheel)
    reader.get_plant_state_input_port().FixValue(context, x)
    q, V, slip = outputs(reader, context)
    np.testing.assert_allclose(q, [2.0, -1.0, yaw], atol=1e-12)
    np.testing.assert_allclose(V, [v, w], atol=1e-12)
    np.testing.assert_allclose(slip, [0.0, 0.1], atol=1e-12)


def test_heading_is_continuous_past_pi(reader_and_state):
    reader, n, layout = reader_and_state
    context = reader.CreateDefaultContext()
    port = reader.get_plant_state_input_port()
    theta = 0.0
    # Turn three quarters of a turn past π in steps of 0.5 rad, updating the
    # heading branch as the periodic event does.
    for k in range(1, 15):
        theta = 0.5 * k
        port.FixValue(context, make_state(n, layout, theta))
        q = reader.get_q_output_port().Eval(context)
        assert q[2] == pytest.approx(theta)
        update = reader.EvalUniquePeriodicDiscreteUpdate(context)
        context.SetDiscreteState(update)
    assert theta > 2 * math.pi
    # Turning back below -π works the same way.
    reader.set_heading(context, -3.0)
    port.FixValue(context, make_state(n, layout, -3.5))
    assert reader.get_q_output_port().Eval(context)[2] == pytest.approx(-3.5)


@pytest.mark.parametrize(
    "roll, pitch, tilt",
    [
        (0.0, 0.0, 0.0),
        (0.1, 0.0, 0.1),
        (0.0, -0.1, 0.1),
        # The chassis z axis has world z component cos(roll) cos(pitch).
        (0.06, 0.08, math.acos(math.cos(0.06) * math.cos(0.08))),
    ],
)
def test_chassis_height_and_tilt_of_a_hand_set_pose(
    reader_and_state, roll, pitch, tilt
):
    reader, n, layout = reader_and_state
    context = reader.CreateDefaultContext()
    yaw, z = 1.1, 0.07
    x = make_state(n, layout, yaw, scale=0.8, roll=roll, pitch=pitch, z=z)
    reader.get_plant_state_input_port().FixValue(context, x)
    height = reader.get_chassis_height_output_port().Eval(context)
    np.testing.assert_allclose(height, [z], atol=1e-12)
    angle = reader.get_chassis_tilt_output_port().Eval(context)
    # acos is flat at 0: level reads to sqrt(machine epsilon), a tilt exactly.
    np.testing.assert_allclose(angle, [tilt], atol=1e-12 if tilt else 1e-7)
    # The yaw of a tilted chassis is still the heading (Z-Y-X angles).
    assert reader.get_q_output_port().Eval(context)[2] == pytest.approx(yaw, abs=1e-12)
