# cython: infer_types=True
"""Brain emotional learning (eq. 1-5), BEL-TSMC's SI and EC (32, 33), its sample.

The laws, written once: one BEL channel's outputs and learning step on flat
doubles (:func:`channel_outputs`, :func:`channel_update`; for Python
:func:`bel_outputs` and :func:`bel_learn` on flat arrays), the sensory inputs
(:func:`sensory_pair`, :func:`uncertainty_row`) and the emotional cue
(:func:`emotional_cue`, :func:`sampled_emotional_cue`, :func:`stored_sample`).
:mod:`drake_wmr.systems.bel` and :mod:`drake_wmr.systems.bel_tsmc` document
them in full and re-export them (their LeafSystems call them).
:class:`BelTsmcKernel` is BEL-TSMC's whole sample: the TSMC
(:class:`~drake_wmr.systems.kernels.sliding_mode.TsmcKernel`) plus MO of a
2-channel learner.

A flat weight vector is ``[G_A, G_OC]``, each channel-major (channel i's
``n`` weights at ``i n``); SI is channel-major too.
"""

import dataclasses

import cython
from cython.cimports.drake_wmr.systems.kernels.controller import ControllerKernel
from cython.cimports.drake_wmr.systems.kernels.sliding_mode import (
    write_logged,
    write_state,
)
from cython.cimports.libc.math import fabs

from drake_wmr.systems.validation import fail

COMPILED = cython.compiled

#: The weight bound that clips nothing (a C double where compiled).
INFINITY = cython.declare(cython.double, float("inf"))

#: The learner's sensory inputs: eq. (32), or inputs that persist (BelConfig).
SENSORY_INPUTS = ("paper", "uncertainty")

#: Names of :func:`uncertainty_row`, in order.
UNCERTAINTY_INPUTS = ("1", "v_d", "w_d", "v_d w_d", "w_d^2", "v_d_dot", "w_d_dot")


# ----------------------------------------------------------------------------
# BEL, eq. (1)-(5), one channel on flat doubles
# ----------------------------------------------------------------------------


def channel_outputs(si, s, w, a, o, n):
    """``(sum_j A_ij, MO_i)`` of one channel, eq. (2), (4), (1).

    Args:
        si: SI; the channel's ``n`` inputs start at ``s``.
        s: where the channel's SI starts.
        w: the weights; the channel's G_A start at ``a``, its G_OC at ``o``.
        a: where the channel's G_A start.
        o: where the channel's G_OC start.
        n: the inputs per channel.
    """
    j: cython.Py_ssize_t
    amygdala: cython.double = 0.0
    orbitofrontal: cython.double = 0.0
    for j in range(n):
        amygdala += w[a + j] * si[s + j]
    for j in range(n):
        orbitofrontal += w[o + j] * si[s + j]
    return (amygdala, amygdala - orbitofrontal)


