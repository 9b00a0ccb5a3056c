"""A speed schedule of the reference: the same path, run faster or slower.

The scenario part ``reference_speed`` (off by default: no knots) runs the
reference on a scheduled time τ(t) whose rate ṡ = dτ/dt is piecewise linear
through knots ``(times[i], rates[i])``: ``rates[0]`` before the first knot,
the last rate after the last, τ(0) = 0. The loops then track

    q_r(t) = q(τ),   V_r(t) = ṡ V(τ),   V̇_r(t) = ṡ² V'(τ) + s̈ V(τ),

exact (analytic) between the knots, s̈ the slope of a ramp and 0 elsewhere:
the path is the trajectory's, only its speed changes. A speed step is a
short ramp, two knots close together: ``times: [3.0, 3.02], rates: [1.0,
1.5]`` raises the speed by half within 20 ms, faster than a disturbance
observer of bandwidth 20 1/s follows (its lag is 1/L = 50 ms), with V̇_r
finite and exact during the ramp. The times where a ramp starts are the
scenario's change times (:meth:`SpeedSchedule.change_times`), from which the
peak error and the recovery time after each change are measured
(:mod:`drake_wmr.change_metrics`).

The law is :class:`~drake_wmr.systems.kernels.reference.ScheduledReference`
(compiled with the other reference kernels); a scheduled reference is a
shape like the others, so both loops, the feasibility check and the
governor (which runs on top of it) see the same samples.
"""

import dataclasses

from drake_wmr.systems.kernels import KernelConfig
from drake_wmr.systems.kernels.reference import ScheduledReference
from drake_wmr.systems.trajectories import ReferenceTrajectory, reference_kernel
from drake_wmr.systems.validation import fail, require

#: The largest rate a schedule may ask for (10 times the trajectory's speed).
MAX_RATE = 10.0


@dataclasses.dataclass
class SpeedSchedule:
    """The scenario part ``reference_speed`` (module docstring): no knots, off."""

    # Times of the knots [s], strictly increasing, >= 0.
    times: list[float] = dataclasses.field(default_factory=list)
    # The rate ṡ at each knot [-] (1: the trajectory's own speed), in (0, 10].
    rates: list[float] = dataclasses.field(default_factory=list)

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Raise ConfigError naming the field, value and rule of a bad field."""
        require(
            len(self.times) == len(self.rates),
            "rates",
            self.rates,
            f"have one rate per time ({len(self.times)} times)",
        )
        for i, t in enumerate(self.times):
            require(_is_number(t) and t >= 0.0, f"times[{i}]", t, "be a number >= 0")
            if i and not t > self.times[i - 1]:
                fail(f"times[{i}]", t, f"be larger than times[{i - 1}]")
        for i, rate in enumerate(self.rates):
            require(
                _is_number(rate) and 0.0 < rate <= MAX_RATE,
                f"rates[{i}]",
                rate,
                f"be a number in (0, {MAX_RATE:g}]",
            )

    @property
    def enabled(self) -> bool:
        """Whether the schedule changes anything (it has knots)."""
        return bool(self.times)

    def change_times(self) -> list[float]:
        """The times where the rate starts to change [s] (each ramp's start)."""
        return [
            float(self.times[i])
            for i in range(len(self.times) - 1)
            if self.rates[i + 1] != self.rates[i]
        ]


@dataclasses.dataclass
class ScheduledTrajectory(KernelConfig):
    """A reference shape run on the schedule's time: a shape like the others.

    Args:
        shape: the reference shape (any with a kernel or ``evaluate``).
        schedule: the :class:`SpeedSchedule`.
    """

    shape: object
    schedule: SpeedSchedule

    def validate(self) -> None:
        """Raise ConfigError naming the field, value and rule of a bad field."""
        self.schedule.validate()

    def build_kernel(self) -> ScheduledReference:
        """The scheduled kernel of the shape's own."""
        return ScheduledReference(
            reference_kernel(self.shape), self.schedule.times, self.schedule.rates
        )

    def evaluate(self, t: float):
        """(q_r, V_r, V̇_r) of the scheduled reference at t [s].

        Args:
            t: time [s].
        """
        return self.kernel().evaluate(t)

    def make_system(self) -> ReferenceTrajectory:
        """A :class:`ReferenceTrajectory` of this scheduled reference."""
        return ReferenceTrajectory(self)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


__all__ = ["MAX_RATE", "ScheduledTrajectory", "SpeedSchedule"]
