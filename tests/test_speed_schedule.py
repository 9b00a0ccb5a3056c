"""The reference's speed schedule: τ(t), V_r and V̇_r by hand, the path kept,
bad knots named, the scenario part and its change times."""

import math

import pytest

from drake_wmr.scenario import apply_overrides, load_scenario
from drake_wmr.systems.kernels.reference import ScheduledReference
from drake_wmr.systems.speed_schedule import ScheduledTrajectory, SpeedSchedule
from drake_wmr.systems.trajectories import CircleTrajectory, FigureEightTrajectory
from drake_wmr.systems.validation import ConfigError

CIRCLE = CircleTrajectory(v=2.0, w=1.0, start=[0.0, 0.0, math.pi / 4])
# Rate 1 until 1 s, a ramp to 1.5 at 1.1 s, held; τ(1.1) = 1 + 0.1 * 1.25.
SCHEDULE = SpeedSchedule(times=[1.0, 1.1], rates=[1.0, 1.5])


@pytest.mark.parametrize(
    "t, tau, rate, accel",
    [
        (0.5, 0.5, 1.0, 0.0),
        (1.0, 1.0, 1.0, 0.0),
        # On the ramp: ṡ = 1 + 5 (t − 1), τ = 1 + (t − 1) + 2.5 (t − 1)².
        (1.05, 1.05 + 2.5 * 0.05**2, 1.25, 5.0),
        (1.1, 1.125, 1.5, 0.0),
        (2.0, 1.125 + 1.5 * 0.9, 1.5, 0.0),
    ],
)
def test_scheduled_time_by_hand(t, tau, rate, accel):
    kernel = ScheduledReference(CIRCLE.kernel(), SCHEDULE.times, SCHEDULE.rates)
    assert kernel.timing(t) == pytest.approx((tau, rate, accel), rel=1e-12)


def test_the_circle_scheduled_is_the_circle_at_the_scheduled_time():
    shape = ScheduledTrajectory(CIRCLE, SCHEDULE)
    for t in (0.3, 1.05, 1.7):
        tau, rate, accel = shape.kernel().timing(t)
        (q, V, V_dot) = shape.evaluate(t)
        q_base, V_base, _ = CIRCLE.evaluate(tau)
        assert q == pytest.approx(q_base, rel=1e-14)
        assert V == pytest.approx((rate * 2.0, rate * 1.0), rel=1e-14)
        # The circle's own V̇ is 0: only the ramp's s̈ V is left.
        assert V_dot == pytest.approx((accel * 2.0, accel * 1.0), rel=1e-14, abs=1e-15)


def test_v_dot_is_the_derivative_of_v_on_a_curve_with_its_own_acceleration():
    # The figure eight has V̇ ≠ 0: ṡ² V'(τ) + s̈ V(τ) against a central
    # difference of the scheduled V_r, on the ramp.
    shape = ScheduledTrajectory(FigureEightTrajectory(), SCHEDULE)
    t, h = 1.04, 1e-6
    _, V_plus, _ = shape.evaluate(t + h)
    _, V_minus, _ = shape.evaluate(t - h)
    _, _, V_dot = shape.evaluate(t)
    numeric = [(p - m) / (2 * h) for p, m in zip(V_plus, V_minus, strict=True)]
    assert V_dot == pytest.approx(numeric, rel=1e-6, abs=1e-6)


def test_without_knots_the_reference_is_the_trajectory():
    scenario = load_scenario("field")
    assert scenario.reference() is scenario.trajectory
    assert scenario.reference_speed.change_times() == []


def test_change_times_are_the_ramps_starts():
    schedule = SpeedSchedule(times=[1.0, 1.1, 2.0, 3.0, 3.1], rates=[1, 2, 2, 2, 1])
    assert schedule.change_times() == [1.0, 3.0]


@pytest.mark.parametrize(
    "times, rates, message",
    [
        ([1.0], [], r"rates must have one rate per time \(1 times\)"),
        ([1.0, 1.0], [1.0, 2.0], r"times\[1\] must be larger than times\[0\]"),
        ([-1.0], [1.0], r"times\[0\] must be a number >= 0"),
        ([1.0], [0.0], r"rates\[0\] must be a number in \(0, 10\]"),
        ([1.0], [11.0], r"rates\[0\] must be a number in \(0, 10\]"),
    ],
)
def test_bad_knots_are_named(times, rates, message):
    with pytest.raises(ConfigError, match=message):
        SpeedSchedule(times=times, rates=rates)


def test_the_scenario_part_loads_and_names_its_path():
    scenario = load_scenario(
        "field", ["reference_speed={times: [2.0, 2.02], rates: [1.0, 1.1]}"]
    )
    assert isinstance(scenario.reference(), ScheduledTrajectory)
    assert scenario.change_times() == [2.0]
    _, V, _ = scenario.reference().evaluate(3.0)
    assert V == pytest.approx((2.2, 1.1), rel=1e-14)
    with pytest.raises(ConfigError, match=r"reference_speed\.rates\[0\]"):
        apply_overrides(scenario, ["reference_speed.rates=[0.0, 1.0]"])


def test_the_speed_steps_scenario_changes_at_its_steps():
    scenario = load_scenario("speed_steps")
    assert scenario.change_times() == [5.0, 8.0, 11.0, 14.0]
    _, V, _ = scenario.reference().evaluate(6.0)
    assert V == pytest.approx((2.2, 1.1), rel=1e-14)
