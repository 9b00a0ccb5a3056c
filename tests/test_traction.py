"""Traction control: detector and limiter on hand-computed inputs; closed loop."""

import numpy as np
import pytest

from drake_wmr.metrics import peak_wheel_slip
from drake_wmr.results import SIGNALS
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems.kernels import actuation
from drake_wmr.systems.traction import TractionControlConfig
from drake_wmr.systems.validation import ConfigError, validate_tree

H = 1e-3
R = 0.25


TRACTION = 10.0 * 9.81 / 2 * 0.05  # m̂ g r / 2 of the nominal robot [N m]


def kernel(friction=1.0, **fields):
    config = TractionControlConfig(enabled=True, **fields)
    return config.kernel(H, R, friction, TRACTION)


def step(k, held, rim_R, rim_L, v, w, tau=(0.0, 0.0)):
    out = np.zeros(k.size)
    held = np.ascontiguousarray(held)
    result = k.sample(held, 0, rim_R, rim_L, v, w, *tau, out, 0)
    return result, out


def test_a_wheel_accelerating_faster_than_mu_g_is_cut_by_drop():
    k = kernel()  # window 20, drop 0.8, μ̂ = 1: 9.81 m/s² over 20 ms
    held = k.initial_state(1.0, 1.0)
    # v = 1.1, w = 0.4: ground speeds 1.2 (right) and 1.0 (left). The right
    # rim went from 1.0 to 1.25 m/s in 20 ms: 12.5 m/s² > 9.81, although it
    # is only 0.05 m/s off its ground speed (under slip_speed 0.1).
    (k_R, k_L, slip_R, slip_L), out = step(k, held, 1.25, 1.0, 1.1, 0.4)
    assert (slip_R, slip_L) == (1.0, 0.0)
    assert k_R == pytest.approx(0.8) and k_L == 1.0
    assert out[2] == 100.0  # hold 0.1 s = 100 samples
    # The history shifted: the newest rim speeds last.
    assert out[5 + 19] == 1.25 and out[5 + 39] == 1.0
    # Told a floor of μ̂ = 2 (19.6 m/s² allowed), the same wheel is rolling.
    (k_R, _, slip_R, _), _ = step(kernel(2.0), held, 1.25, 1.0, 1.1, 0.4)
    assert (k_R, slip_R) == (1.0, 0.0)


def test_a_wheel_faster_than_its_ground_speed_is_slipping():
    k = kernel()
    held = k.initial_state(0.5, 0.5)
    # Rim 0.5 on both, chassis read at v = 0.35, w = 0: 0.15 m/s of slip each.
    (k_R, k_L, slip_R, slip_L), _ = step(k, held, 0.5, 0.5, 0.35, 0.0)
    assert (slip_R, slip_L) == (1.0, 1.0)
    assert k_R == k_L == pytest.approx(0.8)
    # 0.08 m/s of slip is under slip_speed: rolling.
    (k_R, _, slip_R, _), _ = step(k, held, 0.5, 0.5, 0.42, 0.0)
    assert (k_R, slip_R) == (1.0, 0.0)


def test_the_cut_stops_at_the_floor():
    k = kernel()
    held = k.initial_state(0.5, 0.5)
    factors = []
    for _ in range(8):  # slipping at every sample: 0.8^n, floored at 0.3
        (k_R, _, _, _), held = step(k, held, 0.5, 0.5, 0.2, 0.0)
        factors.append(k_R)
    expected = [max(0.3, 0.8**n) for n in range(1, 9)]
    assert factors == pytest.approx(expected)
    assert factors[-1] == 0.3


