"""The whole tracking controller as one Diagram a user drops into their own.

    q, V ──► TrackingController ──► wheel_torque

Inside (each part named): an optional ``reference`` (ReferenceTrajectory),
the ``kinematic_law`` (eq. 15-16), the ``controller`` (SMC, TSMC or BEL-TSMC,
chosen by :attr:`ControllerConfig.kind`) and the ``torque_map``
(τ = B̄⁻¹ τ̄ with the motor limit). The torque map's ``saturated`` output is
fed back to the controller (used only with anti-windup) and, for BEL-TSMC, its
``applied_tau_bar`` is the τ̄ that EC (eq. 33) subtracts M̄0 V̇ from.
"""

import dataclasses
from dataclasses import field

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder

from drake_wmr.systems.actuation import TorqueLimitConfig, WheelTorqueMap
from drake_wmr.systems.bel_tsmc import BelConfig, BelTsmcController, BelTsmcGains
from drake_wmr.systems.kinematics import KinematicGains, KinematicLaw
from drake_wmr.systems.sliding_mode import (
    SlidingModeController,
    SmcGains,
    TerminalSlidingModeController,
    TsmcGains,
)
from drake_wmr.systems.trajectories import ReferenceTrajectory
from drake_wmr.systems.validation import require_choice, require_positive

CONTROLLER_KINDS = ("smc", "tsmc", "bel_tsmc")

#: Output ports every TrackingController has (BEL-TSMC adds BEL_PORTS).
COMMON_PORTS = (
    "wheel_torque",
    "saturated",
    "applied_tau_bar",
    "V_d",
    "V_d_dot",
    "pose_error",
    "tau_bar",
    "s",
    "e",
    "e_dot",
)
BEL_PORTS = ("mo", "ec", "G_A", "G_OC")


@dataclasses.dataclass
class ControllerConfig:
    """Which controller, with all its gains; defaults are the paper's section 5.

    ``control_period`` is the one sample period of the digital controller:
    every part is built with it, so the parts can never disagree.
    """

    # Controller: smc, tsmc or bel_tsmc.
    kind: str = "bel_tsmc"
    # Sample period of the controller (and of BEL's per-sample learning) [s].
    control_period: float = 1e-3
    # Kinematic law gains k1, k2, k3, eq. (16).
    kinematic: KinematicGains = field(default_factory=KinematicGains)
    # SMC baseline gains (linear surface, K_r).
    smc: SmcGains = field(default_factory=SmcGains)
    # TSMC baseline gains, eq. (18)-(21).
    tsmc: TsmcGains = field(default_factory=TsmcGains)
    # TSMC part of BEL-TSMC, eq. (28)-(30), (41): ρ0 = 50, smoothed switching.
    bel_tsmc: BelTsmcGains = field(default_factory=BelTsmcGains)
    # BEL part of BEL-TSMC, eq. (1)-(5), (31)-(33).
    bel: BelConfig = field(default_factory=BelConfig)
    # Per-wheel motor limit and how it saturates (default: unlimited).
    torque_limit: TorqueLimitConfig = field(default_factory=TorqueLimitConfig)

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_choice("kind", self.kind, CONTROLLER_KINDS)
        require_positive("control_period", self.control_period)

    def with_kind(self, kind: str) -> "ControllerConfig":
        """A copy of this configuration for another controller kind."""
        require_choice("kind", kind, CONTROLLER_KINDS)
        return dataclasses.replace(self, kind=kind)


class TrackingController(Diagram):
    """Kinematic law + SMC | TSMC | BEL-TSMC + wheel-torque map.

    Input ports:
        q (3), V (2): the robot's pose [x, y, θ] and velocity [v, w].
        q_r (3), V_r (2), V_r_dot (2): the reference, only when no
            ``reference`` shape is given (otherwise it is internal).

    Output ports:
        wheel_torque (2): [τ_R, τ_L] to the robot [N m], after the limit.
        saturated (1), applied_tau_bar (2): from the torque map.
        V_d, V_d_dot, pose_error: from the kinematic law.
        tau_bar, s, e, e_dot: from the controller (held between samples).
        mo, ec, G_A, G_OC: BEL-TSMC only.
        q_r, V_r, V_r_dot: only with an internal reference.

    Parameters:
        config: :class:`ControllerConfig`.
        M0: nominal inertia M̄0 (2×2), e.g. ``Robot.M0`` read off the plant.
        B: input matrix B̄ (2×2, τ̄ = B̄ τ), e.g. ``Robot.B``.
        reference: a trajectory shape (``TrajectoryShape``) for an internal
            :class:`ReferenceTrajectory`, or None to take the reference from
            input ports.
    """

    def __init__(self, config: ControllerConfig, M0, B, reference=None):
        super().__init__()
        config.validate()
        self.config = config
        self.kind = config.kind
        period = config.control_period
        builder = DiagramBuilder()
        law = builder.AddNamedSystem("kinematic_law", KinematicLaw(config.kinematic))
        limit = config.torque_limit
        torque_map = builder.AddNamedSystem(
            "torque_map", WheelTorqueMap(np.asarray(B), limit.limit, limit.mode)
        )
        if config.kind == "smc":
            controller = SlidingModeController(M0, config.smc, control_period=period)
        elif config.kind == "tsmc":
            controller = TerminalSlidingModeController(
                M0, config.tsmc, control_period=period
            )
        else:
            controller = BelTsmcController(
                M0, config.bel_tsmc, config.bel, control_period=period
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
        if config.kind == "bel_tsmc":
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
            trajectory = builder.AddNamedSystem(
                "reference", ReferenceTrajectory(reference)
            )
            for name in reference_names:
                builder.Connect(trajectory.GetOutputPort(name), law.GetInputPort(name))
                builder.ExportOutput(trajectory.GetOutputPort(name), name)

        builder.ExportOutput(torque_map.get_wheel_torque_output_port(), "wheel_torque")
        builder.ExportOutput(torque_map.get_saturated_output_port(), "saturated")
        builder.ExportOutput(
            torque_map.get_applied_tau_bar_output_port(), "applied_tau_bar"
        )
        for name in ("V_d", "V_d_dot", "pose_error"):
            builder.ExportOutput(law.GetOutputPort(name), name)
        for name in ("tau_bar", "s", "e", "e_dot"):
            builder.ExportOutput(controller.GetOutputPort(name), name)
        if config.kind == "bel_tsmc":
            for name in BEL_PORTS:
                builder.ExportOutput(controller.GetOutputPort(name), name)
        builder.BuildInto(self)
        self.has_internal_reference = reference is not None

    def get_q_input_port(self):
        return self.GetInputPort("q")

    def get_V_input_port(self):
        return self.GetInputPort("V")

    def get_wheel_torque_output_port(self):
        return self.GetOutputPort("wheel_torque")

    def controller(self):
        """The SMC / TSMC LeafSystem or the BelTsmcController Diagram."""
        return self.GetSubsystemByName("controller")

    def output_names(self) -> tuple[str, ...]:
        """Names of the output ports of this controller (for logging)."""
        return tuple(
            self.get_output_port(i).get_name() for i in range(self.num_output_ports())
        )
