"""RunSummary fixtures of the paper's controllers, for the claims and report tests."""

from drake_wmr.runs import RunSummary

NAMES = {
    "smc": ("SMC", "Smc"),
    "tsmc": ("TSMC", "Tsmc"),
    "bel_tsmc": ("BEL-TSMC", "BelTsmc"),
}


def run(controller, settle, tv, status="ok", failure_time=None, approx=(0.1, 1.0)):
    """A RunSummary of one of the paper's controllers with the given numbers."""
    metrics = {
        "settling_time_s": settle,
        "tv_rate_Nm_per_s": [tv, tv],
        "final_error_m": 0.5,
        "bel_rms_approx_error": approx[0],
        "bel_rms_ec": approx[1],
    }
    failure = None if status == "ok" else "the robot tipped over"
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
    )
