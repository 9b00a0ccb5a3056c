"""The !NonsingularTsmc entry: loads by tag, converges on the ideal plant like TSMC."""

import math

import numpy as np
import pytest

from drake_wmr.controllers.nonsingular_tsmc import NonsingularTsmc
from drake_wmr.scenario import apply_overrides, dump_scenario, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.systems.validation import ConfigError


def test_loads_by_tag_and_keeps_its_surface():
    scenario = apply_overrides(
        load_scenario("field"), ["controllers.NTSMC=!NonsingularTsmc {rho: [6, 6]}"]
    )
    entry = scenario.controllers["NTSMC"]
    assert isinstance(entry, NonsingularTsmc) and entry.surface == "nonsingular"
    assert entry.terminal_surface() == {"l": [5.0, 5.0], "alpha": 3, "beta": 5}
    with pytest.raises(ConfigError, match="surface must be nonsingular"):
        NonsingularTsmc(surface="terminal")


def test_converges_on_the_ideal_plant_like_tsmc():
    scenario = apply_overrides(
        load_scenario("field"),
        ["plant=!IdealPlant {}", "controllers.NTSMC=!NonsingularTsmc {rho: [6, 6]}"],
    )
    result = simulate(scenario, "NTSMC", duration=4.0)
    error = np.hypot(*(result.q_r[:, :2] - result.q[:, :2]).T)
    assert error[0] == pytest.approx(math.hypot(0.25, 0.25))
    assert np.all(error[result.t >= 3.0] < 0.01)
    # It slides on the same dynamics as TSMC: both settle, within 25 % of
    # each other.
    tsmc = simulate(scenario, "TSMC", duration=4.0)
    settle = {}
    for name, run in (("NTSMC", result), ("TSMC", tsmc)):
        err = np.hypot(*(run.q_r[:, :2] - run.q[:, :2]).T)
        outside = np.nonzero(err >= 0.01)[0]
        settle[name] = run.t[outside[-1] + 1]
    assert settle["NTSMC"] == pytest.approx(settle["TSMC"], rel=0.25)


def test_the_resolved_scenario_keeps_its_type(tmp_path):
    # A dump must tag it !NonsingularTsmc, not the !Tsmc it resembles, or
    # `drake-wmr show` would not reproduce the scenario.
    scenario = apply_overrides(
        load_scenario("field"), ["controllers.NTSMC=!NonsingularTsmc {rho: [6, 6]}"]
    )
    text = dump_scenario(scenario)
    assert "NTSMC: !NonsingularTsmc" in text
    path = tmp_path / "again.yaml"
    path.write_text(text)
    again = load_scenario(str(path)).controllers["NTSMC"]
    assert type(again) is NonsingularTsmc and again == scenario.controllers["NTSMC"]
