"""Disturbance profiles as typed configs, their sources, and the chassis force."""

import dataclasses
import math
import typing
from dataclasses import field

import numpy as np
import pytest
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_wmr.robot import RobotModel, add_robot, plant_from_name
from drake_wmr.systems.disturbances import (
    DISTURBANCE_TYPES,
    ChassisDisturbance,
    ConstantDisturbance,
    Disturbance,
    DisturbanceSource,
    NoDisturbance,
    SinusoidDisturbance,
    StepDisturbance,
    disturbance_kernel,
)
from drake_wmr.systems.kernels.disturbance import PythonDisturbance
from drake_wmr.systems.validation import ConfigError, validate_tree
from drake_wmr.wmr_plant import BASE_LINK, add_wmr_plant

M_BAR = 10.0 + 2 * 6.25e-4 / 0.05**2  # rolling inertia of the URDF robot [kg]
I_BAR = 5.0 + 2 * 6.25e-4 * 0.25**2 / 0.05**2  # its yaw inertia, wheels [kg m²]


@pytest.mark.parametrize(
    "disturbance, t, expected",
    [
        (NoDisturbance(), 3.0, (0.0, 0.0)),
        (ConstantDisturbance(magnitude=[1.5, -0.5]), -1.0, (1.5, -0.5)),
        (StepDisturbance(magnitude=[1, 2], start_time=2.0), 1.9, (0.0, 0.0)),
        (StepDisturbance(magnitude=[1, 2], start_time=2.0), 2.0, (1.0, 2.0)),
        # sin(2π · 0.25 · 1) = 1; sin(2π · 0.25 · 3) = −1 (phase of t, not t − t0).
        (SinusoidDisturbance(magnitude=[2, 4], frequency=0.25), 1.0, (2.0, 4.0)),
        (
            SinusoidDisturbance(magnitude=[2, 4], frequency=0.25, start_time=2.5),
            3.0,
            (-2.0, -4.0),
        ),
        (
            SinusoidDisturbance(magnitude=[2, 4], frequency=0.25, start_time=2.5),
            2.4,
            (0.0, 0.0),
        ),
        # With a phase: sin(2π · 0.25 · 1 + π/2) = cos(π/2) = 0; at t = 0,
        # sin(π/6) = 1/2.
        (
            SinusoidDisturbance(magnitude=[2, 4], frequency=0.25, phase=math.pi / 2),
            1.0,
            (0.0, 0.0),
        ),
        (
            SinusoidDisturbance(magnitude=[2, 4], frequency=0.25, phase=math.pi / 6),
            0.0,
            (1.0, 2.0),
        ),
    ],
)
def test_force_hand_values(disturbance, t, expected):
    F_d, M_d = disturbance.force(t)
    assert type(F_d) is float and type(M_d) is float
    assert (F_d, M_d) == pytest.approx(expected, abs=1e-12)


def test_source_follows_profile():
    source = DisturbanceSource(
        SinusoidDisturbance(magnitude=[2.0, -1.0], frequency=0.25)
    )
    assert source.num_input_ports() == 0
    context = source.CreateDefaultContext()
    context.SetTime(1.0)  # sin(2π · 0.25 · 1) = 1
    np.testing.assert_allclose(source.get_tau_d_output_port().Eval(context), [2, -1])


def test_systems_keep_their_own_copy():
    push = ConstantDisturbance(magnitude=[1.0, 2.0])
    source = DisturbanceSource(push)
    push.magnitude = [5.0, 5.0]
    context = source.CreateDefaultContext()
    np.testing.assert_array_equal(source.get_tau_d_output_port().Eval(context), [1, 2])


def test_assigning_a_field_rebuilds_the_kernel():
    step = StepDisturbance(magnitude=[1.0, 2.0], start_time=2.0)
    assert step.force(1.0) == (0.0, 0.0)
    step.start_time = 0.5  # assigned, as yaml_load_typed does after __init__
    step.magnitude[1] = -3.0  # edited in place
    assert step.force(1.0) == (1.0, -3.0)
    step.start_time = -1.0
    with pytest.raises(ConfigError, match="start_time"):
        step.force(1.0)


