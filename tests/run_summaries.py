"""RunSummary fixtures of the paper's controllers, for the claims and report tests."""

from drake_wmr.runs import RunSummary

NAMES = {
    "smc": ("SMC", "Smc"),
    "tsmc": ("TSMC", "Tsmc"),
    "bel_tsmc": ("BEL-TSMC", "BelTsmc"),
}


def channel(e_reach, measured, predicted):
    """One channel of the eq. (34) check, as compute_metrics reports it."""
    return {
        "t_reach_s": 0.5,
        "e_at_reach": e_reach,
        "measured_s": measured,
        "predicted_to_tol_s": predicted,
        "predicted_s": predicted,
    }


#: A terminal controller that slides as eq. (34) says, in both channels.
ON_TIME = [channel(0.2, 0.232, 0.233), channel(0.03, 0.095, 0.096)]


def run(
    controller,
    settle,
    tv,
    status="ok",
    failure_time=None,
    approx=(0.1, 1.0),
    finite_time=None,
    reason=None,
):
    """A RunSummary of one of the paper's controllers with the given numbers."""
    metrics = {
        "settling_time_s": settle,
        "tv_rate_Nm_per_s": [tv, tv],
        "final_error_m": 0.5,
        "bel_rms_approx_error": approx[0],
        "bel_rms_ec": approx[1],
        "finite_time_e_tol": 1e-3,
        "finite_time": None
        if controller == "smc"
        else (ON_TIME if finite_time is None else finite_time),
    }
    failure = None if status != "failed" else "the robot tipped over"
    if reason is None:
        reason = {
            "ok": f"tracked: within the 1 cm band from t = {settle} s to the end",
            "failed": "the robot tipped over",
            "not_converged": "never came within the 1 cm band",
        }[status]
    name, kind = NAMES[controller]
    return RunSummary(
        "s",
        "ideal",
        name,
        kind,
        status,
        failure,
        failure_time,
        metrics,
        paper_role=controller,
        reason=reason,
    )
