"""Super-twisting sliding mode (Levant's second-order algorithm) on the SMC surface.

A baseline a researcher picks instead of a learner: a continuous control that
still rejects a bounded-rate disturbance exactly, without the chattering of
sgn(s). Per channel [v, w], on the linear surface of the SMC baseline,

    s = ė + l e,   e = ∫ (V_d − V) dt,   ė = V_d − V,

    τ̄ = M̄0 (V̇_d + l ė) + C̄0 V + k1 |s|^(1/2) sgn(s) + ν,   ν̇ = k2 sgn(s).

With the nominal model M̄0 V̇ + C̄0 V + f = τ̄ this gives, per channel (M̄0 of
this robot is diagonal), ``m ṡ = −k1 |s|^(1/2) sgn(s) − ν + f``: the
super-twisting algorithm (A. Levant, "Sliding order and sliding accuracy in
sliding mode control", Int. J. Control 58(6), 1993). With z = ν − f it reads
``m ṡ = −k1 |s|^(1/2) sgn(s) − z``, ``ż = k2 sgn(s) − ḟ``; s and ṡ reach zero
in finite time for any f with ``|ḟ| ≤ L`` when ``k2 > L`` and k1 is large
enough. Divided by the channel's inertia m this is the algorithm in its
textbook form, with gains k1/m, k2/m and rate bound L/m; the choice
``k1/m = 1.5 √(L/m)``, ``k2/m = 1.1 L/m`` (J. A. Moreno and M. Osorio, "Strict
Lyapunov functions for the super-twisting algorithm", IEEE TAC 57(4), 2012,
and Levant's own example) gives ``k1 = 1.5 √(L m)``, ``k2 = 1.1 L``. The
defaults take L = 20 N/s and 10 N m/s (the `field` scenario's disturbance
changes at up to 6.3 N/s and 1.6 N m/s; the rest is margin for the model
error) with this robot's m = 10.5 kg and 5.03 kg m²: k1 = [22, 11],
k2 = [22, 11]. Once s = 0, e decays as e^(−l t) like
SMC's. ν then equals f: the integral term *is* an estimate of the lumped
uncertainty, which BEL-TSMC's MO is meant to be.

Digital implementation, as the other controllers (:mod:`sliding_mode`): at the
sample t_k, e and ν first integrate over the last period by forward Euler
with the held ė and sgn(s) (both skipped while the applied torque was
saturated, with ``anti_windup``), then ė, s and τ̄ are computed from the
sampled inputs. The sample is :class:`SuperTwistingKernel`'s (the loop's
kernel, :mod:`drake_wmr.systems.kernels.super_twisting`); the fused loop runs it
and
:class:`~drake_wmr.systems.kernel_controller.KernelController` runs the same
kernel as a LeafSystem for the modular diagram.
"""

import dataclasses
from dataclasses import field

from drake_wmr.systems.kernels import super_twisting as _kernel
from drake_wmr.systems.sliding_mode import (
    NominalDynamics,
    _require_bool,
    _require_positive_pair,
)
from drake_wmr.systems.validation import require_vector


@dataclasses.dataclass
class SuperTwistingGains:
    """Gains of the super-twisting controller (diagonal entries [v, w])."""

    # Surface slope l of s = ė + l e, 1/s.
    l: list[float] = field(default_factory=lambda: [5.0, 5.0])  # noqa: E741
    # Gain k1 of k1 |s|^(1/2) sgn(s), N/(m/s)^(1/2) and N m/(rad/s)^(1/2)
    # (1.5 sqrt(L m), module docstring).
    k1: list[float] = field(default_factory=lambda: [22.0, 11.0])
    # Gain k2 of ν̇ = k2 sgn(s), N/s and N m/s (1.1 L, above the rate bound L
    # of f).
    k2: list[float] = field(default_factory=lambda: [22.0, 11.0])
    # Conditional integration of e and ν while the applied torque is
    # saturated (needs the `saturated` input connected).
    anti_windup: bool = False
    # Integrated velocity error e at t = 0, [m, rad].
    initial_e: list[float] = field(default_factory=lambda: [0.0, 0.0])

    def __post_init__(self):
        self.validate()

    def validate(self):
        _require_positive_pair("l", self.l)
        _require_positive_pair("k1", self.k1)
        _require_positive_pair("k2", self.k2)
        _require_bool("anti_windup", self.anti_windup)
        require_vector("initial_e", self.initial_e, 2)


#: The kernel (compiled from the same source where built).
SuperTwistingKernel = _kernel.SuperTwistingKernel


def super_twisting_sample(
    x, V_d, V_d_dot, V, saturated, model: NominalDynamics, gains, h
) -> list[float]:
    """One sample of the super-twisting controller; returns the new state.

    (:class:`~drake_wmr.systems.kernels.super_twisting.SuperTwistingKernel`'s
    sample.)

    Args:
        x: the state before the sample, ``[τ̄ (2), e (2), ė (2), s (2), ν (2)]``.
        V_d: desired velocity now, pair [m/s, rad/s].
        V_d_dot: its derivative now, pair [m/s², rad/s²].
        V: measured velocity now, pair [m/s, rad/s].
        saturated: whether the torque held over the last period was limited.
        model: the :class:`~drake_wmr.systems.sliding_mode.NominalDynamics`.
        gains: :class:`SuperTwistingGains`.
        h: the sample period [s].

    Returns:
        The state after the sample, the same layout.
    """
    kernel = SuperTwistingKernel(model, gains, h)
    return kernel.step(x, V_d, V_d_dot, V, saturated, (0.0, 0.0))[0]


__all__ = [
    "SuperTwistingGains",
    "SuperTwistingKernel",
    "super_twisting_sample",
]
