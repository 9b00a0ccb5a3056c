"""The effective bandwidth of an estimate: BEL's linearised update by hand, the
fit recovering a known low-pass and the observer's own bandwidth."""

import math

import numpy as np
import pytest

from drake_wmr.bandwidth import bel_linear_bandwidth, fit_low_pass_bandwidth, low_pass
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate


def test_bel_linear_bandwidth_by_hand():
    # Field's circle, BEL's uncertainty inputs: |SI|² = 1 + 4 + 1 + 4 + 1 = 11,
    # n = 11/12, Υ n = 0.0458333..., L = −ln(1 − Υ n) / 1 ms.
    expected = -math.log(1.0 - 0.05 * 11.0 / 12.0) / 1e-3
    assert bel_linear_bandwidth(0.05, 11.0, 1e-3) == pytest.approx(expected, rel=1e-14)
    assert expected == pytest.approx(46.917, abs=1e-3)
    assert bel_linear_bandwidth(0.05, 1.0, 1e-3, normalized=False) == pytest.approx(
        -math.log(0.95) / 1e-3, rel=1e-14
    )
    with pytest.raises(ValueError, match=r"upsilon \* n must be in \(0, 1\)"):
        bel_linear_bandwidth(0.5, 4.0, 1e-3, normalized=False)


def test_the_low_pass_by_hand():
    out = low_pass([1.0, 1.0, 0.0], 0.0, 100.0, 1e-3)  # gain 0.1
    assert out == pytest.approx([0.0, 0.1, 0.19], rel=1e-15)


def test_the_fit_recovers_a_known_bandwidth():
    rng = np.random.default_rng(0)
    ec = np.cumsum(rng.normal(size=4000)) * 0.1 + rng.normal(size=4000)
    mo = low_pass(ec, 0.3, 37.0, 1e-3)
    assert fit_low_pass_bandwidth(ec, mo, 1e-3) == pytest.approx(37.0, rel=1e-6)


def test_the_fit_gives_the_observer_its_own_bandwidth():
    # DOB-TSMC logs f̂ (before its update) and EC: exactly the low-pass.
    scenario = load_scenario("arms", ["duration=2.0"])
    result = simulate(scenario, "DOB-matched")
    t, ec, mo = result.t, result.signals["ec"], result.signals["mo"]
    late = t > 0.5
    for channel in (0, 1):
        fitted = fit_low_pass_bandwidth(ec[late, channel], mo[late, channel], 1e-3)
        assert fitted == pytest.approx(47.0, rel=1e-6)
