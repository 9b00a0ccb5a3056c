# cython: infer_types=True
"""Computed-torque PD on the velocity error (not in the paper).

``τ̄ = M̄0 (V̇_d + K_d (V_d − V)) + C̄0 V``: the nominal model inverted
along the command, with a proportional term on ė = V_d − V. No switching
term: the baseline that shows what the sliding modes add.
"""

import cython
from cython.cimports.drake_wmr.systems.kernels.sliding_mode import SlidingModeKernel

COMPILED = cython.compiled


class ComputedTorqueKernel(SlidingModeKernel):
    """The computed-torque PD sample (state ``[τ̄, e, ė, s]``; s is ė here).

    The integrated error e is kept and logged as for the other controllers
    (it does not enter the law); there is no sliding surface, so the logged
    s is the law's error ė.

    Args:
        model: the nominal dynamics.
        gains: the entry (``K_d``, ``anti_windup``, ``initial_e``).
        control_period: the sample period h [s].
    """

    def __init__(self, model, gains, control_period):
        super().__init__(model, gains, control_period)
        self.K_d0, self.K_d1 = (float(x) for x in gains.K_d)

    def control(self, e, e_dot, V_d_dot, V):
        """``(ė0, ė1, F, M)``: the PD law at (e, ė).

        Args:
            e: integrated velocity error, pair [m, rad] (unused by the law).
            e_dot: ė = V_d − V, pair [m/s, rad/s].
            V_d_dot: V̇_d, pair [m/s², rad/s²].
            V: measured velocity, pair [m/s, rad/s].
        """
        f, m = self.nominal.force(
            (V_d_dot[0] + self.K_d0 * e_dot[0], V_d_dot[1] + self.K_d1 * e_dot[1]), V
        )
        return e_dot[0], e_dot[1], f, m


__all__ = ["ComputedTorqueKernel"]
