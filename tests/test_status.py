"""A run's status and its reason, from hand-made signals."""

import numpy as np
import pytest

from drake_wmr.status import TrackingCriteria, tracking_status
from drake_wmr.systems.validation import ConfigError, validate_tree

T = np.linspace(0.0, 10.0, 1001)  # 10 ms samples


def poses(error):
    """Robot poses whose planar distance to a reference at the origin is ``error``."""
    q = np.zeros((len(T), 3))
    q[:, 0] = error
    return q, np.zeros((len(T), 3))


def status(error, saturated=None, slip=None, **criteria):
    q, q_r = poses(error)
    saturated = np.zeros(len(T)) if saturated is None else saturated
    slip = np.zeros((len(T), 2)) if slip is None else slip
    return tracking_status(T, q, q_r, saturated, slip, TrackingCriteria(**criteria))


def test_tracking_from_the_settling_time():
    # 1 m at t = 0, decaying as e^(-2t): below 1 cm from t = ln(100)/2 = 2.30 s.
    assert status(np.exp(-2 * T)) == (
        "ok",
        "tracked: within the 1 cm band from t = 2.31 s to the end",
    )


def test_never_within_the_band():
    assert status(0.5 + 0.1 * T) == (
        "not_converged",
        "never came within the 1 cm band (closest 0.5 m, final 1.5 m)",
    )


def test_left_the_band_again():
    error = np.where(T < 6.0, np.exp(-2 * T), 0.02 * (T - 5.0))
    kind, reason = status(error)
    assert kind == "not_converged"
    # Inside from 2.31 s until 5.99 s; at 6 s the error jumps to 0.02 m.
    assert reason == (
        "came within the 1 cm band at t = 2.31 s but left it again at "
        "t = 6.00 s (final 0.1 m)"
    )


def test_held_at_the_torque_limit_for_most_of_the_steady_part():
    saturated = (T > 4.0).astype(float)  # 6 of the 7.7 s after settling
    kind, reason = status(np.exp(-2 * T), saturated=saturated)
    assert kind == "not_converged"
    assert reason == (
        "within the 1 cm band from t = 2.31 s, but held at the torque limit "
        "for 78% of the steady part"
    )
    # Below the share it tracks.
    assert status(np.exp(-2 * T), saturated=(T > 8.0).astype(float))[0] == "ok"


def test_wheels_slipping_persistently():
    slip = np.zeros((len(T), 2))
    slip[T > 7.0, 1] = 0.3
    kind, reason = status(np.exp(-2 * T), slip=slip)
    assert kind == "not_converged"
    assert reason == (
        "within the 1 cm band from t = 2.31 s, but wheels slipping "
        "(|slip| > 0.05 m/s) for 39% of the steady part, up to 0.3 m/s"
    )
    assert status(np.exp(-2 * T), slip=slip, max_slipping_share=0.5)[0] == "ok"


def test_a_run_that_never_tracks_says_all_that_went_wrong():
    saturated = np.ones(len(T))
    slip = np.full((len(T), 2), 2.0)
    kind, reason = status(0.5 + 0.1 * T, saturated=saturated, slip=slip)
    assert kind == "not_converged"
    assert reason == (
        "never came within the 1 cm band (closest 0.5 m, final 1.5 m); "
        "a wheel slipped by 2 m/s at t = 0.00 s (above the transient threshold "
        "of 0.5 m/s from t = 0.00 s); held at the torque limit for 100% of the "
        "second half; wheels slipping "
        "(|slip| > 0.05 m/s) for 100% of the second half, up to 2 m/s"
    )


def test_the_band_is_the_scenarios():
    assert status(np.full(len(T), 0.03), band=0.05)[0] == "ok"
    assert status(np.full(len(T), 0.03))[0] == "not_converged"


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"band": 0}, "band must be positive"),
        ({"max_saturated_share": 1.5}, "max_saturated_share must lie in (0, 1)"),
        ({"slip_threshold": -1}, "slip_threshold must be positive"),
        ({"transient_slip_threshold": 0}, "transient_slip_threshold must be positive"),
    ],
)
def test_bad_criteria_name_the_field(kwargs, words):
    with pytest.raises(
        ConfigError, match=words.replace("(", r"\(").replace(")", r"\)")
    ):
        validate_tree(TrackingCriteria(**kwargs), "tracking")


def test_a_transient_slip_above_the_threshold_is_not_tracking():
    # Settled at 2.31 s and never slipping in the steady part, but a wheel
    # spun at 0.8 m/s over the floor for 0.2 s at the start.
    slip = np.zeros((len(T), 2))
    slip[(T >= 0.5) & (T < 0.7), 0] = 0.8
    kind, reason = status(np.exp(-2 * T), slip=slip)
    assert kind == "not_converged"
    assert reason == (
        "within the 1 cm band from t = 2.31 s, but a wheel slipped by 0.8 m/s "
        "at t = 0.50 s (above the transient threshold of 0.5 m/s from t = 0.50 s)"
    )
    # At or below the threshold the transient alone does not count.
    assert status(np.exp(-2 * T), slip=slip * 0.5 / 0.8)[0] == "ok"
    assert status(np.exp(-2 * T), slip=slip, transient_slip_threshold=1.0)[0] == "ok"


def test_the_transient_rule_on_a_synthetic_result():
    from drake_wmr.results import make_synthetic_result

    result = make_synthetic_result(duration=4.0, dt=0.001)
    s = result.signals
    criteria = TrackingCriteria(band=0.05)
    assert (
        tracking_status(
            result.t, s["q"], s["q_r"], s["saturated"], s["wheel_slip"], criteria
        )[0]
        == "ok"
    )
    slip = np.zeros((len(result.t), 2))
    slip[int(0.3 / 0.001), 1] = -0.6  # one sample, the left wheel backwards
    kind, reason = tracking_status(
        result.t, s["q"], s["q_r"], s["saturated"], slip, criteria
    )
    assert kind == "not_converged"
    assert "a wheel slipped by 0.6 m/s at t = 0.30 s" in reason
