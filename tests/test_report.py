"""The report: the claims and status tables first, the tables of each group,
the story of a failed run."""

import dataclasses
import re

from robot_facts import M_BAR, G, M, r
from run_summaries import run

from drake_wmr.claims import (
    APPROXIMATES,
    CLAIM_RULE,
    CLAIM_TEXT,
    SIMILAR,
    judge_claims,
)
from drake_wmr.report import claims_table, estimate_table, failure_story, write_report
from drake_wmr.scenario import describe_scenario, load_scenario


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
    learner.metrics.update(rms_error_m=0.00099, f_estimate_error_ec=0.19)
    paper = run("bel_tsmc", 2.0, 0.02)
    paper.metrics.update(rms_error_m=0.0009, f_estimate_error=1.0)  # an old record
    table = estimate_table([tsmc, learner, paper])
    rows = table.splitlines()
    assert "against TSMC" in rows[0]
    assert "| RMS(EC − estimate) / RMS(EC) | TV / TSMC's |" in rows[2]
    # One row per estimating run: the EC-based estimate error, TV and error
    # ratios (an old record's f_estimate_error was the EC-based one).
    assert rows[-2] == "| BEL-TSMC-learns | ok | 0.19 | 0.25 | 1.10 |"
    assert rows[-1] == "| BEL-TSMC | ok | 1.00 | 0.000125 | 1.00 |"
    # Without a TSMC run there is nothing to compare with.
    assert estimate_table([learner, paper]) == ""
    # Runs that logged the true f get its columns too.
    learner.metrics.update(f_estimate_error=0.2241, f_constant_error=0.158)
    rows = estimate_table([tsmc, learner]).splitlines()
    assert "RMS(f − estimate) / RMS(f) | RMS(f − mean f) / RMS(f)" in rows[2]
    assert rows[-1] == "| BEL-TSMC-learns | ok | 0.19 | 0.224 | 0.158 | 0.25 | 1.10 |"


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
    _, contact, ideal = text.split("\n### ")
    assert contact.startswith("field on the contact plant")
    assert ideal.startswith("field on the ideal plant")
    # μ m g r / 2 of the true robot (10 kg + 10 % of m̄ = 10.5 kg), μ = 0.5.
    traction = f"traction {0.5 * (M + 0.1 * M_BAR) * G * r / 2:.3g} N m"
    assert traction == "traction 1.36 N m"
    assert traction in contact and "μ = 0.5" in contact
    assert "plant.friction=0.5" in contact and "plant.friction=0.5" in ideal
    assert "On the ideal plant" in ideal and "no traction limit" in ideal
    for contact_only in (traction, "wheel-floor", "μ = "):
        assert contact_only not in ideal


def _two_groups():
    """paper/ideal: the three controllers tracked; field/contact: no SMC, TSMC
    failed, BEL-TSMC tracked."""
    numbers = {"smc": (2.4, 1200.0), "tsmc": (1.06, 967.0), "bel_tsmc": (0.95, 0.39)}
    paper = [run(role, *numbers[role], approx=(0.2, 1.6)) for role in numbers]
    failed = run("tsmc", None, 40.0, status="failed", failure_time=0.005)
    failed.metrics.update(traction_limit_Nm=2.71, peak_torque_demand_Nm=174.0)
    field = [failed, run("bel_tsmc", 1.44, 0.12, approx=(1.0, 1.0))]
    for summary in paper:
        summary.scenario, summary.plant = "paper", "ideal"
    for summary in field:
        summary.scenario, summary.plant = "field", "contact"
    return paper, field, numbers


def _table(report: str, heading: str) -> list[list[str]]:
    """The cells of the first Markdown table after ``heading``."""
    lines = report.split(heading, 1)[1].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    rows = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        cells = re.split(r"(?<!\\)\|", line.strip()[1:-1])
        rows.append([c.strip().replace("\\|", "|") for c in cells])
    return rows[:1] + rows[2:]  # without the rule


def _write(tmp_path, runs):
    scenarios = [load_scenario(n) for n in ("paper", "field")]
    verdicts = {}
    for summary in runs:
        group = f"{summary.scenario}/{summary.plant}"
        verdicts[group] = judge_claims(
            [r for r in runs if f"{r.scenario}/{r.plant}" == group]
        )
    path = write_report(runs, verdicts, scenarios, str(tmp_path), 1.0)
    with open(path) as handle:
        return handle.read()


