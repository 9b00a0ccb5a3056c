"""Tuning: the spec, the objective, and a tiny tuning on the ideal plant
(resumed after SIGKILL, its best.yaml run). Timeouts are hang guards only."""

import io
import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from drake_wmr.cli import main as cli_main
from drake_wmr.scenario import load_scenario
from drake_wmr.systems.validation import ConfigError
from drake_wmr.tune import run_tuning
from drake_wmr.tune_report import bootstrap_median
from drake_wmr.tune_spec import (
    Objective,
    TunedParameter,
    candidate_cost,
    load_tuning_spec,
    resolve,
)

HANG_GUARD = 300.0  # s

TINY = """\
name: tiny
base: field
set: [duration=0.5, "plant=!IdealPlant {}"]
controller: TSMC
budget: 7
population: 3
sigma0: 0.3
parameters:
  TSMC:
    - {path: rho, min: 1.0, max: 30.0, scale: log, per_channel: false}
    - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}
training:
  seed: 1
  parts:
    mc:
      monte_carlo:
        samples: 2
        parameters:
          robot.mass_scale: !Uniform {min: 0.8, max: 1.4}
validation:
  seed: 2
  parts:
    mc:
      monte_carlo:
        samples: 3
        parameters:
          robot.mass_scale: !Uniform {min: 0.8, max: 1.4}
"""


