"""Peak error and recovery time after each of a scenario's changes, and the
RMS error over one window for every controller.

A scenario knows when it changes what the controllers must follow
(:meth:`drake_wmr.scenario.Scenario.change_times`: each ramp of a
``reference_speed`` schedule, a disturbance step). For change i at c_i, its
window runs to the next change (or the end of the run), and with e(t) the
position error ||(x, y) − (x_r, y_r)||:

- the **peak error** is max e(t) over the window;
- the **recovery time** is the time from c_i to the first sample after the
  last one in the window with e > ``recovery_band``
  (``tracking.recovery_band``, 1 mm by default): from then on to the next
  change the error stays within the band. 0 if it never leaves the band;
  None (not recovered) if it is outside at the window's last sample.

A run's metrics hold the worst of its changes (``change_peak_error_m``,
``change_recovery_s``: None if any change was not recovered), the mean of the
peaks (``change_mean_peak_error_m``), how many were not recovered
(``change_unrecovered``) and every change's values (``change_response``,
nested, so not a table column).

``rms_error_compared_m`` is the RMS position error over t ≥
``tracking.compare_from`` (None when that is not set): one window for every
controller of a comparison, where ``rms_error_m`` starts at each run's own
settling time.
"""

import math
from typing import Any

import numpy as np

from drake_wmr.metrics import position_error


def change_response(
    t: Any, error: Any, change_times: list[float], recovery_band: float
) -> list[dict]:
    """Per change: ``{"time_s", "peak_error_m", "recovery_s"}`` (module docstring).

    A change without a sample in its window is left out.

    Args:
        t: sample times (N,) [s], increasing.
        error: the position error at those times (N,) [m].
        change_times: the changes' times [s], increasing.
        recovery_band: the band the error must stay within [m] (> 0).
    """
    t = np.asarray(t, dtype=float)
    error = np.asarray(error, dtype=float)
    changes = [float(c) for c in change_times]
    out = []
    for i, start in enumerate(changes):
        end = changes[i + 1] if i + 1 < len(changes) else math.inf
        window = np.flatnonzero((t >= start) & (t < end))
        if not len(window):
            continue
        values = error[window]
        outside = np.flatnonzero(values > recovery_band)
        if not len(outside):
            recovery = 0.0
        elif outside[-1] == len(window) - 1:
            recovery = None
        else:
            recovery = float(t[window[outside[-1] + 1]] - start)
        out.append(
            {
                "time_s": start,
                "peak_error_m": float(values.max()),
                "recovery_s": recovery,
            }
        )
    return out


def rms_error_from(t: Any, q: Any, q_r: Any, start: float | None) -> float | None:
    """RMS of the position error over t ≥ ``start`` [m] (None: no start, or
    no sample there).

    Args:
        t: sample times (N,) [s].
        q, q_r: robot and reference poses (N, 3) [m, m, rad].
        start: the window's start [s], or None.
    """
    if start is None:
        return None
    t = np.asarray(t, dtype=float)
    inside = t >= start
    if not inside.any():
        return None
    error = position_error(t, q, q_r)[inside]
    return float(np.sqrt(np.mean(error**2)))


def change_metrics(
    t: Any, q: Any, q_r: Any, change_times: list[float], recovery_band: float
) -> dict:
    """The run's change metrics (module docstring); all None without changes.

    Args:
        t: sample times (N,) [s].
        q, q_r: robot and reference poses (N, 3) [m, m, rad].
        change_times: the scenario's change times [s].
        recovery_band: ``tracking.recovery_band`` [m].
    """
    metrics: dict[str, Any] = {
        "change_peak_error_m": None,
        "change_mean_peak_error_m": None,
        "change_recovery_s": None,
        "change_unrecovered": None,
        "change_response": None,
    }
    if not change_times or not len(t):
        return metrics
    changes = change_response(t, position_error(t, q, q_r), change_times, recovery_band)
    if not changes:
        return metrics
    peaks = [c["peak_error_m"] for c in changes]
    recoveries = [c["recovery_s"] for c in changes]
    unrecovered = sum(r is None for r in recoveries)
    metrics.update(
        change_peak_error_m=max(peaks),
        change_mean_peak_error_m=float(np.mean(peaks)),
        change_recovery_s=None if unrecovered else max(recoveries),
        change_unrecovered=unrecovered,
        change_response={"recovery_band_m": recovery_band, "changes": changes},
    )
    return metrics


__all__ = ["change_metrics", "change_response", "rms_error_from"]