@cython.cdivision(True)  # 1 / (1 + |SI|^2): never a division by zero
def channel_update(
    si, s, ec, amygdala, mo, w, wn, a, o, n, gamma, upsilon, normalized, bound,
    dead_zone, leakage,
):  # fmt: skip
    """One learning sample of eq. (3) and (5) of one channel, into ``wn``.

    ``wn`` may be ``w`` (each weight is read before it is written).

    Args:
        si: SI; the channel's ``n`` inputs start at ``s``.
        s: where the channel's SI starts.
        ec: the channel's emotional cue EC_i.
        amygdala: ``sum_j A_ij`` at the current weights (:func:`channel_outputs`).
        mo: ``MO_i`` at the current weights (:func:`channel_outputs`).
        w: the current weights (G_A at ``a``, G_OC at ``o``).
        wn: where the new weights go (the same places).
        a: where the channel's G_A start.
        o: where the channel's G_OC start.
        n: the inputs per channel.
        gamma: amygdala learning rate Gamma (per sample).
        upsilon: orbitofrontal learning rate Upsilon (per sample).
        normalized: divide the increments by ``1 + |SI_i|^2``.
        bound: clip the weights to ``[-bound, bound]`` (INFINITY: no clip).
        dead_zone: learn nothing while ``|MO_i - EC_i| <= dead_zone`` (0: always).
        leakage: each weight also loses ``leakage`` times itself (0: none).
    """
    j: cython.Py_ssize_t
    norm: cython.double
    x: cython.double
    g_a: cython.double
    g_o: cython.double
    if dead_zone > 0.0 and fabs(mo - ec) <= dead_zone:
        for j in range(n):
            wn[a + j] = w[a + j]
            wn[o + j] = w[o + j]
        return
    amygdala_gain: cython.double = ec - amygdala
    amygdala_gain = gamma * amygdala_gain if amygdala_gain > 0.0 else 0.0
    orbitofrontal_gain: cython.double = upsilon * (mo - ec)
    if normalized:
        norm = 1.0
        for j in range(n):
            norm += si[s + j] * si[s + j]
        inverse: cython.double = 1.0 / norm
        amygdala_gain *= inverse
        orbitofrontal_gain *= inverse
    keep: cython.double = 1.0 - leakage
    for j in range(n):
        x = si[s + j]
        g_a = w[a + j] + amygdala_gain * x
        g_o = w[o + j] + orbitofrontal_gain * x
        if leakage > 0.0:
            g_a = g_a * keep
            g_o = g_o * keep
        if bound != INFINITY:  # a NaN stays NaN
            g_a = bound if g_a > bound else (-bound if g_a < -bound else g_a)
            g_o = bound if g_o > bound else (-bound if g_o < -bound else g_o)
        wn[a + j] = g_a
        wn[o + j] = g_o


def bel_outputs(si, weights, mo, n_inputs):
    """MO of eq. (1) of every channel, into ``mo`` (flat arrays of doubles).

    Args:
        si: SI, ``len(mo) * n_inputs`` doubles, channel-major.
        weights: ``[G_A, G_OC]``, each the shape of ``si``.
        mo: where MO goes, one double per channel.
        n_inputs: the inputs per channel.
    """
    n: cython.Py_ssize_t = n_inputs
    channels: cython.Py_ssize_t = len(mo)
    half: cython.Py_ssize_t = channels * n
    i: cython.Py_ssize_t
    outputs: tuple[cython.double, cython.double]
    for i in range(channels):
        if cython.compiled:
            outputs = channel_outputs(
                cython.address(si[0]), i * n, cython.address(weights[0]), i * n,
                half + i * n, n,
            )  # fmt: skip
        else:
            outputs = channel_outputs(si, i * n, weights, i * n, half + i * n, n)
        mo[i] = outputs[1]


def bel_learn(
    si, ec, weights, new, n_inputs, gamma, upsilon, normalized, bound, dead_zone,
    leakage,
):  # fmt: skip
    """One learning sample of every channel, into ``new`` (flat arrays of doubles).

    Args:
        si: SI, ``len(ec) * n_inputs`` doubles, channel-major.
        ec: EC, one double per channel.
        weights: the current ``[G_A, G_OC]``, each the shape of ``si``.
        new: where the new weights go (may be ``weights``).
        n_inputs: the inputs per channel.
        gamma: amygdala learning rate Gamma (per sample).
        upsilon: orbitofrontal learning rate Upsilon (per sample).
        normalized: divide the increments by ``1 + |SI_i|^2``.
        bound: clip bound on the weights (INFINITY: none).
        dead_zone: a channel learns nothing while ``|MO_i - EC_i| <= dead_zone``.
        leakage: the σ-modification per sample (0: none).
    """
    n: cython.Py_ssize_t = n_inputs
    channels: cython.Py_ssize_t = len(ec)
    half: cython.Py_ssize_t = channels * n
    i: cython.Py_ssize_t
    sums: tuple[cython.double, cython.double]
    for i in range(channels):
        if cython.compiled:
            sums = channel_outputs(
                cython.address(si[0]), i * n, cython.address(weights[0]), i * n,
                half + i * n, n,
            )  # fmt: skip
            channel_update(
                cython.address(si[0]), i * n, ec[i], sums[0], sums[1],
                cython.address(weights[0]), cython.address(new[0]), i * n,
                half + i * n, n, gamma, upsilon, normalized, bound, dead_zone,
                leakage,
            )  # fmt: skip
        else:
            sums = channel_outputs(si, i * n, weights, i * n, half + i * n, n)
            channel_update(
                si, i * n, ec[i], sums[0], sums[1], weights, new, i * n,
                half + i * n, n, gamma, upsilon, normalized, bound, dead_zone,
                leakage,
            )  # fmt: skip


