"""``!Tsmc``: the terminal sliding mode controller of eq. (18)-(21)."""

from dataclasses import dataclass

from drake_wmr.controllers import ControllerEntry, register
from drake_wmr.systems.sliding_mode import TerminalSlidingModeController, TsmcGains


@register
@dataclass
class Tsmc(TsmcGains, ControllerEntry):
    """TSMC, eq. (18)-(21); ``switching: smoothed`` gives the switching of (41).

    Fields: those of :class:`~drake_wmr.systems.sliding_mode.TsmcGains`.
    """

    label = "TSMC"
    color = "#D55E00"
    order = 10
    paper_role = "tsmc"

    def build(self, M0, *, control_period: float):
        """A :class:`TerminalSlidingModeController` with these gains.

        Args:
            M0: nominal inertia M̄0, 2x2 [kg, kg m²].
            control_period: sample period [s].
        """
        return TerminalSlidingModeController(M0, self, control_period=control_period)

    def terminal_surface(self) -> dict | None:
        """The surface of eq. (18) (both the terminal and the nonsingular one
        slide on ė = −l e^(α/β), so eq. (34) applies to either)."""
        return {"l": list(self.l), "alpha": self.alpha, "beta": self.beta}
