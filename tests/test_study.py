"""The study runner: files written, statuses, metrics, provenance, the output policy."""

import errno
import json
import os
import signal
import sys

import numpy as np
import pandas as pd
import pytest

import drake_wmr.study as study_module
from drake_wmr.report import summary_table
from drake_wmr.results import SIGNALS, SimulationResult
from drake_wmr.scenario import dump_scenario, load_scenario
from drake_wmr.study import prepare_output, run_study, versions
from drake_wmr.systems.validation import ConfigError


@pytest.fixture(scope="module")
def short_study(tmp_path_factory):
    # 1.5 s of the paper on the ideal plant: TSMC (1.06 s) and BEL-TSMC
    # (0.95 s) settle into the 1 cm band, SMC (2.40 s) does not yet.
    out = tmp_path_factory.mktemp("study") / "out"
    lines = []
    study = run_study(
        ["paper"],
        ["ideal"],
        str(out),
        duration=1.5,
        replay=False,
        progress=lines.append,
        command=["drake-wmr", "paper", "--duration", "1.5"],
    )
    assert len(study.ablations) == 3
    return study, str(out), lines


def test_study_writes_everything(short_study):
    study, out, lines = short_study
    assert study.out == out and study.report == os.path.join(out, "report.md")
    assert len(lines) == 6 and lines[0].startswith("[1/6] paper/ideal/SMC")
    assert "not_converged: never came within the 1 cm band" in lines[0]
    assert lines[1].startswith("[2/6] paper/ideal/TSMC") and ", ok: tracked" in lines[1]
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
    # Files of the summaries point into the final directory.
    assert study.runs[0].files["npz"].startswith(out + os.sep)
    assert os.path.isfile(study.runs[0].files["npz"])
    # Nothing partial is left beside it.
    parent = os.path.dirname(out)
    assert [n for n in os.listdir(parent) if "partial" in n or ".old-" in n] == []


def test_metrics_json_keeps_status_reason_and_absent_metrics(short_study):
    _, out, _ = short_study
    with open(os.path.join(out, "metrics.json")) as handle:
        payload = json.load(handle)
    runs = payload["runs"]
    assert [r["controller"] for r in runs] == ["SMC", "TSMC", "BEL-TSMC"]
    assert [r["status"] for r in runs] == ["not_converged", "ok", "ok"]
    assert runs[1]["reason"].startswith("tracked: within the 1 cm band from t = 1.06")
    # Metrics that do not apply are absent: no eq. (34) row and no BEL error
    # for SMC, no slip on the ideal plant.
    smc = runs[0]["metrics"]
    assert smc["finite_time"] is None and smc["bel_rms_approx_error"] is None
    assert smc["peak_slip_m_s"] is None
    assert runs[1]["metrics"]["finite_time"] is not None
    assert runs[0]["metrics"]["n_samples"] == 1501
    assert [a["controller"] for a in payload["ablations"]] == [
        "tsmc_smoothed",
        "bel_off",
        "bel_tsmc_sign",
    ]
    # SMC did not converge: every claim that needs it is not judged.
    verdicts = payload["verdicts"]["paper/ideal"]
    assert verdicts["chattering_order"]["mark"] == "not judged"
    assert (
        "SMC did not converge: never came within"
        in (verdicts["chattering_order"]["why"])
    )
    assert verdicts["bel_as_fast_as_tsmc"]["held"] is True


def test_the_metrics_table_has_a_row_per_run(short_study):
    _, out, _ = short_study
    table = pd.read_csv(os.path.join(out, "metrics.csv"))
    assert len(table) == 6
    assert list(table["controller"][:3]) == ["SMC", "TSMC", "BEL-TSMC"]
    assert list(table["status"][:3]) == ["not_converged", "ok", "ok"]
    assert table["settling_time_s"][1] == pytest.approx(1.06, abs=1e-3)


def test_report_lists_statuses_verdicts_and_tables(short_study):
    study, _, _ = short_study
    with open(study.report) as handle:
        report = handle.read()
    assert "## paper scenario\n" in report and "### paper on the ideal plant" in report
    # SMC did not converge: the claims about it are not judged, and say so.
    assert (
        "| BEL-TSMC chatters less than TSMC, both less than SMC "
        "| not judged: SMC did not converge |"
    ) in report
    assert "| BEL-TSMC converges about as fast as TSMC | held: settle 0.95 s" in report
    assert "![fig04_xy_path](paper/ideal/figures/fig04_xy_path.png)" in report
    assert "| bel_off | BEL-TSMC with BEL switched off" in report
    assert "Finite-time check, eq. (34)" in report
    assert (
        "| paper | ideal | SMC | not_converged | never came within the 1 cm band"
        in (report)
    )
    assert (
        "| paper | ideal | TSMC | ok | within the 1 cm band from t = 1.06 s" in report
    )