def test_a_profile_of_your_own_runs_through_the_python_kernel():
    class Ramp:
        def force(self, t):
            return 2 * t, -t  # ints for integer t: the kernel gives floats

    kernel = disturbance_kernel(Ramp())
    assert isinstance(kernel, PythonDisturbance)
    assert kernel.force(3) == (6.0, -3.0) and type(kernel.force(3)[0]) is float
    source = DisturbanceSource(Ramp())
    context = source.CreateDefaultContext()
    context.SetTime(1.5)
    np.testing.assert_array_equal(
        source.get_tau_d_output_port().Eval(context), [3.0, -1.5]
    )
    assert disturbance_kernel(kernel) is kernel


@dataclasses.dataclass
class Holder:
    """A scenario's disturbance field, as the scenario layer declares it."""

    disturbance: Disturbance = field(default_factory=NoDisturbance)


def test_a_step_is_a_change_time_and_a_bad_phase_is_named():
    assert StepDisturbance(magnitude=[1, 0], start_time=2.0).change_times() == [2.0]
    assert StepDisturbance(magnitude=[1, 0]).change_times() == []
    with pytest.raises(
        ConfigError, match="phase must be a finite number, got phase=inf"
    ):
        SinusoidDisturbance(phase=math.inf)


def test_disturbance_union_is_the_types_with_none_first():
    assert typing.get_origin(Disturbance) is typing.Union
    assert typing.get_args(Disturbance) == DISTURBANCE_TYPES
    assert DISTURBANCE_TYPES[0] is NoDisturbance
    assert yaml_load_typed(schema=Holder, data="{}") == Holder()


@pytest.mark.parametrize(
    "text, expected",
    [
        ("disturbance: !NoDisturbance {}", NoDisturbance()),
        (
            "disturbance: !ConstantDisturbance {magnitude: [1, 2]}",
            ConstantDisturbance(magnitude=[1.0, 2.0]),
        ),
        (
            "disturbance: !StepDisturbance {magnitude: [1, 0], start_time: 2}",
            StepDisturbance(magnitude=[1.0, 0.0], start_time=2.0),
        ),
        (
            "disturbance: !SinusoidDisturbance {magnitude: [2, 0.5], frequency: 1}",
            SinusoidDisturbance(magnitude=[2.0, 0.5], frequency=1.0),
        ),
    ],
)
def test_each_profile_loads_from_yaml_by_its_tag(text, expected):
    loaded = validate_tree(yaml_load_typed(schema=Holder, data=text), "holder")
    assert type(loaded.disturbance) is type(expected)
    assert loaded.disturbance == expected


def test_an_unknown_tag_is_an_error():
    with pytest.raises(RuntimeError, match="'GustDisturbance' did not match"):
        yaml_load_typed(schema=Holder, data="disturbance: !GustDisturbance {}")


@pytest.mark.parametrize(
    "disturbance",
    [
        NoDisturbance(),
        ConstantDisturbance(magnitude=[1.0, -2.0]),
        StepDisturbance(magnitude=[0.5, 0.25], start_time=1.5),
        SinusoidDisturbance(magnitude=[2.0, 0.5], frequency=0.7, start_time=0.2),
    ],
)
def test_yaml_round_trip_gives_an_equal_profile(disturbance):
    holder = Holder(disturbance=disturbance)
    loaded = yaml_load_typed(schema=Holder, data=yaml_dump_typed(holder))
    assert type(loaded.disturbance) is type(disturbance)
    assert loaded == holder


def test_bad_values_loaded_from_yaml_are_caught_with_their_path():
    holder = yaml_load_typed(
        schema=Holder, data="disturbance: !StepDisturbance {start_time: -1}"
    )
    with pytest.raises(ConfigError, match="scenario.disturbance.start_time must be"):
        validate_tree(holder, "scenario")
    with pytest.raises(ConfigError, match="start_time must be non-negative"):
        DisturbanceSource(holder.disturbance)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: ConstantDisturbance(magnitude=[1.0]), "magnitude must have 2 entries"),
        (lambda: StepDisturbance(start_time=-1.0), "start_time must be non-negative"),
        (lambda: SinusoidDisturbance(frequency=-0.5), "frequency must be non-neg"),
        (lambda: DisturbanceSource(object()), "force"),
    ],
)
def test_bad_configuration_raises_a_clear_error(make, message):
    with pytest.raises((ConfigError, TypeError), match=message):
        make()


