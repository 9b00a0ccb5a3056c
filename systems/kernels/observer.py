# cython: infer_types=True
"""The disturbance observer's step and DOB-TSMC's sample (TSMC plus f̂).

``f̂_k = f̂_(k−1) + h L (EC_k − f̂_(k−1))``: the forward-Euler nonlinear
disturbance observer, a first-order low-pass of BEL-TSMC's emotional cue
(:func:`~drake_wmr.systems.kernels.bel.sampled_emotional_cue`); or, with
``estimate: mean``, the running mean of EC, ``f̂_k = f̂_(k−1) + (EC_k −
f̂_(k−1)) / min(n_k, N)`` (:func:`mean_update`);
:mod:`drake_wmr.systems.observer` documents both and re-exports them.
"""

import dataclasses

import cython
from cython.cimports.drake_wmr.systems.kernels.bel import (
    sampled_emotional_cue,
    stored_sample,
)
from cython.cimports.drake_wmr.systems.kernels.controller import ControllerKernel
from cython.cimports.drake_wmr.systems.kernels.sliding_mode import (
    write_logged,
    write_state,
)

COMPILED = cython.compiled


def observer_update(f_hat, ec, bandwidth, h):
    """One Euler step of the disturbance observer: ``f̂ + h L (EC − f̂)``.

    Args:
        f_hat: the estimate held since the last sample, pair [N, N m].
        ec: the measured lumped uncertainty EC of this sample, pair [N, N m].
        bandwidth: L per channel, pair [1/s].
        h: the sample period [s].
    """
    return (
        f_hat[0] + h * bandwidth[0] * (ec[0] - f_hat[0]),
        f_hat[1] + h * bandwidth[1] * (ec[1] - f_hat[1]),
    )


def mean_update(f_hat, ec, n, window):
    """One step of the running mean: ``f̂ + (EC − f̂) / min(n, N)``.

    With ``n`` the count of EC samples averaged, this one included (1 for the
    first), it is the mean of every EC so far while ``n ≤ N``, and an
    exponential moving average of weight 1/N per sample after.

    Args:
        f_hat: the estimate held since the last sample, pair [N, N m].
        ec: the measured lumped uncertainty EC of this sample, pair [N, N m].
        n: the count of EC samples averaged, this one included (>= 1).
        window: N, the most samples the mean weighs alike (>= 1).
    """
    weight: cython.double = 1.0 / (n if n < window else window)
    return (
        f_hat[0] + weight * (ec[0] - f_hat[0]),
        f_hat[1] + weight * (ec[1] - f_hat[1]),
    )


class DobTsmcKernel(ControllerKernel):
    """TSMC plus the disturbance observer's f̂, as one kernel.

    State: ``[τ̄ (2), e (2), ė (2), s (2), f̂ (2), stored (5), k (1)]`` (the
    stored sample of BelSignals: V and the applied force of the last sample;
    k the count of samples with an EC so far). With ``estimate: low_pass``
    f̂ follows :func:`observer_update` from the first EC on; with ``estimate:
    mean`` f̂ is 0 for the first ``K0 = round(start_time / h)`` EC samples,
    then :func:`mean_update` with ``n = k − K0 + 1`` and ``N = max(1,
    round(window / h))``. Logged:
    f̂ in the ``mo`` slot and EC in the ``ec`` slot (the estimate and what it
    estimates), so the comparison with BEL reads the same columns.

    Args:
        tsmc: the TSMC's :class:`~drake_wmr.systems.kernels.sliding_mode.TsmcKernel`
            (it adds f̂ to τ̄).
        config: the ``ObserverConfig`` (copied).
        M0: nominal inertia, 2 x 2.
    """

    def __init__(self, tsmc, config, M0):
        super().__init__(16, tsmc.period)
        self.tsmc = tsmc
        self.config = dataclasses.replace(config)
        self.M0 = tuple(tuple(float(v) for v in row) for row in M0)
        (self.m00, self.m01), (self.m10, self.m11) = self.M0
        self.L0, self.L1 = (float(v) for v in self.config.bandwidth)
        self.force_delay = int(self.config.force_delay)
        self.mean = self.config.estimate == "mean"
        self.window = max(1.0, float(round(self.config.window / tsmc.period)))
        self.skipped = float(round(self.config.start_time / tsmc.period))

    def initial_state(self) -> list[float]:
        """The TSMC's initial state, f̂ = 0, nothing stored."""
        return [*self.tsmc.initial_state(), 0.0, 0.0, *(0.0,) * 5, 0.0]

    def sample(self, x, u, xn, y):
        """One sample (see ``ControllerKernel.sample``).

        Args:
            x: the state before the sample.
            u: the inputs.
            xn: where the state after the sample goes.
            y: where the logged values go.
        """
        h: cython.double = self.period
        ec0, ec1 = sampled_emotional_cue(
            (x[10], x[11], x[12], x[13], x[14]), (u[4], u[5]), (u[7], u[8]),
            (self.m00, self.m01, self.m10, self.m11), h, self.force_delay,
        )  # fmt: skip
        f0: cython.double = x[8]
        f1: cython.double = x[9]
        k: cython.double = x[15]
        if x[14] > 0.0:  # no EC before the first stored sample
            k += 1.0
            if not self.mean:
                f0, f1 = observer_update((f0, f1), (ec0, ec1), (self.L0, self.L1), h)
            elif k > self.skipped:
                f0, f1 = mean_update(
                    (f0, f1), (ec0, ec1), k - self.skipped, self.window
                )
        e0, e1, d0, d1, s0, s1, f, m = self.tsmc.update(
            (x[2], x[3]), (x[4], x[5]), (u[0], u[1]), (u[2], u[3]), (u[4], u[5]),
            u[6] > 0.5, True, (f0, f1),
        )  # fmt: skip
        write_logged(y, x, x[8], x[9], ec0, ec1)
        write_state(xn, f, m, e0, e1, d0, d1, s0, s1)
        xn[8] = f0
        xn[9] = f1
        v, w, force, moment, has_previous = stored_sample(
            (x[10], x[11], x[12], x[13], x[14]), (u[4], u[5]), (u[7], u[8]),
            self.force_delay,
        )  # fmt: skip
        xn[10] = v
        xn[11] = w
        xn[12] = force
        xn[13] = moment
        xn[14] = has_previous
        xn[15] = k


__all__ = ["DobTsmcKernel", "mean_update", "observer_update"]
