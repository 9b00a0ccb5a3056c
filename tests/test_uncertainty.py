"""The true lumped uncertainty f of eq. (26): logged on both plants, in both loops.

On the ideal plant against eq. (8) written out here (from the logged state
and torque and the plant's true parameters) and against the plant's own
acceleration (differences of the logged V); on the contact plant against a
hand-computed case; the two loops log the same f; the metric against it.
"""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink

from drake_wmr.metrics import compute_metrics, estimate_error
from drake_wmr.robot import (
    ContactPlant,
    RobotModel,
    add_robot,
    ideal_plant_parameters,
    read_nominal_model,
)
from drake_wmr.runs import ec_estimate_error
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems.disturbances import ConstantDisturbance
from drake_wmr.systems.uncertainty import SteppedUncertainty
from drake_wmr.systems.validation import ConfigError


def learning(plant, *overrides, duration=0.3):
    """The learning scenario, short, with f logged and its step at 0.1 s."""
    return load_scenario(
        "learning",
        [
            "log.f_true=true",
            f"duration={duration}",
            "disturbance.start_time=0.1",
            *overrides,
        ],
    ).with_plant(plant)


def eq8_uncertainty(result, scenario):
    """f = B̄ τ − M̄0 V̇ with V̇ of eq. (8) written out, from the log.

    At each log instant: the true state, the torque the plant held up to it
    (the logged wheel_torque) and the disturbance there.
    """
    p = ideal_plant_parameters(scenario.robot)
    r, R, Iw = p.wheel_radius, p.half_axle, p.wheel_spin_inertia
    m_bar = p.mass_scale * (p.mass + 2 * Iw / r**2)
    I_bar = p.inertia_scale * (p.yaw_inertia + 2 * Iw * R**2 / r**2)
    md = p.mass * p.com_offset
    b_v, b_w = p.viscous_friction
    g_R, g_L = p.motor_gain
    v, w = result.V[:, 0], result.V[:, 1]
    tau_R, tau_L = result.wheel_torque[:, 0], result.wheel_torque[:, 1]
    d = np.array([scenario.disturbance.force(t) for t in result.t])
    F_true = (g_R * tau_R + g_L * tau_L) / r
    M_true = R * (g_R * tau_R - g_L * tau_L) / r
    v_dot = (F_true + md * w**2 - b_v * v - d[:, 0]) / m_bar
    w_dot = (M_true - md * v * w - b_w * w - d[:, 1]) / I_bar
    nominal = read_nominal_model(scenario.nominal.urdf)
    applied = result.wheel_torque @ nominal.B.T
    return applied - np.stack([v_dot, w_dot], axis=1) @ nominal.M0.T


def test_ideal_f_true_is_eq8_of_the_logged_state_and_torque():
    scenario = learning("ideal")
    result = simulate(scenario, "BEL-TSMC-learns", structure="fused")
    f = result.signals["f_true"]
    expected = eq8_uncertainty(result, scenario)
    np.testing.assert_allclose(f, expected, rtol=0, atol=1e-9)
    # The scenario's model error and the step make f large in both channels.
    assert np.abs(f[result.t > 0.15]).mean(axis=0).min() > 0.3


def test_ideal_f_true_is_what_the_plant_does():
    # Independently of eq. (8): the plant's own acceleration. Over
    # [t_k, t_k+1] the plant holds the torque logged at t_k+1, so
    # B̄ τ_{k+1} − M̄0 (V_{k+1} − V_k)/h is f over that period, within O(h)
    # of f at its end (f_true[k+1]).
    scenario = learning("ideal")
    result = simulate(scenario, "DOB-TSMC", structure="fused")
    nominal = read_nominal_model(scenario.nominal.urdf)
    h = scenario.control_period
    V_dot = np.diff(result.V, axis=0) / h
    over = result.wheel_torque[1:] @ nominal.B.T - V_dot @ nominal.M0.T
    f = result.signals["f_true"][1:]
    # Except at the disturbance's step (at the sample t = 0.1 s, which f at
    # that instant sees and the period before it did not).
    others = ~np.isclose(result.t[1:], 0.1)
    assert others.sum() == len(f) - 1
    gap = np.abs(over - f)[others].max(axis=0) / np.abs(f).max(axis=0)
    assert np.all(gap < 1e-3), gap
    # There f has the whole step through M̄0 M̄⁻¹ = I / 1.2 and the period
    # only the 1/6 of it RK3's last stage (at t + h) sees: 5/6 of it apart.
    np.testing.assert_allclose(
        np.abs(over - f)[~others][0], np.array([2.0, 0.5]) / 1.2 * 5 / 6, rtol=1e-3
    )


