# cython: infer_types=True
"""Traction control: detect a slipping wheel from what the robot senses, and
lower that wheel's torque limit while it slips.

:mod:`drake_wmr.systems.traction` documents the equations and the
parameters; :class:`TractionControlKernel` is the per-sample law that its
LeafSystem and the fused loop both call.
"""

import cython
from cython.cimports.libc.math import fabs

COMPILED = cython.compiled


def rim_speeds(v, w, slip_R, slip_L, R):
    """The rim speeds ``(r ω_R, r ω_L)`` from a velocity and the wheel slips.

    ``r ω = slip + (v ± R w)``: from the plant's V and ``wheel_slip`` it is
    the wheel joint's rate times r (what an encoder measures, unquantised);
    from the encoders' [v, w] with zero slip it is their per-wheel reading.

    Args:
        v, w: a chassis velocity [m/s, rad/s].
        slip_R, slip_L: the wheel slips on top of it [m/s].
        R: the half axle [m].
    """
    Rw = R * w
    return slip_R + (v + Rw), slip_L + (v - Rw)


class TractionControlKernel:
    """Per-wheel slip detection and limit factors k_R, k_L in [floor, 1].

    State (5 + 2 N): ``[k_R, k_L, hold_R, hold_L, μ̂, rim_R(k−N) …
    rim_R(k−1), rim_L(k−N) … rim_L(k−1)]``: the limit factors, the samples
    each wheel still holds its factor before recovering, the friction
    estimated from the slip onsets, and the last N rim speeds of each wheel,
    oldest first.

    Args:
        h: the sample period [s].
        half_axle: R of the nominal model [m] (the ground speed of wheel
            R/L is v ± R w).
        slip_speed: |rim − ground| above which a wheel slips [m/s].
        max_acceleration: |rim acceleration| over the window above which a
            wheel slips [m/s²].
        window: N, the samples the acceleration is taken over.
        drop: the factor k is multiplied by at each slipping sample.
        floor: the lowest k.
        hold: samples k is held after the wheel stops slipping.
        recovery: the increase of k per sample after the hold.
        friction: μ̂, the floor's friction the controllers are told (the
            estimate's start) [-].
        traction_per_friction: m̂ g r / 2, a wheel's traction per unit of
            friction under half the nominal weight [N m].
    """

    def __init__(self, h, half_axle, slip_speed, max_acceleration, window, drop,
                 floor, hold, recovery, friction, traction_per_friction):  # fmt: skip
        self.h = float(h)
        self.half_axle = float(half_axle)
        self.slip_speed = float(slip_speed)
        self.max_acceleration = float(max_acceleration)
        self.window = int(window)
        self.drop = float(drop)
        self.floor = float(floor)
        self.hold = float(hold)
        self.recovery = float(recovery)
        self.friction = float(friction)
        self.traction_per_friction = float(traction_per_friction)
        self.size = 5 + 2 * self.window

    def initial_state(self, rim_R, rim_L):
        """k = 1, no hold, μ̂ as told, the rim speeds at ``(rim_R, rim_L)`` [m/s]."""
        n = self.window
        head = [1.0, 1.0, 0.0, 0.0, self.friction]
        return head + [float(rim_R)] * n + [float(rim_L)] * n

    def sample(self, held, at, rim_R, rim_L, v, w, tau_R, tau_L, out, out_at):
        """One sample: ``(k_R, k_L, slipping_R, slipping_L)``; the state into ``out``.

        Args:
            held: holds the state of the last sample at ``held[at:at + size]``.
            at: where it starts in ``held``.
            rim_R, rim_L: the wheels' rim speeds r ω as measured now [m/s].
            v, w: the chassis velocity the controllers read now [m/s, rad/s].
            tau_R, tau_L: the wheel torques applied since the last sample
                [N m] (for the friction estimate).
            out: where the new state goes, ``out[out_at:out_at + size]``.
            out_at: where it starts in ``out``.

        Returns:
            The new limit factors and 1.0 for a wheel found slipping (else 0.0).
        """
        Rw = self.half_axle * w
        n = self.window
        k_R, hold_R, slip_R = self.wheel(
            held[at], held[at + 2], rim_R, v + Rw, held[at + 5]
        )
        k_L, hold_L, slip_L = self.wheel(
            held[at + 1], held[at + 3], rim_L, v - Rw, held[at + 5 + n]
        )
        # μ̂: the torque a wheel began to slip at, over m̂ g r / 2 (an onset:
        # slipping now after its hold ran out; within the hold it slips again
        # at the torque already cut, which says nothing new of the floor).
        mu = held[at + 4]
        if slip_R > 0.5 and held[at + 2] == 0.0:
            mu = self.onset_friction(mu, tau_R)
        if slip_L > 0.5 and held[at + 3] == 0.0:
            mu = self.onset_friction(mu, tau_L)
        out[out_at] = k_R
        out[out_at + 1] = k_L
        out[out_at + 2] = hold_R
        out[out_at + 3] = hold_L
        out[out_at + 4] = mu
        base = out_at + 5
        for i in range(n - 1):
            out[base + i] = held[at + 6 + i]
            out[base + n + i] = held[at + 6 + n + i]
        out[base + n - 1] = rim_R
        out[base + 2 * n - 1] = rim_L
        return k_R, k_L, slip_R, slip_L

    def onset_friction(self, mu, tau):
        """``min(μ̂, |τ| / (m̂ g r / 2))``: the estimate after a slip onset at τ.

        Args:
            mu: the estimate so far [-].
            tau: the torque the wheel began to slip at [N m].
        """
        candidate = fabs(tau) / self.traction_per_friction
        return candidate if candidate < mu else mu

    def wheel(self, k, hold, rim, ground, oldest):
        """One wheel: ``(k, hold, slipping)`` after this sample.

        Args:
            k: the limit factor held [-].
            hold: the samples of hold left [-].
            rim: its rim speed now [m/s].
            ground: the ground speed of its contact point, v ± R w [m/s].
            oldest: its rim speed N samples ago [m/s].
        """
        slipping = fabs(rim - ground) > self.slip_speed or fabs(
            rim - oldest
        ) > self.max_acceleration * (self.window * self.h)
        if slipping:
            k = k * self.drop
            if k < self.floor:
                k = self.floor
            return k, self.hold, 1.0
        if hold > 0.0:
            return k, hold - 1.0, 0.0
        k = k + self.recovery
        if k > 1.0:
            k = 1.0
        return k, 0.0, 0.0


__all__ = ["TractionControlKernel", "rim_speeds"]
