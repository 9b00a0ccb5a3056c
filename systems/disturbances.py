"""External disturbance profiles τ̄_d(t) in the (v, w) coordinates of eq. (8).

The paper names a disturbance τ̄_d but never gives it; a scenario picks one of
these profiles. Each is a pure function of time: the same profile can act on
the ideal plant (added to eq. 8) or be logged as the "true" f of eq. (26).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_wmr.systems.validation import (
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
        F_d, M_d = disturbance_force(context.get_time(), self.config)
        value = output.get_mutable_value()
        value[0] = F_d
        value[1] = M_d


class ChassisDisturbance(LeafSystem):
    """Apply τ̄_d = [F_d, M_d] to the contact robot's chassis, as eq. (8) does.

    Eq. (8) subtracts τ̄_d from the drive force, so the chassis receives the
    force −F_d along its heading and the yaw moment −M_d, at the axle midpoint.
    It enters the plant as generalized forces on the floating base (whose
    generalized forces are the torque and force at the body origin, in world),
    a plain vector: much cheaper per step than a list of spatial forces.

    τ̄_d(t) is computed here from ``config`` (one callback per step).

    Input ports:
        q (3): the robot pose [x, y, θ] (for the heading).

    Output ports:
        generalized_force (nv): for the plant's
            ``applied_generalized_force`` input.
    """

    def __init__(self, plant, model_instance, config: DisturbanceConfig):
        super().__init__()
        from drake_wmr.robot import BASE_LINK

        base = plant.GetBodyByName(BASE_LINK, model_instance)
        self._start = base.floating_velocities_start_in_v()
        self._force = np.zeros(plant.num_velocities())
        config.validate()
        self._config = config
        self.q_input = self.DeclareVectorInputPort("q", 3)
        self.generalized_force_output = self.DeclareVectorOutputPort(
            "generalized_force", plant.num_velocities(), self._calc
        )

    def get_q_input_port(self):
        return self.q_input

    def get_generalized_force_output_port(self):
        return self.generalized_force_output

    def _calc(self, context, output):
        F_d, M_d = disturbance_force(context.get_time(), self._config)
        theta = self.q_input.Eval(context)[2]
        force, i = self._force, self._start
        force[i + 2] = -M_d
        force[i + 3] = -F_d * math.cos(theta)
        force[i + 4] = -F_d * math.sin(theta)
        output.SetFromVector(force)