def test_ideal_f_true_follows_a_payload_loaded_during_the_run():
    # The payload scenario's mass grows by half over [0.1, 0.3] s here. f is
    # judged against the plant's own acceleration as above; the payload's
    # share of f is what M̄0 v̇ misses of it: while loading, f_v moves with
    # (m(t) − m̄) v̇ beside the model error, so a kernel that kept m̄
    # (derivatives, not derivatives_at) would be off by that much.
    scenario = load_scenario(
        "payload",
        [
            "log.f_true=true",
            "duration=0.4",
            "plant.payload.start_time=0.1",
            "plant.payload.duration=0.2",
        ],
    )
    result = simulate(scenario, "DOB-TSMC", structure="fused")
    nominal = read_nominal_model(scenario.nominal.urdf)
    h = scenario.control_period
    V_dot = np.diff(result.V, axis=0) / h
    over = result.wheel_torque[1:] @ nominal.B.T - V_dot @ nominal.M0.T
    f = result.signals["f_true"][1:]
    gap = np.abs(over - f).max(axis=0) / np.abs(f).max(axis=0)
    assert np.all(gap < 2e-3), gap
    # The same run's f with the payload's mass left out differs clearly
    # where v̇ is large during the loading: the payload is in f.
    m_bar = nominal.M0[0, 0]
    loading = (result.t[1:] > 0.15) & (result.t[1:] < 0.3)
    share = 0.5 * m_bar * np.clip((result.t[1:] - 0.1) / 0.2, 0, 1)
    assert (
        np.abs(share[loading] * V_dot[loading, 0]).max()
        > 20 * np.abs((over - f)[loading, 0]).max()
    )


@pytest.mark.parametrize("plant", ["ideal", "contact"])
def test_fused_and_modular_loops_log_the_same_f_true(plant):
    scenario = learning(plant, duration=0.2)
    fused = simulate(scenario, "BEL-TSMC-learns", structure="fused")
    modular = simulate(scenario, "BEL-TSMC-learns", structure="modular")
    a, b = fused.signals["f_true"], modular.signals["f_true"]
    assert a.shape == b.shape == (len(fused.t), 2)
    assert np.abs(a).max() > 1.0  # not two zero signals
    if plant == "contact":  # the same discrete steps: bit-equal
        np.testing.assert_array_equal(a, b)
    else:  # fixed RK3 against Drake's RK3: equal to round-off
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9 * np.abs(a).max())


def test_f_true_is_logged_only_when_asked():
    scenario = load_scenario("learning", ["duration=0.05"]).with_plant("ideal")
    result = simulate(scenario, "DOB-TSMC")
    assert "f_true" not in result.signals
    assert compute_metrics(result.as_mapping())["f_estimate_error"] is None


def test_contact_f_true_on_the_contact_plant_equals_ec_with_true_sensors():
    # DOB-TSMC's EC (eq. 33, the stored force) differences the true V and
    # stores the torque held over each period: on the contact plant it is
    # f over the period that ends at the sample, which is f_true there.
    scenario = learning("contact")
    result = simulate(scenario, "DOB-TSMC", structure="fused")
    np.testing.assert_allclose(
        result.signals["f_true"][2:], result.signals["ec"][2:], rtol=0, atol=1e-9
    )


