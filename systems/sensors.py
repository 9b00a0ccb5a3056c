"""Sensors between the robot and its controller: noise, delay, wheel encoders.

The controllers read the pose q and the velocity V. With
:class:`SensorNoiseConfig` set, they read ``q + σ_q n_q`` and ``V + σ_V n_V``
instead, n standard normal and independent per sample and per entry, while
the plant, the logged q and V and every metric keep the true state (the
noise is what the controller sees, not what the robot does).

The noise of sample k (t = k h) is a pure function of the seed and k
(:class:`NoiseTable` draws it in blocks from ``numpy.random.PCG64(seed)``
and keeps them: a memo, not state), so a rerun gives the same noise, the
modular :class:`MeasurementNoise` system and the fused loop see the same
numbers, and runs with different seeds are independent.

With :class:`EncoderConfig` set, V comes from two wheel encoders instead
(quantised wheel angles differenced at the control rate, :func:`odometry`).
The order is: encoders (the velocity source), then the delay of
``sensor_delay`` samples (:class:`SensorDelay`), then the Gaussian noise.
"""

import dataclasses
import math
from dataclasses import field
from typing import NamedTuple

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_wmr.systems.kernels import sensors as _sensors
from drake_wmr.systems.validation import require, require_positive, require_vector


@dataclasses.dataclass
class SensorNoiseConfig:
    """Standard deviations of the Gaussian measurement noise (0: none)."""

    # On the pose [x, y, θ], [m, m, rad].
    q: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    # On the velocity [v, w], [m/s, rad/s].
    V: list[float] = field(default_factory=lambda: [0.0, 0.0])

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_vector("q", self.q, 3)
        require_vector("V", self.V, 2)
        for name, values in (("q", self.q), ("V", self.V)):
            require(all(x >= 0 for x in values), name, values, "be ≥ 0")

    def active(self) -> bool:
        """Whether any standard deviation is positive."""
        return any(x > 0 for x in (*self.q, *self.V))


class NoiseTable:
    """The noise of every sample: ``measure(t, q, V) -> (q + noise, V + noise)``.

    Args:
        config: the :class:`SensorNoiseConfig`.
        seed: the scenario's random seed.
        period: the sample period h (sample k is at t = k h) [s].
        block: samples drawn at a time.
    """

    def __init__(self, config: SensorNoiseConfig, seed: int, period: float, block=4096):
        config.validate()
        require_positive("period", period)
        self.sigma = [float(x) for x in (*config.q, *config.V)]
        self.period = float(period)
        self._generator = np.random.Generator(np.random.PCG64(int(seed)))
        self._block = int(block)
        self._rows: list[list[float]] = []

    def row(self, k: int) -> list[float]:
        """The five standard-normal draws of sample ``k``.

        Args:
            k: the sample index (≥ 0).
        """
        while k >= len(self._rows):
            self._rows += self._generator.standard_normal((self._block, 5)).tolist()
        return self._rows[k]

    def offsets(self, t) -> tuple[float, float, float, float, float]:
        """The noise added at ``t`` to [x, y, θ, v, w]: σ times this sample's draws.

        Args:
            t: the time [s] (rounded to the nearest sample).
        """
        n = self.row(max(0, math.floor(t / self.period + 0.5)))
        s = self.sigma
        return (s[0] * n[0], s[1] * n[1], s[2] * n[2], s[3] * n[3], s[4] * n[4])

    def measure(self, t, q, V):
        """What the controller reads at ``t``: q and V plus :meth:`offsets`.

        Args:
            t: the time [s] (rounded to the nearest sample).
            q: the true pose, three floats.
            V: the true velocity, two floats.
        """
        n = self.offsets(t)
        return (q[0] + n[0], q[1] + n[1], q[2] + n[2]), (V[0] + n[3], V[1] + n[4])


class MeasurementNoise(LeafSystem):
    """The noisy measurement as a system: q, V in; the measured q, V out.

    Input ports: q (3), V (2), the true state. Output ports: q (3), V (2),
    :meth:`NoiseTable.measure` at the context's time.

    Args:
        table: the :class:`NoiseTable`.
    """

    def __init__(self, table: NoiseTable):
        super().__init__()
        self.table = table
        q_in = self.DeclareVectorInputPort("q", 3)
        V_in = self.DeclareVectorInputPort("V", 2)

        def measured(context):
            return table.measure(
                context.get_time(),
                q_in.Eval(context).tolist(),
                V_in.Eval(context).tolist(),
            )

        def calc_q(context, output):
            output.get_mutable_value()[:] = measured(context)[0]

        def calc_V(context, output):
            output.get_mutable_value()[:] = measured(context)[1]

        self.DeclareVectorOutputPort("q", 3, calc_q)
        self.DeclareVectorOutputPort("V", 2, calc_V)


