"""Nonsingular fast terminal sliding mode (Yang and Yang, 2011) for the two channels.

A baseline a researcher would pick instead of the paper's TSMC: its surface
has no negative power of e (no singular term to floor or cap) and a linear
term that makes convergence fast far from the origin. Per channel [v, w], on
the integrated velocity error e (NOTES item 3) and ė = V_d − V,

    s = e + k1 |e|^γ1 sgn(e) + k2 |ė|^γ2 sgn(ė),   1 < γ2 < 2,  γ1 > γ2

(L. Yang and J. Yang, "Nonsingular fast terminal sliding-mode control for
nonlinear dynamical systems", Int. J. Robust Nonlinear Control 21(16), 2011).
With the nominal model M̄0 V̇ + C̄0 V + f = τ̄, the control

    τ̄ = M̄0 (V̇_d + |ė|^(2−γ2) sgn(ė) (1 + k1 γ1 |e|^(γ1−1)) / (k2 γ2) + K_p s)
         + C̄0 V + ρ sgn(s)

gives ṡ = k2 γ2 |ė|^(γ2−1) M̄0⁻¹ (f − ρ sgn(s) − M̄0 K_p s) per channel (M̄0 is
diagonal here): s reaches zero in finite time when ρ exceeds |f| (ė = 0 with
s ≠ 0 is not an attractor: there ë has the sign that moves ė away), and on
s = 0 the error reaches zero in finite time, faster than on eq. (18) while
|e| is large (the k1 |e|^γ1 term). Both powers are positive (γ1 − 1 > 0,
2 − γ2 > 0): nothing is singular at e = 0 or ė = 0.

The defaults take γ2 = 5/3 and k2 = 5^(−5/3) so that near e = 0 the surface
slides like the paper's TSMC (ė ≈ −5 e^(3/5), its l = 5, α/β = 3/5), γ1 = 2,
k1 = 1. The law is a sliding-mode kernel's ``control``
(:class:`~drake_wmr.systems.kernels.fast_terminal.FastTerminalKernel`), so the
digital controller and its sample are those of
:mod:`drake_wmr.systems.sliding_mode`.
"""

import dataclasses
from dataclasses import field

from drake_wmr.systems.kernels import fast_terminal as _kernel
from drake_wmr.systems.sliding_mode import (
    NominalDynamics,
    _require_bool,
    _require_positive_pair,
    _SlidingModeSystem,
    nominal_dynamics,
)
from drake_wmr.systems.validation import require, require_positive, require_vector


@dataclasses.dataclass
class FastTerminalGains:
    """Gains of the nonsingular fast terminal sliding mode (entries [v, w])."""

    # Gain of the fast term k1 |e|^γ1 (> 0), 1/m^(γ1 − 1) and 1/rad^(γ1 − 1).
    k1: list[float] = field(default_factory=lambda: [1.0, 1.0])
    # Gain of the terminal term k2 |ė|^γ2 (> 0); 5^(-5/3) slides like TSMC.
    k2: list[float] = field(default_factory=lambda: [5.0 ** (-5.0 / 3.0)] * 2)
    # Power of the fast term, > γ2.
    gamma1: float = 2.0
    # Power of the terminal term, in (1, 2).
    gamma2: float = 5.0 / 3.0
    # Reaching gain K_p on s (> 0), 1/s.
    K_p: list[float] = field(default_factory=lambda: [4.0, 4.0])
    # Switching gain ρ of ρ sgn(s), N and N m (above |f|).
    rho: list[float] = field(default_factory=lambda: [60.0, 60.0])
    # Conditional integration of e while the applied torque is saturated.
    anti_windup: bool = False
    # Integrated velocity error e at t = 0, [m, rad].
    initial_e: list[float] = field(default_factory=lambda: [0.0, 0.0])

    def __post_init__(self):
        self.validate()

    def validate(self):
        _require_positive_pair("k1", self.k1)
        _require_positive_pair("k2", self.k2)
        _require_positive_pair("K_p", self.K_p)
        _require_positive_pair("rho", self.rho)
        require_positive("gamma2", self.gamma2)
        require(1.0 < self.gamma2 < 2.0, "gamma2", self.gamma2, "be in (1, 2)")
        require_positive("gamma1", self.gamma1)
        require(
            self.gamma1 > self.gamma2,
            "gamma1",
            self.gamma1,
            f"be greater than gamma2 = {self.gamma2}",
        )
        _require_bool("anti_windup", self.anti_windup)
        require_vector("initial_e", self.initial_e, 2)


def fast_terminal_surface(e, e_dot, gains: FastTerminalGains):
    """``s = e + k1 |e|^γ1 sgn(e) + k2 |ė|^γ2 sgn(ė)``, per channel.

    Args:
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        gains: :class:`FastTerminalGains`.

    Returns:
        s, pair [m, rad].
    """
    return _kernel.fast_terminal_surface(
        e, e_dot, gains.k1, gains.k2, gains.gamma1, gains.gamma2
    )


def fast_terminal_control(e, e_dot, V_d_dot, V, model: NominalDynamics, gains):
    """The NFTSM law of the module docstring: ``(s, τ̄)``.

    (:class:`~drake_wmr.systems.kernels.fast_terminal.FastTerminalKernel`'s
    ``control``.)

    Args:
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        V_d_dot: V̇_d, pair [m/s², rad/s²].
        V: measured velocity, pair [m/s, rad/s].
        model: the :class:`~drake_wmr.systems.sliding_mode.NominalDynamics`.
        gains: :class:`FastTerminalGains`.

    Returns:
        ``(s, τ̄)``: s in [m, rad], τ̄ in [N, N m].
    """
    kernel = _kernel.FastTerminalKernel(model, gains, 1.0)
    s0, s1, f, m = kernel.control(e, e_dot, V_d_dot, V)
    return (s0, s1), (f, m)


class FastTerminalController(_SlidingModeSystem):
    """The NFTSM as a digital controller (the ports of the sliding-mode ones).

    Input ports: V_d, V_d_dot, V (2 each), saturated (1, read with
    ``anti_windup``). Output ports (held): tau_bar, s, e, e_dot, logged.
    State: ``[τ̄, e, ė, s]``. Its ``kernel()`` is a
    :class:`~drake_wmr.systems.kernels.fast_terminal.FastTerminalKernel`.

    Args:
        M0: nominal inertia M̄0, 2x2 [kg, kg m²].
        gains: :class:`FastTerminalGains`.
        control_period: sample period h [s].
    """

    def __init__(self, M0, gains: FastTerminalGains, *, control_period=1e-3):
        gains.validate()
        super().__init__(
            nominal_dynamics(M0), gains, control_period, _kernel.FastTerminalKernel
        )


__all__ = [
    "FastTerminalController",
    "FastTerminalGains",
    "fast_terminal_control",
    "fast_terminal_surface",
]
