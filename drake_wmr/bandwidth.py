"""The effective bandwidth of an estimate of f: to match an observer to BEL.

Two ways, which agree on the `arms` scenario (docs/study.md, "Control arms"):

- **BEL's update, linearised.** With the normalized step and the amygdala
  saturated (A ≥ EC, so max(0, EC − A) = 0: the steady state for an f that
  does not grow), eq. (5) moves each channel's MO = Σ_j (G_A − G_OC)_j SI_j
  by ΔMO = −Υ n (MO − EC) per sample at a fixed SI, n = |SI|² / (1 + |SI|²):
  a first-order low-pass of EC with the per-sample gain Υ n, that is the
  observer of :mod:`drake_wmr.systems.observer` with
  ``L = −ln(1 − Υ n) / h`` (:func:`bel_linear_bandwidth`). With BEL's
  uncertainty inputs on field's circle (V_d = [2, 1]: SI = [1, 2, 1, 2, 1, 0,
  0], |SI|² = 11) and Υ = 0.05 per 1 ms sample, L = 46.9 1/s.
- **Fitted to a run.** The bandwidth L whose low-pass
  ``g_(k+1) = g_k + h L (EC_k − g_k)``, fed the run's own logged EC and
  started at its MO, comes closest (least RMS) to the logged MO
  (:func:`fit_low_pass_bandwidth`): what the estimate does, whatever its
  update.
"""

import math

import numpy as np

# The fit's search range [1/s]: slower than 1 1/s is a constant over a run,
# faster than 1000 1/s no longer a low-pass at a 1 ms sample.
FIT_RANGE = (1.0, 1000.0)


def bel_linear_bandwidth(
    upsilon: float, si_norm2: float, period: float, *, normalized: bool = True
) -> float:
    """``L = −ln(1 − Υ n) / h`` of BEL's linearised update (module docstring).

    Args:
        upsilon: the orbitofrontal learning rate Υ (per sample).
        si_norm2: |SI_i|² of the channel.
        period: h, the sample period [s].
        normalized: the normalized step (n = |SI|² / (1 + |SI|²)), else
            n = |SI|².

    Raises:
        ValueError: the per-sample gain Υ n is not in (0, 1).
    """
    n = si_norm2 / (1.0 + si_norm2) if normalized else si_norm2
    gain = upsilon * n
    if not 0.0 < gain < 1.0:
        raise ValueError(
            f"upsilon * n must be in (0, 1) for a low-pass, got {gain!r} "
            f"(upsilon={upsilon!r}, n={n!r})"
        )
    return -math.log1p(-gain) / period


def low_pass(ec, start: float, bandwidth: float, period: float) -> np.ndarray:
    """``g`` with ``g_0 = start``, ``g_(k+1) = g_k + h L (EC_k − g_k)``.

    Args:
        ec: the input, one channel (N,).
        start: g_0.
        bandwidth: L [1/s].
        period: h [s].
    """
    gain = period * bandwidth
    out = np.empty(len(ec))
    g = float(start)
    for k, value in enumerate(np.asarray(ec, dtype=float)):
        out[k] = g
        g += gain * (value - g)
    return out


def fit_low_pass_bandwidth(ec, mo, period: float, *, iterations: int = 60) -> float:
    """The L whose low-pass of ``ec`` is closest (RMS) to ``mo``; one channel.

    A golden-section search over log L within :data:`FIT_RANGE`.

    Args:
        ec: the logged EC of one channel (N,).
        mo: the logged estimate (MO, f̂) of that channel at the same samples.
        period: h, the sample period [s].
        iterations: golden-section steps (60 narrow the range to 1e-12 of it).
    """
    ec = np.asarray(ec, dtype=float)
    mo = np.asarray(mo, dtype=float)

    def cost(log_l: float) -> float:
        fit = low_pass(ec, mo[0], math.exp(log_l), period)
        return float(np.mean((fit - mo) ** 2))

    low, high = (math.log(x) for x in FIT_RANGE)
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = high - ratio * (high - low), low + ratio * (high - low)
    cost_a, cost_b = cost(a), cost(b)
    for _ in range(iterations):
        if cost_a < cost_b:
            high, b, cost_b = b, a, cost_a
            a = high - ratio * (high - low)
            cost_a = cost(a)
        else:
            low, a, cost_a = a, b, cost_b
            b = low + ratio * (high - low)
            cost_b = cost(b)
    return math.exp(0.5 * (low + high))


__all__ = ["FIT_RANGE", "bel_linear_bandwidth", "fit_low_pass_bandwidth", "low_pass"]
