"""The experiments of issue 23: the control-arm scenarios and their sweep
specs load, run a very short run on the ideal plant, and the sweep report's
declared metrics (medians with distribution-free intervals, paired
differences) are what they say."""

import math

import numpy as np
import pandas as pd
import pytest

from drake_wmr.runs import run_metrics
from drake_wmr.scenario import apply_overrides, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.sweep import execute_run, run_sweep
from drake_wmr.sweep_report import median_interval, metric_medians, paired_differences
from drake_wmr.sweep_spec import SweepSpec, expand, load_sweep_spec
from drake_wmr.systems.validation import ConfigError

SCENARIOS = ("arms", "speed_steps", "fast_disturbance", "figure_eight_arms", "payload")
ARMS = ["SMC", "TSMC-rho2", "TSMC-mean", "DOB-TSMC", "DOB-matched", "BEL-TSMC-learns"]


@pytest.mark.parametrize("name", SCENARIOS)
def test_each_experiment_scenario_runs_every_arm_on_the_ideal_plant(name):
    scenario = load_scenario(name, ["duration=0.2"])
    assert scenario.plant_name == "ideal"
    assert list(scenario.controllers) == ARMS
    for controller in scenario.controllers:
        result = simulate(scenario, controller, raise_on_failure=False)
        assert result.status != "failed", (controller, result.reason)
        metrics = run_metrics(
            result, scenario.controllers[controller], scenario.tracking
        )
        assert math.isfinite(metrics["rms_error_m"])


def test_the_arms_share_rho_and_differ_in_their_estimate_only():
    arms = load_scenario("arms").controllers
    for name in ARMS[1:]:
        assert arms[name].rho == [2.0, 2.0] and arms[name].switching == "sign"
    assert arms["TSMC-mean"].observer.estimate == "mean"
    assert arms["DOB-TSMC"].observer.bandwidth == [20.0, 20.0]
    assert arms["DOB-matched"].observer.bandwidth == [47.0, 47.0]


@pytest.mark.parametrize("name", SCENARIOS)
def test_each_built_in_sweep_spec_loads_with_twenty_seeds(name):
    spec, path = load_sweep_spec(name)
    assert path.endswith(f"{name}.yaml") and spec.base == name
    assert spec.controllers == ARMS
    assert spec.reference_controller == "BEL-TSMC-learns"
    assert spec.parts["seeds"].monte_carlo.samples == 20
    assert {"rms_error_compared_m", "tv_rate_Nm_per_s_R", "time_saturated_s"} <= set(
        spec.metrics
    )
    tasks = expand(spec)
    assert len(tasks) == 20 * len(ARMS)
    # The controllers of one seed share its draw.
    first = [t for t in tasks if t.sample == 0]
    assert len({t.scenario_hash for t in first}) == 1


def test_a_seed_draws_the_offset_and_the_phase():
    spec, _ = load_sweep_spec("fast_disturbance")
    tasks = [t for t in expand(spec) if t.controller == "SMC"]
    phases = {t.scenario.disturbance.phase for t in tasks}
    offsets = {tuple(t.scenario.initial.q) for t in tasks}
    assert len(phases) == 20 and len(offsets) == 20
    assert all(0.0 <= p <= 2 * math.pi for p in phases)


def test_the_spec_checks_its_declared_metrics_and_reference():
    with pytest.raises(ConfigError, match=r"metrics\[0\] must be the name of a metric"):
        SweepSpec(parts={}, metrics=["rms error"])
    with pytest.raises(ConfigError, match="reference_controller must be one of"):
        SweepSpec(controllers=["TSMC"], reference_controller="BEL")


@pytest.mark.parametrize(
    "n, j",
    # P(B <= j - 1) <= 0.025 < P(B <= j), B ~ Binomial(n, 1/2): n = 20 has
    # P(B <= 5) = 0.0207 and P(B <= 6) = 0.0577; n = 6 P(B <= 0) = 0.0156;
    # n = 10 P(B <= 1) = 0.0107, P(B <= 2) = 0.0547.
    [(20, 6), (6, 1), (10, 2)],
)
def test_median_interval_by_hand(n, j):
    values = list(range(n, 0, -1))  # n .. 1: sorted, x_(k) = k
    median, low, high = median_interval(values)
    assert median == (n + 1) / 2
    assert (low, high) == (j, n + 1 - j)


def test_median_interval_is_nan_for_too_few_values():
    median, low, high = median_interval([3.0, 1.0, 2.0, float("nan")])
    assert median == 2.0 and math.isnan(low) and math.isnan(high)


def test_medians_and_paired_differences_by_hand():
    rows = []
    for sample in range(6):
        rows.append(
            {"controller": "A", "scenario_hash": sample, "status": "ok", "m": sample}
        )
        rows.append(
            {
                "controller": "B",
                "scenario_hash": sample,
                "status": "ok",
                "m": 2 * sample,
            }
        )
    rows.append({"controller": "B", "scenario_hash": 9, "status": "failed", "m": 99})
    table = pd.DataFrame(rows)
    medians = metric_medians(table, ["m", "absent"])
    b = medians[medians["controller"] == "B"].iloc[0]
    assert (b["n"], b["median"], b["ci95_low"], b["ci95_high"]) == (6, 5.0, 0.0, 10.0)
    paired = paired_differences(table, ["m"], "B").iloc[0]
    # A − B = −sample: 0, −1, ..., −5; five of six lower.
    assert paired["controller"] == "A" and paired["pairs"] == 6
    assert paired["median_difference"] == -2.5 and paired["lower_in"] == 5
    assert (paired["ci95_low"], paired["ci95_high"]) == (-5.0, 0.0)


def test_a_short_sweep_reports_the_declared_metrics(tmp_path):
    spec, _ = load_sweep_spec("arms")
    spec.set = [*spec.set, "duration=0.3"]
    spec.controllers = ["TSMC-rho2", "BEL-TSMC-learns"]
    table = run_sweep(spec, str(tmp_path / "s"), workers=1, limit=4)
    assert len(table) == 4
    report = (tmp_path / "s" / "report.md").read_text()
    assert "### Declared metrics" in report
    assert "Paired against `BEL-TSMC-learns`" in report
    mine = table[table["controller"] == "TSMC-rho2"]["rms_error_m"]
    medians = metric_medians(table, ["rms_error_m"])
    row = medians[medians["controller"] == "TSMC-rho2"].iloc[0]
    assert row["median"] == pytest.approx(np.median(mine), rel=1e-15)


@pytest.mark.parametrize("name", SCENARIOS)
def test_each_built_in_sweep_spec_runs_its_first_seed_briefly(name):
    # The first seed of every arm as a worker runs it (execute_run), 0.2 s.
    spec, _ = load_sweep_spec(name)
    tasks = [t for t in expand(spec) if t.sample == 0]
    assert [t.controller for t in tasks] == ARMS
    for task in tasks:
        outcome = execute_run(
            {
                "scenario": apply_overrides(task.scenario, ["duration=0.2"]),
                "controller": task.controller,
                "keep": (),
                "run_function": None,
            }
        )
        assert outcome["status"] != "failed", (task.controller, outcome["reason"])
        assert math.isfinite(outcome["metrics"]["rms_error_m"])
        assert set(spec.metrics) - {"f_estimate_error"} <= set(outcome["metrics"])