def test_provenance_and_the_scenario_that_reproduces_each_group(short_study):
    _, out, _ = short_study
    with open(os.path.join(out, "provenance.json")) as handle:
        provenance = json.load(handle)
    assert provenance["command"] == ["drake-wmr", "paper", "--duration", "1.5"]
    assert provenance["versions"] == versions()
    assert set(provenance["versions"]) == {"drake-wmr", "drake", "numpy", "python"}
    assert provenance["scenarios"]["paper"]["random_seed"] == 0
    path = os.path.join(out, provenance["scenarios"]["paper"]["files"]["ideal"])
    again = load_scenario(path)
    expected = load_scenario("paper")
    expected.duration = 1.5
    assert dump_scenario(again) == dump_scenario(expected)


def test_summary_table_fits_100_columns(short_study):
    study, _, _ = short_study
    table = summary_table(study.runs)
    rows = table.splitlines()
    assert rows[0] == "paper scenario, ideal plant"
    assert len(rows) == 6 and max(len(row) for row in rows) <= 100
    assert rows[3].startswith("SMC") and "not_converged" in rows[3]
    # The ideal plant has no slip: "–", not 0.
    assert rows[4].rstrip().endswith("–")


def test_an_existing_non_empty_output_is_refused_unless_overwritten(tmp_path):
    out = tmp_path / "results"
    out.mkdir()
    (out / "mine.txt").write_text("earlier results")
    with pytest.raises(ConfigError, match="--out must be a new or empty directory"):
        prepare_output(str(out))
    assert prepare_output(str(out), overwrite=True) == str(out)
    (tmp_path / "file").write_text("x")
    with pytest.raises(ConfigError, match="not an existing file"):
        prepare_output(str(tmp_path / "file"))
    with pytest.raises(ConfigError, match="--out must name a directory"):
        prepare_output("")


def test_overwrite_replaces_the_whole_directory(tmp_path):
    out = tmp_path / "results"
    out.mkdir()
    (out / "stale.txt").write_text("from an older study")
    scenario = load_scenario("paper", ["controllers={TSMC: !Tsmc {}}"])
    run_study(
        [scenario],
        ["ideal"],
        str(out),
        duration=0.05,
        replay=False,
        ablation=False,
        progress=None,
        overwrite=True,
    )
    assert not (out / "stale.txt").exists()
    assert (out / "report.md").is_file()
    assert sorted(os.listdir(tmp_path)) == ["results"]