def test_recovery_holds_then_rises_at_the_rate():
    k = kernel()  # hold 0.1 s, recovery 1 /s: +0.001 per sample
    held = k.initial_state(0.5, 0.5)
    (k_R, _, _, _), held = step(k, held, 0.5, 0.5, 0.3, 0.0)  # one slip
    assert k_R == pytest.approx(0.8)
    trace = []
    for _ in range(400):  # rolling from now on
        (k_R, _, slip, _), held = step(k, held, 0.5, 0.5, 0.5, 0.0)
        assert slip == 0.0
        trace.append(k_R)
    trace = np.array(trace)
    # Held for 100 samples, then 0.8 + 0.001 n: 1 after 200 more (0.3 s in all).
    assert np.all(trace[:100] == pytest.approx(0.8))
    assert trace[100] == pytest.approx(0.801)
    assert trace[199] == pytest.approx(0.9)
    assert trace[298] == pytest.approx(0.999)
    assert np.all(trace[300:] == 1.0)


def test_the_friction_estimate_takes_the_torque_at_each_slip_onset():
    k = kernel()
    held = k.initial_state(0.5, 0.5)
    assert held[4] == 1.0  # the μ̂ told
    # v = 0.4, w = -0.4: ground speeds 0.3 and 0.5; the right wheel, 0.2 m/s
    # over its ground speed, begins to slip at 1.5 N m: μ̂ = 1.5 / 2.4525 = 0.612.
    _, held = step(k, held, 0.5, 0.5, 0.4, -0.4, (1.5, 0.4))
    assert held[4] == pytest.approx(1.5 / TRACTION)
    # Still slipping at the cut torque, or again within the 0.1 s hold: not
    # an onset, μ̂ kept.
    _, held = step(k, held, 0.5, 0.5, 0.4, -0.4, (0.9, 0.4))
    for _ in range(50):
        _, held = step(k, held, 0.5, 0.5, 0.5, 0.0, (0.9, 0.4))
    _, held = step(k, held, 0.5, 0.5, 0.4, -0.4, (0.5, 0.4))
    assert held[4] == pytest.approx(1.5 / TRACTION)
    # Rolling past the hold, then a new onset at 1.2 N m (the left wheel
    # too, at 1.3).
    for _ in range(101):
        _, held = step(k, held, 0.5, 0.5, 0.5, 0.0, (0.9, 0.4))
    assert held[2] == 0.0
    _, held = step(k, held, 0.5, 0.5, 0.3, 0.0, (1.2, -1.3))
    assert held[4] == pytest.approx(1.2 / TRACTION)


def test_per_wheel_limits_scale_both_wheels_by_the_tighter_one():
    # Demands 1.0 and 0.5 N m, limits 0.6 (cut right wheel) and 2: one factor
    # 0.6 for both keeps the ratio; clip clips only the right wheel.
    assert actuation.saturate_each(1.0, 0.5, 0.6, 2.0, False) == pytest.approx(
        (0.6, 0.3, 1.0)
    )
    assert actuation.saturate_each(1.0, -0.5, 0.6, 0.4, True) == (0.6, -0.4, 1.0)
    assert actuation.saturate_each(0.5, 0.5, 0.6, 0.6, False) == (0.5, 0.5, 0.0)
    # Equal limits give the common limit's result to the last bit.
    for a, b in ((1.7, -0.3), (-2.5, 2.9), (0.1, 3.3)):
        assert actuation.saturate_each(a, b, 1.2, 1.2, False) == actuation.saturate(
            a, b, True, 1.2, False
        )


@pytest.mark.parametrize(
    "fields, words",
    [
        ({"slip_speed": 0.0}, "slip_speed must be positive"),
        ({"window": 0}, "window must be a whole number of samples"),
        ({"drop": 1.0}, "drop must lie in (0, 1)"),
        ({"floor": 0.0}, "floor must be in (0, 1]"),
        ({"recovery_rate": -1.0}, "recovery_rate must be positive"),
    ],
)
def test_bad_parameters_name_the_field(fields, words):
    config = TractionControlConfig()
    for name, value in fields.items():
        setattr(config, name, value)
    pattern = words.replace("(", r"\(").replace(")", r"\)")
    with pytest.raises(ConfigError, match=pattern):
        validate_tree(config, "traction_control")


def test_it_needs_a_torque_limit():
    with pytest.raises(ConfigError, match="traction_control.enabled"):
        load_scenario("paper", ["traction_control.enabled=true"])


