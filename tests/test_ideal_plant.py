"""IdealWmrPlant against eq. (8)-(9) evaluated by hand."""

import math

import numpy as np
import pytest

from drake_wmr.results import SIGNALS
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems.disturbances import (
    NoDisturbance,
    SinusoidDisturbance,
    StepDisturbance,
)
from drake_wmr.systems.ideal_plant import (
    IdealPlantParameters,
    IdealWmrPlant,
    PayloadChange,
    ideal_dynamics,
)
from drake_wmr.systems.validation import ConfigError

R, r = 0.25, 0.05
M_BAR = 10.0 + 2 * 6.25e-4 / r**2  # 10.5 kg
I_BAR = 5.0 + 2 * 6.25e-4 * R**2 / r**2  # 5.03125 kg m²


def derivatives(parameters, state, torque, t=0.0, disturbance=None):
    plant = IdealWmrPlant(parameters)
    context = plant.CreateDefaultContext()
    context.SetTime(t)
    context.SetContinuousState(state)
    plant.get_wheel_torque_input_port().FixValue(context, torque)
    if disturbance is not None:
        plant.get_disturbance_input_port().FixValue(context, disturbance)
    return plant.EvalTimeDerivatives(context).CopyToVector()


def test_nominal_dynamics():
    state = [1.0, 2.0, 0.3, 0.8, -0.5]
    tau_R, tau_L = 0.6, 0.2
    F, M = (tau_R + tau_L) / r, R * (tau_R - tau_L) / r  # 16 N, 2 N m
    expected = [0.8 * math.cos(0.3), 0.8 * math.sin(0.3), -0.5, F / M_BAR, M / I_BAR]
    np.testing.assert_allclose(
        derivatives(IdealPlantParameters(), state, [tau_R, tau_L]), expected
    )


def test_model_error_terms():
    d, m = 0.05, 10.0
    p = IdealPlantParameters(
        mass_scale=1.2,
        inertia_scale=0.9,
        com_offset=d,
        viscous_friction=[0.5, 0.1],
    )
    v, w = 0.8, -0.5
    xdot = derivatives(p, [0, 0, 0, v, w], [0.0, 0.0], disturbance=[2.0, -1.0])
    v_dot = (m * d * w * w - 0.5 * v - 2.0) / (1.2 * M_BAR)
    w_dot = (-m * d * v * w - 0.1 * w + 1.0) / (0.9 * I_BAR)
    np.testing.assert_allclose(xdot[3:], [v_dot, w_dot])


def test_outputs_and_initial_state():
    plant = IdealWmrPlant()
    context = plant.CreateDefaultContext()
    plant.set_initial_state(context, [1.0, 1.0, math.pi / 6], [0.5, 0.5])
    np.testing.assert_allclose(
        plant.get_q_output_port().Eval(context), [1, 1, math.pi / 6]
    )
    np.testing.assert_allclose(plant.get_V_output_port().Eval(context), [0.5, 0.5])
    np.testing.assert_array_equal(plant.get_wheel_slip_output_port().Eval(context), 0)


@pytest.mark.parametrize("wheel_radius", [0.05, 0.08])
def test_chassis_rests_on_its_wheels_level(wheel_radius):
    # The planar model: the axle at height r and the chassis upright, whatever
    # the state.
    plant = IdealWmrPlant(IdealPlantParameters(wheel_radius=wheel_radius))
    context = plant.CreateDefaultContext()
    plant.set_initial_state(context, [3.0, -2.0, 2.5], [1.5, -0.7])
    height = plant.get_chassis_height_output_port()
    tilt = plant.get_chassis_tilt_output_port()
    assert (height.get_name(), height.size()) == ("chassis_height", 1)
    assert (tilt.get_name(), tilt.size()) == ("chassis_tilt", 1)
    np.testing.assert_array_equal(height.Eval(context), [wheel_radius])
    np.testing.assert_array_equal(tilt.Eval(context), [0.0])


