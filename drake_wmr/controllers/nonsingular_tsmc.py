"""``!NonsingularTsmc``: TSMC on the nonsingular surface of Feng, Yu, Man (2002)."""

from dataclasses import dataclass

from drake_wmr.controllers import ControllerEntry, register
from drake_wmr.systems.sliding_mode import TerminalSlidingModeController, TsmcGains
from drake_wmr.systems.validation import require


@register
@dataclass
class NonsingularTsmc(TsmcGains, ControllerEntry):
    """NTSMC: ``s = e + l^(−β/α) ė^(β/α)``, the same sliding dynamics as eq. (18).

    Not in the paper: the principled fix of the singular term of eq. (20)
    (``paper/NOTES.md`` item 4). On s = 0 it slides on ė = −l e^(α/β), so
    eq. (34) holds; its equivalent control has no negative power of e, so it
    needs no floor or cap. Needs 1 < β/α < 2 (α = 3, β = 5 by default).

    Fields: those of :class:`~drake_wmr.systems.sliding_mode.TsmcGains`, with
    ``surface`` fixed to ``nonsingular``.
    """

    surface: str = "nonsingular"

    label = "NTSMC"
    color = "#CC79A7"
    order = 30

    def validate(self):
        super().validate()
        require(
            self.surface == "nonsingular",
            "surface",
            self.surface,
            "be nonsingular (use !Tsmc for the terminal surface)",
        )

    def build(self, M0, *, control_period: float):
        """A :class:`TerminalSlidingModeController` on the nonsingular surface.

        Args:
            M0: nominal inertia M̄0, 2x2 [kg, kg m²].
            control_period: sample period [s].
        """
        return TerminalSlidingModeController(M0, self, control_period=control_period)

    def terminal_surface(self) -> dict | None:
        """The terminal surface it slides on (eq. 34 applies)."""
        return {"l": list(self.l), "alpha": self.alpha, "beta": self.beta}