# ----------------------------------------------------------------------------
# SI (32) and EC (33) of BEL-TSMC
# ----------------------------------------------------------------------------


def sensory_pair(e, e_dot, mu1, mu2):
    """One channel's SI of eq. (32): ``(mu1 e_i, mu2 e_dot_i)``.

    Args:
        e: the channel's integrated error.
        e_dot: its rate.
        mu1: weight of e.
        mu2: weight of e_dot.
    """
    return (mu1 * e, mu2 * e_dot)


def uncertainty_row(V_d, V_d_dot):
    """``[1, v_d, w_d, v_d w_d, w_d², v̇_d, ẇ_d]`` (:data:`UNCERTAINTY_INPUTS`).

    Args:
        V_d: the command, pair.
        V_d_dot: its derivative (two samples before, in the kernel), pair.
    """
    v: cython.double = V_d[0]
    w: cython.double = V_d[1]
    return (1.0, v, w, v * w, w * w, V_d_dot[0], V_d_dot[1])


def emotional_cue(tau_bar, M0, V_dot):
    """EC of eq. (33): ``tau_bar - M0 V_dot``.

    Args:
        tau_bar: the applied generalized force, pair.
        M0: nominal inertia, ``(m00, m01, m10, m11)`` row-major.
        V_dot: acceleration, pair.
    """
    v_dot: cython.double = V_dot[0]
    w_dot: cython.double = V_dot[1]
    return (
        tau_bar[0] - (M0[0] * v_dot + M0[1] * w_dot),
        tau_bar[1] - (M0[2] * v_dot + M0[3] * w_dot),
    )


def sampled_emotional_cue(previous, V, force_now, M0, period, delay):
    """EC (33) at a sample instant from the stored sample (BelSignals' timing).

    Args:
        previous: the stored ``(v_prev, w_prev, F_prev, M_prev, has_previous)``.
        V: measured velocity now, pair.
        force_now: the applied generalized force read now, pair (read with
            ``delay`` 0 only).
        M0: nominal inertia, ``(m00, m01, m10, m11)`` row-major.
        period: the sample period h.
        delay: 0 (the force read now) or 1 (the stored one).
    """
    force: cython.double = previous[2]
    moment: cython.double = previous[3]
    if delay == 0:
        force = force_now[0]
        moment = force_now[1]
    v_dot: cython.double = 0.0
    w_dot: cython.double = 0.0
    if previous[4] > 0.0:
        v_dot = (V[0] - previous[0]) / period
        w_dot = (V[1] - previous[1]) / period
    return emotional_cue((force, moment), M0, (v_dot, w_dot))


def stored_sample(previous, V, force_now, delay):
    """The sample stored at an instant: ``(v, w, F, M, 1.0)``.

    Args:
        previous: the stored sample before this instant.
        V: measured velocity now, pair.
        force_now: the applied generalized force read now, pair (read with
            ``delay`` 1 only).
        delay: 0 or 1; with 1 the force is stored for the next EC, with 0
            the stored force is kept.
    """
    if delay == 1:
        return (V[0], V[1], force_now[0], force_now[1], 1.0)
    return (V[0], V[1], previous[2], previous[3], 1.0)


# ----------------------------------------------------------------------------
# BEL-TSMC's sample
# ----------------------------------------------------------------------------


