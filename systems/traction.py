"""Traction control: lower a slipping wheel's torque limit, as a car's does.

A wheel slips when its rim speed r ω is not the ground speed of its contact
point. What the robot senses of that, per wheel i ∈ {R, L}, at sample k:

* the **rim speed** ``ρ_i = r ω_i`` from the wheel joint (what an encoder
  measures; with ``encoders`` configured, their quantised reading);
* the **ground speed** ``g_i = v ± R w`` from the chassis velocity [v, w] the
  controllers read (the plant's V, the encoders' odometry, or later an
  estimator fusing a gyro: whatever feeds the controllers feeds this);
* the **rim acceleration** over a window of N samples,
  ``a_i = (ρ_i(k) − ρ_i(k−N)) / (N h)``. A wheel that rolls moves with the
  chassis, whose acceleration the floor's friction bounds: ``|v̇| ≤ μ g``,
  and ``R |ẇ| ≤ μ m g R² / I`` (1.23 μ m/s² for this robot), so a rim
  accelerating faster than ``μ̂ g`` (μ̂ the friction the controllers are
  told) is a wheel spinning up, whatever the controllers think the floor is.

The wheel is **slipping** at sample k when

    |ρ_i − g_i| > slip_speed     or     |a_i| > acceleration_margin · μ̂ g.

Its torque limit is ``k_i · τ_lim`` (τ_lim the traction-aware limit of
:class:`~drake_wmr.systems.actuation.TorqueLimitConfig`), with the factor

    slipping:      k_i ← max(floor, drop · k_i),   hold_i ← hold_time / h
    else, hold_i > 0:   hold_i ← hold_i − 1        (k_i kept)
    else:          k_i ← min(1, k_i + recovery_rate · h)

so the torque is cut within a sample or two of the slip (by ``drop`` per
sample, to at most ``floor``), held while the wheel regrips, and restored
linearly (from the floor to 1 in ``(1 − floor) / recovery_rate`` s). The
torque map then limits the wheels to their own limits
(:func:`~drake_wmr.systems.kernels.actuation.saturate_each`; in scale mode
one factor for both, which keeps the direction of τ̄).

**Friction estimate.** At a slip onset (a wheel slipping after its hold ran
out, so at a torque not yet cut) with τ_i the torque it was given since the
last sample,

    μ̂ ← min(μ̂, |τ_i| / (m̂ g r / 2)),   μ̂(0) = the μ̂ told,

the friction that torque uses under half the nominal weight. It is the
floor's only as far as the wheel's load is half the nominal weight: a
heavier robot reads high, a wheel unloaded by the chassis rocking or the
turn reads low. It is reported (``metadata["friction_estimate"]``, the run's
last value), not fed back.

Nothing of this needs the true floor: the detector sees the slip itself, so
it works when the controllers are told a floor of μ̂ = 1 on one of 0.5.
What it cannot see: with ``encoders`` the controllers' V is the wheels' own
odometry, so ``ρ_i − g_i`` is zero by construction and only the acceleration
test acts (a wheel spinning up slower than μ̂ g is not caught until a gyro or
an estimator gives an independent [v, w]).

Timing: the factors computed at sample k (from the readings of k) limit the
torque from sample k + 1 on, as the held τ̄ does; both loops run the one
kernel, :class:`~drake_wmr.systems.kernels.traction.TractionControlKernel`.
"""

import dataclasses

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_wmr.systems.kernels import traction as _traction
from drake_wmr.systems.validation import (
    require,
    require_in_open_interval,
    require_nonnegative,
    require_positive,
)

#: g [m/s²], as the traction-aware limit uses it.
GRAVITY = 9.81
#: The longest acceleration window [samples].
MAX_WINDOW = 1000


@dataclasses.dataclass
class TractionControlConfig:
    """Traction control's parameters (module docstring for the equations)."""

    # Whether it runs. Off by default, so scenarios written before it run as
    # they did; needs a torque limit (it lowers it).
    enabled: bool = False
    # |rim speed − ground speed| above which a wheel slips [m/s]; above the
    # noise of the chassis speed read (a 4096-count encoder differenced at
    # 1 kHz: 0.022 m/s per wheel).
    slip_speed: float = 0.1
    # A rim accelerating faster than this times μ̂ g slips [-].
    acceleration_margin: float = 1.0
    # Samples the rim acceleration is taken over (a 4096-count encoder's one
    # count, 0.077 m/s at 1 kHz, is 3.8 m/s² over 20).
    window: int = 20
    # Factor on a slipping wheel's limit at each slipping sample, in (0, 1).
    drop: float = 0.8
    # The lowest share of the limit a wheel is cut to, in (0, 1].
    floor: float = 0.3
    # Time the cut limit is held after the wheel stops slipping [s].
    hold_time: float = 0.1
    # Rate the share recovers at after the hold [1/s].
    recovery_rate: float = 1.0

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            isinstance(self.enabled, bool),
            "enabled",
            self.enabled,
            "be true or false",
        )
        require_positive("slip_speed", self.slip_speed)
        require(
            self.slip_speed <= 5.0,
            "slip_speed",
            self.slip_speed,
            "be at most 5 m/s (a wheel spinning that fast over the floor has "
            "long lost traction)",
        )
        require_positive("acceleration_margin", self.acceleration_margin)
        require(
            isinstance(self.window, int)
            and not isinstance(self.window, bool)
            and 1 <= self.window <= MAX_WINDOW,
            "window",
            self.window,
            f"be a whole number of samples in [1, {MAX_WINDOW}]",
        )
        require_in_open_interval("drop", self.drop, 0.0, 1.0)
        require(
            0.0 < self.floor <= 1.0,
            "floor",
            self.floor,
            "be in (0, 1] (a share of the torque limit)",
        )
        require_nonnegative("hold_time", self.hold_time)
        require_positive("recovery_rate", self.recovery_rate)

    def kernel(
        self,
        control_period: float,
        half_axle: float,
        friction: float,
        traction_per_friction: float,
    ):
        """The kernel of these parameters.

        Args:
            control_period: the sample period h [s].
            half_axle: R of the nominal model [m].
            friction: μ̂, the floor's friction the controllers are told [-].
            traction_per_friction: m̂ g r / 2 of the nominal model [N m].
        """
        self.validate()
        require_positive("control_period", control_period)
        require_positive("friction", friction)
        require_positive("traction_per_friction", traction_per_friction)
        return _traction.TractionControlKernel(
            control_period,
            half_axle,
            self.slip_speed,
            self.acceleration_margin * friction * GRAVITY,
            self.window,
            self.drop,
            self.floor,
            float(round(self.hold_time / control_period)),
            self.recovery_rate * control_period,
            friction,
            traction_per_friction,
        )


