# cython: infer_types=True
"""The sensors between the robot and the controllers: wheel encoders and a delay.

:mod:`drake_wmr.systems.sensors` documents them (quantised wheel angles
differenced at the control rate; a delay line of N samples). The functions
work on flat doubles at offsets, so the LeafSystems and the fused loop call
the same code.
"""

import cython
from cython.cimports.libc.math import floor

COMPILED = cython.compiled

PI = cython.declare(cython.double, 3.141592653589793)


def encoder_count(angle, counts_per_revolution):
    """The counter's reading of a wheel: floor(angle / Δ), Δ = 2π / counts.

    Args:
        angle: the wheel's angle [rad].
        counts_per_revolution: the encoder's counts per revolution.

    Returns:
        The whole number of counts, as a float.
    """
    turns = angle * counts_per_revolution / (2.0 * PI)
    if turns - turns != 0.0:  # NaN or infinite: no count (and no error)
        return turns
    return floor(turns)


class OdometryKernel:
    """The wheel encoders' velocity: counts differenced over one period.

    State (6): ``[count_R, count_L, angle_R, angle_L, v, w]`` of the last sample.

    Args:
        encoder: an :class:`~drake_wmr.systems.sensors.Odometry`.
    """

    def __init__(self, encoder):
        n, h, r, R = encoder
        self.counts = float(n)
        self.h = float(h)
        self.r = float(r)
        self.R = float(R)

    def sample(self, held, at, integrate, angle_R, angle_L, v, w, out, out_at):
        """The measured ``(v, w)``; the next state into ``out[out_at:]``.

        Args:
            held: holds the state of the last sample at ``held[at:at + 6]``.
            at: where that state starts in ``held``.
            integrate: the wheel angles are the last ones plus h times the
                mean rolling rate (the ideal plant); else ``angle_R``,
                ``angle_L``.
            angle_R: the right wheel's angle now [rad] (unless ``integrate``).
            angle_L: the left wheel's angle now [rad] (unless ``integrate``).
            v: the true forward speed now [m/s].
            w: the true yaw rate now [rad/s].
            out: where the next state goes, ``out[out_at:out_at + 6]``.
            out_at: where it starts in ``out``.

        Returns:
            ``(v, w)`` from the count differences over one period [m/s, rad/s].
        """
        h = self.h
        r = self.r
        R = self.R
        if integrate:
            v0 = held[at + 4]
            w0 = held[at + 5]
            angle_R = held[at + 2] + h * ((v0 + R * w0) + (v + R * w)) / (2.0 * r)
            angle_L = held[at + 3] + h * ((v0 - R * w0) + (v - R * w)) / (2.0 * r)
        count_R = encoder_count(angle_R, self.counts)
        count_L = encoder_count(angle_L, self.counts)
        per_count = 2.0 * PI / self.counts / h  # wheel rate of one count per sample
        omega_R = (count_R - held[at]) * per_count
        omega_L = (count_L - held[at + 1]) * per_count
        out[out_at] = count_R
        out[out_at + 1] = count_L
        out[out_at + 2] = angle_R
        out[out_at + 3] = angle_L
        out[out_at + 4] = v
        out[out_at + 5] = w
        return r * (omega_R + omega_L) / 2.0, r * (omega_R - omega_L) / (2.0 * R)


def delayed(held, at, size, q0, q1, q2, v, w, out, out_at):
    """A delay line of ``size`` doubles (N samples of [x, y, θ, v, w]).

    Args:
        held: holds the line, oldest sample first, at ``held[at:at + size]``.
        at: where the line starts in ``held``.
        size: the line's length, 5 N doubles.
        q0, q1, q2: the pose read now [x m, y m, θ rad].
        v, w: the velocity read now [v m/s, w rad/s].
        out: where the line shifted by one sample, with this one appended,
            goes (``out[out_at:out_at + size]``).
        out_at: where it starts in ``out``.

    Returns:
        The oldest sample ``(x, y, θ, v, w)`` [m, m, rad, m/s, rad/s].
    """
    x: cython.double = held[at]
    y: cython.double = held[at + 1]
    theta: cython.double = held[at + 2]
    v_old: cython.double = held[at + 3]
    w_old: cython.double = held[at + 4]
    for i in range(size - 5):
        out[out_at + i] = held[at + 5 + i]
    end = out_at + size - 5
    out[end] = q0
    out[end + 1] = q1
    out[end + 2] = q2
    out[end + 3] = v
    out[end + 4] = w
    return x, y, theta, v_old, w_old


__all__ = ["OdometryKernel", "delayed", "encoder_count"]
