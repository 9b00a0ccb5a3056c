"""The study runner: files written, metrics.json, report, and claim verdicts."""

import json
import os

import pytest

from drake_wmr.study import RunSummary, judge_claims, run_study, summary_table


def run(controller, settle, tv, status="ok", failure_time=None, approx=(0.1, 1.0)):
    metrics = {
        "settling_time_s": settle,
        "tv_rate_Nm_per_s": [tv, tv],
        "final_error_m": 0.5,
        "bel_rms_approx_error": approx[0],
        "bel_rms_ec": approx[1],
    }
    failure = None if status == "ok" else "the robot tipped over"
    return RunSummary("s", "ideal", controller, status, failure, failure_time, metrics)


def test_claims_hold_when_numbers_say_so():
    verdicts = judge_claims(
        [run("smc", 2.4, 1000.0), run("tsmc", 1.06, 900.0), run("bel_tsmc", 0.95, 0.5)]
    )
    assert all(v["held"] is True for v in verdicts.values()), verdicts
    assert "BEL-TSMC 0.95 s, TSMC 1.06 s" in verdicts["bel_as_fast_as_tsmc"]["why"]


def test_claims_fail_with_their_numbers():
    verdicts = judge_claims(
        [run("smc", 1.0, 10.0), run("tsmc", 3.0, 20.0), run("bel_tsmc", None, 30.0)]
    )
    assert verdicts["finite_time"]["held"] is False
    assert "BEL-TSMC never stayed within the band" in verdicts["finite_time"]["why"]
    assert verdicts["chattering_order"]["held"] is False
    assert "SMC 10.0 N m/s" in verdicts["chattering_order"]["why"]
    assert verdicts["bel_as_fast_as_tsmc"]["held"] is False
    # RMS(EC − MO) of 0.6 against RMS(EC) of 1.0 is no approximation of f.
    verdicts = judge_claims(
        [
            run("smc", 1.0, 3.0),
            run("tsmc", 1.0, 2.0),
            run("bel_tsmc", 1.0, 1.0, approx=(0.6, 1.0)),
        ]
    )
    assert verdicts["bel_learns_f"]["held"] is False
    assert "RMS(EC − MO) = 0.6 against RMS(EC) = 1" in verdicts["bel_learns_f"]["why"]
    # 25 % rule: 1.3 s against 1.0 s is not "about as fast".
    verdicts = judge_claims(
        [run("smc", 2.0, 3.0), run("tsmc", 1.0, 2.0), run("bel_tsmc", 1.3, 1.0)]
    )
    assert verdicts["bel_as_fast_as_tsmc"]["held"] is False
    assert verdicts["faster_than_smc"]["held"] is True


def test_failed_run_makes_claims_unjudged_not_true():
    verdicts = judge_claims(
        [
            run("smc", None, 5.0, status="failed", failure_time=1.01),
            run("tsmc", None, 5.0, status="failed", failure_time=0.17),
            run("bel_tsmc", None, 5.0, status="failed", failure_time=0.05),
        ]
    )
    assert verdicts["finite_time"]["held"] is False
    assert "TSMC failed at t = 0.17 s" in verdicts["finite_time"]["why"]
    assert verdicts["chattering_order"]["held"] is None
    assert verdicts["bel_as_fast_as_tsmc"]["held"] is None


@pytest.fixture(scope="module")
def short_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    lines = []
    study = run_study(
        ["paper"],
        ["ideal"],
        str(out),
        duration=0.3,
        replay=False,
        progress=lines.append,
    )
    assert len(study.ablations) == 3
    return study, str(out), lines


def test_study_writes_everything(short_study):
    study, out, lines = short_study
    assert len(lines) == 6 and lines[0].startswith("[1/6] paper/ideal/smc")
    assert lines[3].startswith("[4/6] paper/ideal/tsmc [tsmc_smoothed]")
    ablation = os.listdir(os.path.join(out, "paper", "ideal", "ablation"))
    assert {"tsmc_smoothed.npz", "bel_off.npz", "bel_tsmc_sign.csv"} <= set(ablation)
    for controller in ("smc", "tsmc", "bel_tsmc"):
        for ext in ("npz", "csv"):
            assert os.path.isfile(
                os.path.join(out, "paper", "ideal", f"{controller}.{ext}")
            )
    figures = os.listdir(os.path.join(out, "paper", "ideal", "figures"))
    assert "fig04_xy_path.png" in figures and "fig10_right_torque.png" in figures
    with open(os.path.join(out, "metrics.json")) as handle:
        payload = json.load(handle)
    assert [r["controller"] for r in payload["runs"]] == ["smc", "tsmc", "bel_tsmc"]
    assert payload["runs"][0]["metrics"]["n_samples"] == 301
    assert "paper/ideal" in payload["verdicts"]
    with open(study.report) as handle:
        report = handle.read()
    assert "## paper scenario on the ideal plant" in report
    assert "BEL-TSMC chatters less than TSMC" in report
    assert "![fig04_xy_path](paper/ideal/figures/fig04_xy_path.png)" in report
    assert "| bel_off | BEL-TSMC with BEL switched off" in report
    assert "Finite-time check, eq. (34)" in report
    assert [a["variant"] for a in payload["ablations"]] == [
        "tsmc_smoothed",
        "bel_off",
        "bel_tsmc_sign",
    ]


def test_summary_table_lists_each_run(short_study):
    study, _, _ = short_study
    table = summary_table(study.runs)
    rows = table.splitlines()
    assert len(rows) == 4
    assert "BEL-TSMC" in rows[3] and "ok" in rows[3]


def test_failure_story_names_traction_numbers():
    from drake_wmr.study import failure_story

    failed = run("tsmc", None, 5.0, status="failed", failure_time=0.17)
    failed.metrics.update(
        traction_limit_Nm=2.45, peak_torque_demand_Nm=174.0, slip_onset_s=0.002
    )
    failed.metrics["peak_slip_m_s"] = [295.0, 280.0]
    story = failure_story(failed)
    assert "TSMC **failed** at t = 0.170 s: the robot tipped over." in story
    assert "demanded up to 174 N m per wheel against a traction limit of 2.45" in story
    assert "lost traction at t = 0.002 s (slip up to 295 m/s)" in story
