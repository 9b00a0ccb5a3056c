"""A run's status, with the reason in one plain sentence.

``ok``
    tracked: within the scenario's position band from some time on, to the
    end, with no failure, not pinned at the torque limit, not slipping, and
    its wheels never slipped faster than the transient threshold.
``not_converged``
    finished without failure but did not track: it never came within the
    band, or left it again, or was held at the torque limit for most of the
    steady part, or its wheels slipped for much of it, or at any instant of
    the run (the transient included) a wheel slipped by more than
    ``transient_slip_threshold`` (0.5 m/s by default), whatever the steady
    state: a wheel spinning at that speed over the floor is a robot out of
    control for that while, even if it settles afterwards.
``failed``
    stopped by the failure monitor (non-finite values, runaway, tipped over,
    left the floor); the reason is the monitor's message.

The thresholds live in the scenario (:class:`TrackingCriteria`, the
``tracking:`` key), with defaults a reader of the study would accept.
"""

import dataclasses

import numpy as np

from drake_wmr.metrics import position_error, settling_time
from drake_wmr.systems.validation import (
    require_in_open_interval,
    require_nonnegative,
    require_positive,
)

STATUSES = ("ok", "not_converged", "failed")


@dataclasses.dataclass
class TrackingCriteria:
    """When a finished run counts as tracking (``ok``) or not (``not_converged``)."""

    # Position-error band the robot must enter and stay in to the end [m].
    band: float = 0.01
    # Steady part held at the torque limit for more than this share: not tracking.
    max_saturated_share: float = 0.5
    # |wheel slip| above this counts as slipping [m/s].
    slip_threshold: float = 0.05
    # Steady part slipping for more than this share: not tracking.
    max_slipping_share: float = 0.2
    # |wheel slip| above this at any sample of the run, transient included,
    # is not tracking whatever the steady state [m/s].
    transient_slip_threshold: float = 0.5
    # After each of the scenario's changes (a speed step, a payload change,
    # a disturbance step) the run has recovered once its position error stays
    # within this band until the next change [m] (drake_wmr.change_metrics).
    recovery_band: float = 0.001
    # Where the runs of a comparison are compared from [s]: the metric
    # rms_error_compared_m is the RMS position error over t >= this, the same
    # window for every controller (the steady part starts at each run's own
    # settling time, so its RMS weighs each run's settling tail differently);
    # None: no such metric.
    compare_from: float | None = None

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_positive("band", self.band)
        require_in_open_interval("max_saturated_share", self.max_saturated_share, 0, 1)
        require_positive("slip_threshold", self.slip_threshold)
        require_in_open_interval("max_slipping_share", self.max_slipping_share, 0, 1)
        require_positive("transient_slip_threshold", self.transient_slip_threshold)
        require_positive("recovery_band", self.recovery_band)
        if self.compare_from is not None:
            require_nonnegative("compare_from", self.compare_from)


def tracking_status(
    t, q, q_r, saturated, wheel_slip, criteria: TrackingCriteria
) -> tuple[str, str]:
    """(``"ok"`` or ``"not_converged"``, reason) of a run that finished.

    The steady part starts at the settling time into ``criteria.band``, or
    at half the run if the robot never settled. The transient rule reads
    every sample: a run whose largest |wheel slip| anywhere passes
    ``criteria.transient_slip_threshold`` is ``not_converged``.

    Args:
        t: sample times (N,) [s].
        q, q_r: robot and reference poses (N, 3) [m, m, rad].
        saturated: the torque limit flag per sample (N,), 1 while limited.
        wheel_slip: slip per wheel (N, 2) [m/s].
        criteria: the thresholds.
    """
    t = np.asarray(t, dtype=float)
    if not len(t):
        return "not_converged", "the run has no samples"
    error = position_error(t, q, q_r)
    band = criteria.band
    band_text = f"the {band * 100:g} cm band" if band < 1 else f"the {band:g} m band"
    settled = settling_time(t, error, band)
    # The steady part: from the settling time, or the second half of the run.
    start = settled if settled is not None else float(t[0] + 0.5 * (t[-1] - t[0]))
    steady = t >= start
    where = "of the steady part" if settled is not None else "of the second half"
    saturated_share = _share(t, steady, np.asarray(saturated, dtype=float) > 0.5)
    slip = np.abs(np.asarray(wheel_slip, dtype=float)).reshape(len(t), -1).max(axis=1)
    slipping_share = _share(t, steady, slip > criteria.slip_threshold)
    problems = []
    peak = int(np.argmax(slip)) if len(slip) else 0
    if len(slip) and slip[peak] > criteria.transient_slip_threshold:
        above = slip > criteria.transient_slip_threshold
        problems.append(
            f"a wheel slipped by {slip[peak]:.3g} m/s at t = {t[peak]:.2f} s "
            f"(above the transient threshold of "
            f"{criteria.transient_slip_threshold:g} m/s from "
            f"t = {t[int(np.argmax(above))]:.2f} s)"
        )
    if saturated_share > criteria.max_saturated_share:
        problems.append(f"held at the torque limit for {saturated_share:.0%} {where}")
    if slipping_share > criteria.max_slipping_share:
        problems.append(
            f"wheels slipping (|slip| > {criteria.slip_threshold:g} m/s) for "
            f"{slipping_share:.0%} {where}, up to {np.max(slip[steady]):.3g} m/s"
        )
    if settled is None:
        inside = np.nonzero(error <= band)[0]
        if not len(inside):
            first = (
                f"never came within {band_text} (closest {np.min(error):.3g} m, "
                f"final {error[-1]:.3g} m)"
            )
        else:
            # The last sample is outside (never settled): it left the band
            # for good after its last sample inside.
            entered, left = int(inside[0]), int(inside[-1]) + 1
            first = (
                f"came within {band_text} at t = {t[entered]:.2f} s but left it "
                f"again at t = {t[left]:.2f} s (final {error[-1]:.3g} m)"
            )
        return "not_converged", "; ".join([first, *problems])
    if problems:
        return "not_converged", (
            f"within {band_text} from t = {settled:.2f} s, but " + "; ".join(problems)
        )
    return "ok", f"tracked: within {band_text} from t = {settled:.2f} s to the end"


def _share(t, window, flags) -> float:
    """Share of the window's samples where ``flags`` holds (0 for an empty one)."""
    count = int(np.count_nonzero(window))
    if count == 0:
        return 0.0
    return float(np.count_nonzero(flags & window)) / count


__all__ = ["STATUSES", "TrackingCriteria", "tracking_status"]
