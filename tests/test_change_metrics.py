"""Peak error and recovery after each change, by hand, and the compared RMS."""

import math

import numpy as np
import pytest

from drake_wmr.change_metrics import change_metrics, change_response, rms_error_from
from drake_wmr.runs import run_metrics
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.status import TrackingCriteria
from drake_wmr.systems.validation import ConfigError

T = np.arange(0.0, 1.0, 0.1)  # 0.0 .. 0.9
# Changes at 0.2 and 0.6; the error leaves a 1 mm band after each.
ERROR = np.array([5, 0.5, 0.2, 3.0, 2.0, 0.5, 0.1, 4.0, 0.2, 0.3]) * 1e-3


def test_change_response_by_hand():
    changes = change_response(T, ERROR, [0.2, 0.6], 1e-3)
    # Window [0.2, 0.6): samples 2..5, peak 3 mm at 0.3, last outside at 0.4,
    # back inside at 0.5: recovered 0.3 s after the change.
    assert changes[0] == {
        "time_s": 0.2,
        "peak_error_m": 3e-3,
        "recovery_s": pytest.approx(0.3),
    }
    # Window [0.6, end): peak 4 mm at 0.7, inside from 0.8: 0.2 s.
    assert changes[1]["peak_error_m"] == 4e-3
    assert changes[1]["recovery_s"] == pytest.approx(0.2)


def test_never_leaving_is_zero_and_ending_outside_is_not_recovered():
    error = np.array([0, 0, 0.5, 0.5, 0, 0, 0, 0, 2.0, 2.0]) * 1e-3
    first, second = change_response(T, error, [0.2, 0.6], 1e-3)
    assert first["recovery_s"] == 0.0 and first["peak_error_m"] == 0.5e-3
    assert second["recovery_s"] is None


def test_change_metrics_take_the_worst_change():
    q_r = np.zeros((len(T), 3))
    q = q_r.copy()
    q[:, 0] = ERROR  # position error = |x − x_r|
    metrics = change_metrics(T, q, q_r, [0.2, 0.6], 1e-3)
    assert metrics["change_peak_error_m"] == 4e-3
    assert metrics["change_mean_peak_error_m"] == pytest.approx(3.5e-3)
    assert metrics["change_recovery_s"] == pytest.approx(0.3)
    assert metrics["change_unrecovered"] == 0
    assert len(metrics["change_response"]["changes"]) == 2
    none = change_metrics(T, q, q_r, [], 1e-3)
    assert all(value is None for value in none.values())


def test_rms_error_from_by_hand():
    q_r = np.zeros((len(T), 3))
    q = q_r.copy()
    q[:, 1] = ERROR
    tail = ERROR[T >= 0.65]  # 4, 0.2, 0.3 mm
    assert rms_error_from(T, q, q_r, 0.65) == pytest.approx(
        math.sqrt(np.mean(tail**2)), rel=1e-15
    )
    assert rms_error_from(T, q, q_r, None) is None
    assert rms_error_from(T, q, q_r, 5.0) is None


def test_the_tracking_criteria_check_their_new_fields():
    with pytest.raises(ConfigError, match="recovery_band must be positive"):
        TrackingCriteria(recovery_band=0.0)
    with pytest.raises(ConfigError, match="compare_from must be"):
        TrackingCriteria(compare_from=-1.0)


def test_a_run_of_the_arms_scenario_has_its_change_metrics():
    # The step disturbance at 5 s is the arms scenario's one change; the
    # metrics equal those computed here from the run's own arrays.
    scenario = load_scenario("arms", ["duration=5.5"])
    assert scenario.change_times() == [5.0]
    result = simulate(scenario, "DOB-TSMC")
    metrics = run_metrics(
        result, scenario.controllers["DOB-TSMC"], scenario.tracking,
        scenario.change_times(),
    )  # fmt: skip
    q, q_r = result.signals["q"], result.signals["q_r"]
    error = np.hypot(q[:, 0] - q_r[:, 0], q[:, 1] - q_r[:, 1])
    after = result.t >= 5.0
    assert metrics["change_peak_error_m"] == pytest.approx(
        error[after].max(), rel=1e-12
    )
    compared = result.t >= 4.0
    assert metrics["rms_error_compared_m"] == pytest.approx(
        math.sqrt(np.mean(error[compared] ** 2)), rel=1e-12
    )
