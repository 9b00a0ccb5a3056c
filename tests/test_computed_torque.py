"""The !ComputedTorque entry (a PD, not in the paper): its law by hand, both
structures, the compiled kernel, and what it leaves to the sliding modes."""

import numpy as np
import pytest

from drake_wmr.controllers.computed_torque import ComputedTorque
from drake_wmr.results import SIGNALS
from drake_wmr.scenario import apply_overrides, dump_scenario, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems import kernels
from drake_wmr.systems.kernels.computed_torque import ComputedTorqueKernel
from drake_wmr.systems.sliding_mode import nominal_dynamics
from drake_wmr.systems.validation import ConfigError

M0 = [[12.0, 0.0], [0.0, 0.8]]
PD = "controllers.PD=!ComputedTorque {K_d: [20, 20]}"


def test_one_sample_by_hand():
    h = 1e-3
    kernel = ComputedTorqueKernel(
        nominal_dynamics(M0), ComputedTorque(K_d=[5.0, 4.0]), h
    )
    # τ̄, e, ė, s before the sample.
    x = [1.0, 2.0, 0.1, -0.2, 0.4, 0.3, 0.4, 0.3]
    V_d, V_d_dot, V = (1.0, 0.5), (0.2, -0.1), (0.7, 0.6)
    new, logged = kernel.step(x, V_d, V_d_dot, V, False, (0.0, 0.0))
    d = (0.3, -0.1)  # ė = V_d − V
    F = 12.0 * (0.2 + 5.0 * d[0])
    M = 0.8 * (-0.1 + 4.0 * d[1])
    e = (0.1 + h * 0.4, -0.2 + h * 0.3)  # integrated with the held ė
    assert new == pytest.approx([F, M, *e, *d, *d], rel=1e-12, abs=1e-15)
    # Logged: the held e, s, τ̄; no learner.
    assert logged == [0.1, -0.2, 0.4, 0.3, 1.0, 2.0] + [0.0] * 12


def test_gains_are_checked():
    with pytest.raises(ConfigError, match="K_d must be positive"):
        ComputedTorque(K_d=[1.0, 0.0])


def test_loads_by_tag_and_dumps_back(tmp_path):
    scenario = apply_overrides(load_scenario("field"), [PD])
    entry = scenario.controllers["PD"]
    assert isinstance(entry, ComputedTorque) and entry.K_d == [20.0, 20.0]
    path = tmp_path / "again.yaml"
    path.write_text(dump_scenario(scenario))
    assert load_scenario(str(path)).controllers["PD"] == entry


@pytest.mark.parametrize("plant", ["contact", "ideal"])
def test_runs_compiled_in_the_fused_loop_and_equal_to_the_modular(plant):
    scenario = apply_overrides(load_scenario("field"), [PD]).with_plant(plant)
    fused = simulate(scenario, "PD", duration=1.0, raise_on_failure=False)
    modular = simulate(
        scenario, "PD", duration=1.0, raise_on_failure=False, structure="modular"
    )
    assert fused.metadata["structure"] == "fused"
    assert fused.metadata["fused_step"] == kernels.implementation()[0]
    assert fused.status == modular.status
    for name in SIGNALS:
        a, b = modular.signals[name], fused.signals[name]
        if plant == "contact":
            assert np.array_equal(a, b), name
        else:  # fixed RK3 steps against Drake's error-controlled RK3
            scale = 1.0 + float(np.max(np.abs(a))) if a.size else 1.0
            assert np.max(np.abs(a - b), initial=0.0) <= 1e-6 * scale, name


@pytest.mark.parametrize("plant", ["contact", "ideal"])
def test_its_velocity_error_is_the_model_error_over_its_gain(plant):
    # Without a switching term, the model error f (field: +10 % mass and
    # inertia, centre of mass ahead, drag) stays in the loop ė' = −K_d ė + f/m̄:
    # the steady velocity error is f / (m̄ K_d), so four times the gain leaves
    # a quarter of the error.
    rms = {}
    for gain in (10.0, 40.0):
        scenario = apply_overrides(
            load_scenario("field"),
            [f"controllers.PD=!ComputedTorque {{K_d: [{gain}, {gain}]}}"],
        ).with_plant(plant)
        run = simulate(scenario, "PD", duration=6.0)
        assert run.status == "ok"
        steady = run.t >= 3.0
        e_dot = run.signals["V_d"][steady] - run.signals["V"][steady]
        rms[gain] = np.sqrt(np.mean(e_dot**2, axis=0))
    assert rms[10.0] / rms[40.0] == pytest.approx([4.0, 4.0], rel=0.05)