def contact_plant(builder):
    """The URDF robot on the contact plant and its chassis."""
    wmr = add_wmr_plant(builder)
    return wmr, wmr.plant.GetBodyByName(BASE_LINK, wmr.model_instance)


def simulate(plant_kind, disturbance, viscous_friction, q0, V0, T):
    """Roll the robot with zero wheel torque for T seconds; return q(T), V(T)."""
    builder = DiagramBuilder()
    robot = add_robot(
        builder,
        plant_from_name(plant_kind),
        RobotModel(viscous_friction=list(viscous_friction)),
        disturbance=disturbance,
    )
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(2)))
    builder.Connect(zero.get_output_port(), robot.wheel_torque)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    robot.set_initial_state(context, q0, V0)
    Simulator(diagram, context).AdvanceTo(T)
    output_context = robot.q.get_system().GetMyContextFromRoot(context)
    return robot.q.Eval(output_context), robot.V.Eval(output_context)


@pytest.mark.parametrize("plant_kind", ["contact", "ideal"])
def test_add_robot_wires_the_profile_as_a_named_system(plant_kind):
    builder = DiagramBuilder()
    push = ConstantDisturbance(magnitude=[1.0, 0.5])
    model = RobotModel(viscous_friction=[2.0, 3.0])
    add_robot(builder, plant_from_name(plant_kind), model, disturbance=push)
    diagram = builder.Build()
    system = diagram.GetSubsystemByName("wmr_disturbance")
    if plant_kind == "contact":
        assert isinstance(system, ChassisDisturbance)
        assert system.viscous_friction == (2.0, 3.0)
    else:
        # The ideal plant applies the drag itself, in eq. (8).
        assert isinstance(system, DisturbanceSource)
    assert system.disturbance == push and system.disturbance is not push


@pytest.mark.parametrize("plant_kind", ["contact", "ideal"])
def test_constant_push_decelerates_both_plants_alike(plant_kind):
    # Eq. (8) with τ = 0: m̄ v̇ = −F_d, so the robot rolls backwards along its
    # heading θ at F_d / m̄ (rolling, wheels included), and Ī ẇ = −M_d.
    F_d, theta, T = 3.0, 0.6, 0.5
    push = ConstantDisturbance(magnitude=[F_d, 0.0])
    q, V = simulate(plant_kind, push, (0.0, 0.0), [0.0, 0.0, theta], [0.0, 0.0], T)
    travelled = -0.5 * F_d / M_BAR * T**2
    np.testing.assert_allclose(
        q[:2], [travelled * math.cos(theta), travelled * math.sin(theta)], atol=2e-3
    )
    assert q[2] == pytest.approx(theta, abs=1e-3)
    assert V[0] == pytest.approx(-F_d / M_BAR * T, abs=5e-3)


@pytest.mark.parametrize("plant_kind", ["contact", "ideal"])
def test_viscous_drag_slows_both_plants_alike(plant_kind):
    # Eq. (8) with τ = 0, τ̄_d = 0: m̄ v̇ = −b_v v and Ī ẇ = −b_w w, so
    # v = v0 e^(−b_v t/m̄), w = w0 e^(−b_w t/Ī); the heading gains
    # w0 Ī/b_w (1 − e^(−b_w T/Ī)).
    b_v, b_w, v0, w0, theta0, T = 6.0, 4.0, 0.8, 1.0, 0.3, 1.0
    q, V = simulate(
        plant_kind, NoDisturbance(), (b_v, b_w), [0.0, 0.0, theta0], [v0, w0], T
    )
    assert V[0] == pytest.approx(v0 * math.exp(-b_v * T / M_BAR), abs=3e-3)
    assert V[1] == pytest.approx(w0 * math.exp(-b_w * T / I_BAR), abs=3e-3)
    turned = w0 * I_BAR / b_w * (1.0 - math.exp(-b_w * T / I_BAR))
    assert q[2] == pytest.approx(theta0 + turned, abs=3e-3)


