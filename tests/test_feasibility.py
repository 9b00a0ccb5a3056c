"""The nominal demand of a reference, its one-line warning, and the governor."""

import dataclasses
import math

import numpy as np
import pytest

from drake_wmr import cli
from drake_wmr.feasibility import check_reference
from drake_wmr.results import SIGNALS
from drake_wmr.robot import read_nominal_model
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems.governor import TrajectoryGovernor
from drake_wmr.systems.trajectories import FigureEightTrajectory, LineTrajectory
from drake_wmr.systems.validation import ConfigError

#: A user's figure eight: 2.5 m, 9 s a lap (issue 21).
EIGHT = "trajectory=!FigureEightTrajectory {size: 2.5, period: 9.0}"
#: The field scenario on a floor of μ = 0.3, the controllers told so.
SLIPPERY = ["plant.friction=0.3", "torque_limit.friction=0.3"]


def test_a_circle_at_constant_speed_needs_no_torque_and_v_w_of_friction():
    # V̇_r = 0 and C̄ = 0: τ = B̄⁻¹ M̄0 · 0 = 0; each wheel carries m g / 2 and
    # its share m v w / 2 of the centripetal force: u = (v w / g) / μ.
    scenario = load_scenario("field", SLIPPERY)
    check = check_reference(scenario)
    v, w = scenario.trajectory.v, scenario.trajectory.w
    assert check.peak_torque == 0.0
    assert check.peak_friction == pytest.approx(v * w / 9.81 / 0.3, rel=1e-12)
    assert check.friction == 0.3
    assert check.feasible and check.line() is None


def test_a_straight_ramp_needs_m0_a_over_the_wheels():
    # τ = B̄⁻¹ [m̄ a, 0] = (r/2) m̄ a per wheel (B̄⁻¹ = (r/2)[[1, 1/R], [1, −1/R]]);
    # the friction: τ / (r N) / μ with N = m g / 2.
    a = 8.0
    scenario = dataclasses.replace(
        load_scenario("field"),
        trajectory=LineTrajectory([0.0, 0.0, 0.0], speed=4.0, acceleration=a),
        initial=dataclasses.replace(load_scenario("field").initial, q=[0.1, 0.1, 0.0]),
    )
    nominal = read_nominal_model()
    r, m = nominal.geometry.wheel_radius, nominal.geometry.mass
    torque = r / 2.0 * nominal.M0[0, 0] * a
    check = check_reference(scenario)
    assert check.peak_torque == pytest.approx(torque, rel=1e-12)
    # The ramp starts after t = 0 (at rest there): the first sample after it.
    assert check.peak_torque_time == scenario.control_period
    assert check.peak_friction == pytest.approx(torque / (r * m * 9.81 / 2), rel=1e-12)
    limit = scenario.wheel_torque_limit()
    assert torque > limit  # 2.1 N m against 1.72
    assert check.line() == (
        f"the reference needs {torque:.3g} N·m at t = 0.001 s, limit {limit:.3g} N·m"
    )


def test_the_warning_names_the_friction_circle():
    scenario = load_scenario(
        "field", ["plant.friction=0.15", "torque_limit.friction=0.15"]
    )
    use = 2.0 * 1.0 / 9.81 / 0.15
    assert check_reference(scenario).line() == (
        f"the reference uses {use:.3g} μg of friction at t = 0 s, floor μ = 0.15"
    )


