"""The study runner: files written, metrics.json, report, and claim verdicts."""

import json
import os

import pytest

from drake_wmr.report import summary_table
from drake_wmr.study import run_study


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
    assert len(lines) == 6 and lines[0].startswith("[1/6] paper/ideal/SMC")
    assert lines[3].startswith("[4/6] paper/ideal/tsmc_smoothed [ablation]")
    ablation = os.listdir(os.path.join(out, "paper", "ideal", "ablation"))
    assert {"tsmc_smoothed.npz", "bel_off.npz", "bel_tsmc_sign.csv"} <= set(ablation)
    for controller in ("SMC", "TSMC", "BEL-TSMC"):
        for ext in ("npz", "csv"):
            assert os.path.isfile(
                os.path.join(out, "paper", "ideal", f"{controller}.{ext}")
            )
    figures = os.listdir(os.path.join(out, "paper", "ideal", "figures"))
    assert "fig04_xy_path.png" in figures and "fig10_right_torque.png" in figures
    with open(os.path.join(out, "metrics.json")) as handle:
        payload = json.load(handle)
    assert [r["controller"] for r in payload["runs"]] == ["SMC", "TSMC", "BEL-TSMC"]
    # Metrics that do not apply are absent: no eq. (34) row and no BEL error
    # for SMC.
    smc = payload["runs"][0]["metrics"]
    assert smc["finite_time"] is None and smc["bel_rms_approx_error"] is None
    assert payload["runs"][1]["metrics"]["finite_time"] is not None
    assert payload["runs"][0]["metrics"]["n_samples"] == 301
    assert "paper/ideal" in payload["verdicts"]
    with open(study.report) as handle:
        report = handle.read()
    assert "## paper scenario on the ideal plant" in report
    assert "BEL-TSMC chatters less than TSMC" in report
    assert "![fig04_xy_path](paper/ideal/figures/fig04_xy_path.png)" in report
    assert "| bel_off | BEL-TSMC with BEL switched off" in report
    assert "Finite-time check, eq. (34)" in report
    assert [a["controller"] for a in payload["ablations"]] == [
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
