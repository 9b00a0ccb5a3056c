"""The record of one run of a study, its metrics, and the number formatting its
tables share."""

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from drake_wmr.change_metrics import change_metrics, rms_error_from
from drake_wmr.metrics import ESTIMATE_KEYS, compute_metrics, peak_abs
from drake_wmr.status import TrackingCriteria


@dataclass
class RunSummary:
    """One run of a study: where its files are and what it measured.

    ``controller`` is the entry's name (its label), ``controller_type`` the
    entry's type name (``"Tsmc"``), ``paper_role`` which of the paper's
    controllers it is (``"tsmc"``, or None); ``variant`` is True for an
    ablation entry.
    """

    scenario: str
    plant: str
    controller: str
    controller_type: str
    status: str
    failure: str | None
    failure_time: float | None
    metrics: dict
    files: dict = field(default_factory=dict)
    wall_time_s: float = math.nan
    # True for an entry of the scenario's ``ablation``.
    variant: bool = False
    # The entry's description (shown in the ablation table).
    description: str = ""
    # "smc", "tsmc" or "bel_tsmc" for the paper's controllers, else None.
    paper_role: str | None = None
    # The status's reason, one plain sentence (drake_wmr.status).
    reason: str = ""
    # "fused" or "modular": which loop ran.
    structure: str = ""
    # The fused loop's kernels: "compiled" or "python" ("" for modular).
    step: str = ""


def run_metrics(
    result, entry, criteria: TrackingCriteria, change_times: Sequence[float] = ()
) -> dict:
    """Every metric of one run, as the study and the sweeps report them.

    :func:`drake_wmr.metrics.compute_metrics` with the entry's terminal
    surface and the scenario's band, then: a metric that does not apply to
    the run is None (eq. 34 for a controller without a terminal surface,
    slip on the ideal plant, BEL metrics without a learner), plus the
    traction and motor limits, traction control's friction estimate, the
    peak torque demand, the real-time factor and the RMS of BEL's EC over
    the steady part.

    Args:
        result: the :class:`~drake_wmr.results.SimulationResult`.
        entry: the run's controller entry (its terminal surface, if any).
        criteria: the scenario's tracking criteria (band, slip threshold,
            recovery band).
        change_times: the scenario's change times [s]
            (:meth:`~drake_wmr.scenario.Scenario.change_times`).
    """
    surface = entry.terminal_surface()
    metrics = compute_metrics(
        result.as_mapping(),
        band=criteria.band,
        slip_threshold=criteria.slip_threshold,
        **(surface or {}),
    )
    if surface is None:  # eq. (34) is about terminal surfaces only
        metrics["finite_time"] = None
    if not result.metadata.get("measures_slip", True):  # rolling is enforced
        metrics["peak_slip_m_s"] = None
        metrics["slip_onset_s"] = None
        metrics["time_slipping_s"] = None
        metrics["peak_side_slip_m_s"] = None
    if not result.metadata.get("learner"):  # no MO, EC: no estimate metrics
        metrics["bel_rms_approx_error"] = None
        metrics["bel_rms_approx_error_full"] = None
        for name in ESTIMATE_KEYS[:4]:  # the estimate's (f's own stay)
            metrics[name] = None
    metrics["traction_limit_Nm"] = result.metadata.get("traction_limit_Nm")
    metrics["torque_limit_Nm"] = result.metadata.get("torque_limit")
    # Traction control's estimate of the floor (None when it is off).
    metrics["friction_estimate"] = result.metadata.get("friction_estimate")
    metrics["peak_torque_demand_Nm"] = max_of(
        peak_abs(result.signals["wheel_torque_demand"])
    )
    metrics["real_time_factor"] = result.metadata.get("real_time_factor")
    metrics["bel_rms_ec"] = _rms_after(
        result.t, result.signals["ec"], metrics.get("steady_from_s")
    )
    # EC-based: how far the controller's estimate of f (BEL's MO, an
    # observer's f̂) is from its measured f (EC, eq. 33), relative to EC: 1
    # for an estimate that is zero. Against the true f: f_estimate_error
    # (compute_metrics, when the run logged f_true).
    error, size = metrics.get("bel_rms_approx_error"), metrics["bel_rms_ec"]
    metrics["f_estimate_error_ec"] = (
        None if error is None or not size else float(error) / float(size)
    )
    metrics.update(
        change_metrics(
            result.t,
            result.signals["q"],
            result.signals["q_r"],
            list(change_times),
            criteria.recovery_band,
        )
    )
    metrics["rms_error_compared_m"] = rms_error_from(
        result.t, result.signals["q"], result.signals["q_r"], criteria.compare_from
    )
    return metrics


def ec_estimate_error(metrics: dict) -> float | None:
    """The EC-based RMS(EC − estimate) / RMS(EC) of a run's metrics.

    ``f_estimate_error_ec``; a record written before that name existed
    (no such key) kept it as ``f_estimate_error``, which now means the
    error against the true f.

    Args:
        metrics: a run's metrics (:func:`run_metrics`, or read back).
    """
    if "f_estimate_error_ec" in metrics:
        return metrics["f_estimate_error_ec"]
    return metrics.get("f_estimate_error")


def _rms_after(t, values, t0) -> float | None:
    """RMS of the vector norm of ``values`` over t ≥ t0 (None if all zero)."""
    if t0 is None or not len(t):
        return None
    rows = np.asarray(values)[np.asarray(t) >= t0]
    if not len(rows) or not np.any(rows):
        return None
    return float(np.sqrt(np.mean(np.sum(rows.reshape(len(rows), -1) ** 2, axis=1))))


def max_of(values):
    """The largest non-None, non-NaN value of ``values`` (None if there is none).

    Args:
        values: a list of numbers or None, or None.
    """
    if values is None:
        return None
    values = [v for v in values if v is not None and not math.isnan(v)]
    return max(values) if values else None


def mean_of(values):
    """The mean of the non-None, non-NaN values of ``values`` (None if none).

    Args:
        values: a list of numbers or None, or None.
    """
    if values is None:
        return None
    values = [v for v in values if v is not None and not math.isnan(v)]
    return sum(values) / len(values) if values else None


def fmt(value, pattern: str = "{:.2f}") -> str:
    """``value`` formatted with ``pattern``; "–" for None or NaN.

    Args:
        value: a number or None.
        pattern: a ``str.format`` pattern.
    """
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return pattern.format(value)


__all__ = ["RunSummary", "fmt", "max_of", "mean_of", "run_metrics"]
