# cython: infer_types=True
"""The nonsingular fast terminal sliding-mode sample (NFTSM; not in the paper).

``s = e + k1 |e|^γ1 sgn(e) + k2 |ė|^γ2 sgn(ė)`` and
``τ̄ = M̄0 (V̇_d + ė^(2−γ2) (1 + k1 γ1 |e|^(γ1−1)) / (k2 γ2) + K_p s) + C̄0 V
+ ρ sgn(s)``, per channel (:mod:`drake_wmr.systems.fast_terminal` derives it).
"""

import cython
from cython.cimports.drake_wmr.systems.kernels.sliding_mode import (
    SlidingModeKernel,
    odd_power,
    sign_switching,
)
from cython.cimports.libc.math import fabs, pow

COMPILED = cython.compiled


def fast_terminal_surface(e, e_dot, k1, k2, gamma1, gamma2):
    """``s = e + k1 |e|^γ1 sgn(e) + k2 |ė|^γ2 sgn(ė)``, per channel.

    Args:
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        k1: gain of the fast term k1 |e|^γ1 (> 0), pair.
        k2: gain of the terminal term k2 |ė|^γ2 (> 0), pair.
        gamma1: power γ1 of the fast term (> γ2).
        gamma2: power γ2 of the terminal term, in (1, 2).

    Returns:
        s, pair [m, rad].
    """
    return (
        e[0]
        + k1[0] * odd_power(e[0], gamma1, 1.0)
        + k2[0] * odd_power(e_dot[0], gamma2, 1.0),
        e[1]
        + k1[1] * odd_power(e[1], gamma1, 1.0)
        + k2[1] * odd_power(e_dot[1], gamma2, 1.0),
    )


class FastTerminalKernel(SlidingModeKernel):
    """The NFTSM sample (state ``[τ̄, e, ė, s]``, as :class:`SlidingModeKernel`).

    Args:
        model: the nominal dynamics.
        gains: :class:`~drake_wmr.systems.fast_terminal.FastTerminalGains`.
        control_period: the sample period h [s].
    """

    def __init__(self, model, gains, control_period):
        super().__init__(model, gains, control_period)
        self.k1_0, self.k1_1 = (float(x) for x in gains.k1)
        self.k2_0, self.k2_1 = (float(x) for x in gains.k2)
        self.gamma1 = float(gains.gamma1)
        self.gamma2 = float(gains.gamma2)
        self.K_p0, self.K_p1 = (float(x) for x in gains.K_p)
        self.rho0, self.rho1 = (float(x) for x in gains.rho)

    def control(self, e, e_dot, V_d_dot, V):
        """The NFTSM law (module docstring): ``(s0, s1, F, M)``.

        Args:
            e: integrated velocity error, pair [m, rad].
            e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
            V_d_dot: V̇_d, pair [m/s², rad/s²].
            V: measured velocity, pair [m/s, rad/s].

        Returns:
            ``(s0, s1, F, M)``: s [m, rad] and τ̄ = [F, M] [N, N m].
        """
        k1 = (self.k1_0, self.k1_1)
        k2 = (self.k2_0, self.k2_1)
        g1 = self.gamma1
        g2 = self.gamma2
        s = fast_terminal_surface(e, e_dot, k1, k2, g1, g2)
        a0 = (
            V_d_dot[0]
            + odd_power(e_dot[0], 2.0 - g2, 1.0)
            * (1.0 + k1[0] * g1 * pow(fabs(e[0]), g1 - 1.0))
            / (k2[0] * g2)
            + self.K_p0 * s[0]
        )
        a1 = (
            V_d_dot[1]
            + odd_power(e_dot[1], 2.0 - g2, 1.0)
            * (1.0 + k1[1] * g1 * pow(fabs(e[1]), g1 - 1.0))
            / (k2[1] * g2)
            + self.K_p1 * s[1]
        )
        f, m = self.nominal.force((a0, a1), V)
        f_s, m_s = sign_switching(s, (self.rho0, self.rho1))
        return s[0], s[1], f + f_s, m + m_s


__all__ = ["FastTerminalKernel", "fast_terminal_surface"]