def run_contact_hand_case(model, disturbance, torque, duration=0.4):
    """The contact robot at rest, straight, under constant wheel torques and a
    constant chassis disturbance; its logged f (SteppedUncertainty) and V."""
    builder = DiagramBuilder()
    nominal = read_nominal_model()
    robot = add_robot(
        builder, ContactPlant(), model, nominal=nominal, disturbance=disturbance
    )
    h = robot.plant.time_step()
    source = builder.AddSystem(ConstantVectorSource(torque))
    builder.Connect(source.get_output_port(), robot.wheel_torque)
    f_true = builder.AddSystem(SteppedUncertainty(nominal.M0, nominal.B, h))
    builder.Connect(robot.V, f_true.GetInputPort("V"))
    builder.Connect(source.get_output_port(), f_true.GetInputPort("wheel_torque"))
    logs = {}
    for name, port in (("f", f_true.get_f_true_output_port()), ("V", robot.V)):
        logs[name] = builder.AddSystem(VectorLogSink(2, h))
        builder.Connect(port, logs[name].get_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    robot.set_initial_state(context, [0.0, 0.0, 0.3], [0.0, 0.0])
    Simulator(diagram, context).AdvanceTo(duration)
    t = logs["f"].FindLog(context).sample_times()
    return t, logs["f"].FindLog(context).data().T, logs["V"].FindLog(context).data().T


def test_contact_f_true_hand_case_payload_and_push():
    # 0.5 N m on each wheel: F = 2 (0.5) / r = 20 N, M = 0. The robot is 20 %
    # heavier and 30 % more inertial than its nominal model (a payload) and
    # pushed back by F_d = 5 N and turned by M_d = 0.2 N m against w. Rolling,
    # M̄ = diag(1.2 m̄0, 1.3 Ī0) and eq. (8) give m̄ v̇ = F − F_d, Ī ẇ = −M_d,
    # so f = B̄ τ − M̄0 V̇ = [20 − 15/1.2, 0.2/1.3] = [7.5 N, 0.1538 N m]
    # whatever m̄0 and Ī0 are.
    model = RobotModel(mass_scale=1.2, inertia_scale=1.3)
    t, f, V = run_contact_hand_case(
        model, ConstantDisturbance(magnitude=[5.0, 0.2]), [0.5, 0.5]
    )
    rolling = t >= 0.05  # after the first contact transient
    assert V[-1, 0] > 0.4  # it drives: ~1.2 m/s² for 0.4 s
    mean = f[rolling].mean(axis=0)
    # (0.2 % less on v: the compliant point contact's rolling resistance.)
    assert mean[0] == pytest.approx(7.5, rel=0.005)
    assert mean[1] == pytest.approx(0.2 / 1.3, rel=1e-3)
    assert np.abs(f[rolling] - [7.5, 0.2 / 1.3]).max() < 0.05


def test_contact_f_true_hand_case_at_rest_is_zero():
    # No torque, no push: the robot stands, V̇ = 0, and the nominal model
    # predicts exactly that: f = 0 (however wrong its mass).
    t, f, V = run_contact_hand_case(
        RobotModel(mass_scale=1.5), ConstantDisturbance(magnitude=[0.0, 0.0]), [0, 0]
    )
    assert np.abs(V).max() < 1e-3
    assert np.abs(f[t >= 0.05]).max() < 0.05


def test_estimate_error_by_hand():
    t = np.arange(6) * 0.1
    f_true = np.array([[1.0, 0.0], [3.0, 0.0], [1.0, 0.0], [3.0, 0.0], [1, 0], [3, 0]])
    f_hat = np.tile([2.0, 0.0], (6, 1))  # the mean: the best constant
    m = estimate_error(t, f_true, f_hat)
    # RMS(f) = sqrt(5), RMS(f − 2) = 1.
    assert m["f_true_rms"] == pytest.approx(math.sqrt(5))
    assert m["f_estimate_rms"] == pytest.approx(1.0)
    assert m["f_estimate_error"] == pytest.approx(1 / math.sqrt(5))
    assert m["f_constant_error"] == pytest.approx(1 / math.sqrt(5))
    assert m["f_estimate_error_v"] == pytest.approx(1 / math.sqrt(5))
    assert math.isnan(m["f_estimate_error_w"])  # f_w = 0 there
    # A zero estimate misses all of f; over t >= 0.25 only the last three.
    assert estimate_error(t, f_true, 0 * f_hat)["f_estimate_error"] == 1.0
    late = estimate_error(t, f_true, f_hat, 0.25)
    assert late["f_true_rms"] == pytest.approx(math.sqrt((9 + 1 + 9) / 3))
    assert estimate_error(t, f_true)["f_estimate_error"] is None
    with pytest.raises(ValueError, match="f_hat must have the shape of f_true"):
        estimate_error(t, f_true, f_hat[:, :1])


def test_run_metrics_name_the_ec_based_error_apart():
    # Records written before the EC-based error had its own name kept it
    # as f_estimate_error; new ones have both.
    assert ec_estimate_error({"f_estimate_error": 0.4}) == 0.4
    both = {"f_estimate_error": 0.2, "f_estimate_error_ec": 0.9}
    assert ec_estimate_error(both) == 0.9


def test_log_f_true_must_be_a_bool():
    with pytest.raises(ConfigError, match=r"log\.f_true.*be true or false"):
        load_scenario("learning", ["log.f_true=3"])


def test_sweep_rows_carry_the_estimate_metrics():
    from drake_wmr.runs import run_metrics
    from drake_wmr.sweep import _flat_metrics

    scenario = learning("ideal", duration=0.2)
    entries = scenario.all_controllers()
    for name, estimating in (("DOB-TSMC", True), ("TSMC", False)):
        result = simulate(scenario, name)
        row = _flat_metrics(run_metrics(result, entries[name], scenario.tracking))
        for column in ("f_true_rms", "f_constant_error"):
            assert math.isfinite(row[column]) and row[column] > 0, column
        for column in (
            "f_estimate_error",
            "f_estimate_error_v",
            "f_estimate_error_w",
            "f_estimate_rms",
            "f_estimate_error_ec",
        ):
            # A number for an estimating entry; NaN (absent) for TSMC.
            assert math.isfinite(row[column]) == estimating, (name, column)


def test_bel_figure_draws_the_true_f_when_logged():
    from drake_wmr import plots
    from drake_wmr.results import make_synthetic_result

    result = make_synthetic_result("BEL-TSMC")
    assert result.metadata["learner"]
    n = len(result.t)
    figure = plots._bel_figure(plots._runs([result]))
    labels = {line.get_label() for axes in figure.axes for line in axes.get_lines()}
    assert not any(label.startswith("true f") for label in labels)
    result.signals["f_true"] = np.column_stack([np.full(n, 3.0), np.full(n, -1.0)])
    figure = plots._bel_figure(plots._runs([result]))
    lines = [
        line
        for axes in figure.axes
        for line in axes.get_lines()
        if line.get_label() == "true f (eq. 26) BEL-TSMC"
    ]
    assert len(lines) == 1 and set(lines[0].get_ydata()) == {3.0}
