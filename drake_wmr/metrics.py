"""Metrics of a tracking run, computed from its logged arrays.

Pure numpy, no Drake: every function takes plain arrays sampled on one time
base and returns plain Python values, so the metrics of a run are a
JSON-serialisable dict (:func:`compute_metrics`) and each metric can be
checked on a synthetic signal with a known answer.

Conventions shared by every function here:

- ``t`` is the time base, shape ``(N,)``, in seconds, finite and strictly
  increasing. ``N = 0`` and ``N = 1`` are allowed (a run that failed at once);
  the metrics of such runs are ``None`` or ``nan`` as documented.
- A signal is ``(N,)`` or ``(N, k)``. Per-column metrics return a ``float``
  for a 1-D signal and a ``list`` of ``k`` floats for a 2-D one, in column
  order (wheel torques are ``[right, left]``, controller channels ``[v, w]``).
- Times returned are instants on the time base of ``t`` (drake-wmr runs start
  at ``t = 0``, so they read as time since the start), resolved to one sample:
  "the first time x enters and stays within a band" is the time of the first
  sample from which every later sample is within the band; no interpolation.
- "Over t >= t0" means the samples with ``t >= t0`` (the window starts at the
  first sample at or after ``t0``).
- ``None`` means "never happened" (never settled, never reached the band,
  signal absent); ``math.nan`` means the statistic is undefined (empty
  window, zero duration, zero signal power). NaN samples in a signal count as
  outside any band.
- Bad input raises ``ValueError`` naming the argument, its value and the rule
  it breaks (``"band must be a finite number >= 0, got band=-0.1"``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from drake_wmr.systems.sliding_mode import terminal_convergence_time

#: Keys :func:`compute_metrics` needs in its ``result_like`` mapping.
REQUIRED_SIGNALS = ("t", "q", "q_r", "e", "s", "wheel_torque")
#: Keys it uses when present (absent or ``None``: the metric is ``None``).
OPTIONAL_SIGNALS = ("saturated", "wheel_slip", "mo", "ec", "f_true")

#: Keys of :func:`estimate_error`'s dict, as :func:`compute_metrics` names them.
ESTIMATE_KEYS = (
    "f_estimate_error",
    "f_estimate_error_v",
    "f_estimate_error_w",
    "f_estimate_rms",
    "f_true_rms",
    "f_constant_error",
)

#: Keys of each channel's dict returned by :func:`finite_time_check`.
FINITE_TIME_KEYS = (
    "t_reach_s",
    "e_at_reach",
    "t_zero_s",
    "measured_s",
    "predicted_s",
    "predicted_to_tol_s",
    "difference_s",
    "ratio",
)

# Relative spread of the sample intervals tolerated as "uniform sampling".
_UNIFORM_RTOL = 1e-6


def compute_metrics(
    result_like: Any,
    *,
    band: float = 0.01,
    steady_from: float | None = None,
    cutoff_hz: float = 50.0,
    l: float | Sequence[float] = 5.0,  # noqa: E741 (the paper's symbol)
    alpha: float = 3.0,
    beta: float = 5.0,
    s_band: float = 0.05,
    e_tol: float = 1e-3,
    slip_threshold: float = 0.05,
) -> dict[str, Any]:
    """All metrics of one run as a flat, JSON-serialisable dict.

    Args:
        result_like: a mapping of named arrays on one time base (a dict, an
            ``np.load``-ed ``.npz``), or an object with those attributes
            (a simulation result). Required: ``t`` (N,) s; ``q``, ``q_r``
            (N, >=2) poses [x m, y m, theta rad, ...]; ``e``, ``s`` (N, k)
            integrated velocity error and sliding variable per channel
            [v, w]; ``wheel_torque`` (N, k) N·m [right, left]. Optional
            (absent or ``None``: metric ``None``): ``saturated`` (N,) or
            (N, k) flags; ``wheel_slip`` (N, k) m/s per wheel; ``mo`` and
            ``ec`` (N, k) the controller's estimate of f (BEL's MO, an
            observer's f̂) and the emotional cue EC of eq. (33);
            ``f_true`` (N, k) the true lumped uncertainty f of eq. (26)
            (logged when the scenario asks, ``log.f_true``).
        band: position-error band of the settling time, m (>= 0).
        steady_from: start of the steady part, s; ``None`` picks it (below).
        cutoff_hz: cut-off of the high-frequency power share, Hz (> 0).
        l, alpha, beta: terminal sliding surface of eq. (18), for the
            finite-time prediction of eq. (34); ``l`` scalar or per channel.
        s_band: band of |s| that counts as "on the sliding surface" (>= 0).
        e_tol: tolerance of |e| that counts as "converged" (>= 0), in the
            channel's unit (m for v, rad for w).
        slip_threshold: |wheel slip| above which traction counts as lost,
            m/s (>= 0).

    Returns:
        A dict with these keys (lists are per column as documented above):

        - ``n_samples``: samples used; ``duration_s``: ``t[-1] - t[0]`` (nan
          if empty).
        - ``nonfinite_from_s``: ``None`` if every signal is finite; else the
          time of the first sample where any signal is NaN or infinite, and
          every metric below is computed on the samples before it (the valid
          prefix of a failed run: it describes that part only, so a run that
          failed while within the band shows as settled).
        - ``band_m``; ``settling_time_s``: :func:`settling_time` of the
          position error (``None`` if it never settles).
        - ``steady_from_s``, ``steady_from_source``: start of the steady part
          and why: ``"given"`` (``steady_from``), ``"settled"`` (the settling
          time) or ``"second_half"`` (never settled: ``t[0]`` plus half the
          duration). nan if there are no samples.
        - ``rms_error_m``, ``iae_m_s``: :func:`rms_after`, :func:`iae_after`
          of the position error over the steady part; ``final_error_m``: its
          last sample.
        - ``peak_torque_Nm``: :func:`peak_abs` of each wheel torque over the
          whole run (the first commands are often the largest).
        - ``tv_rate_Nm_per_s``: :func:`total_variation_rate`, and
          ``hf_power_share``: :func:`high_frequency_power_share` of each
          wheel torque over the steady part; ``cutoff_hz``.
        - ``time_saturated_s``: :func:`time_in_saturation` of "any column of
          ``saturated`` set".
        - ``peak_slip_m_s``: :func:`peak_wheel_slip` per wheel, over the
          whole run (the transient included);
          ``slip_onset_s``: first time any wheel's |slip| exceeds
          ``slip_threshold`` (``None`` if never or if slip is absent);
          ``time_slipping_s``: seconds of the whole run with any wheel's
          |slip| above ``slip_threshold`` (held to the next sample, as
          :func:`time_in_saturation`); ``peak_side_slip_m_s``:
          :func:`peak_side_slip` of the chassis over the whole run;
          ``slip_threshold_m_s``.
        - ``bel_rms_approx_error``: EC-based: RMS of ||EC - MO|| (N and N·m
          combined, as the paper's norm) over the steady part;
          ``bel_rms_approx_error_full``: over the whole run. EC is the
          controller's own, measured f (one sample late, from differences of
          the V it reads), not the true f.
        - Against the true f (``f_true`` given, else ``None``), over the
          steady part (:func:`estimate_error`): ``f_estimate_error``
          RMS(||f - mo||) / RMS(||f||) (1 for an estimate that stays zero),
          ``f_estimate_error_v``, ``f_estimate_error_w`` the same per
          channel, ``f_estimate_rms`` RMS(||f - mo||) [N and N·m combined]
          (these four also need ``mo``); ``f_true_rms`` RMS(||f||) and
          ``f_constant_error`` RMS(||f - mean f||) / RMS(||f||), the error
          of the best constant estimate (the mean of f over the window).
        - ``finite_time``: :func:`finite_time_check` per channel [v, w];
          ``finite_time_s_band``, ``finite_time_e_tol``.

    Raises:
        ValueError: a required signal is missing, shapes disagree, ``t`` is
            not strictly increasing or a parameter breaks its rule.
    """
    band = _nonnegative("band", band)
    cutoff_hz = _positive("cutoff_hz", cutoff_hz)
    s_band = _nonnegative("s_band", s_band)
    e_tol = _nonnegative("e_tol", e_tol)
    slip_threshold = _nonnegative("slip_threshold", slip_threshold)
    if steady_from is not None:
        steady_from = _finite("steady_from", steady_from)
    _check_surface(l, alpha, beta)

    signals = _read_signals(result_like)
    t = signals["t"]
    valid = _finite_prefix_length(signals)
    nonfinite_from = None if valid == t.size else float(t[valid])
    signals = {name: value[:valid] for name, value in signals.items()}
    t = signals["t"]
    n = t.size

    err = position_error(t, signals["q"], signals["q_r"])
    settled = settling_time(t, err, band)
    if steady_from is not None:
        start, source = steady_from, "given"
    elif settled is not None:
        start, source = settled, "settled"
    else:
        start = float(t[0] + 0.5 * (t[-1] - t[0])) if n else math.nan
        source = "second_half"

    steady = start if n else None  # no samples: every window is empty anyway
    torque = signals["wheel_torque"]
    metrics: dict[str, Any] = {
        "n_samples": int(n),
        "duration_s": float(t[-1] - t[0]) if n else math.nan,
        "nonfinite_from_s": nonfinite_from,
        "band_m": band,
        "settling_time_s": settled,
        "steady_from_s": start,
        "steady_from_source": source,
        "rms_error_m": rms_after(t, err, steady),
        "iae_m_s": iae_after(t, err, steady),
        "final_error_m": final_value(err),
        "peak_torque_Nm": peak_abs(torque),
        "tv_rate_Nm_per_s": total_variation_rate(t, torque, steady),
        "hf_power_share": high_frequency_power_share(t, torque, steady, cutoff_hz),
        "cutoff_hz": cutoff_hz,
        "time_saturated_s": None,
        "peak_slip_m_s": None,
        "slip_onset_s": None,
        "time_slipping_s": None,
        "peak_side_slip_m_s": None,
        "slip_threshold_m_s": slip_threshold,
        "bel_rms_approx_error": None,
        "bel_rms_approx_error_full": None,
        **dict.fromkeys(ESTIMATE_KEYS),
        "finite_time": finite_time_check(
            t, signals["e"], signals["s"], l, alpha, beta, s_band, e_tol
        ),
        "finite_time_s_band": s_band,
        "finite_time_e_tol": e_tol,
    }
    saturated = signals.get("saturated")
    if saturated is not None:
        any_column = _as_2d(saturated).max(axis=1, initial=0.0)
        metrics["time_saturated_s"] = time_in_saturation(t, any_column)
    slip = signals.get("wheel_slip")
    if slip is not None:
        metrics["peak_slip_m_s"] = peak_wheel_slip(slip)
        largest = np.abs(_as_2d(slip)).max(axis=1, initial=0.0)
        metrics["slip_onset_s"] = first_time_above(t, largest, slip_threshold)
        metrics["time_slipping_s"] = time_in_saturation(
            t, (largest > slip_threshold).astype(float)
        )
        metrics["peak_side_slip_m_s"] = peak_side_slip(t, signals["q"])
    ec, mo = signals.get("ec"), signals.get("mo")
    if ec is not None and mo is not None:
        norm, metrics["bel_rms_approx_error_full"] = approximation_error(t, ec, mo)
        metrics["bel_rms_approx_error"] = rms_after(t, norm, steady)
    f_true = signals.get("f_true")
    if f_true is not None:
        metrics.update(estimate_error(t, f_true, mo, steady))
    return metrics


def position_error(t: Any, q: Any, q_r: Any) -> np.ndarray:
    """Planar position error ||(x_r - x, y_r - y)|| per sample, m.

    Args:
        t: time base (N,), s (checked, used for the length only).
        q, q_r: robot and reference poses (N, >=2), columns [x, y, ...] in m.

    Returns:
        Array (N,), m.
    """
    t = _time("t", t)
    q = _signal("q", q, t.size, min_columns=2)
    q_r = _signal("q_r", q_r, t.size, min_columns=2)
    return np.hypot(q_r[:, 0] - q[:, 0], q_r[:, 1] - q[:, 1])


def settling_time(
    t: Any, err: Any, band: float = 0.01
) -> float | None | list[float | None]:
    """First time after which ``err`` stays <= ``band`` until the end, s.

    The time of the first sample k with ``err[j] <= band`` for every j >= k
    (the band edge counts as inside; NaN as outside). ``t[0]`` (0 for a run
    starting at 0) if ``err`` is within the band from the start, ``None`` if
    the last sample is outside (never settles) or there are no samples.

    Args:
        t: time base (N,), s.
        err: error (N,) or (N, k), per column, in the band's unit.
        band: the band, >= 0 (default 0.01 m, the 1 cm of the study).
    """
    t = _time("t", t)
    band = _nonnegative("band", band)
    err, one_d = _columns("err", err, t.size)
    times = []
    for column in err.T:
        k = _first_index_staying(column <= band)
        times.append(None if k is None else float(t[k]))
    return times[0] if one_d else times


def rms_after(t: Any, err: Any, t0: float | None = None) -> float | list[float]:
    """Root mean square of ``err`` over the samples with t >= t0.

    ``sqrt(mean(err[t >= t0] ** 2))``: samples weigh equally (the logs are
    uniformly sampled). nan if no sample has t >= t0.

    Args:
        t: time base (N,), s.
        err: signal (N,) or (N, k), per column.
        t0: start of the window, s; ``None`` for ``t[0]`` (the whole run).
    """
    t = _time("t", t)
    err, one_d = _columns("err", err, t.size)
    window = err[_window(t, t0)]
    if window.shape[0] == 0:
        values = [math.nan] * err.shape[1]
    else:
        values = np.sqrt(np.mean(window**2, axis=0)).tolist()
    return _per_column(values, one_d)


def iae_after(t: Any, err: Any, t0: float | None = None) -> float | list[float]:
    """Integral of |err| dt over the samples with t >= t0 (trapezoidal rule).

    In the signal's unit times seconds (m·s for the position error). 0 for a
    window of a single sample (zero length), nan for an empty window.

    Args:
        t: time base (N,), s.
        err: signal (N,) or (N, k), per column.
        t0: start of the window, s; ``None`` for ``t[0]``.
    """
    t = _time("t", t)
    err, one_d = _columns("err", err, t.size)
    mask = _window(t, t0)
    if not mask.any():
        values = [math.nan] * err.shape[1]
    else:
        values = np.trapezoid(np.abs(err[mask]), t[mask], axis=0).tolist()
    return _per_column(values, one_d)


def final_value(x: Any) -> float | list[float]:
    """Last sample of ``x`` (N,) or (N, k), per column; nan if empty.

    Args:
        x: signal (N,) or (N, k), any unit (the result has the same); a
            float for (N,), a list of k floats for (N, k).
    """
    x, one_d = _columns("x", x, None)
    values = x[-1].tolist() if x.shape[0] else [math.nan] * x.shape[1]
    return _per_column(values, one_d)


def peak_abs(u: Any) -> float | list[float]:
    """max |u| of ``u`` (N,) or (N, k), per column; nan if empty (or NaN in u).

    Args:
        u: signal (N,) or (N, k), e.g. wheel torques in N m; the result has
            its unit, a float for (N,), a list of k floats for (N, k).
    """
    u, one_d = _columns("u", u, None)
    values = np.abs(u).max(axis=0).tolist() if u.shape[0] else [math.nan] * u.shape[1]
    return _per_column(values, one_d)


def peak_wheel_slip(slip: Any) -> float | list[float]:
    """Peak |wheel slip| per wheel, m/s (:func:`peak_abs` of ``slip``).

    Args:
        slip: wheel slip (N, 2) [right, left], m/s (the ``wheel_slip``
            signal), or (N,) for one wheel.
    """
    return peak_abs(slip)


def peak_side_slip(t: Any, q: Any) -> float:
    """Largest |lateral velocity| of the chassis, m/s (0 for fewer than two samples).

    The chassis's velocity across its heading, from the logged pose by
    differences between consecutive samples k, k+1:

        u_k = −sin θ̄ (x_{k+1} − x_k)/Δt + cos θ̄ (y_{k+1} − y_k)/Δt,
        θ̄ = (θ_k + θ_{k+1})/2,

    exact for motion along a circular arc between the samples and O(Δt²)
    otherwise. A robot whose wheels roll without sliding sideways has
    u = 0; on the contact plant u is its side-slip.

    Args:
        t: time base (N,), s.
        q: poses (N, >=3) [x m, y m, θ rad].
    """
    t = _time("t", t)
    q = _float_array("q", q)
    if t.size < 2:
        return 0.0
    dt = np.diff(t)
    heading = 0.5 * (q[1:, 2] + q[:-1, 2])
    across = (
        -np.sin(heading) * np.diff(q[:, 0]) + np.cos(heading) * np.diff(q[:, 1])
    ) / dt
    return float(np.max(np.abs(across)))


def first_time_above(t: Any, x: Any, threshold: float) -> float | None:
    """Time of the first sample with ``x > threshold``; ``None`` if never.

    Args:
        t: time base (N,), s.
        x: signal (N,).
        threshold: the level, finite.
    """
    t = _time("t", t)
    threshold = _finite("threshold", threshold)
    x = _signal("x", x, t.size, one_d=True)
    above = np.flatnonzero(x > threshold)
    return float(t[above[0]]) if above.size else None


def time_in_saturation(t: Any, saturated_flag: Any) -> float | list[float]:
    """Seconds during which ``saturated_flag > 0.5``, per column.

    Each sample's flag is held until the next sample (zero-order hold, as
    the controller holds its output): the sum of ``t[k+1] - t[k]`` over the
    samples k < N - 1 with the flag set; the last sample adds nothing. 0 for
    fewer than two samples.

    Args:
        t: time base (N,), s.
        saturated_flag: (N,) or (N, k) flags (bool or 0/1).
    """
    t = _time("t", t)
    flag, one_d = _columns("saturated_flag", saturated_flag, t.size)
    held = np.diff(t)[:, None] * (flag[:-1] > 0.5)
    return _per_column(held.sum(axis=0).tolist(), one_d)


def approximation_error(
    t: Any, ec: Any, mo: Any, t0: float | None = None
) -> tuple[np.ndarray, float]:
    """BEL approximation error ||EC - MO|| per sample, and its RMS over t >= t0.

    EC (eq. 33) is what the BEL output MO should approximate (the lumped
    uncertainty f of eq. 26); the norm is over the channels [v, w] (N and
    N·m combined, as in the paper).

    Args:
        t: time base (N,), s.
        ec, mo: emotional cue and model output (N, k).
        t0: start of the RMS window, s; ``None`` for ``t[0]``.

    Returns:
        ``(norm, rms)``: the array (N,) and :func:`rms_after` of it (nan if
        the window is empty).
    """
    t = _time("t", t)
    ec, _ = _columns("ec", ec, t.size)
    mo, _ = _columns("mo", mo, t.size)
    if ec.shape != mo.shape:
        raise ValueError(
            f"mo must have the shape of ec {ec.shape}, got mo.shape={mo.shape}"
        )
    norm = np.sqrt(np.sum((ec - mo) ** 2, axis=1))
    return norm, rms_after(t, norm, t0)


def estimate_error(
    t: Any, f_true: Any, f_hat: Any = None, t0: float | None = None
) -> dict[str, Any]:
    """A controller's estimate f̂ against the true lumped uncertainty f, over t >= t0.

    Norms are over the channels [v, w] (N and N·m combined, as the paper's
    ||f − MO|| of eq. 27); samples pair by index (f at the log instant t_k
    with the estimate logged at t_k: see docs/systems.md, "The true lumped
    uncertainty f", for what each is at t_k).

    Args:
        t: time base (N,), s.
        f_true: the true f (N, k), ``f_true`` of a run [N, N·m].
        f_hat: the estimate (N, k), the ``mo`` signal (BEL's MO, DOB-TSMC's
            f̂), or None (only the two metrics of f itself).
        t0: start of the window, s; ``None`` for ``t[0]``.

    Returns:
        The :data:`ESTIMATE_KEYS`: ``f_estimate_error`` RMS(||f − f̂||) /
        RMS(||f||), ``f_estimate_error_v`` and ``f_estimate_error_w`` the
        same per channel (of a two-channel f), ``f_estimate_rms``
        RMS(||f − f̂||) (these four None without ``f_hat``), ``f_true_rms``
        RMS(||f||), ``f_constant_error`` RMS(||f − f̄||) / RMS(||f||) with f̄
        the mean of f over the window (the best constant estimate). nan for
        an empty window or f = 0 there.
    """
    t = _time("t", t)
    f_true, _ = _columns("f_true", f_true, t.size)
    window = _window(t, t0)
    f = f_true[window]
    result: dict[str, Any] = dict.fromkeys(ESTIMATE_KEYS)
    if f.shape[0] == 0:
        result.update(f_true_rms=math.nan, f_constant_error=math.nan)
    else:
        size = _rms_norm(f)
        result["f_true_rms"] = size
        result["f_constant_error"] = _ratio(_rms_norm(f - f.mean(axis=0)), size)
    if f_hat is None:
        return result
    f_hat, _ = _columns("f_hat", f_hat, t.size)
    if f_hat.shape != f_true.shape:
        raise ValueError(
            f"f_hat must have the shape of f_true {f_true.shape}, "
            f"got f_hat.shape={f_hat.shape}"
        )
    if f.shape[0] == 0:
        result.update(
            f_estimate_error=math.nan,
            f_estimate_rms=math.nan,
            f_estimate_error_v=math.nan,
            f_estimate_error_w=math.nan,
        )
        return result
    miss = f - f_hat[window]
    result["f_estimate_rms"] = _rms_norm(miss)
    result["f_estimate_error"] = _ratio(result["f_estimate_rms"], result["f_true_rms"])
    if f.shape[1] == 2:
        for j, channel in enumerate(("v", "w")):
            result[f"f_estimate_error_{channel}"] = _ratio(
                float(np.sqrt(np.mean(miss[:, j] ** 2))),
                float(np.sqrt(np.mean(f[:, j] ** 2))),
            )
    return result


def _rms_norm(x: np.ndarray) -> float:
    """RMS over the rows of the row norms of ``x`` (N, k)."""
    return float(np.sqrt(np.mean(np.sum(x**2, axis=1))))


def _ratio(value: float, size: float) -> float:
    return value / size if size > 0 else math.nan


def total_variation_rate(
    t: Any, u: Any, t0: float | None = None
) -> float | list[float]:
    """Total variation per second of ``u`` over t >= t0, per column.

    ``sum_k |u[k+1] - u[k]| / (t_last - t_first)`` over the window's samples,
    in the signal's unit per second (N·m/s for a wheel torque): a measure of
    chattering. A sine of amplitude A and frequency f sampled at its peaks
    gives 4 A f. nan for a window of fewer than two samples.

    Args:
        t: time base (N,), s.
        u: signal (N,) or (N, k).
        t0: start of the window, s; ``None`` for ``t[0]``.
    """
    t = _time("t", t)
    u, one_d = _columns("u", u, t.size)
    mask = _window(t, t0)
    tw, uw = t[mask], u[mask]
    if tw.size < 2:
        return _per_column([math.nan] * u.shape[1], one_d)
    variation = np.abs(np.diff(uw, axis=0)).sum(axis=0)
    return _per_column((variation / (tw[-1] - tw[0])).tolist(), one_d)


def high_frequency_power_share(
    t: Any, u: Any, t0: float | None = None, cutoff_hz: float = 50.0
) -> float | list[float]:
    """Share of the power of ``u`` above ``cutoff_hz`` over t >= t0, per column.

    Over the window's n samples (uniform interval dt required), the mean is
    removed and the one-sided power spectrum P_k = w_k |FFT(u)_k|^2 at the
    frequencies f_k = k / (n dt) is formed (w_k = 2, except 1 at 0 Hz and at
    Nyquist), so that sum_k P_k is the signal's power (Parseval). The share
    is ``sum(P_k, f_k > cutoff_hz) / sum(P_k)``, in [0, 1]: for
    ``A1 sin(2 pi 5 t) + A2 sin(2 pi 200 t)`` and a 50 Hz cut-off it is
    ``A2^2 / (A1^2 + A2^2)``. No window function: leakage moves power across
    the cut-off only for components close to it. nan if the window has fewer
    than two samples or the signal is constant there (no power).

    A window of more than :data:`FFT_EXACT_LENGTH` samples is shortened at
    its start to the nearest length with no prime factor above 7 (0.6 % shorter
    for the 598 941 samples of a 600 s run): an FFT of a length with a large
    prime factor needs many times the signal's memory (measured: 118 MB for
    that run). The columns are transformed one at a time.

    Args:
        t: time base (N,), s.
        u: signal (N,) or (N, k).
        t0: start of the window, s; ``None`` for ``t[0]``.
        cutoff_hz: the cut-off, Hz (> 0); components at exactly the cut-off
            count as below it.

    Raises:
        ValueError: ``t`` is not uniformly sampled over the window.
    """
    t = _time("t", t)
    u, one_d = _columns("u", u, t.size)
    cutoff_hz = _positive("cutoff_hz", cutoff_hz)
    mask = _window(t, t0)
    tw, uw = t[mask], u[mask]
    n = tw.size
    if n < 2:
        return _per_column([math.nan] * u.shape[1], one_d)
    dt = np.diff(tw)
    if dt.max() - dt.min() > _UNIFORM_RTOL * dt.mean():
        raise ValueError(
            "t must be uniformly sampled over the window of "
            "high_frequency_power_share (t >= t0), got sample intervals from "
            f"{dt.min():.9g} s to {dt.max():.9g} s"
        )
    if n > FFT_EXACT_LENGTH:
        keep = _smooth_length(n)
        tw, uw, n = tw[n - keep :], uw[n - keep :], keep
    weight = np.full(n // 2 + 1, 2.0)
    weight[0] = 1.0
    if n % 2 == 0:
        weight[-1] = 1.0
    above = np.fft.rfftfreq(n, d=float(dt.mean())) > cutoff_hz
    shares = []
    for j in range(u.shape[1]):
        column = uw[:, j]
        if np.ptp(column) == 0.0:
            shares.append(math.nan)
            continue
        power = weight * np.abs(np.fft.rfft(column - column.mean())) ** 2
        shares.append(float(power[above].sum() / power.sum()))
    return _per_column(shares, one_d)


#: Windows up to this many samples are transformed as they are (every run of
#: the built-in study); longer ones are shortened to a 7-smooth length.
FFT_EXACT_LENGTH = 65_536


def _smooth_length(n: int) -> int:
    """The largest m <= n whose prime factors are all 2, 3, 5 or 7."""
    lengths = [1]
    for prime in (2, 3, 5, 7):
        grown = []
        for m in lengths:
            while m <= n:
                grown.append(m)
                m *= prime
        lengths = grown
    return max(lengths)


def finite_time_check(
    t: Any,
    e: Any,
    s: Any,
    l: float | Sequence[float],  # noqa: E741 (the paper's symbol)
    alpha: float,
    beta: float,
    s_band: float,
    e_tol: float,
) -> dict[str, Any] | list[dict[str, Any]]:
    """Measured against predicted finite-time convergence, per channel.

    On the terminal sliding surface of eq. (18), s = ė + l e^(α/β) = 0, each
    channel obeys ė = -l e^(α/β), whose solution reaches e = 0 exactly

        t_s = β / (l (β - α)) |e(t_reach)|^(1 - α/β)

    after reaching the surface (eq. 34, per channel as paper/NOTES.md item 9
    reads it; 0.5 |e|^0.4 for l = 5, α = 3, β = 5). Per channel:

    - ``t_reach_s``: first time |s| enters and stays within ``s_band``
      (:func:`settling_time` of |s|), ``None`` if never;
    - ``e_at_reach``: e (signed) at that sample;
    - ``t_zero_s``: first time at or after ``t_reach_s`` from which |e| stays
      <= ``e_tol`` until the end, ``None`` if never;
    - ``measured_s``: ``t_zero_s - t_reach_s``;
    - ``predicted_s``: t_s of eq. (34) from ``e_at_reach``;
    - ``predicted_to_tol_s``: the same solution's time to reach |e| = e_tol,
      β/(l(β-α)) (|e_reach|^(1-α/β) - e_tol^(1-α/β)) (0 if already within),
      the like-for-like prediction for ``measured_s``;
    - ``difference_s``: ``measured_s - predicted_s``; ``ratio``:
      ``measured_s / predicted_s`` (nan if ``predicted_s`` is 0).

    Times and derived values are ``None`` when the event never happened.
    Sampling resolves ``measured_s`` to one sample.

    Args:
        t: time base (N,), s.
        e, s: integrated velocity error and sliding variable, (N,) or (N, k).
        l: surface gain (> 0), scalar or one per channel.
        alpha, beta: surface exponents, 0 < alpha < beta.
        s_band: band of |s|, >= 0.
        e_tol: tolerance of |e|, >= 0.

    Returns:
        One dict for a 1-D ``e``, a list of dicts (one per column) otherwise.
    """
    t = _time("t", t)
    e, one_d = _columns("e", e, t.size)
    s, _ = _columns("s", s, t.size)
    if s.shape != e.shape:
        raise ValueError(f"s must have the shape of e {e.shape}, got s.shape={s.shape}")
    gains = _check_surface(l, alpha, beta, channels=e.shape[1])
    s_band = _nonnegative("s_band", s_band)
    e_tol = _nonnegative("e_tol", e_tol)
    checks = []
    for j in range(e.shape[1]):
        check: dict[str, Any] = dict.fromkeys(FINITE_TIME_KEYS)
        checks.append(check)
        k_reach = _first_index_staying(np.abs(s[:, j]) <= s_band)
        if k_reach is None:
            continue
        e_reach = float(e[k_reach, j])
        predicted = terminal_convergence_time(e_reach, gains[j], alpha, beta)
        check["t_reach_s"] = float(t[k_reach])
        check["e_at_reach"] = e_reach
        check["predicted_s"] = predicted
        check["predicted_to_tol_s"] = max(
            predicted - terminal_convergence_time(e_tol, gains[j], alpha, beta), 0.0
        )
        k_zero = _first_index_staying(np.abs(e[:, j]) <= e_tol)
        if k_zero is None:
            continue
        measured = float(t[max(k_zero, k_reach)] - t[k_reach])
        check["t_zero_s"] = float(t[max(k_zero, k_reach)])
        check["measured_s"] = measured
        check["difference_s"] = measured - predicted
        check["ratio"] = measured / predicted if predicted > 0 else math.nan
    return checks[0] if one_d else checks


# --- helpers -----------------------------------------------------------------


def _first_index_staying(inside: np.ndarray) -> int | None:
    """First k with inside[j] for every j >= k; None if the last is outside."""
    if inside.size == 0:
        return None
    outside = np.flatnonzero(~inside)
    if outside.size == 0:
        return 0
    k = int(outside[-1]) + 1
    return k if k < inside.size else None


def _window(t: np.ndarray, t0: float | None) -> np.ndarray:
    if t0 is None:
        return np.ones(t.size, dtype=bool)
    return t >= _finite("t0", t0)


def _per_column(values: list[float], one_d: bool) -> float | list[float]:
    values = [float(v) for v in values]
    return values[0] if one_d else values


def _time(name: str, t: Any) -> np.ndarray:
    """t as a float array (N,), finite and strictly increasing."""
    t = _float_array(name, t)
    if t.ndim != 1:
        raise ValueError(
            f"{name} must be one-dimensional (N,), got {name}.shape={t.shape}"
        )
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"{name} must be finite, got {name}[{k}]={float(t[k])!r}")
    steps = np.flatnonzero(np.diff(t) <= 0)
    if steps.size:
        k = int(steps[0]) + 1
        raise ValueError(
            f"{name} must be strictly increasing, got "
            f"{name}[{k}]={float(t[k])!r} after {name}[{k - 1}]={float(t[k - 1])!r}"
        )
    return t


def _columns(name: str, x: Any, n: int | None) -> tuple[np.ndarray, bool]:
    """x (N,) or (N, k) as a float array (N, k), and whether it was 1-D."""
    x = _signal(name, x, n)
    return _as_2d(x), x.ndim == 1


def _as_2d(x: np.ndarray) -> np.ndarray:
    return x[:, None] if x.ndim == 1 else x


def _signal(
    name: str, x: Any, n: int | None, *, min_columns: int = 1, one_d: bool = False
) -> np.ndarray:
    """x as a float array (N,) or (N, k) with N == n (when n is given)."""
    x = _float_array(name, x)
    if x.ndim not in ((1,) if one_d else (1, 2)):
        shapes = "(N,)" if one_d else "(N,) or (N, k)"
        raise ValueError(f"{name} must have shape {shapes}, got {name}.shape={x.shape}")
    if n is not None and x.shape[0] != n:
        raise ValueError(
            f"{name} must have as many rows as t has samples ({n}), "
            f"got {name}.shape={x.shape}"
        )
    columns = 1 if x.ndim == 1 else x.shape[1]
    if columns < min_columns:
        raise ValueError(
            f"{name} must have at least {min_columns} columns, "
            f"got {name}.shape={x.shape}"
        )
    return x


def _float_array(name: str, x: Any) -> np.ndarray:
    try:
        return np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be an array of numbers, got {name}={x!r}"
        ) from None


def _finite(name: str, value: Any) -> float:
    number = _number(value)
    if not math.isfinite(number):
        raise ValueError(f"{name} must be a finite number, got {name}={value!r}")
    return number


def _nonnegative(name: str, value: Any) -> float:
    number = _number(value)
    if not (math.isfinite(number) and number >= 0):
        raise ValueError(f"{name} must be a finite number >= 0, got {name}={value!r}")
    return number


def _positive(name: str, value: Any) -> float:
    number = _number(value)
    if not (math.isfinite(number) and number > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {name}={value!r}")
    return number


def _number(value: Any) -> float:
    """float(value), or nan if value is not a number."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _check_surface(
    l: Any,  # noqa: E741 (the paper's symbol)
    alpha: Any,
    beta: Any,
    channels: int | None = None,
) -> list[float]:
    """Validate l > 0 (scalar or per channel) and 0 < alpha < beta; l per channel."""
    alpha = _positive("alpha", alpha)
    beta = _positive("beta", beta)
    if not alpha < beta:
        raise ValueError(
            f"alpha must be smaller than beta, got alpha={alpha!r}, beta={beta!r}"
        )
    gains = list(np.ravel(_float_array("l", l)))
    if channels is not None and len(gains) == 1:
        gains *= channels
    if channels is not None and len(gains) != channels:
        raise ValueError(
            f"l must be a number or have one entry per channel ({channels}), "
            f"got l={l!r}"
        )
    for gain in gains:
        if not (math.isfinite(gain) and gain > 0):
            raise ValueError(f"l must be positive and finite, got l={l!r}")
    return [float(gain) for gain in gains]