def test_show_and_run_print_the_warning_on_one_line(capsys, tmp_path):
    assert cli.main(["show", "field", "--set", EIGHT]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("drake-wmr: field on the contact plant: the reference ")
    assert "needs 2 N·m at t = 0.992 s, limit 1.72 N·m" in err[0]


def test_run_prints_the_warning_for_the_run_it_makes(capsys, tmp_path):
    # The figure eight's 2 N m is at t = 0.992 s: a 1 s run reaches it, a
    # 0.5 s run does not (and says nothing).
    for duration, warned in (("1.0", True), ("0.5", False)):
        argv = ["run", "field", "--set", EIGHT, "--plant", "ideal"]
        argv += ["--controller", "SMC", "--duration", duration, "--no-replay"]
        argv += ["--no-ablation", "--out", str(tmp_path / duration)]
        assert cli.main(argv) == 0
        lines = [
            line
            for line in capsys.readouterr().err.splitlines()
            if "the reference" in line
        ]
        assert lines == (
            ["drake-wmr: field on the ideal plant: the reference needs 2 N·m at "
             "t = 0.992 s, limit 1.72 N·m"]
            if warned
            else []
        )  # fmt: skip


def test_the_governor_keeps_the_figure_eight_within_the_limit():
    scenario = load_scenario("field", [EIGHT, "trajectory_governor.enabled=true"])
    check = check_reference(scenario)
    assert not check.ungoverned.torque_ok  # 2.0 N m against 1.72
    assert check.torque_ok and check.friction_ok
    assert check.peak_torque <= scenario.wheel_torque_limit()
    assert check.min_rate < 1.0
    assert check.final_time < scenario.duration
    assert "the governor slows the reference to ṡ ≥" in check.line()


def test_the_governed_reference_is_a_unicycle_on_the_slowed_time():
    # q_r moves at V_r = ṡ V(τ): the position's difference over a sample is
    # v_r h along θ_r (to second order).
    scenario = load_scenario("field", [EIGHT, "trajectory_governor.enabled=true"])
    kernel = scenario.reference().kernel()
    h = scenario.control_period
    for t in (0.5, 1.0, 2.0, 5.0):
        (x0, y0, theta), (v, _), _ = kernel.evaluate(t)
        (x1, y1, _), _, _ = kernel.evaluate(t + h)
        assert math.hypot(x1 - x0, y1 - y0) == pytest.approx(v * h, rel=1e-3)
        heading = math.atan2(y1 - y0, x1 - x0)
        assert abs(math.remainder(heading - theta, 2 * math.pi)) < 1e-2
    tau, rate, lowest = kernel.state(scenario.duration)
    assert 0.0 < lowest <= rate <= 1.0 and tau < scenario.duration


@pytest.mark.parametrize("plant", ["ideal", "contact"])
def test_on_a_feasible_reference_the_governor_changes_nothing(plant):
    scenario = load_scenario("field").with_plant(plant)
    governed = dataclasses.replace(
        scenario, trajectory_governor=TrajectoryGovernor(enabled=True)
    )
    assert check_reference(governed).min_rate == 1.0
    off = simulate(scenario, "TSMC", duration=0.5)
    on = simulate(governed, "TSMC", duration=0.5)
    for name in SIGNALS:
        assert np.array_equal(off.signals[name], on.signals[name]), name


@pytest.mark.parametrize("plant", ["ideal", "contact"])
def test_the_governed_reference_is_the_same_in_both_loops(plant):
    scenario = load_scenario(
        "field", [*SLIPPERY, EIGHT, "trajectory_governor.enabled=true"]
    ).with_plant(plant)
    fused = simulate(scenario, "TSMC", duration=1.5, raise_on_failure=False)
    modular = simulate(
        scenario, "TSMC", duration=1.5, raise_on_failure=False, structure="modular"
    )
    q_r = np.asarray(fused.signals["q_r"])
    assert np.array_equal(q_r, np.asarray(modular.signals["q_r"]))
    if plant == "contact":  # the whole run, as without the governor
        for name in SIGNALS:
            assert np.array_equal(fused.signals[name], modular.signals[name]), name
    # It ran slowed: the reference is behind the ungoverned one at the end.
    own = FigureEightTrajectory([0.0, 0.0], 2.5, 9.0, 0.0).evaluate(1.5)[0]
    assert not np.allclose(q_r[-1], own)
    feasibility = fused.metadata["feasibility"]
    assert feasibility["governed"] and feasibility["min_rate"] < 1.0


@pytest.mark.parametrize(
    "setting, rule",
    [
        ("trajectory_governor.margin=0.0", "margin must be in (0, 1]"),
        ("trajectory_governor.margin=1.5", "margin must be in (0, 1]"),
        ("trajectory_governor.recovery=-1.0", "recovery must be positive"),
    ],
)
def test_bad_governor_settings_are_named(setting, rule):
    with pytest.raises(
        ConfigError,
        match=rf"trajectory_governor\.{rule}".replace("(", r"\(").replace(")", r"\)"),
    ):
        load_scenario("field", [setting])


def test_the_governor_slows_a_hard_ramp_and_restores_the_rate_after_it():
    # 8 m/s² asks 2.1 N m of a 1.72 N m limit while it ramps (0.5 s of its
    # own time); cruising at 4 m/s asks nothing, so ṡ climbs back to 1.
    field = load_scenario("field")
    scenario = dataclasses.replace(
        field,
        trajectory=LineTrajectory([0.0, 0.0, 0.0], speed=4.0, acceleration=8.0),
        initial=dataclasses.replace(field.initial, q=[0.1, 0.1, 0.0]),
        trajectory_governor=TrajectoryGovernor(enabled=True),
    )
    check = check_reference(scenario)
    assert not check.ungoverned.torque_ok and check.torque_ok
    kernel = scenario.reference().kernel()
    tau, rate, lowest = kernel.state(0.3)
    assert rate < 1.0 and tau < 0.3
    tau, rate, lowest = kernel.state(scenario.duration)
    assert rate == 1.0 and lowest < 1.0
    # Back at ṡ = 1 the reference runs at its own speed, late by t − τ.
    _, (v, _), (v_dot, _) = kernel.evaluate(scenario.duration)
    assert (v, v_dot) == (4.0, 0.0) and tau < scenario.duration
