"""Results save and load; files are written atomically."""

import os

import numpy as np
import pytest

from drake_wmr.results import (
    SIGNALS,
    SimulationResult,
    atomic_write,
    make_synthetic_result,
)
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate


def test_npz_round_trip(tmp_path):
    result = make_synthetic_result("BEL-TSMC", duration=0.5)
    result.status, result.failure, result.failure_time = "failed", "it tipped", 0.42
    result.metadata["torque_limit"] = 2.0
    path = result.save(str(tmp_path / "run.npz"))
    loaded = SimulationResult.load(path)
    assert (loaded.scenario, loaded.plant, loaded.controller) == (
        "paper",
        "ideal",
        "BEL-TSMC",
    )
    assert (loaded.status, loaded.failure, loaded.failure_time) == (
        "failed",
        "it tipped",
        0.42,
    )
    assert loaded.metadata == {
        "controller_type": "BelTsmc",
        "paper_role": "bel_tsmc",
        "learner": True,
        "color": "#009E73",
        "torque_limit": 2.0,
    }
    np.testing.assert_array_equal(loaded.t, result.t)
    for name in SIGNALS:
        np.testing.assert_array_equal(getattr(loaded, name), result.signals[name])


def test_csv_has_one_row_per_sample(tmp_path):
    result = make_synthetic_result(duration=0.2, dt=0.1)
    path = result.save_csv(str(tmp_path / "run.csv"))
    with open(path) as handle:
        lines = handle.read().splitlines()
    header = lines[0].split(",")
    assert header[:4] == ["t", "q_0", "q_1", "q_2"]
    assert "saturated" in header  # one column, no index
    assert len(header) == 1 + sum(width for width, _, _ in SIGNALS.values())
    assert len(lines) == 1 + len(result.t)
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 0], result.t)
    np.testing.assert_allclose(table[:, 1:4], result.q, rtol=1e-8)
    assert oct(os.stat(path).st_mode & 0o777) != oct(0o600)


def test_failed_write_leaves_nothing_behind(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")

    def broken(handle):
        handle.write("half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        atomic_write(str(target), broken, binary=False)
    assert target.read_text() == "old"
    assert os.listdir(tmp_path) == ["out.txt"]


@pytest.mark.parametrize("name", ["SMC", "TSMC", "BEL-TSMC"])
def test_a_synthetic_result_is_named_and_styled_like_a_real_run(name):
    scenario = load_scenario("paper").with_plant("ideal")
    real = simulate(scenario, name, duration=0.01)
    fake = make_synthetic_result(name)
    assert (fake.scenario, fake.plant, fake.controller) == (
        real.scenario,
        real.plant,
        real.controller,
    )
    for key in ("controller_type", "paper_role", "learner", "color"):
        assert fake.metadata[key] == real.metadata[key], key
    assert set(fake.signals) == set(real.signals) == set(SIGNALS)


def test_a_synthetic_result_outside_the_registry_has_no_style():
    result = make_synthetic_result("my law")
    assert result.controller == "my law"
    assert "color" not in result.metadata
    assert "controller_type" not in result.metadata
