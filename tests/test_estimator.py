"""The state estimator: its gains against hand-solved ones, its error on both plants."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_wmr.results import SIGNALS
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import add_tracking_loop, simulate
from drake_wmr.systems import kernels
from drake_wmr.systems.estimator import (
    ESTIMATOR_STATE,
    SIZE,
    EstimatorConfig,
    GyroConfig,
    GyroTable,
    constant_acceleration_model,
    design_estimator,
    estimate,
    estimator_kernel,
    initial_estimate,
    periodic_gains,
    random_walk_fix_gain,
    steady_state_filter,
)
from drake_wmr.systems.sensors import Odometry
from drake_wmr.systems.validation import ConfigError

WHEELS = Odometry(4096, 1e-3, 0.05, 0.25)
ENCODERS = ["encoders.counts_per_revolution=4096"]


def riccati_by_iteration(A, C, W, V, steps=200000):
    """The prior covariance of the Kalman filter, iterated until it repeats."""
    P = np.array(W, dtype=float)
    for _ in range(steps):
        K = P @ C.T @ np.linalg.inv(C @ P @ C.T + V)
        nxt = A @ (np.eye(len(A)) - K @ C) @ P @ A.T + W
        if np.max(np.abs(nxt - P)) <= 1e-15 * np.max(np.abs(P)):
            return nxt
        P = nxt
    raise AssertionError("did not settle")


def test_the_scalar_fix_gain_is_the_hand_solved_one():
    # x_k+1 = x_k + w, z = x + v: P⁻ solves P⁻² − Q P⁻ − Q R = 0.
    for Q, R in ((1e-8, 1e-6), (4.0, 1.0), (1.0, 0.0)):
        prior = (Q + math.sqrt(Q * Q + 4 * Q * R)) / 2
        expected = prior / (prior + R)
        assert random_walk_fix_gain(Q, R) == pytest.approx(expected, rel=1e-9)
    # The covariances, through the general LTI path (Drake's DARE).
    K, prior, post = steady_state_filter([[1.0]], [[1.0]], [[4.0]], [[1.0]])
    assert prior[0, 0] == pytest.approx(2 + 2 * math.sqrt(2), rel=1e-12)
    assert post[0, 0] == pytest.approx(prior[0, 0] / (prior[0, 0] + 1), rel=1e-12)
    assert K[0, 0] == pytest.approx(post[0, 0], rel=1e-12)  # K = P⁺ / R, R = 1
    # Q = 4, R = 1: P⁻ = 2 + 2√2 solves P² − 4P − 4 = 0, K = P⁻ / (P⁻ + 1):
    assert random_walk_fix_gain(4.0, 1.0) == pytest.approx(
        (2 + 2 * math.sqrt(2)) / (3 + 2 * math.sqrt(2)), rel=1e-12
    )


def test_the_constant_acceleration_gain_and_covariance_match_the_riccati_recursion():
    A, W = constant_acceleration_model(1e-3, 250.0)
    C = np.array([[1.0, 0.0, 0.0]])
    V = np.array([[(0.05 * 2 * math.pi / 4096) ** 2 / 24]])
    K, prior, post = steady_state_filter(A, C, W, V)
    iterated = riccati_by_iteration(A, C, W, V)
    np.testing.assert_allclose(prior, iterated, rtol=1e-6)
    gain = iterated @ C.T / (C @ iterated @ C.T + V)
    np.testing.assert_allclose(K, gain, rtol=1e-6)
    np.testing.assert_allclose(post, (np.eye(3) - gain @ C) @ iterated, rtol=1e-5)
    # The white-jerk model's W: q [h⁵/20, h⁴/8, h³/6; ...; h³/6, h²/2, h].
    assert W[0, 0] == pytest.approx(250.0 * 1e-15 / 20)
    assert W[2, 2] == pytest.approx(250.0 * 1e-3)


def test_the_periodic_gains_of_one_phase_are_drakes_steady_state_ones():
    design = design_estimator(
        EstimatorConfig(), WHEELS, GyroConfig(enabled=True), [0, 0, 0]
    )
    A, W = constant_acceleration_model(1e-3, 250.0 / 0.25**2)
    A4 = np.eye(4)
    A4[:3, :3] = A
    W4 = np.zeros((4, 4))
    W4[:3, :3] = W
    W4[3, 3] = 1e-6 * 1e-3
    C = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 1.0]])
    V = np.diag([(0.05 * 2 * math.pi / 4096) ** 2 / 24 / 0.25**2, 0.005**2])
    gains, posts = periodic_gains(A4, W4, [(C, V)])
    np.testing.assert_allclose(
        np.asarray(design.yaw_gains).reshape(4, 2), gains[0], rtol=1e-5, atol=1e-12
    )
    np.testing.assert_allclose(design.yaw_covariance, posts[0], rtol=1e-5, atol=1e-18)


def test_the_per_wheel_filter_is_the_travel_and_yaw_pair():
    # Equal, independent wheels: the yaw channel's gain is the travel's.
    design = design_estimator(EstimatorConfig(), WHEELS, GyroConfig(), [0, 0, 0])
    yaw = np.asarray(design.yaw_gains).reshape(4, 2)
    np.testing.assert_allclose(yaw[:3, 0], design.travel_gain, rtol=1e-9)
    assert not yaw[:, 1].any() and yaw[3, 0] == 0.0
    # The predicted σ of ŵ is that of v̂ over R.
    assert design.V_sigma[1] == pytest.approx(design.V_sigma[0] / 0.25, rel=1e-6)


def test_an_exact_fix_gives_the_fix_and_no_fix_dead_reckons():
    exact = design_estimator(EstimatorConfig(), WHEELS, GyroConfig(), [0, 0, 0])
    assert exact.fix_gain == 1.0 and exact.heading_gain == 1.0
    kernel = estimator_kernel(exact)
    held = initial_estimate([1.0, 2.0, 0.3], [0.5, 0.2], WHEELS)
    q, _, _ = estimate(kernel, held, [1.1, 2.2, 0.4], [0.5, 0.2])
    assert q == (1.1, 2.2, 0.4)
    # Dead reckoning alone: straight on at 0.5 m/s along θ = 0.3.
    none = design_estimator(
        EstimatorConfig(position_fix=False), WHEELS, GyroConfig(), [0.001] * 3
    )
    assert none.fix_gain == 0.0
    kernel = estimator_kernel(none)
    held = initial_estimate([1.0, 2.0, 0.3], [0.5, 0.0], WHEELS)
    for _ in range(1001):  # t = 0 to 1 s, the ideal plant's integrated angles
        q, V, held = estimate(kernel, held, [9.0, 9.0, 9.0], [0.5, 0.0])
    assert q[0] == pytest.approx(1.0 + 0.5 * math.cos(0.3), abs=2e-4)
    assert q[1] == pytest.approx(2.0 + 0.5 * math.sin(0.3), abs=2e-4)
    assert V[0] == pytest.approx(0.5, abs=0.01)


def test_the_gyro_table_is_seeded_with_the_noise_and_bias_asked_for():
    config = GyroConfig(enabled=True, noise=0.01, bias=0.02, bias_walk=0.0, period=2)
    table = GyroTable(config, seed=3, period=1e-3)
    errors = np.array([table.error(k * 2e-3) for k in range(20000)])
    assert errors.mean() == pytest.approx(0.02, abs=3 * 0.01 / math.sqrt(20000))
    assert errors.std() == pytest.approx(0.01, rel=0.03)
    # Both samples of one gyro period read the same reading's error.
    assert table.error(2e-3) == table.error(3e-3)
    again = GyroTable(config, seed=3, period=1e-3)
    assert again.error(5.0) == table.error(5.0)
    assert GyroTable(config, seed=4, period=1e-3).error(5.0) != table.error(5.0)
    # The random walk: the bias after T s has spread σ_β √T.
    walk = GyroConfig(enabled=True, noise=1e-12, bias_walk=0.01, period=1)
    ends = [GyroTable(walk, seed, 1e-3).error(1.0) for seed in range(400)]
    assert np.std(ends) == pytest.approx(0.01, rel=0.15)


def _estimate_errors(plant, gyro=False):
    """RMS of the estimate's and the raw differences' error against the true V,
    over a 3 s field TSMC run (after 0.5 s)."""
    sets = [*ENCODERS] + (["gyro.enabled=true", "gyro.bias=0.01"] if gyro else [])
    scenario = load_scenario("field", sets).with_plant(plant)
    builder = DiagramBuilder()
    loop = add_tracking_loop(builder, scenario, "TSMC")
    estimator = builder.GetSubsystemByName("wmr_estimator")
    logs = {
        "estimate": LogVectorOutput(estimator.GetOutputPort("V"), builder, 1e-3),
        "rims": LogVectorOutput(
            estimator.GetOutputPort("wheel_rim_speed"), builder, 1e-3
        ),
        "true": LogVectorOutput(loop.signals["V"], builder, 1e-3),
    }
    diagram = builder.Build()
    simulator = Simulator(diagram)
    loop.set_initial_state(simulator.get_mutable_context())
    simulator.AdvanceTo(3.0)
    context = simulator.get_context()
    data = {k: log.FindLog(context).data().T for k, log in logs.items()}
    t = logs["true"].FindLog(context).sample_times()
    late = t >= 0.5
    R = 0.25
    rims = data["rims"]
    raw = np.column_stack(
        [(rims[:, 0] + rims[:, 1]) / 2, (rims[:, 0] - rims[:, 1]) / (2 * R)]
    )
    true = data["true"]
    rms = lambda x: np.sqrt(np.mean(x[late] ** 2, axis=0))  # noqa: E731
    return rms(data["estimate"] - true), rms(raw - true)


@pytest.mark.parametrize("plant", ["contact", "ideal"])
def test_the_estimate_is_closer_to_the_true_velocity_than_the_raw_differences(plant):
    estimated, raw = _estimate_errors(plant)
    # The raw differences: two uniform count errors over h per wheel,
    # σ = r Δ / (h √6); v their mean, w their difference over 2R.
    per_wheel = 0.05 * 2 * math.pi / 4096 / 1e-3 / math.sqrt(6)
    assert raw[0] == pytest.approx(per_wheel / math.sqrt(2), rel=0.25)
    assert raw[1] == pytest.approx(per_wheel / math.sqrt(2) / 0.25, rel=0.25)
    assert estimated[0] < raw[0] / 3
    assert estimated[1] < raw[1] / 3


def test_the_gyro_brings_the_yaw_rate_estimate_closer():
    wheels_only, _ = _estimate_errors("contact")
    with_gyro, raw = _estimate_errors("contact", gyro=True)
    # A 0.005 rad/s gyro against the wheels' ~0.09 rad/s raw yaw rate; its
    # 0.01 rad/s bias is learned.
    assert with_gyro[1] < wheels_only[1] / 2
    assert with_gyro[1] < 0.01


@pytest.mark.parametrize("plant", ["contact", "ideal"])
def test_the_estimator_with_a_gyro_and_a_fix_is_equal_in_both_structures(plant):
    sets = [
        *ENCODERS,
        "gyro={enabled: true, bias: 0.01, bias_walk: 0.001, period: 3}",
        "sensor_noise={q: [0.001, 0.001, 0.002], V: [0.0, 0.0]}",
        "sensor_delay=2",
    ]
    scenario = load_scenario("field", sets).with_plant(plant)
    fused = simulate(scenario, "BEL-TSMC", duration=0.5, raise_on_failure=False)
    modular = simulate(
        scenario, "BEL-TSMC", duration=0.5, raise_on_failure=False, structure="modular"
    )
    assert fused.metadata["fused_step"] == kernels.implementation()[0]
    errors = fused.metadata["estimate_rms_error"]
    assert errors["samples"] == 500  # t = 0 to 0.499 s
    if plant == "contact":
        assert errors == modular.metadata["estimate_rms_error"]
    assert errors["v_m_s"] < errors["raw_v_m_s"] / 2
    assert errors["w_rad_s"] < errors["raw_w_rad_s"] / 2
    for name in SIGNALS:
        a, b = modular.signals[name], fused.signals[name]
        if plant == "contact":
            assert np.array_equal(a, b), name
        else:  # fixed against error-controlled RK3: round-off
            assert np.max(np.abs(a - b), initial=0.0) <= 1e-6 * (1 + np.abs(a).max())
    raw = simulate(
        load_scenario("field", [*sets, "estimator.filter=none", "gyro.enabled=false"]),
        "BEL-TSMC",
        duration=0.5,
        raise_on_failure=False,
    )
    assert not np.array_equal(raw.signals["tau_bar"], fused.signals["tau_bar"])


def test_the_state_names_are_where_the_kernel_writes():
    design = design_estimator(
        EstimatorConfig(), WHEELS, GyroConfig(enabled=True), [0.001] * 3
    )
    held = initial_estimate([0.0, 0.0, 0.0], [0.5, 0.4], WHEELS)
    q, V, new = estimate(
        estimator_kernel(design), held, [0.0, 0.0, 0.0], [0.5, 0.4], gyro=0.45
    )
    at = ESTIMATOR_STATE.index
    assert len(new) == SIZE == len(ESTIMATOR_STATE) == 25
    assert (new[at("v")], new[at("w")]) == V
    assert (new[at("x")], new[at("y")], new[at("theta")]) == q
    assert new[at("gyro_yaw_rate")] == 0.45 and new[at("gyro_phase")] == 0.0
    # The raw rim speeds: the count differences of this sample over h.
    count = 0.05 * 2 * math.pi / 4096
    for side, i in (("R", 0), ("L", 1)):
        expected = (new[i] - held[i]) * count / 1e-3
        assert new[at(f"rim_speed_{side}")] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    "override, message",
    [
        ("estimator.filter=kalmann", "estimator.filter must be one of"),
        ("estimator.jerk_density=-1", "estimator.jerk_density must be"),
        ("estimator.bias_walk=0", "estimator.bias_walk must be"),
        ("estimator.predict_delay=2", "estimator.predict_delay"),
        ("gyro.period=0", "gyro.period must be a whole number"),
        ("gyro.period=2.5", "gyro.period"),
        ("gyro.noise=-0.1", "gyro.noise must be"),
        ("gyro.bias=5", "gyro.bias must be within"),
        ("gyro.bias_walk=-1", "gyro.bias_walk must be"),
    ],
)
def test_bad_estimator_and_gyro_fields_are_refused(override, message):
    with pytest.raises(ConfigError, match=message):
        load_scenario("field", [*ENCODERS, override])


def test_a_gyro_without_the_kalman_filter_is_refused():
    with pytest.raises(ConfigError, match="gyro.enabled .* need encoders"):
        load_scenario("field", ["gyro.enabled=true"])
    with pytest.raises(ConfigError, match="gyro.enabled"):
        load_scenario(
            "field", [*ENCODERS, "estimator.filter=none", "gyro.enabled=true"]
        )


def test_the_delayed_pose_is_predicted_over_the_delay():
    design = design_estimator(EstimatorConfig(), WHEELS, GyroConfig(), [0] * 3, 2)
    assert design.lead == pytest.approx(2e-3)
    kernel = estimator_kernel(design)
    x, y, theta = kernel.ahead(1.0, 2.0, 0.5, 0.4, 0.2)
    assert x == pytest.approx(1.0 + 2e-3 * 0.4 * math.cos(0.5 + 1e-3 * 0.2), rel=1e-15)
    assert y == pytest.approx(2.0 + 2e-3 * 0.4 * math.sin(0.5 + 1e-3 * 0.2), rel=1e-15)
    assert theta == pytest.approx(0.5 + 2e-3 * 0.2, rel=1e-15)
    late = design_estimator(
        EstimatorConfig(predict_delay=False), WHEELS, GyroConfig(), [0] * 3, 2
    )
    assert estimator_kernel(late).ahead(1.0, 2.0, 0.5, 0.4, 0.2) == (1.0, 2.0, 0.5)