class RimSpeed(LeafSystem):
    """The wheels' rim speeds ``r ω = slip + (v ± R w)`` (stateless).

    Input ports:
        V (2): a chassis velocity [v, w] [m/s, rad/s]: the plant's (with
            ``wheel_slip``: the joint rates times r) or the encoders'
            odometry (without: their per-wheel reading).
        wheel_slip (2, only with ``with_slip``): [right, left] [m/s].
    Output ports:
        rim_speed (2): [r ω_R, r ω_L] [m/s].

    Args:
        half_axle: R [m].
        with_slip: whether there is a ``wheel_slip`` input.
    """

    def __init__(self, half_axle: float, with_slip: bool):
        super().__init__()
        R = float(half_axle)
        V = self.DeclareVectorInputPort("V", 2)
        slip = self.DeclareVectorInputPort("wheel_slip", 2) if with_slip else None

        def calc(context, output):
            v, w = V.Eval(context).tolist()
            s = (0.0, 0.0) if slip is None else slip.Eval(context).tolist()
            output.get_mutable_value()[:] = _traction.rim_speeds(v, w, s[0], s[1], R)

        self.DeclareVectorOutputPort("rim_speed", 2, calc)


class TractionControl(LeafSystem):
    """Traction control as a digital system (module docstring).

    Input ports:
        rim_speed (2): [r ω_R, r ω_L] as measured [m/s].
        V (2): the chassis velocity the controllers read [m/s, rad/s].
        wheel_torque (2): the wheel torques applied [N m] (for μ̂).
    Output ports:
        wheel_limit_factor (2): [k_R, k_L], each wheel's share of the torque
            limit (held between samples).
        friction_estimate (1): μ̂ from the slip onsets (module docstring).
    State: one discrete group, the kernel's (``5 + 2 window`` doubles),
    updated every ``control_period`` from t = 0.

    Args:
        kernel: a :class:`~drake_wmr.systems.kernels.traction.TractionControlKernel`
            (``TractionControlConfig.kernel(...)``).
        initial_rim_speed: [r ω_R, r ω_L] at t = 0 [m/s].
    """

    def __init__(self, kernel, initial_rim_speed):
        super().__init__()
        self._kernel = kernel
        rim = self.DeclareVectorInputPort("rim_speed", 2)
        V = self.DeclareVectorInputPort("V", 2)
        torque = self.DeclareVectorInputPort("wheel_torque", 2)
        state = self.DeclareDiscreteState(
            BasicVector(kernel.initial_state(*initial_rim_speed))
        )
        size = kernel.size

        def update(context, discrete_state):
            held = np.array(context.get_discrete_state_vector().get_value())
            out = np.zeros(size)
            rim_R, rim_L = rim.Eval(context).tolist()
            v, w = V.Eval(context).tolist()
            tau_R, tau_L = torque.Eval(context).tolist()
            kernel.sample(held, 0, rim_R, rim_L, v, w, tau_R, tau_L, out, 0)
            discrete_state.get_mutable_value()[:] = out

        self.DeclarePeriodicDiscreteUpdateEvent(kernel.h, 0.0, update)

        def factors(context, output):
            x = context.get_discrete_state_vector().get_value()
            output.get_mutable_value()[:] = x[0:2]

        self.DeclareVectorOutputPort(
            "wheel_limit_factor",
            2,
            factors,
            prerequisites_of_calc={self.discrete_state_ticket(state)},
        )

        def friction(context, output):
            output.get_mutable_value()[0] = context.get_discrete_state_vector()[4]

        self.DeclareVectorOutputPort(
            "friction_estimate",
            1,
            friction,
            prerequisites_of_calc={self.discrete_state_ticket(state)},
        )

    def kernel(self):
        """The kernel this system runs (the fused loop runs it too)."""
        return self._kernel


__all__ = ["RimSpeed", "TractionControl", "TractionControlConfig"]