def _read_signals(result_like: Any) -> dict[str, np.ndarray]:
    """The named arrays of a run, checked against each other."""

    def get(name: str) -> Any:
        if isinstance(result_like, Mapping):
            return result_like[name] if name in result_like else None
        return getattr(result_like, name, None)

    signals: dict[str, np.ndarray] = {}
    for name in REQUIRED_SIGNALS:
        value = get(name)
        if value is None:
            raise ValueError(
                f"result_like must contain the signal {name!r} "
                f"(required: {', '.join(REQUIRED_SIGNALS)})"
            )
        signals[name] = value
    t = _time("t", signals["t"])
    signals["t"] = t
    for name in REQUIRED_SIGNALS[1:]:
        signals[name] = _signal(name, signals[name], t.size)
    for name in OPTIONAL_SIGNALS:
        value = get(name)
        if value is not None:
            signals[name] = _signal(name, value, t.size)
    return signals


def _finite_prefix_length(signals: dict[str, np.ndarray]) -> int:
    """Number of leading samples at which every signal is finite."""
    n = signals["t"].size
    finite = np.ones(n, dtype=bool)
    for value in signals.values():
        finite &= np.isfinite(_as_2d(value)).all(axis=1)
    bad = np.flatnonzero(~finite)
    return int(bad[0]) if bad.size else n