def delayed(buffer, q, V):
    """A delay line of samples of (q, V): what it gives out, and its next contents.

    Args:
        buffer: the last N samples, oldest first, each ``[x, y, θ, v, w]``
            (flat, 5 N floats); N ≥ 1.
        q: the pose now, three floats.
        V: the velocity now, two floats.

    Returns:
        ``(q_old, V_old, next_buffer)``: the sample of N samples ago, and the
        buffer with the oldest sample dropped and this one appended.
    """
    held = np.asarray(buffer, dtype=float)
    shifted = np.empty(len(held))
    x, y, theta, v, w = _sensors.delayed(
        held, 0, len(held), q[0], q[1], q[2], V[0], V[1], shifted, 0
    )
    return (x, y, theta), (v, w), shifted.tolist()


class SensorDelay(LeafSystem):
    """A measurement delay of N samples: q, V in; their values N samples ago out.

    State: the last N samples (flat, oldest first), at first the initial
    state repeated; a periodic update every ``period`` from t = 0 shifts it
    (:func:`delayed`). The outputs at the sample t_k are the state of t_k−N.

    Args:
        delay: N, samples (≥ 1).
        period: the sample period h [s].
        initial_q: the pose at t = 0, three floats.
        initial_V: the velocity at t = 0, two floats.
    """

    def __init__(self, delay: int, period: float, initial_q, initial_V):
        super().__init__()
        require(
            isinstance(delay, int) and not isinstance(delay, bool) and delay >= 1,
            "delay",
            delay,
            "be a whole number of samples, at least 1",
        )
        require_positive("period", period)
        q_in = self.DeclareVectorInputPort("q", 3)
        V_in = self.DeclareVectorInputPort("V", 2)
        start = [float(x) for x in (*initial_q, *initial_V)] * delay
        state = self.DeclareDiscreteState(start)

        def update(context, discrete_state):
            value = discrete_state.get_mutable_value()
            value[:] = delayed(
                value.tolist(), q_in.Eval(context).tolist(), V_in.Eval(context).tolist()
            )[2]

        self.DeclarePeriodicDiscreteUpdateEvent(float(period), 0.0, update)
        ticket = {self.discrete_state_ticket(state)}

        def calc_q(context, output):
            output.get_mutable_value()[:] = (
                context.get_discrete_state_vector().get_value()[0:3]
            )

        def calc_V(context, output):
            output.get_mutable_value()[:] = (
                context.get_discrete_state_vector().get_value()[3:5]
            )

        self.DeclareVectorOutputPort("q", 3, calc_q, prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("V", 2, calc_V, prerequisites_of_calc=ticket)


@dataclasses.dataclass
class EncoderConfig:
    """Wheel encoders as the controllers' velocity source (0 counts: off).

    With ``counts_per_revolution`` set, the controllers read V from the two
    wheel encoders instead of the true state: each wheel's angle is quantised
    to the counter's reading, the readings are differenced at the control
    rate, and V = [r (ω̂_R + ω̂_L)/2, r (ω̂_R − ω̂_L)/(2R)] (:func:`odometry`).
    On the contact plant the angles are the wheel joints' (so slip shows in
    V, as on a real robot); the ideal plant has no wheels, and its angles are
    the rolling angles of the true V integrated by the trapezoidal rule.
    """

    # Counts per wheel revolution after quadrature decoding (0: off).
    counts_per_revolution: int = 0

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            isinstance(self.counts_per_revolution, int)
            and not isinstance(self.counts_per_revolution, bool)
            and self.counts_per_revolution >= 0,
            "counts_per_revolution",
            self.counts_per_revolution,
            "be a whole number of counts, 0 (off) or more",
        )

    def active(self) -> bool:
        """Whether the encoders are the velocity source."""
        return self.counts_per_revolution > 0


def encoder_count(angle, counts_per_revolution) -> float:
    """The counter's reading of a wheel: floor(angle / Δ), Δ = 2π / counts.

    Args:
        angle: the wheel's angle [rad].
        counts_per_revolution: the encoder's counts per revolution.

    Returns:
        The whole number of counts, as a float.
    """
    return float(_sensors.encoder_count(angle, counts_per_revolution))


class Odometry(NamedTuple):
    """What :func:`odometry` needs besides the angles: counts per revolution,
    the sample period h [s], the wheel radius r and half axle R [m]."""

    counts_per_revolution: int
    period: float
    r: float
    R: float


#: Entries of the encoders' state (:func:`odometry`'s ``held``).
ODOMETRY_SIZE = 6