def told_the_wrong_floor(traction: bool, floor: float = 0.6):
    overrides = [f"plant.friction={floor}", "torque_limit.friction=1.0"]
    if traction:
        overrides.append("traction_control.enabled=true")
    return load_scenario("field", overrides)


@pytest.mark.parametrize(
    "controller, plant, encoders",
    [
        ("SMC", "contact", None),
        ("BEL-TSMC", "contact", None),
        ("TSMC", "contact", "kalman"),
        ("TSMC", "contact", "none"),
        ("BEL-TSMC", "contact", "gyro"),
        ("TSMC", "ideal", None),
    ],
)
def test_fused_and_modular_loops_agree_with_traction_control(
    controller, plant, encoders
):
    scenario = told_the_wrong_floor(True).with_plant(plant)
    scenario.torque_limit.switching_share = 0.5
    if encoders:  # the rim speeds from 4096-count encoders, V from the
        # Kalman filter on them (with a gyro), or their raw differences
        scenario.encoders.counts_per_revolution = 4096
        scenario.estimator.filter = "none" if encoders == "none" else "kalman"
        scenario.gyro.enabled = encoders == "gyro"
    fused = simulate(scenario, controller, duration=0.4, raise_on_failure=False)
    modular = simulate(
        scenario, controller, duration=0.4, raise_on_failure=False, structure="modular"
    )
    assert fused.metadata["traction_control"] and fused.status != "failed"
    if plant == "ideal":  # fixed RK3 against Drake's RK3: round-off (as ever)
        for name in SIGNALS:
            a, b = modular.signals[name], fused.signals[name]
            scale = 1.0 + float(np.max(np.abs(a), initial=0.0))
            assert np.max(np.abs(a - b), initial=0.0) <= 1e-6 * scale, name
        return
    # The wheels slipped at the start: μ̂ is below the μ̂ = 1 told, the same
    # in both loops.
    assert fused.metadata["friction_estimate"] < 1.0
    assert modular.metadata["friction_estimate"] == fused.metadata["friction_estimate"]
    assert fused.metadata["switching_limit_Nm"] == pytest.approx(0.5 * 1.71675)
    assert modular.metadata["structure"] == "modular"
    for name in SIGNALS:
        assert np.array_equal(modular.signals[name], fused.signals[name]), name


def test_told_the_wrong_floor_traction_control_bounds_the_slip():
    # Told μ = 1 on a floor of 0.6: the traction-aware limit (1.72 N m) is
    # above the wheels' traction (about 1.63 N m), and TSMC spins a wheel up
    # by metres per second in the first second. With traction control the
    # slip is caught at slip_speed (0.1 m/s) and the torque cut within a few
    # samples: it stays below 0.2 m/s (measured 0.125).
    without = simulate(told_the_wrong_floor(False), "TSMC", duration=2.0)
    with_control = simulate(told_the_wrong_floor(True), "TSMC", duration=2.0)
    assert max(peak_wheel_slip(without.signals["wheel_slip"])) > 1.0
    assert max(peak_wheel_slip(with_control.signals["wheel_slip"])) < 0.2
    assert without.status == "not_converged"
    assert "above the transient threshold" in without.reason


def test_fitted_feedback_ends_the_bang_bang_at_a_low_limit():
    # μ = 0.3, a 1.3x payload, a slow circle: the traction-aware limit is
    # 0.515 N m and SMC's switching alone asks (r/2)(6 + 6/R) = 0.75 N m per
    # wheel, so unfitted the torque sits at the limit; fitted to half of it
    # the feedback leaves the limit alone once the robot tracks.
    overrides = [
        "plant.friction=0.3",
        "robot.mass_scale=1.3",
        "trajectory.v=1.0",
        "trajectory.w=0.5",
    ]
    shares = {}
    for share in ("null", "0.5"):
        scenario = load_scenario(
            "field", [*overrides, f"torque_limit.switching_share={share}"]
        )
        run = simulate(scenario, "SMC", duration=4.0)
        late = run.t >= 3.0
        shares[share] = float(np.mean(run.signals["saturated"][late] > 0.5))
    assert shares["null"] > 0.9
    assert shares["0.5"] < 0.2
