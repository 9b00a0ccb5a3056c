"""Measurement noise: seeded, the statistics asked for, the same in both structures."""

import math

import numpy as np
import pytest

from drake_wmr.results import SIGNALS
from drake_wmr.scenario import apply_overrides, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems import kernels
from drake_wmr.systems.sensors import (
    EncoderConfig,
    NoiseTable,
    Odometry,
    SensorNoiseConfig,
    delayed,
    encoder_count,
    initial_odometry,
    odometry,
)
from drake_wmr.systems.validation import ConfigError

NOISY = ["sensor_noise={q: [0.002, 0.002, 0.004], V: [0.01, 0.02]}"]


def test_the_noise_has_the_standard_deviations_asked_for():
    config = SensorNoiseConfig(q=[0.002, 0.003, 0.004], V=[0.01, 0.02])
    table = NoiseTable(config, seed=7, period=1e-3)
    q, V = (1.0, 2.0, 0.5), (0.3, 0.1)
    samples = np.array(
        [sum(table.measure(k * 1e-3, q, V), ()) for k in range(20000)]
    ) - np.array([*q, *V])
    std = samples.std(axis=0)
    # 20 000 draws: the sample standard deviation is within 2 % (4 sigma).
    assert std == pytest.approx([0.002, 0.003, 0.004, 0.01, 0.02], rel=0.02)
    assert np.abs(samples.mean(axis=0) / std).max() < 0.03  # zero mean
    # Entries and samples are independent.
    assert np.abs(np.corrcoef(samples.T) - np.eye(5)).max() < 0.03


def test_the_noise_is_a_function_of_seed_and_sample():
    config = SensorNoiseConfig(q=[0.01, 0.01, 0.01], V=[0.1, 0.1])
    a = NoiseTable(config, seed=3, period=1e-3)
    b = NoiseTable(config, seed=3, period=1e-3)
    c = NoiseTable(config, seed=4, period=1e-3)
    # Read in a different order: the same numbers per sample.
    late = a.measure(5.0, (0, 0, 0), (0, 0))
    early = a.measure(0.002, (0, 0, 0), (0, 0))
    assert b.measure(0.002, (0, 0, 0), (0, 0)) == early
    assert b.measure(5.0, (0, 0, 0), (0, 0)) == late
    assert c.measure(0.002, (0, 0, 0), (0, 0)) != early


def test_bad_noise_is_refused():
    with pytest.raises(ConfigError, match="V must be ≥ 0"):
        SensorNoiseConfig(V=[-0.1, 0.0])


def test_noise_reaches_the_controller_not_the_log_and_both_structures_agree():
    scenario = apply_overrides(load_scenario("field"), NOISY)
    quiet = simulate(load_scenario("field"), "BEL-TSMC", duration=1.0)
    fused = simulate(scenario, "BEL-TSMC", duration=1.0)
    modular = simulate(scenario, "BEL-TSMC", duration=1.0, structure="modular")
    assert fused.metadata["fused_step"] == kernels.implementation()[0]
    for name in SIGNALS:
        assert np.array_equal(fused.signals[name], modular.signals[name]), name
    # The logged q is the robot's: at t = 0 exactly the initial state.
    assert np.array_equal(fused.q[0], quiet.q[0])
    # The controller saw noise: its command differs from the quiet run's.
    assert not np.array_equal(fused.signals["V_d"][1:], quiet.signals["V_d"][1:])


def test_the_delay_line_gives_out_the_sample_of_n_samples_ago():
    buffer = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0]  # N = 2
    q_old, V_old, buffer = delayed(buffer, (2.0, 2.0, 2.0), (2.0, 2.0))
    assert (q_old, V_old) == ((0.0, 0.0, 0.0), (0.0, 0.0))
    q_old, V_old, buffer = delayed(buffer, (3.0, 3.0, 3.0), (3.0, 3.0))
    assert (q_old, V_old) == ((1.0, 1.0, 1.0), (1.0, 1.0))
    assert buffer == [2.0] * 5 + [3.0] * 5


@pytest.mark.parametrize("plant", ["contact", "ideal"])
def test_a_delayed_run_reads_late_and_both_structures_agree(plant):
    scenario = apply_overrides(
        load_scenario("field").with_plant(plant), [*NOISY, "sensor_delay=3"]
    )
    fused = simulate(scenario, "TSMC", duration=0.5, raise_on_failure=False)
    modular = simulate(
        scenario, "TSMC", duration=0.5, raise_on_failure=False, structure="modular"
    )
    assert fused.status == modular.status
    for name in SIGNALS:
        a, b = np.asarray(fused.signals[name]), np.asarray(modular.signals[name])
        if plant == "contact":
            assert np.array_equal(a, b), name
        else:  # fixed against error-controlled RK3: round-off
            assert np.max(np.abs(a - b), initial=0.0) <= 1e-6 * (1 + np.abs(b).max())
    # The delay changes what the controller commands.
    undelayed = simulate(
        apply_overrides(load_scenario("field").with_plant(plant), NOISY),
        "TSMC",
        duration=0.5,
        raise_on_failure=False,
    )
    assert not np.array_equal(fused.signals["V_d"][5:], undelayed.signals["V_d"][5:])


def test_a_bad_delay_is_refused():
    with pytest.raises(ConfigError, match="sensor_delay must be a whole number"):
        apply_overrides(load_scenario("field"), ["sensor_delay=-1"])


ODO = Odometry(counts_per_revolution=1000, period=1e-3, r=0.05, R=0.25)
ENCODERS = ["encoders.counts_per_revolution=4096"]


