"""``!Smc``: the paper's SMC baseline (linear surface s = ė + l e)."""

from dataclasses import dataclass

from drake_wmr.controllers import ControllerEntry, register
from drake_wmr.systems.sliding_mode import SlidingModeController, SmcGains


@register
@dataclass
class Smc(SmcGains, ControllerEntry):
    """SMC: ``τ̄ = M̄0 (V̇_d + l ė) + K_r sgn(s)``, ``s = ė + l e`` (the paper's baseline).

    Fields: those of :class:`~drake_wmr.systems.sliding_mode.SmcGains`.
    """

    label = "SMC"
    color = "#0072B2"
    order = 0
    paper_role = "smc"

    def build(self, M0, *, control_period: float):
        """A :class:`SlidingModeController` with these gains.

        Args:
            M0: nominal inertia M̄0, 2x2 [kg, kg m²].
            control_period: sample period [s].
        """
        return SlidingModeController(M0, self, control_period=control_period)
