"""``!BelTsmc``: BEL-TSMC, eq. (28)-(33): TSMC plus a brain emotional learner."""

from dataclasses import dataclass, field

from drake_wmr.controllers import ControllerEntry, register
from drake_wmr.systems.bel_tsmc import (
    BelConfig,
    BelTsmcController,
    BelTsmcGains,
)


@register
@dataclass
class BelTsmc(BelTsmcGains, ControllerEntry):
    """BEL-TSMC: the TSMC part (ρ0, smoothed switching (41)) plus MO of BEL.

    Fields: those of :class:`~drake_wmr.systems.bel_tsmc.BelTsmcGains`, and
    ``bel`` (:class:`~drake_wmr.systems.bel_tsmc.BelConfig`), the learner.
    """

    # The BEL part, eq. (1)-(5), (31)-(33).
    bel: BelConfig = field(default_factory=BelConfig)

    label = "BEL-TSMC"
    color = "#009E73"
    order = 20
    paper_role = "bel_tsmc"
    learner = True

    def build(self, M0, *, control_period: float):
        """The controller system for these gains.

        The three-system :class:`BelTsmcController` (TSMC, SI/EC, learner),
        for every :class:`~drake_wmr.systems.bel_tsmc.BelConfig`; its
        ``kernel()`` is the fused loop's form of the same laws.

        Args:
            M0: nominal inertia M̄0, 2x2 [kg, kg m²].
            control_period: sample period of the TSMC and of the learning [s].
        """
        return BelTsmcController(M0, self, self.bel, control_period=control_period)

    def terminal_surface(self) -> dict | None:
        """The terminal surface of eq. (18) that BEL-TSMC shares with TSMC."""
        return {"l": list(self.l), "alpha": self.alpha, "beta": self.beta}