def test_the_report_opens_with_the_claims_on_each_group(tmp_path):
    paper, field, n = _two_groups()
    report = _write(tmp_path, paper + field)
    # The claims table comes first, then the status table, then the groups.
    order = ["## Claims of the paper", "## Status of each run", "## paper scenario"]
    assert [report.index(h) for h in order] == sorted(report.index(h) for h in order)
    rows = _table(report, "## Claims of the paper")
    assert rows[0] == ["claim", "paper, ideal", "field, contact"]
    cells = {row[0]: row[1:] for row in rows[1:]}
    # Every claim applies to paper/ideal; field/contact has no SMC, so the
    # claims about SMC are left out there ("–").
    assert list(cells) == list(CLAIM_TEXT.values())
    smc, tsmc, bel = n["smc"], n["tsmc"], n["bel_tsmc"]
    chatter = cells[CLAIM_TEXT["chattering_order"]]
    assert chatter == [
        f"held: TV {bel[1]:.3g} < {tsmc[1]:.3g} < {smc[1]:.3g} N m/s",
        "–",
    ]
    assert bel[1] < tsmc[1] < smc[1]
    faster = cells[CLAIM_TEXT["faster_than_smc"]]
    assert faster == [
        f"held: settle {tsmc[0]:.2f} s, {bel[0]:.2f} s vs {smc[0]:.2f} s",
        "–",
    ]
    similar = abs(bel[0] - tsmc[0]) / tsmc[0]
    assert similar <= SIMILAR
    assert cells[CLAIM_TEXT["bel_as_fast_as_tsmc"]] == [
        f"held: settle {bel[0]:.2f} s vs {tsmc[0]:.2f} s ({-similar:+.0%})",
        "not judged: TSMC failed",
    ]
    # ON_TIME: the w channels have the least room (limit 0.096 s × 1.25 + 5 ms
    # = 0.125 s, 0.095 s measured); TSMC's, the first of the tie, is shown.
    assert cells[CLAIM_TEXT["finite_time"]] == [
        "held: TSMC w: 0.095 s vs 0.096 s predicted",
        "not judged: TSMC failed",
    ]
    # RMS(EC − MO) / RMS(EC): 0.2 / 1.6 learns, 1.0 / 1.0 does not.
    assert 0.2 / 1.6 < APPROXIMATES <= 1.0 / 1.0
    assert cells[CLAIM_TEXT["bel_learns_f"]] == [
        f"held: RMS(EC − MO) / RMS(EC) = {0.2 / 1.6:.2f}",
        f"**did NOT hold**: RMS(EC − MO) / RMS(EC) = {1.0:.2f}",
    ]
    assert "–: a controller the claim is about did not run there." in report
    # The status table: one row per run, the failure with its traction numbers.
    rows = _table(report, "## Status of each run")
    assert rows[0] == ["scenario", "plant", "controller", "status", "reason"]
    assert [row[:4] for row in rows[1:]] == [
        [r.scenario, r.plant, r.controller, r.status] for r in paper + field
    ]
    assert rows[1][4] == "within the 1 cm band from t = 2.4 s to the end"
    assert rows[4][4] == (
        "the robot tipped over; it demanded up to 174 N m per wheel against a "
        "traction limit of 2.71 N m"
    )
    # Each claim's text is told in the table and in its rule, nowhere else.
    for claim, text in CLAIM_TEXT.items():
        assert report.count(text) == 2, claim
        assert CLAIM_RULE[claim] in report
    # Each group's description once (generated for its plant), each group
    # under its scenario.
    paper_ideal = describe_scenario(load_scenario("paper").with_plant("ideal"))
    assert report.count(paper_ideal) == 1
    assert "### field on the contact plant" in report


def test_a_report_without_the_papers_controllers_lists_no_claims(tmp_path):
    only = run("tsmc", 1.06, 967.0)
    only.scenario = "paper"
    report = _write(tmp_path, [only])
    claims = report.split("## Claims of the paper", 1)[1].split("## Status", 1)[0]
    assert claims.strip().startswith("None applies")
    assert "not judged" not in report
    for text in CLAIM_TEXT.values():
        assert text not in report
    assert claims_table([("paper", "ideal")], {"paper/ideal": {}}) == ""
