"""The report's tables and the story of a failed run."""

from drake_wmr.report import failure_story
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
    return RunSummary("s", "ideal", name, kind, status, failure, failure_time, metrics)


def test_failure_story_names_traction_numbers():
    failed = run("tsmc", None, 5.0, status="failed", failure_time=0.17)
    failed.metrics.update(
        traction_limit_Nm=2.45, peak_torque_demand_Nm=174.0, slip_onset_s=0.002
    )
    failed.metrics["peak_slip_m_s"] = [295.0, 280.0]
    story = failure_story(failed)
    assert "TSMC **failed** at t = 0.170 s: the robot tipped over." in story
    assert "demanded up to 174 N m per wheel against a traction limit of 2.45" in story
    assert "lost traction at t = 0.002 s (slip up to 295 m/s)" in story
