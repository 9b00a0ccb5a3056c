# cython: infer_types=True
"""The chassis disturbance τ̄_d(t) = [F_d, M_d]: each profile's law once.

:mod:`drake_wmr.systems.disturbances` documents the profiles (its config
dataclasses build these kernels and delegate ``force`` to them). Every kernel
has ``force(t) -> (F_d, M_d)``, callable from C (the fused loop) and from
Python (the profiles, :class:`~drake_wmr.systems.disturbances.DisturbanceSource`
and :class:`~drake_wmr.systems.disturbances.ChassisDisturbance`).
:class:`PythonDisturbance` runs a profile of your own, written in Python,
through the same interface.
"""

import cython
from cython.cimports.libc.math import sin

COMPILED = cython.compiled

TWO_PI = cython.declare(cython.double, 2.0 * 3.141592653589793)


class DisturbanceKernel:
    """τ̄_d = 0 (``NoDisturbance``), and the interface of every profile."""

    def force(self, t):
        """τ̄_d(t) = (F_d, M_d) [N, N m].

        Args:
            t: time [s].
        """
        return 0.0, 0.0


class StepForce(DisturbanceKernel):
    """τ̄_d = magnitude for t ≥ ``start_time``, 0 before (−∞: a constant).

    Args:
        magnitude: [F_d N, M_d N m].
        start_time: time of the step [s].
    """

    def __init__(self, magnitude, start_time):
        self.F = float(magnitude[0])
        self.M = float(magnitude[1])
        self.start_time = float(start_time)

    def force(self, t):
        """τ̄_d(t) = (F_d, M_d) [N, N m].

        Args:
            t: time [s].
        """
        if t < self.start_time:
            return 0.0, 0.0
        gain = self.gain(t)
        return self.F * gain, self.M * gain

    def gain(self, t):
        """The factor of the magnitude once on: 1 (exact: F · 1 is F).

        Args:
            t: time [s] (≥ ``start_time``).
        """
        return 1.0


class SinusoidForce(StepForce):
    """τ̄_d = magnitude · sin(2π frequency t + phase) for t ≥ ``start_time``, 0 before.

    Args:
        magnitude: amplitude [F_d N, M_d N m].
        frequency: frequency [Hz].
        start_time: onset [s] (the phase is that of t).
        phase: phase at t = 0 [rad].
    """

    def __init__(self, magnitude, frequency, start_time, phase=0.0):
        super().__init__(magnitude, start_time)
        self.frequency = float(frequency)
        self.phase = float(phase)

    def gain(self, t):
        """sin(2π frequency t + phase), the phase of t.

        Args:
            t: time [s] (≥ ``start_time``).
        """
        return sin(TWO_PI * self.frequency * t + self.phase)


class PythonDisturbance(DisturbanceKernel):
    """A profile written in Python (any ``force(t)`` giving two floats), as a kernel.

    Args:
        disturbance: the profile (kept as ``disturbance``).
    """

    def __init__(self, disturbance):
        self.disturbance = disturbance

    def force(self, t):
        """The profile's ``force(t)`` as (F_d, M_d) [N, N m].

        Args:
            t: time [s].
        """
        F, M = self.disturbance.force(t)
        return float(F), float(M)


__all__ = ["DisturbanceKernel", "PythonDisturbance", "SinusoidForce", "StepForce"]