def write_spec(tmp_path, text=TINY, name="tiny.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_unit_coordinates_are_linear_or_logarithmic():
    linear = TunedParameter(path="rho", min=2.0, max=10.0)
    assert linear.to_unit(4.0) == pytest.approx(0.25)
    log = TunedParameter(path="rho", min=1.0, max=100.0, scale="log")
    assert log.to_unit(10.0) == pytest.approx(0.5)  # ln 10 / ln 100
    assert log.from_unit(0.5) == pytest.approx(10.0)
    assert log.from_unit(1.7) == pytest.approx(100.0)  # clipped to the bound


@pytest.mark.parametrize(
    "change, message",
    [
        ("min: 1.0, max: 30.0, scale: log", None),
        (
            "min: 0.0, max: 30.0, scale: log",
            "tuning.parameters.TSMC[0].min must be > 0 for scale log, got min=0.0",
        ),
        (
            "min: 3.0, max: 2.0",
            "tuning.parameters.TSMC[0].max must be greater than min (3.0), got max=2.0",
        ),
        (
            "min: 7.0, max: 30.0",
            "tuning.parameters.TSMC[0].min must and max (30.0) hold the start value "
            "6.0",
        ),
        ("min: 1.0, max: 30.0, scale: cubic", "tuning.parameters.TSMC[0].scale must"),
    ],
)
def test_bad_parameters_are_one_line_errors_naming_the_field(tmp_path, change, message):
    text = TINY.replace("min: 1.0, max: 30.0, scale: log", change)
    path = write_spec(tmp_path, text)
    if message is None:
        resolve(load_tuning_spec(path)[0])
        return
    with pytest.raises(ConfigError) as error:
        resolve(load_tuning_spec(path)[0])
    assert str(error.value).startswith(message), str(error.value)
    assert "\n" not in str(error.value)


def test_one_tuned_coordinate_is_refused(tmp_path):
    text = TINY.replace(
        "    - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}\n", ""
    )
    with pytest.raises(ConfigError, match="give at least 2 tuned coordinates"):
        resolve(load_tuning_spec(write_spec(tmp_path, text))[0])


def test_a_controller_without_parameters_or_a_bad_path_is_refused(tmp_path):
    spec, _ = load_tuning_spec(write_spec(tmp_path))
    with pytest.raises(ConfigError, match="--controller must be an entry the spec"):
        resolve(spec, "SMC")
    with pytest.raises(ConfigError, match="--controller must be one of"):
        resolve(spec, "PID")
    bad = TINY.replace("path: rho,", "path: alpha,")
    with pytest.raises(ConfigError, match="name a real-valued field"):
        resolve(load_tuning_spec(write_spec(tmp_path, bad, "bad.yaml"))[0])


def test_field_robust_serves_every_entry_of_field_and_learning():
    spec, _ = load_tuning_spec("field_robust")
    names = set(load_scenario("field").controllers) | set(
        load_scenario("learning").controllers
    )
    for name in names:
        problem = resolve(spec, name)
        entry = problem.start.controllers[problem.controller]
        assert list(problem.start.controllers) == [name]
        for dimension in problem.dimensions:
            value = getattr(entry, dimension.parameter.path.split(".")[0])
            assert dimension.parameter.min <= dimension.start <= dimension.parameter.max
            assert value is not None
    assert spec.training.parts["monte_carlo"].monte_carlo.samples == 16
    assert spec.training.seed != spec.validation.seed
    assert load_scenario("field", spec.set).duration == 4.0


def test_speed_steps_arms_starts_each_arm_at_the_experiments_hand_gains():
    spec, _ = load_tuning_spec("speed_steps_arms")
    experiment = load_scenario("speed_steps")
    assert list(spec.parameters) == ["BEL-TSMC-learns", "DOB-matched", "TSMC-rho2"]
    expected = {  # arms.yaml, which speed_steps inherits
        "BEL-TSMC-learns": {"rho": 2.0, "K_p": 4.0, "bel.gamma": 0.05},
        "DOB-matched": {"rho": 2.0, "observer.bandwidth": 47.0},
        "TSMC-rho2": {"rho": 2.0, "l": 5.0},
    }
    for name, values in expected.items():
        problem = resolve(spec, name)
        starts = {d.label: d.start for d in problem.dimensions}
        for label, value in values.items():
            assert starts[label] == value
        # The tuned scenario is the experiment itself, with only this entry.
        start = problem.start
        assert list(start.controllers) == [name]
        assert start.duration == experiment.duration == 17.0
        assert start.reference_speed.times == experiment.reference_speed.times
    # The RMS error from 4 s weighs: 20 µm costs 2, against the default's 0.0002.
    assert spec.objective.rms_error == 1e5
    assert spec.objective.rms_metric == "rms_error_compared_m"
    assert experiment.tracking.compare_from == 4.0
    assert spec.training.seed != spec.validation.seed
    assert spec.validation.parts["seeds"].monte_carlo.samples == 20


def test_the_objective_is_the_mean_of_each_runs_weighted_cost():
    table = pd.DataFrame(
        {
            "status": ["ok", "not_converged", "failed"],
            "duration_s": [4.0, 4.0, math.nan],
            "settling_time_s": [1.5, math.nan, math.nan],
            "rms_error_m": [0.01, 0.2, 5.0],
            "tv_rate_Nm_per_s_R": [100.0, 300.0, 1e6],
            "tv_rate_Nm_per_s_L": [200.0, 100.0, 1e6],
            "time_saturated_s": [0.5, 2.0, 3.0],
        }
    )
    weights = Objective()
    cost = candidate_cost(table, weights)
    # By hand: ok run 1.5 + 10*0.01 + 0.001*150 + 0.5*0.5 = 2.0;
    # not converged 20 + 4 + 10*0.2 + 0.001*200 + 0.5*2 = 27.2; failed 100.
    assert cost["objective"] == pytest.approx((2.0 + 27.2 + 100.0) / 3)
    assert cost["cost_failed"] == pytest.approx(100 / 3)
    assert cost["cost_settling_time"] == pytest.approx((1.5 + 4.0) / 3)
    assert (cost["n_ok"], cost["n_not_converged"], cost["n_failed"]) == (1, 1, 1)
    # The RMS error from compare_from instead: 1e5 * (20e-6 + 40e-6) / 3 = 2.
    table["rms_error_compared_m"] = [20e-6, 40e-6, 1.0]
    compared = Objective(rms_error=1e5, rms_metric="rms_error_compared_m")
    assert candidate_cost(table, compared)["cost_rms_error"] == pytest.approx(2.0)
    with pytest.raises(ConfigError) as error:
        Objective(rms_metric="rms_error")
    assert str(error.value) == (
        "objective.rms_metric must be one of rms_error_m, rms_error_compared_m, "
        "got objective.rms_metric='rms_error'"
    )


def test_the_bootstrap_interval_holds_the_median_and_is_seeded():
    values = np.arange(1.0, 22.0)
    median, low, high = bootstrap_median(values, 500)
    assert median == 11.0
    assert low < 11.0 < high
    assert bootstrap_median(values, 500) == (median, low, high)
    assert all(math.isnan(v) for v in bootstrap_median([math.nan], 500))


def test_a_tuning_killed_midway_resumes_to_the_uninterrupted_result(tmp_path):
    path = write_spec(tmp_path)
    whole = run_tuning(path, str(tmp_path / "whole"), workers=2)
    rows = whole.evaluations
    search = rows[rows["kind"].isin(["start", "search"])]
    assert list(search["candidate"]) == list(range(7))
    assert search.iloc[0]["rho"] == 6.0  # the start gains first
    assert whole.best_objective == search["objective"].min()
    assert whole.best_objective <= whole.start_objective
    assert set(whole.validation) == {"start", "best"}
    assert all(len(t) == 3 for t in whole.validation.values())
    # 7 candidates x 2 training runs, 4 sensitivity probes x 2, 2 x 3 validation
    assert whole.runs == 7 * 2 + 4 * 2 + 2 * 3

    out = tmp_path / "killed"
    errors = (tmp_path / "stderr.txt").open("w")
    process = subprocess.Popen(
        [sys.executable, "-m", "drake_wmr.cli", "tune", path, "--out", str(out)],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=errors,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    evaluations = out / "evaluations.parquet"
    deadline = time.monotonic() + HANG_GUARD
    stored = 0
    try:
        while time.monotonic() < deadline and process.poll() is None:
            if evaluations.exists():
                # One read of the whole file: the tuning replaces it by a
                # rename, and pyarrow opening the path twice could get the
                # old file's metadata and the new file's pages.
                stored = len(pd.read_parquet(io.BytesIO(evaluations.read_bytes())))
                if stored >= 3:
                    break
            time.sleep(0.02)
        assert process.poll() is None, (tmp_path / "stderr.txt").read_text()
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGKILL)
        process.wait(timeout=HANG_GUARD)
        errors.close()
    before = pd.read_parquet(evaluations)
    assert 3 <= len(before) < 7
    stored_runs = (
        len(pd.read_parquet(out / "runs" / "runs.parquet"))
        if (out / "runs" / "runs.parquet").exists()
        else 0
    )
    stored_runs += len(list((out / "runs" / "parts").glob("*.parquet")))

    lines = []
    resumed = run_tuning(path, str(out), workers=2, progress=lines.append)
    assert any("took over the lock" in line for line in lines)
    # No stored candidate ran again: the runs made are those not stored.
    assert resumed.runs == whole.runs - stored_runs
    said = [line for line in lines if line.startswith("candidate ")]
    assert [int(line.split()[1].rstrip(":")) for line in said] == list(
        range(len(before[before["kind"].isin(["start", "search"])]), 7)
    )
    columns = ["candidate", "kind", "probe", "rho", "K_p", "objective"]
    columns.append("unit_coordinates")
    assert resumed.evaluations[columns].equals(rows[columns])
    assert resumed.best == whole.best

    # best.yaml is a complete scenario: show and run accept it.
    assert cli_main(["show", resumed.best_yaml]) == 0
    best = load_scenario(resumed.best_yaml)
    assert best.controllers["TSMC"].rho == [resumed.best["rho"]] * 2
    assert (
        cli_main(
            [
                "run",
                resumed.best_yaml,
                "--out",
                str(tmp_path / "run"),
                "--no-replay",
                "--jobs",
                "1",
            ]
        )
        == 0
    )
    report = (out / "report.md").read_text()
    assert "## Start against tuned gains on the validation set" in report
    assert (out / "figures" / "convergence.png").is_file()
    assert json.loads(resumed.evaluations.iloc[0]["overrides"]) == [
        "controllers.TSMC.rho=[6.0, 6.0]",
        "controllers.TSMC.K_p=[4.0, 4.0]",
    ]


def test_an_out_of_another_seed_is_refused(tmp_path):
    path = write_spec(tmp_path, TINY.replace("budget: 7", "budget: 1"))
    out = str(tmp_path / "out")
    run_tuning(path, out, workers=1)
    with pytest.raises(ConfigError, match="--out must hold the evaluations of this"):
        run_tuning(path, out, workers=1, seed=5)
