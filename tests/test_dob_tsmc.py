"""The !DobTsmc entry: the observer step and the running mean by hand, both
structures, f̂ against f."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_wmr.controllers.dob_tsmc import DobTsmc
from drake_wmr.fast_loop import build_fused_diagram
from drake_wmr.results import SIGNALS
from drake_wmr.robot import read_nominal_model
from drake_wmr.scenario import apply_overrides, dump_scenario, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems.observer import (
    DobTsmcKernel,
    ObserverConfig,
    mean_update,
    observer_update,
)
from drake_wmr.systems.sliding_mode import TerminalSlidingModeController, TsmcGains
from drake_wmr.systems.validation import ConfigError


def test_the_observer_step_by_hand():
    f_hat = observer_update((1.0, -0.5), (3.0, 0.5), (20.0, 10.0), 1e-3)
    assert f_hat == pytest.approx((1.0 + 0.02 * 2.0, -0.5 + 0.01 * 1.0), rel=1e-15)


def test_config_is_checked():
    with pytest.raises(ConfigError, match="force_delay must be 0 or 1"):
        ObserverConfig(force_delay=2)
    with pytest.raises(ConfigError, match="bandwidth must contain only positive"):
        ObserverConfig(bandwidth=[0.0, 1.0])


def test_loads_by_tag_and_dumps_back(tmp_path):
    scenario = apply_overrides(
        load_scenario("field"),
        ["controllers.DOB=!DobTsmc {rho: [6, 6], observer: {bandwidth: [10, 5]}}"],
    )
    entry = scenario.controllers["DOB"]
    assert isinstance(entry, DobTsmc) and entry.observer.bandwidth == [10.0, 5.0]
    path = tmp_path / "again.yaml"
    path.write_text(dump_scenario(scenario))
    assert load_scenario(str(path)).controllers["DOB"] == entry


def test_fused_and_modular_are_equal_on_the_contact_plant():
    scenario = apply_overrides(
        load_scenario("field"),
        ["controllers.DOB=!DobTsmc {rho: [6, 6], anti_windup: true}"],
    )
    fused = simulate(scenario, "DOB", duration=1.0, raise_on_failure=False)
    modular = simulate(
        scenario, "DOB", duration=1.0, raise_on_failure=False, structure="modular"
    )
    assert fused.status == modular.status
    for name in SIGNALS:
        assert np.array_equal(fused.signals[name], modular.signals[name]), name


def test_f_hat_finds_a_constant_disturbance_on_the_ideal_plant():
    # No model error: the lumped uncertainty f of M0 V̇ + f = τ̄ is the
    # disturbance itself, and EC measures it exactly (the continuous plant:
    # force delay 0), so the low-pass f̂ settles on it.
    scenario = apply_overrides(
        load_scenario("field"),
        [
            "plant=!IdealPlant {}",
            "robot.mass_scale=1.0",
            "robot.inertia_scale=1.0",
            "robot.com_offset=0.0",
            "robot.viscous_friction=[0.0, 0.0]",
            "disturbance=!ConstantDisturbance {magnitude: [2.0, 0.5]}",
            "controllers.DOB=!DobTsmc {rho: [6, 6], singular_term_limit: 10.0,"
            " anti_windup: true, observer: {force_delay: 0}}",
        ],
    )
    diagram, loop, _ = build_fused_diagram(scenario, "DOB")
    context = diagram.CreateDefaultContext()
    loop.set_initial_state(context)
    Simulator(diagram, context).AdvanceTo(6.0)
    held = loop.hold.GetMyContextFromRoot(context).get_discrete_state_vector()
    f_hat = held.get_value()[loop.step.layout["controller"]][8:10]
    assert f_hat == pytest.approx([2.0, 0.5], abs=1e-6)
    result = simulate(scenario, "DOB", duration=6.0)
    assert result.status == "ok"
    # Logged: f̂ in the mo slot, EC in the ec slot.
    assert result.signals["mo"][-1] == pytest.approx([2.0, 0.5], abs=1e-6)
    assert result.signals["ec"][-1] == pytest.approx([2.0, 0.5], abs=1e-6)


def test_the_mean_step_by_hand():
    # n = 1: the first EC itself; n = 3 of N = 5: a third of the way.
    assert mean_update((7.0, -7.0), (3.0, 0.5), 1.0, 5.0) == (3.0, 0.5)
    f_hat = mean_update((1.0, -0.5), (4.0, 0.5), 3.0, 5.0)
    assert f_hat == pytest.approx((1.0 + 3.0 / 3.0, -0.5 + 1.0 / 3.0), rel=1e-15)
    # Past the window: weight 1/N.
    f_hat = mean_update((1.0, -0.5), (4.0, 0.5), 9.0, 5.0)
    assert f_hat == pytest.approx((1.0 + 3.0 / 5.0, -0.5 + 1.0 / 5.0), rel=1e-15)


def test_the_mean_config_is_checked():
    with pytest.raises(ConfigError, match="estimate must be one of"):
        ObserverConfig(estimate="median")
    with pytest.raises(ConfigError, match="window must be positive"):
        ObserverConfig(estimate="mean", window=0.0)
    with pytest.raises(ConfigError, match="start_time must be"):
        ObserverConfig(estimate="mean", start_time=-1.0)


def _kernel(config):
    M0 = read_nominal_model().M0
    tsmc = TerminalSlidingModeController(M0, TsmcGains(), control_period=1e-3)
    return DobTsmcKernel(tsmc.kernel(), config, M0), M0


def _samples(kernel, inputs):
    """Step the kernel through ``inputs``; the logged f̂ (mo) and EC per sample."""
    x = kernel.initial_state()
    logged = []
    for V, tau in inputs:
        xn, y = kernel.step(x, (0.5, 0.2), (0.0, 0.0), V, False, tau)
        logged.append((y[6], y[7], y[8], y[9]))
        x = xn
    return np.array(logged), x


def test_the_mean_estimate_is_the_mean_of_ec_from_its_start_then_forgets():
    # Random V and applied forces: EC (the kernel's, logged) changes every
    # sample. f̂ must be 0 for the first K0 = 3 EC samples (start_time 3 ms),
    # then the plain mean of EC from the 4th on while n <= N = 5 (window
    # 5 ms), then the exponential average with weight 1/5.
    rng = np.random.default_rng(3)
    inputs = [(tuple(rng.normal(size=2)), tuple(rng.normal(size=2))) for _ in range(12)]
    kernel, _ = _kernel(
        ObserverConfig(estimate="mean", window=5e-3, start_time=3e-3, force_delay=0)
    )
    logged, state = _samples(kernel, inputs)
    f_hat, ec = logged[:, :2], logged[:, 2:]
    # The first sample's EC is not used (nothing stored yet: no V before it);
    # the logged f̂ of sample k is the estimate held before it.
    held = [np.zeros(2)]
    estimate = np.zeros(2)
    for k in range(1, 12):
        n = k - 3  # EC samples since start (sample 1 is EC sample 1)
        if n >= 1:
            if n <= 5:
                estimate = ec[4 : k + 1].mean(axis=0)
            else:
                estimate = estimate + (ec[k] - estimate) / 5.0
        held.append(estimate.copy())
    expected = np.array(held)
    assert np.allclose(f_hat[1:], expected[:-1], rtol=1e-13, atol=1e-15)
    assert state[15] == 11.0  # EC samples counted
    assert np.allclose(state[8:10], expected[-1], rtol=1e-13)


def test_the_low_pass_is_unchanged_by_the_counter():
    # The default estimate follows observer_update from the first EC on.
    rng = np.random.default_rng(4)
    inputs = [(tuple(rng.normal(size=2)), tuple(rng.normal(size=2))) for _ in range(6)]
    kernel, _ = _kernel(ObserverConfig(force_delay=0))
    logged, state = _samples(kernel, inputs)
    estimate = (0.0, 0.0)
    for k in range(1, 6):
        estimate = observer_update(estimate, tuple(logged[k, 2:]), (20.0, 20.0), 1e-3)
    assert state[8:10] == pytest.approx(estimate, rel=1e-15)
    assert state[15] == 5.0


def test_the_mean_arm_is_equal_fused_and_modular():
    # On the contact plant the two loops run the same arithmetic on the same
    # plant steps (the ideal plant's are held to a tolerance in test_fast_loop).
    scenario = load_scenario("arms", ["duration=1.5"]).with_plant("contact")
    fused = simulate(scenario, "TSMC-mean", raise_on_failure=False)
    modular = simulate(
        scenario, "TSMC-mean", raise_on_failure=False, structure="modular"
    )
    assert fused.status == modular.status
    for name in SIGNALS:
        assert np.array_equal(fused.signals[name], modular.signals[name]), name
    # From start_time (1 s) on the estimate is no longer zero.
    mo = fused.signals["mo"]
    assert np.all(mo[fused.t < 0.999] == 0.0) and np.any(mo[fused.t > 1.01] != 0.0)
