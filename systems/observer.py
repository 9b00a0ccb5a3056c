"""A disturbance-observer-compensated TSMC: "observing" the uncertainty f.

The baseline to compare BEL's "learning" with. The nominal model of the
sliding-mode controllers is ``M̄0 V̇ + C̄0 V + f = τ̄`` with f the lumped
uncertainty (model error, friction, disturbance). The nonlinear disturbance
observer of W.-H. Chen ("Disturbance observer based control for nonlinear
systems", IEEE/ASME Trans. Mechatronics 9(4), 2004; for this model
``ż = −L z + L (τ̄ − C̄0 V) + L² M̄0 V``, ``f̂ = z − L M̄0 V``) makes the estimate
error obey ``d(f − f̂)/dt = −L (f − f̂) + ḟ``: f̂ follows f through a
first-order lag of bandwidth L (per channel), and the error stays below
``max |ḟ| / L`` for a disturbance of bounded rate.

Discretized by forward Euler at the sample period h, that observer is exactly

    f̂_k = f̂_(k−1) + h L (EC_k − f̂_(k−1)),   EC_k = τ̄ − M̄0 (V_k − V_(k−1)) / h,

a first-order low-pass of the measured lumped uncertainty EC, which is BEL-TSMC's
emotional cue of eq. (33): the same function
(:func:`~drake_wmr.systems.bel_tsmc.sampled_emotional_cue`, with its
``force_delay``: 1 for the discrete contact plant, 0 for the continuous ideal
plant) and the same stored sample. The controller is the TSMC of eq. (18)-(21)
with f̂ added to τ̄ (feedforward compensation), as BEL-TSMC adds MO:
``τ̄ = τ̄_TSMC + f̂_k``. The step and the sample are written once, in
:mod:`drake_wmr.systems.kernels.observer`, and re-exported here.

A constant estimate instead (``estimate: mean``, a control arm: "does an
estimate that changes help, or only its mean?"): the running mean of the same
EC, from the ``K0 = round(start_time / h)``-th EC sample on (f̂ = 0 before),

    f̂_k = f̂_(k−1) + (EC_k − f̂_(k−1)) / min(n_k, N),   n_k = 1, 2, ...,
    N = max(1, round(window / h)),

which is exactly the mean of every EC since ``start_time`` while n_k ≤ N
(the best constant in the least-squares sense for what it has seen), and an
exponential moving average of time constant ``window`` after (bandwidth
1/window, so it forgets the transient it started in). ``bandwidth`` is not
used then.
"""

import dataclasses

from drake_wmr.systems.kernels import observer as _kernel
from drake_wmr.systems.sliding_mode import _require_positive_pair
from drake_wmr.systems.validation import (
    require,
    require_nonnegative,
    require_positive,
)

#: What ObserverConfig.estimate may be.
ESTIMATES = ("low_pass", "mean")


@dataclasses.dataclass
class ObserverConfig:
    """The disturbance observer of :class:`DobTsmcKernel`."""

    # Observer bandwidth L per channel [v, w], 1/s (the estimate lags f by
    # about 1/L; L h must stay well below 1).
    bandwidth: list[float] = dataclasses.field(default_factory=lambda: [20.0, 20.0])
    # Which applied force moved V over the last period: 1 for the discrete
    # contact plant (the force read one sample earlier), 0 for a continuous
    # plant (see BelSignals, Timing).
    force_delay: int = 1
    # What f̂ is: "low_pass" (the observer above, bandwidth L) or "mean" (the
    # running mean of EC over the last `window` seconds, from `start_time`).
    estimate: str = "low_pass"
    # The mean's window [s]: the mean of every EC since start_time until that
    # long, then an exponential average of this time constant (mean only).
    window: float = 5.0
    # The mean leaves out EC before this time [s] (f̂ = 0 until then; mean only).
    start_time: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self):
        _require_positive_pair("bandwidth", self.bandwidth)
        require(
            self.estimate in ESTIMATES,
            "estimate",
            self.estimate,
            f"be one of {ESTIMATES}",
        )
        require_positive("window", self.window)
        require_nonnegative("start_time", self.start_time)
        require(
            self.force_delay in (0, 1) and not isinstance(self.force_delay, bool),
            "force_delay",
            self.force_delay,
            "be 0 or 1",
        )


#: One Euler step of the observer, ``f̂ + h L (EC − f̂)``, on pairs:
#: ``observer_update(f_hat, ec, bandwidth, h)`` (the kernel's law).
observer_update = _kernel.observer_update

#: One step of the running mean, ``f̂ + (EC − f̂) / min(n, N)``, on pairs:
#: ``mean_update(f_hat, ec, n, window)`` (the kernel's law with ``estimate: mean``).
mean_update = _kernel.mean_update

#: TSMC plus the observer's f̂, as one kernel: state ``[τ̄, e, ė, s, f̂, stored, k]``
#: (:class:`drake_wmr.systems.kernels.observer.DobTsmcKernel`).
DobTsmcKernel = _kernel.DobTsmcKernel


__all__ = [
    "ESTIMATES",
    "DobTsmcKernel",
    "ObserverConfig",
    "mean_update",
    "observer_update",
]