@pytest.mark.parametrize(
    "config, t, expected",
    [
        (NoDisturbance(), 1.0, (0.0, 0.0)),
        (StepDisturbance(magnitude=[1, 2], start_time=2.0), 1.9, (0, 0)),
        (StepDisturbance(magnitude=[1, 2], start_time=2.0), 2.0, (1, 2)),
        (
            SinusoidDisturbance(magnitude=[2, 4], frequency=0.25),
            1.0,
            (2.0, 4.0),  # sin(2π · 0.25 · 1) = 1
        ),
    ],
)
def test_disturbance_profiles(config, t, expected):
    np.testing.assert_allclose(config.force(t), expected, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"mass": -10.0}, "mass must be positive, got mass=-10.0"),
        ({"wheel_radius": 0.0}, "wheel_radius must be positive, got wheel_radius=0.0"),
        ({"viscous_friction": [1.0]}, "viscous_friction must have 2 entries"),
    ],
)
def test_bad_parameters(kwargs, words):
    with pytest.raises(ConfigError, match=words):
        IdealPlantParameters(**kwargs)


@pytest.mark.parametrize(
    "t, added",
    # 50 % of m̄ over 10 s from 3 s: none before, a fifth at 5 s, all after 13 s.
    [(2.0, 0.0), (3.0, 0.0), (5.0, 0.1), (13.0, 0.5), (20.0, 0.5)],
)
def test_a_payload_grows_the_mass_seen_by_v(t, added):
    payload = PayloadChange(mass_fraction=0.5, start_time=3.0, duration=10.0)
    state = [0.0, 0.0, 0.0, 0.8, -0.5]
    tau = [0.6, 0.2]
    F, M = 0.8 / r, R * 0.4 / r
    result = derivatives(IdealPlantParameters(payload=payload), state, tau, t=t)
    # v̇ = F / (m̄ (1 + added)); ẇ unchanged (the payload is at the axle).
    assert result[3] == pytest.approx(F / (M_BAR * (1.0 + added)), rel=1e-14)
    assert result[4] == pytest.approx(M / I_BAR, rel=1e-14)
    assert ideal_dynamics(IdealPlantParameters(payload=payload)).mass_at(
        t
    ) == pytest.approx(M_BAR * (1.0 + added), rel=1e-14)


def test_a_payload_of_no_duration_is_a_step_and_none_changes_nothing():
    step = ideal_dynamics(
        IdealPlantParameters(payload=PayloadChange(mass_fraction=1.0, start_time=2.0))
    )
    assert step.mass_at(1.999) == M_BAR and step.mass_at(2.0) == 2.0 * M_BAR
    plain = ideal_dynamics(IdealPlantParameters())
    assert plain.mass_at(5.0) == plain.m
    assert plain.derivatives_at(5.0, 0.3, 0.8, -0.5, 0.6, 0.2, 0.0, 0.0) == (
        plain.derivatives(0.3, 0.8, -0.5, 0.6, 0.2, 0.0, 0.0)
    )


def test_a_bad_payload_is_named():
    with pytest.raises(ConfigError, match="mass_fraction must be at most 10"):
        PayloadChange(mass_fraction=11.0)
    with pytest.raises(ConfigError, match="duration must be"):
        PayloadChange(mass_fraction=0.5, duration=-1.0)


def test_the_payload_scenario_runs_alike_in_both_loops():
    scenario = load_scenario("payload", ["duration=7.0"])
    assert scenario.change_times() == [6.0]
    fused = simulate(scenario, "DOB-TSMC")
    modular = simulate(scenario, "DOB-TSMC", structure="modular")
    for name in SIGNALS:
        a, b = np.asarray(modular.signals[name]), np.asarray(fused.signals[name])
        scale = 1.0 + float(np.max(np.abs(a))) if a.size else 1.0
        assert np.max(np.abs(a - b), initial=0.0) <= 1e-6 * scale, name
    # Without the payload the runs part after 6 s, not before.
    plain = simulate(
        load_scenario("payload", ["duration=7.0", "plant.payload.mass_fraction=0.0"]),
        "DOB-TSMC",
    )
    before = fused.t < 6.0
    assert np.array_equal(plain.signals["q"][before], fused.signals["q"][before])
    assert not np.array_equal(plain.signals["q"][~before], fused.signals["q"][~before])
