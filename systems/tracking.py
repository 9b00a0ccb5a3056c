"""The whole tracking controller as one Diagram a user drops into their own.

    q, V ──► TrackingController ──► wheel_torque

Inside (each part named): an optional ``reference`` (ReferenceTrajectory),
the ``kinematic_law`` (eq. 15-16), the dynamic ``controller`` (any system with
the ports of the sliding-mode controllers: SMC, TSMC, BEL-TSMC or one of your
own, e.g. built by a controller entry of :mod:`drake_wmr.controllers`) and
the ``torque_map`` (τ = B̄⁻¹ τ̄ with the motor limit). The torque map's
``saturated`` output is fed back to the controller (used only with
anti-windup); if the controller has a ``tau_applied`` input (BEL-TSMC) it
gets the torque map's ``applied_tau_bar``, the τ̄ that EC (eq. 33) subtracts
M̄0 V̇ from.
"""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder

from drake_wmr.systems.actuation import TorqueLimitConfig, WheelTorqueMap
from drake_wmr.systems.kinematics import KinematicGains, KinematicLaw
from drake_wmr.systems.validation import fail

#: Inputs every dynamic controller has (``tau_applied`` is optional).
CONTROLLER_INPUTS = ("V_d", "V_d_dot", "V", "saturated")
#: Outputs every dynamic controller has (it may have more: all are exported).
CONTROLLER_OUTPUTS = ("tau_bar", "s", "e", "e_dot")


class TrackingController(Diagram):
    """Kinematic law + a dynamic controller + wheel-torque map.

    Input ports:
        q (3), V (2): the robot's pose [x, y, θ] and velocity [v, w].
        q_r (3), V_r (2), V_r_dot (2): the reference, only when no
            ``reference`` shape is given (otherwise it is internal).
        wheel_limit_factor (2): only with ``per_wheel_limit``: each wheel's
            share of the torque limit (from a
            :class:`~drake_wmr.systems.traction.TractionControl`).

    Output ports:
        wheel_torque (2): [τ_R, τ_L] to the robot [N m], after the limit.
        saturated (1), applied_tau_bar (2), wheel_torque_demand (2): from the
            torque map.
        V_d, V_d_dot, pose_error: from the kinematic law.
        tau_bar, s, e, e_dot and any other output of the controller (BEL-TSMC:
            mo, ec, si, G_A, G_OC), held between samples.
        q_r, V_r, V_r_dot: only with an internal reference.

    Parameters:
        controller: the dynamic controller system (inputs V_d, V_d_dot, V,
            saturated and optionally tau_applied; outputs tau_bar, s, e,
            e_dot), e.g. ``Tsmc().build(robot.M0, control_period=1e-3)``.
        B: input matrix B̄ (2×2, τ̄ = B̄ τ), e.g. ``Robot.B``.
        kinematic: kinematic law gains (default: the paper's).
        torque_limit: motor limit (default: none).
        reference: a trajectory shape (``CircleTrajectory()``, ...) for an
            internal :class:`ReferenceTrajectory`, or None to take the
            reference from input ports.
        per_wheel_limit: whether the torque map takes per-wheel limit
            factors (input ``wheel_limit_factor``; needs a limit).
    """

    def __init__(
        self,
        controller,
        B,
        *,
        kinematic: KinematicGains | None = None,
        torque_limit: TorqueLimitConfig | None = None,
        reference=None,
        per_wheel_limit: bool = False,
    ):
        super().__init__()
        kinematic = KinematicGains() if kinematic is None else kinematic
        limit = TorqueLimitConfig() if torque_limit is None else torque_limit
        kinematic.validate()
        limit.validate()
        for name in CONTROLLER_INPUTS:
            if not controller.HasInputPort(name):
                fail("controller", controller.get_name(), f"have an input {name!r}")
        for name in CONTROLLER_OUTPUTS:
            if not controller.HasOutputPort(name):
                fail("controller", controller.get_name(), f"have an output {name!r}")
        builder = DiagramBuilder()
        law = builder.AddNamedSystem("kinematic_law", KinematicLaw(kinematic))
        torque_map = builder.AddNamedSystem(
            "torque_map",
            WheelTorqueMap(np.asarray(B), limit.limit, limit.mode, per_wheel_limit),
        )
        if per_wheel_limit:
            builder.ExportInput(
                torque_map.get_wheel_limit_factor_input_port(), "wheel_limit_factor"
            )
        controller = builder.AddNamedSystem("controller", controller)

        builder.Connect(law.GetOutputPort("V_d"), controller.GetInputPort("V_d"))
        builder.Connect(
            law.GetOutputPort("V_d_dot"), controller.GetInputPort("V_d_dot")
        )
        builder.Connect(
            controller.GetOutputPort("tau_bar"), torque_map.get_tau_bar_input_port()
        )
        builder.Connect(
            torque_map.get_saturated_output_port(),
            controller.GetInputPort("saturated"),
        )
        if controller.HasInputPort("tau_applied"):
            builder.Connect(
                torque_map.get_applied_tau_bar_output_port(),
                controller.GetInputPort("tau_applied"),
            )

        builder.ExportInput(law.GetInputPort("q"), "q")
        V = builder.ExportInput(law.GetInputPort("V"), "V")
        builder.ConnectInput(V, controller.GetInputPort("V"))
        reference_names = ("q_r", "V_r", "V_r_dot")
        if reference is None:
            for name in reference_names:
                builder.ExportInput(law.GetInputPort(name), name)
        else:
            trajectory = builder.AddNamedSystem("reference", reference.make_system())
            for name in reference_names:
                builder.Connect(trajectory.GetOutputPort(name), law.GetInputPort(name))
                builder.ExportOutput(trajectory.GetOutputPort(name), name)

        builder.ExportOutput(torque_map.get_wheel_torque_output_port(), "wheel_torque")
        builder.ExportOutput(torque_map.get_saturated_output_port(), "saturated")
        builder.ExportOutput(
            torque_map.get_applied_tau_bar_output_port(), "applied_tau_bar"
        )
        builder.ExportOutput(
            torque_map.get_wheel_torque_demand_output_port(), "wheel_torque_demand"
        )
        for name in ("V_d", "V_d_dot", "pose_error"):
            builder.ExportOutput(law.GetOutputPort(name), name)
        for index in range(controller.num_output_ports()):
            port = controller.get_output_port(index)
            builder.ExportOutput(port, port.get_name())
        builder.BuildInto(self)
        self.has_internal_reference = reference is not None

    def get_q_input_port(self):
        return self.GetInputPort("q")

    def get_V_input_port(self):
        return self.GetInputPort("V")

    def get_wheel_torque_output_port(self):
        return self.GetOutputPort("wheel_torque")

    def controller(self):
        """The dynamic controller system (named ``controller``)."""
        return self.GetSubsystemByName("controller")

    def output_names(self) -> tuple[str, ...]:
        """Names of the output ports of this controller (for logging)."""
        return tuple(
            self.get_output_port(i).get_name() for i in range(self.num_output_ports())
        )