def test_straight_drag_covers_the_hand_computed_distance():
    # x(T) = v0 m̄/b_v (1 − e^(−b_v T/m̄)) along the heading, on the contact plant.
    b_v, v0, theta, T = 6.0, 0.8, -0.4, 1.0
    q, _ = simulate("contact", NoDisturbance(), (b_v, 0.0), [0, 0, theta], [v0, 0], T)
    distance = v0 * M_BAR / b_v * (1.0 - math.exp(-b_v * T / M_BAR))
    np.testing.assert_allclose(
        q[:2], [distance * math.cos(theta), distance * math.sin(theta)], atol=2e-3
    )


def test_contact_plant_matches_the_ideal_plant_under_disturbance_and_drag():
    # The chassis force is eq. (8)'s: both robots follow the same path.
    disturbance = SinusoidDisturbance(magnitude=[4.0, 1.0], frequency=1.0)
    drag = (3.0, 2.0)
    runs = [
        simulate(kind, disturbance, drag, [0.5, -0.2, 1.0], [0.6, 0.4], 1.5)
        for kind in ("contact", "ideal")
    ]
    (q_contact, V_contact), (q_ideal, V_ideal) = runs
    np.testing.assert_allclose(q_contact, q_ideal, atol=3e-3)
    np.testing.assert_allclose(V_contact, V_ideal, atol=3e-3)


def test_chassis_disturbance_is_the_generalized_force():
    builder = DiagramBuilder()
    wmr, base = contact_plant(builder)
    disturbance = SinusoidDisturbance(magnitude=[4.0, 1.5], frequency=0.25)
    applier = ChassisDisturbance(wmr.plant, base, disturbance, (2.0, 3.0))
    names = [applier.get_input_port(i).get_name() for i in range(2)]
    assert names == ["q", "V"]
    assert applier.get_V_input_port().size() == 2
    context = applier.CreateDefaultContext()
    context.SetTime(1.0)  # sin(π/2) = 1: τ̄_d = [4, 1.5]
    theta, v, w = 2.0, 0.5, -0.2
    applier.get_q_input_port().FixValue(context, [0.0, 0.0, theta])
    applier.get_V_input_port().FixValue(context, [v, w])
    force = applier.get_generalized_force_output_port().Eval(context)
    # F = −(F_d + b_v v) = −5 N along the heading; M = −(M_d + b_w w) = −0.9 N m.
    i = base.floating_velocities_start_in_v()
    expected = np.zeros(wmr.plant.num_velocities())
    expected[i : i + 6] = [0, 0, -0.9, -5 * math.cos(theta), -5 * math.sin(theta), 0]
    np.testing.assert_allclose(force, expected, atol=1e-12)


def test_chassis_disturbance_needs_the_floating_base_and_sane_friction():
    builder = DiagramBuilder()
    wmr, base = contact_plant(builder)
    wheel = wmr.plant.GetBodyByName("wheel_right", wmr.model_instance)
    with pytest.raises(ConfigError, match="base_body must be the floating base"):
        ChassisDisturbance(wmr.plant, wheel, NoDisturbance())
    with pytest.raises(ConfigError, match="viscous_friction must be non-negative"):
        ChassisDisturbance(wmr.plant, base, NoDisturbance(), (-1.0, 0.0))
    with pytest.raises(ConfigError, match="viscous_friction must have 2 entries"):
        ChassisDisturbance(wmr.plant, base, NoDisturbance(), (1.0,))
    with pytest.raises(ConfigError, match="magnitude must have 2 entries"):
        ChassisDisturbance(
            wmr.plant,
            base,
            yaml_load_typed(schema=ConstantDisturbance, data="magnitude: [1]"),
        )
