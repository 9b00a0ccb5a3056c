"""The report's tables and the story of a failed run."""

from run_summaries import run

from drake_wmr.report import failure_story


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
