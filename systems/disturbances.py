"""External disturbance profiles τ̄_d(t) in the (v, w) coordinates of eq. (8).

The paper names a disturbance τ̄_d but never gives it; a scenario picks one of
these profiles. Each is a pure function of time: the same profile can act on
the ideal plant (added to eq. 8) or be logged as the "true" f of eq. (26).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem

from drake_wmr.validation import (
    require_choice,
    require_nonnegative,
    require_vector,
)

DISTURBANCE_KINDS = ("none", "constant", "step", "sinusoid")


@dataclass
class DisturbanceConfig:
    """A generalized-force disturbance τ̄_d(t) = [F_d, M_d].

    kinds:
        none:     τ̄_d = 0.
        constant: τ̄_d = magnitude.
        step:     τ̄_d = magnitude for t ≥ start_time, else 0.
        sinusoid: τ̄_d = magnitude · sin(2π frequency t) for t ≥ start_time.
    """

    # Profile: none, constant, step or sinusoid.
    kind: str = "none"
    # Amplitude [F_d in N, M_d in N m].
    magnitude: list[float] = field(default_factory=lambda: [0.0, 0.0])
    # Frequency of the sinusoid [Hz].
    frequency: float = 0.5
    # Onset of the step and the sinusoid [s].
    start_time: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_choice("kind", self.kind, DISTURBANCE_KINDS)
        require_vector("magnitude", self.magnitude, 2)
        require_nonnegative("frequency", self.frequency)
        require_nonnegative("start_time", self.start_time)


def disturbance_force(t: float, config: DisturbanceConfig) -> tuple[float, float]:
    """τ̄_d(t) = [F_d, M_d] of eq. (8) for the profile ``config``."""
    kind = config.kind
    if kind == "none":
        return 0.0, 0.0
    F, M = config.magnitude
    if kind == "constant":
        return float(F), float(M)
    if t < config.start_time:
        return 0.0, 0.0
    if kind == "step":
        return float(F), float(M)
    gain = math.sin(2.0 * math.pi * config.frequency * t)
    return F * gain, M * gain


class DisturbanceSource(LeafSystem):
    """τ̄_d(t) of a :class:`DisturbanceConfig` as a signal.

    Output ports:
        tau_d (2): [F_d, M_d] [N, N m].
    """

    def __init__(self, config: DisturbanceConfig):
        super().__init__()
        config.validate()
        self.config = config
        self.tau_d_output = self.DeclareVectorOutputPort(
            "tau_d", 2, self._calc, prerequisites_of_calc={self.time_ticket()}
        )

    def get_tau_d_output_port(self):
        return self.tau_d_output

    def _calc(self, context, output):
        output.SetFromVector(
            np.array(disturbance_force(context.get_time(), self.config))
        )


class ChassisDisturbance(LeafSystem):
    """Apply τ̄_d = [F_d, M_d] to the contact robot's chassis, as eq. (8) does.

    Eq. (8) subtracts τ̄_d from the drive force, so the chassis receives the
    force −F_d along its heading and the yaw moment −M_d, at the axle midpoint.

    Input ports:
        tau_d (2): [F_d, M_d] [N, N m].
        q (3): the robot pose [x, y, θ] (for the heading).

    Output ports:
        spatial_forces: list of ExternallyAppliedSpatialForce, for the plant's
            ``applied_spatial_force`` input.
    """

    def __init__(self, plant, model_instance):
        super().__init__()
        from drake_wmr.robot import BASE_LINK

        self._body_index = plant.GetBodyByName(BASE_LINK, model_instance).index()
        self.tau_d_input = self.DeclareVectorInputPort("tau_d", 2)
        self.q_input = self.DeclareVectorInputPort("q", 3)
        self.spatial_forces_output = self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc,
        )
        self._origin = np.zeros(3)

    def get_tau_d_input_port(self):
        return self.tau_d_input

    def get_q_input_port(self):
        return self.q_input

    def get_spatial_forces_output_port(self):
        return self.spatial_forces_output

    def _calc(self, context, output):
        F_d, M_d = self.tau_d_input.Eval(context)
        theta = self.q_input.Eval(context)[2]
        force = ExternallyAppliedSpatialForce()
        force.body_index = self._body_index
        force.p_BoBq_B = np.zeros(3)
        force.F_Bq_W = SpatialForce(
            tau=[0.0, 0.0, -M_d],
            f=[-F_d * math.cos(theta), -F_d * math.sin(theta), 0.0],
        )
        output.set_value([force])