def test_the_counter_reads_whole_counts_down():
    # Δ = 2π/1000: 3.5 counts reads 3, −0.5 counts reads −1 (floor).
    delta = 2 * math.pi / 1000
    assert encoder_count(3.5 * delta, 1000) == 3.0
    assert encoder_count(-0.5 * delta, 1000) == -1.0
    assert encoder_count(0.0, 1000) == 0.0


def test_odometry_hand_values():
    # Three counts right and one left in 1 ms: ω_R = 3·2π/1000/1e-3 = 6π rad/s,
    # ω_L = 2π rad/s; v = r (ω_R + ω_L)/2 = 0.2π m/s, w = r (ω_R − ω_L)/(2R)
    # = 0.4π rad/s.
    delta = 2 * math.pi / 1000
    angles = (3.2 * delta, 1.7 * delta)
    V, held = odometry(angles, [0.0] * 6, (0.7, 0.1), ODO)
    assert V == pytest.approx((0.2 * math.pi, 0.4 * math.pi))
    assert held == [3.0, 1.0, *angles, 0.7, 0.1]


def test_odometry_on_the_ideal_plant_integrates_the_rolling_angles():
    # V = [1, 2]: ω_R = (1 + 0.5)/0.05 = 30 rad/s, ω_L = (1 − 0.5)/0.05 =
    # 10 rad/s; at sample k the angles are k h ω, the counts their floor.
    held = initial_odometry((1.0, 2.0), ODO)
    assert held[2:4] == pytest.approx([-0.03, -0.01])  # the angles at t = −h
    readings = []
    for _ in range(1001):  # samples 0 to 1000: t = 0 to 1 s
        V, held = odometry(None, held, (1.0, 2.0), ODO)
        readings.append(V)
    assert held[2:4] == pytest.approx([30.0, 10.0])  # 1 s of rolling
    assert held[4:] == [1.0, 2.0]
    # Each reading is within one count per sample of the truth, and over the
    # second they average to it (the counts telescope).
    quantum = 2 * math.pi / 1000 / 1e-3 * 0.05  # rim speed of one count/sample
    readings = np.array(readings)
    assert np.abs(readings[:, 0] - 1.0).max() <= quantum
    assert readings.mean(axis=0) == pytest.approx([1.0, 2.0], abs=quantum / 1000 * 2)


def test_the_ideal_plant_integrates_the_rolling_rate_by_the_trapezoidal_rule():
    # v rising from 0 to 1 m/s in one sample (w = 0): the wheels turn by
    # h (0 + 20)/2 = 0.01 rad, the mean of the two rolling rates (20 rad/s at
    # 1 m/s), as a real wheel accelerating through the period would.
    held = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    _, held = odometry(None, held, (1.0, 0.0), ODO)
    assert held[2:4] == pytest.approx([0.01, 0.01])


def test_the_first_reading_is_the_initial_velocity_not_zero():
    held = initial_odometry((1.0, 2.0), ODO)
    V, _ = odometry(None, held, (1.0, 2.0), ODO)
    quantum = 2 * math.pi / 1000 / 1e-3 * 0.05
    assert abs(V[0] - 1.0) <= quantum and abs(V[1] - 2.0) <= quantum / 0.25


@pytest.mark.parametrize("plant", ["contact", "ideal"])
def test_encoder_odometry_is_equal_in_both_structures(plant):
    scenario = load_scenario("field", ENCODERS).with_plant(plant)
    fused = simulate(scenario, "BEL-TSMC", duration=1.0, raise_on_failure=False)
    modular = simulate(
        scenario, "BEL-TSMC", duration=1.0, raise_on_failure=False, structure="modular"
    )
    assert fused.metadata["fused_step"] == kernels.implementation()[0]
    for name in SIGNALS:
        a, b = modular.signals[name], fused.signals[name]
        if plant == "contact":
            assert np.array_equal(a, b), name
        else:
            assert np.max(np.abs(a - b), initial=0.0) <= 1e-6 * (1 + np.abs(a).max())
    # The encoders change what the controller does (and the log keeps the
    # true V): the run differs from the one with the true V.
    true_V = simulate(
        load_scenario("field").with_plant(plant), "BEL-TSMC", duration=1.0
    )
    assert not np.array_equal(true_V.signals["tau_bar"], fused.signals["tau_bar"])


def test_coarse_encoders_chatter_more_and_fine_ones_track():
    # 4096 counts per revolution at 1 kHz: one count per sample is 0.077 m/s
    # of rim speed, and the sliding-mode controllers chatter on it.
    torque_tv = {}
    for counts in (4096, 65536):
        scenario = load_scenario("field", [f"encoders.counts_per_revolution={counts}"])
        result = simulate(scenario, "TSMC", duration=3.0, raise_on_failure=False)
        tau = result.signals["wheel_torque"][2000:]
        torque_tv[counts] = np.abs(np.diff(tau, axis=0)).sum()
        error = np.hypot(
            *(result.signals["q"][2000:, :2] - result.signals["q_r"][2000:, :2]).T
        )
        assert error.max() < 0.01  # within the 1 cm band either way
    assert torque_tv[4096] > 1.5 * torque_tv[65536]


def test_bad_encoder_counts_are_refused():
    with pytest.raises(ConfigError, match="counts_per_revolution"):
        load_scenario("field", ["encoders.counts_per_revolution=-5"])
    with pytest.raises(ConfigError, match="counts_per_revolution"):
        EncoderConfig(counts_per_revolution=2.5)