class BelTsmcKernel(ControllerKernel):
    """BEL-TSMC's sample (TSMC + SI/EC + learner) on flat doubles.

    The fused loop's form of ``BelTsmcController``, in the order of the
    diagram's events: every part reads the values held before the instant.

    State: ``[τ̄ (2), e (2), ė (2), s (2), G_A (2 n), G_OC (2 n), stored (5)]``
    with n the inputs per channel (2 for the paper's SI, 7 for
    ``inputs = "uncertainty"``) and ``stored`` the sample of BelSignals; with
    ``inputs = "uncertainty"`` four more, V̇_d of the last two samples (k − 1,
    then k − 2); with ``ec_filter`` two more, the low-passed EC. With n = 2
    the weights are logged as ``G_A`` and ``G_OC``; otherwise those columns
    are zero (the weights stay in the state).

    Args:
        tsmc: the TSMC's :class:`~drake_wmr.systems.kernels.sliding_mode.TsmcKernel`
            (it adds MO).
        bel_config: the ``BelConfig`` (copied).
        M0: nominal inertia, 2 x 2.
        initial_weights: ``(G_A, G_OC)`` flat channel-major, 2 n floats each.
    """

    def __init__(self, tsmc, bel_config, M0, initial_weights):
        self.tsmc = tsmc
        self.config = dataclasses.replace(bel_config)
        self.M0 = tuple(tuple(float(v) for v in row) for row in M0)
        (self.m00, self.m01), (self.m10, self.m11) = self.M0
        self.initial_weights = [float(v) for part in initial_weights for v in part]
        self.paper = bel_config.inputs == "paper"
        self.n_inputs = 2 if self.paper else len(UNCERTAINTY_INPUTS)
        if len(self.initial_weights) != 4 * self.n_inputs:
            fail(
                "initial_weights",
                len(self.initial_weights),
                f"hold 2 x 2 x {self.n_inputs} weights",
            )
        # The V̇_d of the last two samples (uncertainty inputs only).
        self.lagged = 0 if self.paper else 4
        # The low-passed EC (with ec_filter only).
        self.filtered = 2 if bel_config.ec_filter > 0.0 else 0
        self.stored = 8 + 4 * self.n_inputs
        super().__init__(self.stored + 5 + self.lagged + self.filtered, tsmc.period)
        c = self.config
        self.mu1 = float(c.mu1)
        self.mu2 = float(c.mu2)
        self.gamma = float(c.gamma)
        self.upsilon = float(c.upsilon)
        self.normalized = bool(c.normalized_step)
        self.bound = INFINITY if c.weight_bound is None else float(c.weight_bound)
        self.dead_zone = float(c.dead_zone)
        self.leakage = float(c.leakage)
        self.force_delay = int(c.ec_force_delay)
        ratio = self.period / c.ec_filter if self.filtered else 1.0
        self.ec_gain = min(1.0, ratio)

    def initial_state(self) -> list[float]:
        """The TSMC's initial state, the initial weights, nothing stored."""
        return [
            *self.tsmc.initial_state(),
            *self.initial_weights,
            *(0.0,) * (5 + self.lagged + self.filtered),
        ]

    def weights(self, x) -> tuple[list[list[float]], list[list[float]]]:
        """``(G_A, G_OC)`` of a state ``x``, one row per channel.

        Args:
            x: a state of this kernel.
        """
        n = self.n_inputs
        a = 8
        o = 8 + 2 * n
        return [x[a : a + n], x[a + n : a + 2 * n]], [
            x[o : o + n],
            x[o + n : o + 2 * n],
        ]

    def sample(self, x, u, xn, y):
        """One sample (see ``ControllerKernel.sample``); ``xn`` must not be ``x``.

        Args:
            x: the state before the sample.
            u: the inputs.
            xn: where the state after the sample goes (another buffer than ``x``).
            y: where the logged values go.
        """
        n: cython.Py_ssize_t = self.n_inputs
        o: cython.Py_ssize_t = 8 + 2 * n
        p: cython.Py_ssize_t = self.stored
        q: cython.Py_ssize_t
        i: cython.Py_ssize_t
        j: cython.Py_ssize_t
        sensed: tuple[cython.double, cython.double]
        sums: tuple[cython.double, cython.double]
        cue: tuple[cython.double, cython.double]
        row: tuple[cython.double, cython.double, cython.double, cython.double,
                   cython.double, cython.double, cython.double]  # fmt: skip
        previous: tuple[cython.double, cython.double, cython.double, cython.double,
                        cython.double]  # fmt: skip
        kept: tuple[cython.double, cython.double, cython.double, cython.double,
                    cython.double]  # fmt: skip
        si = cython.declare(cython.double[14])
        amygdala = cython.declare(cython.double[2])
        mo = cython.declare(cython.double[2])
        ec = cython.declare(cython.double[2])
        if self.paper:
            sensed = sensory_pair(x[2], x[4], self.mu1, self.mu2)
            si[0] = sensed[0]
            si[1] = sensed[1]
            sensed = sensory_pair(x[3], x[5], self.mu1, self.mu2)
            si[2] = sensed[0]
            si[3] = sensed[1]
        else:  # V̇_d of two samples before (see uncertainty_inputs)
            row = uncertainty_row((u[0], u[1]), (x[p + 7], x[p + 8]))
            si[0] = row[0]
            si[1] = row[1]
            si[2] = row[2]
            si[3] = row[3]
            si[4] = row[4]
            si[5] = row[5]
            si[6] = row[6]
            for j in range(7):
                si[7 + j] = si[j]
        for i in range(2):
            sums = channel_outputs(si, i * n, x, 8 + i * n, o + i * n, n)
            amygdala[i] = sums[0]
            mo[i] = sums[1]
        e0, e1, d0, d1, s0, s1, f, m = self.tsmc.update(
            (x[2], x[3]), (x[4], x[5]), (u[0], u[1]), (u[2], u[3]), (u[4], u[5]),
            u[6] > 0.5, True, (mo[0], mo[1]),
        )  # fmt: skip
        previous = (x[p], x[p + 1], x[p + 2], x[p + 3], x[p + 4])
        cue = sampled_emotional_cue(
            previous, (u[4], u[5]), (u[7], u[8]),
            (self.m00, self.m01, self.m10, self.m11), self.period, self.force_delay,
        )  # fmt: skip
        ec[0] = cue[0]
        ec[1] = cue[1]
        if self.filtered:  # learn from the low-passed EC (and log it)
            q = self.size - 2
            if x[p + 4] > 0.0:
                ec[0] = x[q] + self.ec_gain * (ec[0] - x[q])
                ec[1] = x[q + 1] + self.ec_gain * (ec[1] - x[q + 1])
            else:
                ec[0] = x[q]
                ec[1] = x[q + 1]
            xn[q] = ec[0]
            xn[q + 1] = ec[1]
        for i in range(2):
            channel_update(
                si, i * n, ec[i], amygdala[i], mo[i], x, xn, 8 + i * n, o + i * n, n,
                self.gamma, self.upsilon, self.normalized, self.bound,
                self.dead_zone, self.leakage,
            )  # fmt: skip
        write_logged(y, x, mo[0], mo[1], ec[0], ec[1])
        if n == 2:
            for j in range(8):
                y[10 + j] = x[8 + j]
        write_state(xn, f, m, e0, e1, d0, d1, s0, s1)
        kept = stored_sample(previous, (u[4], u[5]), (u[7], u[8]), self.force_delay)
        xn[p] = kept[0]
        xn[p + 1] = kept[1]
        xn[p + 2] = kept[2]
        xn[p + 3] = kept[3]
        xn[p + 4] = kept[4]
        if self.lagged:
            xn[p + 5] = u[2]
            xn[p + 6] = u[3]
            xn[p + 7] = x[p + 5]
            xn[p + 8] = x[p + 6]


__all__ = [
    "SENSORY_INPUTS",
    "UNCERTAINTY_INPUTS",
    "BelTsmcKernel",
    "bel_learn",
    "bel_outputs",
    "channel_outputs",
    "channel_update",
    "emotional_cue",
    "sampled_emotional_cue",
    "sensory_pair",
    "stored_sample",
    "uncertainty_row",
]
