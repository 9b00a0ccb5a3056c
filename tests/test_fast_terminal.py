"""The !FastTerminal entry: its law by hand, both structures, tracking."""

import math

import numpy as np
import pytest

from drake_wmr.controllers.fast_terminal import FastTerminal
from drake_wmr.results import SIGNALS
from drake_wmr.scenario import apply_overrides, dump_scenario, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems import kernels
from drake_wmr.systems.fast_terminal import fast_terminal_control
from drake_wmr.systems.sliding_mode import nominal_dynamics
from drake_wmr.systems.validation import ConfigError


def test_the_law_by_hand():
    gains = FastTerminal(k1=[1.0, 2.0], k2=[0.1, 0.2], K_p=[4.0, 3.0], rho=[6.0, 5.0])
    e, e_dot, V_d_dot, V = (0.2, -0.1), (0.5, -0.3), (0.1, 0.2), (1.0, 0.5)
    s, (F, M) = fast_terminal_control(
        e, e_dot, V_d_dot, V, nominal_dynamics([[12.0, 0.0], [0.0, 0.8]]), gains
    )
    g1, g2 = 2.0, 5.0 / 3.0
    s0 = 0.2 + 1.0 * 0.2**g1 + 0.1 * 0.5**g2
    s1 = -0.1 - 2.0 * 0.1**g1 - 0.2 * 0.3**g2
    assert s == pytest.approx((s0, s1), rel=1e-12)
    a0 = 0.1 + 0.5 ** (2 - g2) * (1 + 1.0 * g1 * 0.2 ** (g1 - 1)) / (0.1 * g2)
    a0 += 4.0 * s0
    a1 = 0.2 - 0.3 ** (2 - g2) * (1 + 2.0 * g1 * 0.1 ** (g1 - 1)) / (0.2 * g2)
    a1 += 3.0 * s1
    assert F == pytest.approx(12.0 * a0 + math.copysign(6.0, s0), rel=1e-12)
    assert M == pytest.approx(0.8 * a1 + math.copysign(5.0, s1), rel=1e-12)


def test_gains_are_checked():
    with pytest.raises(ConfigError, match=r"gamma2 must be in \(1, 2\)"):
        FastTerminal(gamma2=2.5, gamma1=3.0)
    with pytest.raises(ConfigError, match="gamma1 must be greater than gamma2"):
        FastTerminal(gamma1=1.5)


def test_loads_by_tag_and_dumps_back(tmp_path):
    scenario = apply_overrides(
        load_scenario("field"), ["controllers.NFTSM=!FastTerminal {rho: [6, 6]}"]
    )
    entry = scenario.controllers["NFTSM"]
    assert isinstance(entry, FastTerminal) and entry.terminal_surface() is None
    path = tmp_path / "again.yaml"
    path.write_text(dump_scenario(scenario))
    assert load_scenario(str(path)).controllers["NFTSM"] == entry


def test_fused_and_modular_are_equal_on_the_contact_plant():
    scenario = apply_overrides(
        load_scenario("field"),
        ["controllers.NFTSM=!FastTerminal {rho: [6, 6], anti_windup: true}"],
    )
    fused = simulate(scenario, "NFTSM", duration=1.0, raise_on_failure=False)
    modular = simulate(
        scenario, "NFTSM", duration=1.0, raise_on_failure=False, structure="modular"
    )
    assert fused.metadata["fused_step"] == kernels.implementation()[0]
    for name in SIGNALS:
        assert np.array_equal(fused.signals[name], modular.signals[name]), name


def _settle(result, band=0.01):
    error = np.hypot(*(result.q_r[:, :2] - result.q[:, :2]).T)
    outside = np.nonzero(error >= band)[0]
    return result.t[outside[-1] + 1]


def test_tracks_and_settles_no_slower_than_tsmc_on_the_ideal_plant():
    scenario = apply_overrides(
        load_scenario("field"),
        [
            "plant=!IdealPlant {}",
            "controllers.NFTSM=!FastTerminal {rho: [6, 6], anti_windup: true}",
        ],
    )
    nftsm = simulate(scenario, "NFTSM", duration=5.0)
    tsmc = simulate(scenario, "TSMC", duration=5.0)
    assert nftsm.status == tsmc.status == "ok"
    # The fast term speeds up the approach while e is large (measured: 1.27 s
    # against TSMC's 1.44 s).
    assert _settle(nftsm) <= _settle(tsmc)
