# cython: infer_types=True
"""The super-twisting sample (STA; not in the paper).

``s = ė + l e``; ``τ̄ = M̄0 (V̇_d + l ė) + C̄0 V + k1 |s|^(1/2) sgn(s) + ν`` with
``ν̇ = k2 sgn(s)`` integrated by forward Euler, per channel
(:mod:`drake_wmr.systems.super_twisting` documents it).
"""

import cython
from cython.cimports.drake_wmr.systems.kernels.controller import ControllerKernel
from cython.cimports.drake_wmr.systems.kernels.sliding_mode import (
    NominalModel,
    write_logged,
    write_state,
)
from cython.cimports.libc.math import fabs, sqrt

COMPILED = cython.compiled


def sign(x):
    """sgn(x): 1, −1, or 0 at exactly 0.

    Args:
        x: the value.
    """
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


class SuperTwistingKernel(ControllerKernel):
    """The super-twisting sample: state ``[τ̄ (2), e (2), ė (2), s (2), ν (2)]``.

    ν, the integral term, is the controller's estimate of the lumped
    uncertainty f once s = 0 (in the state, not logged: ``mo`` and ``ec``
    are BEL's).

    Args:
        model: the nominal dynamics.
        gains: :class:`~drake_wmr.systems.super_twisting.SuperTwistingGains`.
        control_period: the sample period h [s].
    """

    def __init__(self, model, gains, control_period):
        super().__init__(10, float(control_period))
        self.nominal = NominalModel(model)
        self.model = model
        self.gains = gains
        self.l0, self.l1 = (float(x) for x in gains.l)
        self.k1_0, self.k1_1 = (float(x) for x in gains.k1)
        self.k2_0, self.k2_1 = (float(x) for x in gains.k2)
        self.anti_windup = bool(gains.anti_windup)
        self.initial_e0, self.initial_e1 = (float(x) for x in gains.initial_e)

    def initial_state(self) -> list[float]:
        """τ̄ = 0, e = ``initial_e``, ė = s = ν = 0."""
        return [0.0, 0.0, self.initial_e0, self.initial_e1, 0.0, 0.0, 0.0, 0.0,
                0.0, 0.0]  # fmt: skip

    def sample(self, x, u, xn, y):
        """One sample (see ``ControllerKernel.sample``): e and ν, then ė, s, τ̄.

        Args:
            x: the state before the sample, ``[τ̄, e, ė, s, ν]``.
            u: the inputs.
            xn: where the state after the sample goes.
            y: where the logged values go.
        """
        h = self.period
        e0 = x[2]
        e1 = x[3]
        nu0 = x[8]
        nu1 = x[9]
        if not (u[6] > 0.5 and self.anti_windup):
            e0 += h * x[4]
            e1 += h * x[5]
            nu0 += h * self.k2_0 * sign(x[6])
            nu1 += h * self.k2_1 * sign(x[7])
        l0 = self.l0
        l1 = self.l1
        d0 = u[0] - u[4]
        d1 = u[1] - u[5]
        s0 = d0 + l0 * e0
        s1 = d1 + l1 * e1
        f, m = self.nominal.force((u[2] + l0 * d0, u[3] + l1 * d1), (u[4], u[5]))
        f += self.k1_0 * sqrt(fabs(s0)) * sign(s0) + nu0
        m += self.k1_1 * sqrt(fabs(s1)) * sign(s1) + nu1
        write_state(xn, f, m, e0, e1, d0, d1, s0, s1)
        xn[8] = nu0
        xn[9] = nu1
        write_logged(y, x, 0.0, 0.0, 0.0, 0.0)


__all__ = ["SuperTwistingKernel", "sign"]
