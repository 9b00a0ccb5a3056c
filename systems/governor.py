"""The reference governor: time scaling that keeps a reference within the limits.

A reference q_r(t) asks the robot for wheel torques and friction whatever the
controllers do: with the nominal model (M̄0, B̄, the centre of mass on the
axle, so C̄ = 0, eq. 8-9) following it exactly takes

    τ = B̄⁻¹ M̄0 V̇_r                              (wheel torques)
    u_i = sqrt((τ_i / (r N))² + (v_r w_r / g)²) / μ  (friction circle, N = m g / 2)

(:class:`~drake_wmr.systems.kernels.governor.NominalDemand`). The governor
runs the reference on its own time τ, advancing at a rate ṡ = dτ/dt ∈ (0, 1]
chosen once per control sample k:

    q_r = q(τ),   V_r = ṡ V(τ),   V̇_r = ṡ² V'(τ) + s̈ V(τ).

At s̈ = 0 every term of the demand scales with ṡ²: τ_i with V̇_r = ṡ² V',
the lateral v_r w_r with ṡ², so the ratio to the limits (the largest of
|τ_i| / limit and u_i) is ρ(ṡ) = ṡ² ρ(1). The rate that brings it to the
``margin`` is therefore

    ṡ*_k = min(1, sqrt(margin / ρ(1) at τ_k)),

and the governor takes ṡ_k = min(ṡ*_k, ṡ_{k−1} + h·recovery, 1): it slows
at once (the demand must not pass the limit; along a smooth reference ṡ*
itself changes smoothly, so does ṡ) and speeds up again at most at
``recovery`` per second, so the s̈ V term of the recovery stays small; the
margin below 1 is the room for s̈ (of either sign). τ_{k+1} = τ_k + h ṡ_k;
ṡ returns to 1 wherever the reference allows it, and the time lost (t − τ)
is not made up: the reference runs late by it.

The governor reads the reference and the nominal model only, never the
robot, so ṡ is a pure function of time: the same in both loops, bit for bit,
and on a reference that never needs it (ρ(1) ≤ margin throughout) the
reference's own samples, unchanged.
"""

import dataclasses

from drake_wmr.systems.kernels import KernelConfig
from drake_wmr.systems.kernels.governor import GovernedReference, NominalDemand
from drake_wmr.systems.trajectories import ReferenceTrajectory, reference_kernel
from drake_wmr.systems.validation import require, require_positive


@dataclasses.dataclass
class TrajectoryGovernor:
    """The scenario part ``trajectory_governor`` (module docstring): off by default."""

    # Slow the reference so its nominal demand stays within the limits.
    enabled: bool = False
    # The share of the torque limit and of the friction circle ṡ aims at.
    margin: float = 0.8
    # The largest rise of ṡ per second while it recovers [1/s].
    recovery: float = 0.5

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Raise ConfigError naming the field, value and rule of a bad field."""
        require(
            isinstance(self.enabled, bool), "enabled", self.enabled, "be true or false"
        )
        require(0.0 < self.margin <= 1.0, "margin", self.margin, "be in (0, 1]")
        require_positive("recovery", self.recovery)


@dataclasses.dataclass
class GovernedTrajectory(KernelConfig):
    """A reference shape run by the governor: a shape like the others.

    Args:
        shape: the reference shape (any with a kernel or ``evaluate``).
        governor: the :class:`TrajectoryGovernor` settings.
        demand: ``NominalDemand`` arguments (M0, B_inverse, wheel_radius,
            mass, gravity, friction, torque_limit; 0: no torque limit).
        control_period: h, the period ṡ is chosen at [s].
    """

    shape: object
    governor: TrajectoryGovernor
    demand: tuple
    control_period: float

    def validate(self) -> None:
        """Raise ConfigError naming the field, value and rule of a bad field."""
        self.governor.validate()
        require_positive("control_period", self.control_period)

    def build_kernel(self) -> GovernedReference:
        """The governed kernel of the shape's own."""
        return GovernedReference(
            reference_kernel(self.shape),
            NominalDemand(*self.demand),
            self.control_period,
            self.governor.margin,
            self.governor.recovery,
        )

    def evaluate(self, t: float):
        """(q_r, V_r, V̇_r) of the governed reference at t [s].

        Args:
            t: time [s].
        """
        return self.kernel().evaluate(t)

    def make_system(self) -> ReferenceTrajectory:
        """A :class:`ReferenceTrajectory` of this governed reference."""
        return ReferenceTrajectory(self)


__all__ = ["GovernedTrajectory", "TrajectoryGovernor"]