def odometry(angles, held, V_true, encoder: Odometry):
    """One sample of the encoders: the velocity they give and their next state.

    Args:
        angles: the wheel angles (right, left) now [rad] (contact plant), or
            None to integrate them (ideal plant): the last sample's angles
            plus h times the mean of the last and the present rolling rates
            (ω = (v ± R w)/r; the trapezoidal rule, so a reading lags the
            motion by half a period, as a real encoder's does).
        held: ``[count_R, count_L, angle_R, angle_L, v, w]`` of the last
            sample: the readings, the wheel angles and the true V.
        V_true: the true [v, w] now.
        encoder: the :class:`Odometry` parameters.

    Returns:
        ``(V_measured, next_held)``: [v, w] from the count differences over
        one period, and the state for the next sample.
    """
    state = np.asarray(held, dtype=float)
    new = np.empty(ODOMETRY_SIZE)
    integrate = angles is None
    angle_R, angle_L = (0.0, 0.0) if integrate else angles
    V = _sensors.OdometryKernel(encoder).sample(
        state, 0, integrate, angle_R, angle_L, V_true[0], V_true[1], new, 0
    )
    return V, new.tolist()


def initial_odometry(V0, encoder: Odometry) -> list[float]:
    """The encoders' state before the first sample.

    The robot has been moving at V(0) with its wheel angles 0 at t = 0, so
    the last sample (t = −h) read the angles −h ω(0).

    Args:
        V0: the velocity [v, w] at t = 0.
        encoder: the :class:`Odometry` parameters.
    """
    n, h, r, R = encoder
    v, w = (float(x) for x in V0)
    angle_R = -h * (v + R * w) / r
    angle_L = -h * (v - R * w) / r
    return [
        encoder_count(angle_R, n),
        encoder_count(angle_L, n),
        angle_R,
        angle_L,
        v,
        w,
    ]


class EncoderOdometry(LeafSystem):
    """Wheel-encoder odometry as a system: the plant's wheels in, V out.

    Input ports: ``plant_state`` (the MultibodyPlant's state, contact plant)
    and ``V`` (2, the true velocity; the ideal plant integrates it into the
    wheel angles). Output port: ``V`` (2), the encoders' velocity at the last
    sample (:func:`odometry`).

    State: :func:`odometry`'s six entries, then the last sample's time and
    its reading, updated every period from t = 0. At a sample, before the
    update, the output is what the update is about to store, so every system
    that samples it at that instant reads this sample's V; between samples
    it is the last sample's.

    Args:
        encoder: the :class:`Odometry` parameters.
        V0: the velocity at t = 0 (:func:`initial_odometry`).
        plant_state_size: the plant's state size (contact), or None (ideal).
        angle_indices: the (right, left) wheel angles' indices in the plant's
            state (contact).
    """

    def __init__(
        self, encoder: Odometry, V0, plant_state_size=None, angle_indices=None
    ):
        super().__init__()
        require_positive("period", encoder.period)
        h = float(encoder.period)
        contact = plant_state_size is not None
        V_in = self.DeclareVectorInputPort("V", 2)
        if contact:
            x_in = self.DeclareVectorInputPort("plant_state", int(plant_state_size))
            i_R, i_L = (int(i) for i in angle_indices)
        start = [*initial_odometry(V0, encoder), -1.0, 0.0, 0.0]
        self.DeclareDiscreteState(start)

        def sample(context):
            held = context.get_discrete_state_vector().get_value().tolist()
            V = V_in.Eval(context).tolist()
            if contact:
                x = x_in.Eval(context)
                return odometry((float(x[i_R]), float(x[i_L])), held, V, encoder)
            return odometry(None, held, V, encoder)

        def update(context, discrete_state):
            V, nxt = sample(context)
            discrete_state.get_mutable_value()[:] = [*nxt, context.get_time(), *V]

        self.DeclarePeriodicDiscreteUpdateEvent(h, 0.0, update)
        last = ODOMETRY_SIZE

        def calc_V(context, output):
            held = context.get_discrete_state_vector().get_value()
            if context.get_time() < held[last] + 0.5 * h:  # this sample's, stored
                output.get_mutable_value()[:] = held[last + 1 : last + 3]
            else:  # a new sample: what the update will store
                output.get_mutable_value()[:] = sample(context)[0]

        self.DeclareVectorOutputPort("V", 2, calc_V)


__all__ = [
    "EncoderConfig",
    "EncoderOdometry",
    "MeasurementNoise",
    "ODOMETRY_SIZE",
    "Odometry",
    "NoiseTable",
    "SensorDelay",
    "SensorNoiseConfig",
    "delayed",
    "encoder_count",
    "initial_odometry",
    "odometry",
]
