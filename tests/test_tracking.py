"""TrackingController: the parts, the ports, the wiring of any dynamic controller."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from drake_wmr.controllers.bel_tsmc import BelTsmc
from drake_wmr.controllers.smc import Smc
from drake_wmr.controllers.tsmc import Tsmc
from drake_wmr.systems.actuation import TorqueLimitConfig, input_matrix
from drake_wmr.systems.kinematics import KinematicGains
from drake_wmr.systems.tracking import TrackingController
from drake_wmr.systems.trajectories import CircleTrajectory
from drake_wmr.systems.validation import ConfigError

M0 = np.diag([10.5, 5.03125])
B = input_matrix(0.05, 0.25)
COMMON = [
    "wheel_torque",
    "saturated",
    "applied_tau_bar",
    "wheel_torque_demand",
    "V_d",
    "V_d_dot",
    "pose_error",
    # the controller's (a KernelController: its state, then its logged values)
    "tau_bar",
    "e",
    "e_dot",
    "s",
    "logged",
    "mo",
    "ec",
    "G_A",
    "G_OC",
]


def outputs(system):
    return [
        system.get_output_port(i).get_name() for i in range(system.num_output_ports())
    ]


def inputs(system):
    return [
        system.get_input_port(i).get_name() for i in range(system.num_input_ports())
    ]


def test_with_a_reference_it_takes_q_and_V_and_exports_the_reference():
    tracking = TrackingController(
        Tsmc().build(M0, control_period=1e-3), B, reference=CircleTrajectory()
    )
    assert inputs(tracking) == ["q", "V"]
    assert outputs(tracking) == ["q_r", "V_r", "V_r_dot", *COMMON]
    parts = {s.get_name() for s in tracking.GetSystems()}
    assert parts == {"kinematic_law", "controller", "torque_map", "reference"}


def test_without_a_reference_the_reference_is_an_input():
    tracking = TrackingController(Smc().build(M0, control_period=1e-3), B)
    assert inputs(tracking) == ["q", "V", "q_r", "V_r", "V_r_dot"]
    assert outputs(tracking) == COMMON


def test_bel_tsmc_gets_the_applied_force_and_exports_its_learner():
    tracking = TrackingController(
        BelTsmc().build(M0, control_period=1e-3),
        B,
        torque_limit=TorqueLimitConfig(limit=2.0),
        reference=CircleTrajectory(),
    )
    assert {"mo", "ec", "si", "G_A", "G_OC"} <= set(outputs(tracking))
    # tau_applied is wired inside (from the torque map), so it is no input.
    assert "tau_applied" not in inputs(tracking)


def test_the_wheel_torque_is_the_limited_B_inverse_of_tau_bar():
    # One evaluation at t = 0 with the robot on the reference at rest:
    # V_d = V_r, and the first sample's τ̄ comes from the law; the torque
    # map then gives τ = B̄⁻¹ τ̄ scaled to the 2 N m limit.
    tracking = TrackingController(
        Smc().build(M0, control_period=1e-3),
        B,
        kinematic=KinematicGains(),
        torque_limit=TorqueLimitConfig(limit=2.0),
        reference=CircleTrajectory(),
    )
    builder = DiagramBuilder()
    builder.AddSystem(tracking)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    sub = tracking.GetMyMutableContextFromRoot(context)
    tracking.get_q_input_port().FixValue(sub, [0.0, 0.0, np.pi / 4])
    tracking.get_V_input_port().FixValue(sub, [0.0, 0.0])
    state = diagram.EvalUniquePeriodicDiscreteUpdate(context)
    context.SetDiscreteState(state)
    tau_bar = tracking.GetOutputPort("tau_bar").Eval(sub)
    demand = np.linalg.solve(B, tau_bar)
    np.testing.assert_allclose(
        tracking.GetOutputPort("wheel_torque_demand").Eval(sub), demand, rtol=1e-12
    )
    scale = min(1.0, 2.0 / np.max(np.abs(demand)))
    np.testing.assert_allclose(
        tracking.get_wheel_torque_output_port().Eval(sub), demand * scale, rtol=1e-12
    )
    assert tracking.GetOutputPort("saturated").Eval(sub)[0] == (scale < 1.0)


class _NoSaturatedInput(LeafSystem):
    def __init__(self):
        super().__init__()
        for name in ("V_d", "V_d_dot", "V"):
            self.DeclareVectorInputPort(name, 2)


def test_a_controller_without_the_standard_ports_is_an_error():
    with pytest.raises(ConfigError, match="have an input 'saturated'"):
        TrackingController(_NoSaturatedInput(), B)
