"""The report's tables and the story of a failed run."""

import dataclasses

from robot_facts import M_BAR, G, M, r
from run_summaries import run

from drake_wmr.report import estimate_table, failure_story, write_report
from drake_wmr.scenario import load_scenario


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


def test_estimate_table_compares_each_estimate_with_tsmc():
    tsmc = run("tsmc", 2.0, 160.0)
    tsmc.metrics["rms_error_m"] = 0.0009
    learner = run("bel_tsmc", 1.9, 40.0)
    learner.controller = "BEL-TSMC-learns"
    learner.metrics.update(rms_error_m=0.00099, f_estimate_error=0.19)
    paper = run("bel_tsmc", 2.0, 0.02)
    paper.metrics.update(rms_error_m=0.0009, f_estimate_error=1.0)
    table = estimate_table([tsmc, learner, paper])
    rows = table.splitlines()
    assert "against TSMC" in rows[0]
    # One row per estimating run: the estimate error, TV and error ratios.
    assert rows[-2] == "| BEL-TSMC-learns | ok | 0.19 | 0.25 | 1.10 |"
    assert rows[-1] == "| BEL-TSMC | ok | 1.00 | 0.000125 | 1.00 |"
    # Without a TSMC run there is nothing to compare with.
    assert estimate_table([learner, paper]) == ""


def test_each_section_opens_with_what_runs_on_its_plant(tmp_path):
    scenario = load_scenario("field", ["plant.friction=0.5"])
    runs = [
        dataclasses.replace(run("tsmc", 2.0, 5.0), scenario="field", plant=plant)
        for plant in ("contact", "ideal")
    ]
    verdicts = {"field/contact": {}, "field/ideal": {}}
    path = write_report(runs, verdicts, [scenario], str(tmp_path), wall=1.0)
    with open(path, encoding="utf-8") as handle:
        text = handle.read()
    _, contact, ideal = text.split("\n## ")
    assert contact.startswith("field scenario on the contact plant")
    assert ideal.startswith("field scenario on the ideal plant")
    # μ m g r / 2 of the true robot (10 kg + 10 % of m̄ = 10.5 kg), μ = 0.5.
    traction = f"traction {0.5 * (M + 0.1 * M_BAR) * G * r / 2:.3g} N m"
    assert traction == "traction 1.36 N m"
    assert traction in contact and "μ = 0.5" in contact
    assert "plant.friction=0.5" in contact and "plant.friction=0.5" in ideal
    assert "On the ideal plant" in ideal and "no traction limit" in ideal
    for contact_only in (traction, "wheel-floor", "μ = "):
        assert contact_only not in ideal
