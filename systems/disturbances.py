"""External disturbance profiles τ̄_d(t) in the (v, w) coordinates of eq. (8).

The paper names a disturbance τ̄_d but never gives it; a scenario picks one of
these profiles. Each is a pure function of time: the same profile can act on
the ideal plant (added to eq. 8) or be logged as the "true" f of eq. (26).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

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