def test_a_study_that_raises_leaves_nothing_behind(tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(study_module, "write_report", broken)
    scenario = load_scenario("paper", ["controllers={TSMC: !Tsmc {}}"])
    with pytest.raises(RuntimeError, match="boom"):
        run_study(
            [scenario],
            ["ideal"],
            str(tmp_path / "out"),
            duration=0.05,
            replay=False,
            ablation=False,
            progress=None,
        )
    assert os.listdir(tmp_path) == []


# Fields that measure how long a run took, not what it computed.
TIMING = {"wall_time_s", "real_time_factor"}


def _without_timing(value):
    if isinstance(value, dict):
        return {k: _without_timing(v) for k, v in value.items() if k not in TIMING}
    if isinstance(value, list):
        return [_without_timing(v) for v in value]
    return value


def _files(root):
    return sorted(
        os.path.relpath(os.path.join(folder, name), root)
        for folder, _, names in os.walk(root)
        for name in names
    )


def test_parallel_writing_gives_the_files_of_serial_writing(short_study, tmp_path):
    # short_study wrote every file in this process, one after the other; with
    # two workers each worker writes the files of the runs it simulated.
    _, serial, _ = short_study
    parallel = str(tmp_path / "out")
    run_study(
        ["paper"],
        ["ideal"],
        parallel,
        duration=1.5,
        replay=False,
        jobs=2,
        progress=None,
        command=["drake-wmr", "paper", "--duration", "1.5"],
    )
    assert _files(parallel) == _files(serial)
    # Dates, command timing and wall times are in these, the rest compared.
    undated = {"provenance.json", "report.md", "metrics.csv"}
    for name in (n for n in _files(serial) if n not in undated):
        one, two = os.path.join(serial, name), os.path.join(parallel, name)
        if name.endswith(".npz"):
            with np.load(one) as a, np.load(two) as b:
                assert a.files == b.files, name
                for key in a.files:
                    if key == "header":
                        first = json.loads(str(a[key]))
                        second = json.loads(str(b[key]))
                        assert _without_timing(first) == _without_timing(second)
                    else:
                        assert np.array_equal(a[key], b[key]), f"{name}: {key}"
        elif name == "metrics.json":
            with open(one) as a, open(two) as b:
                first, second = json.load(a), json.load(b)
            assert _without_timing(first) == _without_timing(second)
        else:  # the CSVs, figures and scenario files: the same bytes
            with open(one, "rb") as a, open(two, "rb") as b:
                assert a.read() == b.read(), name
    first, second = (
        pd.read_csv(os.path.join(d, "metrics.csv")).drop(columns=sorted(TIMING))
        for d in (serial, parallel)
    )
    pd.testing.assert_frame_equal(first, second)


def test_figures_are_drawn_once_the_compared_runs_are_done(short_study):
    # The figures show the compared runs only: they do not wait for the
    # ablation runs (with one process: drawn between the two).
    _, out, _ = short_study
    folder = os.path.join(out, "paper", "ideal")
    figures = [
        os.path.getmtime(os.path.join(folder, "figures", n))
        for n in os.listdir(os.path.join(folder, "figures"))
    ]
    compared = [
        os.path.getmtime(os.path.join(folder, f"{controller}.{ext}"))
        for controller in ("SMC", "TSMC", "BEL-TSMC")
        for ext in ("npz", "csv")
    ]
    ablation = [
        os.path.getmtime(os.path.join(folder, "ablation", n))
        for n in os.listdir(os.path.join(folder, "ablation"))
    ]
    assert max(compared) < min(figures) and max(figures) < min(ablation)


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_failed_write_names_its_file_and_leaves_nothing(tmp_path, monkeypatch, jobs):
    study_pid = os.getpid()

    def disk_full(handle, *args, **kwargs):
        handle.write("0.001,1.5,2.5\n")  # half a file, then the disk is full
        raise OSError(errno.ENOSPC, f"No space left on device (pid {os.getpid()})")

    # Processes that simulate are forked from this one, so they write with it.
    monkeypatch.setattr(np, "savetxt", disk_full)
    scenario = load_scenario("paper", ["controllers={TSMC: !Tsmc {}, SMC: !Smc {}}"])
    out = tmp_path / "out"
    with pytest.raises(study_module.ResultWriteError) as raised:
        run_study(
            [scenario],
            ["ideal"],
            str(out),
            duration=0.05,
            replay=False,
            ablation=False,
            jobs=jobs,
            progress=None,
        )
    error = raised.value
    folder, name = os.path.split(error.path)
    assert name in ("TSMC.csv", "SMC.csv") and folder.endswith(
        os.path.join("paper", "ideal")
    )
    assert str(error).startswith(f"could not write {error.path}: OSError: ")
    assert "No space left on device" in str(error)
    writer = int(error.reason.rsplit("pid ", 1)[1].rstrip(")"))
    assert (writer == study_pid) == (jobs == 1)  # two jobs: a worker wrote it
    assert os.listdir(tmp_path) == []


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_worker_killed_while_writing_leaves_no_partial_file(tmp_path, monkeypatch):
    study_pid = os.getpid()
    savetxt = np.savetxt

    def killed_while_writing(handle, *args, **kwargs):
        path = os.readlink(f"/proc/self/fd/{handle.fileno()}")
        if os.getpid() != study_pid and ".TSMC.csv." in os.path.basename(path):
            handle.write("0.001,1.5,2.5\n")
            handle.flush()
            os.kill(os.getpid(), signal.SIGKILL)
        savetxt(handle, *args, **kwargs)

    monkeypatch.setattr(np, "savetxt", killed_while_writing)
    out = tmp_path / "out"
    study = run_study(
        ["paper"],
        ["ideal"],
        str(out),
        duration=0.05,
        replay=False,
        jobs=2,
        progress=None,
    )
    tsmc = next(r for r in study.runs if r.controller == "TSMC")
    assert tsmc.status == "failed" and "BrokenProcessPool" in tsmc.reason
    everything = _files(str(out))
    assert [n for n in everything if n.endswith(".tmp")] == []
    # Every run listed has its two files, complete; no file of another run.
    with open(out / "metrics.json") as handle:
        payload = json.load(handle)
    listed = set()
    for record, folder in [(r, "") for r in payload["runs"]] + [
        (r, "ablation") for r in payload["ablations"]
    ]:
        for ext in ("npz", "csv"):
            listed.add(
                os.path.join("paper", "ideal", folder, f"{record['controller']}.{ext}")
            )
    assert {n for n in everything if n.endswith((".npz", ".csv"))} - {
        "metrics.csv"
    } == listed
    for name in listed:
        path = os.path.join(out, name)
        if name.endswith(".npz"):
            SimulationResult.load(path)
        else:
            rows = pd.read_csv(path)
            assert len(rows.columns) == 1 + sum(w for w, _, _ in SIGNALS.values())
    assert pd.read_csv(out / "paper" / "ideal" / "TSMC.csv").empty
