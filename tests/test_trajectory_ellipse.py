"""!EllipseTrajectory (a shape added as its own module): geometry, derivatives, YAML."""

import math

import numpy as np
import pytest

from drake_wmr.scenario import apply_overrides, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems.trajectories import TRAJECTORY_TYPES, Trajectory
from drake_wmr.systems.trajectory_ellipse import EllipseTrajectory
from drake_wmr.systems.validation import ConfigError


def test_with_equal_axes_it_is_a_circle():
    radius, period, psi = 2.0, 8.0, 0.3
    shape = EllipseTrajectory(center=[1.0, -1.0], semi_axes=[radius, radius],
                              period=period, orientation=psi)  # fmt: skip
    omega = 2 * math.pi / period
    for t in np.linspace(0.0, 20.0, 41):
        (x, y, theta), (v, w), (v_dot, w_dot) = shape.evaluate(float(t))
        phi = omega * t
        assert x == pytest.approx(1.0 + radius * math.cos(phi + psi), abs=1e-12)
        assert y == pytest.approx(-1.0 + radius * math.sin(phi + psi), abs=1e-12)
        assert theta == pytest.approx(phi + math.pi / 2 + psi, abs=1e-12)
        assert (v, w) == pytest.approx((radius * omega, omega), abs=1e-12)
        assert (v_dot, w_dot) == pytest.approx((0.0, 0.0), abs=1e-12)


def test_velocities_are_the_derivatives_of_the_pose():
    shape = EllipseTrajectory(semi_axes=[3.0, 1.0], period=10.0, orientation=-0.7)
    h = 1e-5
    thetas = []
    for t in np.linspace(0.0, 25.0, 101):
        t = float(t)
        (x, y, theta), (v, w), (v_dot, w_dot) = shape.evaluate(t)
        before, after = shape.evaluate(t - h), shape.evaluate(t + h)
        rate = [(p1 - p0) / (2 * h) for p0, p1 in zip(before[0], after[0], strict=True)]
        # The unicycle: ẋ = v cos θ, ẏ = v sin θ, θ̇ = w (θ continuous).
        assert rate == pytest.approx(
            [v * math.cos(theta), v * math.sin(theta), w], rel=1e-6, abs=1e-8
        )
        V_rate = [(b - a) / (2 * h) for a, b in zip(before[1], after[1], strict=True)]
        assert V_rate == pytest.approx([v_dot, w_dot], rel=1e-5, abs=1e-7)
        thetas.append(theta)
    # Over 2.5 laps the heading grows by 2.5 turns, without jumps.
    assert np.all(np.diff(thetas) > 0)
    assert thetas[-1] - thetas[0] == pytest.approx(2.5 * 2 * math.pi, abs=1e-9)


def test_it_is_a_scenario_trajectory_by_its_tag():
    assert EllipseTrajectory in TRAJECTORY_TYPES
    assert TRAJECTORY_TYPES[0].__name__ == "CircleTrajectory"  # still the default
    assert EllipseTrajectory in Trajectory.__args__
    scenario = apply_overrides(
        load_scenario("field"),
        ["trajectory=!EllipseTrajectory {semi_axes: [3.0, 2.0], period: 15.0}"],
    ).with_plant("ideal")
    assert scenario.trajectory == EllipseTrajectory(semi_axes=[3.0, 2.0], period=15.0)
    # Start on it (at t = 0 the reference is at (a, 0) heading +y), at the
    # field scenario's V(0): TSMC closes the speed difference and tracks.
    scenario = apply_overrides(scenario, ["initial.q=[3.0, 0.0, 1.5707963268]"])
    run = simulate(scenario, "TSMC", duration=4.0)
    assert run.metadata["structure"] == "fused"
    assert run.status == "ok", run.reason
    assert np.hypot(*run.signals["pose_error"][-1, :2]) < 1e-3


def test_bad_fields_are_named():
    with pytest.raises(ConfigError, match="semi_axes must be positive"):
        EllipseTrajectory(semi_axes=[1.0, 0.0])
    with pytest.raises(ConfigError, match="period must be positive"):
        EllipseTrajectory(period=0.0)
