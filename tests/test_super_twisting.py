"""The !SuperTwisting entry: its sample by hand, both structures, what ν becomes."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_wmr.controllers.super_twisting import SuperTwisting
from drake_wmr.fast_loop import build_fused_diagram
from drake_wmr.results import SIGNALS
from drake_wmr.scenario import apply_overrides, dump_scenario, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems import kernels
from drake_wmr.systems.sliding_mode import nominal_dynamics
from drake_wmr.systems.super_twisting import super_twisting_sample
from drake_wmr.systems.validation import ConfigError

M0 = [[12.0, 0.0], [0.0, 0.8]]


def test_one_sample_by_hand():
    gains = SuperTwisting(l=[5.0, 4.0], k1=[6.0, 3.0], k2=[20.0, 5.0])
    h = 1e-3
    # tau, e, e_dot, s, nu before the sample.
    x = [0.0, 0.0, 0.1, -0.2, 0.4, 0.3, -0.5, 0.25, 1.5, -0.5]
    V_d, V_d_dot, V = (1.0, 0.5), (0.2, -0.1), (0.7, 0.6)
    new = super_twisting_sample(
        x, V_d, V_d_dot, V, False, nominal_dynamics(M0), gains, h
    )
    # e and ν integrate over the last period with the held ė and sgn(s).
    e = (0.1 + h * 0.4, -0.2 + h * 0.3)
    nu = (1.5 + h * 20.0 * -1.0, -0.5 + h * 5.0 * 1.0)
    d = (0.3, -0.1)
    s = (d[0] + 5.0 * e[0], d[1] + 4.0 * e[1])
    F = 12.0 * (0.2 + 5.0 * d[0]) + 6.0 * math.sqrt(abs(s[0])) * math.copysign(1, s[0])
    M = 0.8 * (-0.1 + 4.0 * d[1]) + 3.0 * math.sqrt(abs(s[1])) * math.copysign(1, s[1])
    expected = [F + nu[0], M + nu[1], *e, *d, *s, *nu]
    assert new == pytest.approx(expected, rel=1e-12, abs=1e-15)
    # Saturated, with anti-windup: neither e nor ν integrates.
    gains.anti_windup = True
    held = super_twisting_sample(
        x, V_d, V_d_dot, V, True, nominal_dynamics(M0), gains, h
    )
    assert held[2:4] == [0.1, -0.2] and held[8:10] == [1.5, -0.5]


def test_gains_are_checked():
    with pytest.raises(ConfigError, match="k2 must contain only positive gains"):
        SuperTwisting(k2=[1.0, 0.0])


def test_loads_by_tag_and_dumps_back(tmp_path):
    scenario = apply_overrides(
        load_scenario("field"), ["controllers.STA=!SuperTwisting {k2: [30, 6]}"]
    )
    entry = scenario.controllers["STA"]
    assert isinstance(entry, SuperTwisting) and entry.k2 == [30.0, 6.0]
    path = tmp_path / "again.yaml"
    path.write_text(dump_scenario(scenario))
    assert load_scenario(str(path)).controllers["STA"] == entry


def test_fused_and_modular_are_equal_on_the_contact_plant():
    scenario = apply_overrides(
        load_scenario("field"), ["controllers.STA=!SuperTwisting {anti_windup: true}"]
    )
    fused = simulate(scenario, "STA", duration=1.0, raise_on_failure=False)
    modular = simulate(
        scenario, "STA", duration=1.0, raise_on_failure=False, structure="modular"
    )
    # Its kernel runs in the form the kernels were installed in (compiled).
    assert fused.metadata["fused_step"] == kernels.implementation()[0]
    assert fused.status == modular.status
    for name in SIGNALS:
        assert np.array_equal(fused.signals[name], modular.signals[name]), name


def test_nu_converges_to_the_disturbance_and_the_robot_tracks():
    # The ideal plant with no model error and a constant disturbance: on the
    # circle (constant V_r) the lumped uncertainty f of M0 V̇ + f = τ̄ is
    # exactly the disturbance, which ν must cancel.
    scenario = apply_overrides(
        load_scenario("field"),
        [
            "plant=!IdealPlant {}",
            "robot.mass_scale=1.0",
            "robot.inertia_scale=1.0",
            "robot.com_offset=0.0",
            "robot.viscous_friction=[0.0, 0.0]",
            "disturbance=!ConstantDisturbance {magnitude: [2.0, 0.5]}",
            "controllers.STA=!SuperTwisting {}",
        ],
    )
    diagram, loop, log = build_fused_diagram(scenario, "STA")
    context = diagram.CreateDefaultContext()
    loop.set_initial_state(context)
    Simulator(diagram, context).AdvanceTo(8.0)
    held = loop.hold.GetMyContextFromRoot(context).get_discrete_state_vector()
    state = held.get_value()[loop.step.layout["controller"]]
    # ν chatters by k2 h = 0.022 and 0.011 per sample around f.
    assert state[8:10] == pytest.approx([2.0, 0.5], abs=0.03)
    result = simulate(scenario, "STA", duration=8.0)
    error = np.hypot(*(result.q_r[:, :2] - result.q[:, :2]).T)
    assert np.all(error[result.t >= 6.0] < 0.01)
