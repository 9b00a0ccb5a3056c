"""Sweep specs, the store and the report's statistics, without a cluster."""

import hashlib
import math

import pandas as pd
import pytest
from pydrake.common import RandomGenerator
from pydrake.common.schema import Uniform, UniformVectorX

from drake_wmr import sweep_spec
from drake_wmr.scenario import apply_overrides, dump_scenario, load_scenario
from drake_wmr.sweep_report import (
    margins,
    success_rates,
    success_shares,
    wilson_interval,
)
from drake_wmr.sweep_spec import (
    GridAxis,
    MonteCarlo,
    SweepPart,
    SweepSpec,
    count_runs,
    expand,
    load_sweep_spec,
    sample_seed,
)
from drake_wmr.sweep_store import ResultStore
from drake_wmr.systems.validation import ConfigError

SPEC = """\
name: mine
base: field
set: [duration=0.5]
controllers: [TSMC, bel-tsmc]
parts:
  grid:
    grid:
      - {path: plant.friction, values: [0.3, 1.0], harder: smaller, nominal: 1.0}
      - name: offset
        path: initial.q
        values: [[0.25, 0.25, 0.72], [2, 2, 0.26]]
        coordinates: [0.25, 2.0]
  random:
    monte_carlo:
      samples: 3
      parameters:
        robot.mass_scale: !Uniform {min: 0.8, max: 1.4}
        initial.V: !UniformVector {min: [0.0, 0.0], max: [1.0, 0.5]}
"""


def write(tmp_path, text):
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    return str(path)


def test_a_spec_file_expands_into_grid_and_samples(tmp_path):
    spec, _ = load_sweep_spec(write(tmp_path, SPEC))
    tasks = expand(spec)
    assert len(tasks) == 2 * 2 * 2 + 3 * 2
    grid = [t for t in tasks if t.part == "grid"]
    assert [t.controller for t in grid[:2]] == ["TSMC", "BEL-TSMC"]
    assert grid[0].swept == {"plant.friction": 0.3, "offset": 0.25}
    assert grid[0].scenario.initial.q == [0.25, 0.25, 0.72]
    assert grid[-1].scenario.plant.friction == 1.0
    assert grid[-1].scenario.initial.q == [2.0, 2.0, 0.26]
    assert list(grid[0].scenario.controllers) == ["TSMC"]
    # The controllers of one point share the scenario hash, not the run id.
    assert grid[0].scenario_hash == grid[1].scenario_hash
    assert len({t.run_id for t in tasks}) == len(tasks)
    # Sample k draws, in order, from RandomGenerator(sample_seed(seed, part, k)).
    for task in (t for t in tasks if t.part == "random"):
        seed = sample_seed(0, "random", task.sample)
        generator = RandomGenerator(seed)
        mass = Uniform(min=0.8, max=1.4).Sample(generator)
        velocity = UniformVectorX(min=[0.0, 0.0], max=[1.0, 0.5]).Sample(generator)
        assert task.scenario.random_seed == seed
        assert task.scenario.robot.mass_scale == mass
        assert task.scenario.initial.V == list(velocity)
        assert task.swept["robot.mass_scale"] == mass
    # Expanding again gives the same runs.
    assert [t.run_id for t in expand(spec)] == [t.run_id for t in tasks]
    # The run id is SHA-256 of the run's whole scenario as dump_scenario
    # writes it (the scenario hash: of the scenario before its controller
    # was picked); the fast field-by-field text must give exactly that.
    for task in tasks:
        text = dump_scenario(task.scenario)
        assert task.run_id == hashlib.sha256(text.encode()).hexdigest()[:16]
    shared = apply_overrides(
        load_scenario("field", ["duration=0.5"]), grid[0].overrides
    )
    digest = hashlib.sha256(dump_scenario(shared).encode()).hexdigest()[:16]
    assert grid[0].scenario_hash == digest
    assert count_runs(spec) == len(tasks)


def test_a_limit_makes_only_the_runs_asked_for(monkeypatch):
    spec, _ = load_sweep_spec("robustness")
    made = []
    original = sweep_spec._with_controller
    monkeypatch.setattr(
        sweep_spec,
        "_with_controller",
        lambda *args: made.append(args[1]) or original(*args),
    )
    first = expand(spec, limit=12)
    assert len(made) == 12  # not the 924 of the whole spec
    assert count_runs(spec) == 4 * 3 * 3 * 3 * 3 + 200 * 3
    assert [t.index for t in first] == list(range(12))
    assert [t.controller for t in first[:3]] == ["SMC", "TSMC", "BEL-TSMC"]
    assert first[3].swept == {
        "offset": 0.25,
        "friction": 1.0,
        "mass_scale": 1.1,
        "torque_limit": 1.5,
    }


def test_sample_seeds_are_sha256_of_seed_part_and_sample():
    digest = hashlib.sha256(b"7/random/3").digest()
    assert sample_seed(7, "random", 3) == int.from_bytes(digest[:4], "big")
    assert sample_seed(0, "random", 0) != sample_seed(0, "random", 1)
    assert sample_seed(0, "random", 0) != sample_seed(0, "other", 0)


def test_the_built_in_robustness_spec_loads():
    spec, path = load_sweep_spec("robustness")
    assert path.endswith("robustness.yaml")
    grid = spec.parts["grid"].grid
    assert [axis.label for axis in grid] == [
        "offset",
        "friction",
        "mass_scale",
        "torque_limit",
    ]
    assert spec.parts["monte_carlo"].monte_carlo.samples == 200
    assert spec.controllers == ["SMC", "TSMC", "BEL-TSMC"]


def test_the_sensed_robustness_spec_is_the_same_sweep_on_field_sensed_in_10_s():
    plain, _ = load_sweep_spec("robustness")
    sensed, path = load_sweep_spec("robustness_sensed")
    assert path.endswith("robustness_sensed.yaml")
    assert count_runs(sensed) == count_runs(plain) == 924
    plain_tasks, sensed_tasks = expand(plain), expand(sensed)
    # The same conditions in the same order: only the base differs.
    assert [t.swept for t in sensed_tasks] == [t.swept for t in plain_tasks]
    assert [t.controller for t in sensed_tasks] == [t.controller for t in plain_tasks]
    first = sensed_tasks[0].scenario
    assert first.duration == 10.0
    assert first.encoders.counts_per_revolution == 4096
    assert first.gyro.enabled and first.gyro.bias == 0.01
    assert first.sensor_delay == 2
    assert list(first.sensor_noise.q) == [0.001, 0.001, 0.002]
    assert plain_tasks[0].scenario.encoders.counts_per_revolution == 0  # none


@pytest.mark.parametrize(
    "change, message",
    [
        (
            (
                "values: [0.3, 1.0], harder: smaller, nominal: 1.0",
                "values: [0.3, true]",
            ),
            "sweep.parts.grid.grid[0].values[1]: plant.friction must be a number",
        ),
        (
            ("[2, 2, 0.26]]", "[2, 2]]"),
            "sweep.parts.grid.grid[1].values[1]: scenario.initial.q must have 3 "
            "entries",
        ),
        (
            ("values: [0.3, 1.0]", "values: [-1.0, 1.0]"),
            "sweep.parts.grid.grid[0].values[0]: scenario.plant.friction must be "
            "positive, got friction=-1.0",
        ),
        (
            ("path: plant.friction", "path: plant.fiction"),
            "name a field ('plant.fiction' is not one",
        ),
        (
            ("harder: smaller", "harder: lower"),
            "sweep.parts.grid.grid[0].harder must be one of , larger, smaller, "
            "got harder='lower'",
        ),
        (
            ("nominal: 1.0", "nominal: 0.5"),
            "sweep.parts.grid.grid[0].nominal must be one of the axis' coordinates",
        ),
        (("samples: 3", "samples: many"), "monte_carlo.samples must be a number"),
        (("controllers: [TSMC", "controllers: [NOPE"), "controller must be one of"),
        (("name: mine", "name: mine\nname: again"), "key 'name' appears twice"),
        (("name: mine", "nmae: mine"), "nmae"),
    ],
)
def test_bad_specs_name_the_place_the_value_and_the_rule(tmp_path, change, message):
    old, new = change
    assert old in SPEC
    with pytest.raises(ConfigError) as caught:
        load_sweep_spec(write(tmp_path, SPEC.replace(old, new, 1)))
    assert message in str(caught.value)


def test_spec_dataclasses_validate_themselves():
    with pytest.raises(ConfigError, match="coordinates must give one number per"):
        GridAxis(path="plant.friction", values=[0.3, 1.0], coordinates=[1.0])
    with pytest.raises(ConfigError, match="must have at least one axis"):
        SweepPart()
    with pytest.raises(ConfigError, match="parameters must name at least one"):
        MonteCarlo(samples=2)
    with pytest.raises(ConfigError, match="arrays must be one of"):
        SweepSpec(
            parts={"a": SweepPart(grid=[GridAxis("duration", [1.0])])}, arrays="x"
        )


def test_the_store_keeps_one_row_per_run_and_refuses_the_other_format(tmp_path):
    store = ResultStore(str(tmp_path / "s"))
    store.append({"run_id": "a", "index": 1, "x": 1.5})
    store.append({"run_id": "b", "index": 0, "x": None})
    store.append({"run_id": "a", "index": 1, "x": 1.5})  # the same run again
    assert sorted(store.read()["run_id"]) == ["a", "b"]
    store.merge()
    store.append({"run_id": "c", "index": 2, "x": 3.0})
    table = store.read()
    assert list(table["run_id"]) == ["b", "a", "c"]
    assert table["x"].iloc[1] == 1.5
    assert math.isnan(table["x"].iloc[0])
    with pytest.raises(ConfigError, match="--format must match the store"):
        ResultStore(str(tmp_path / "s"), "csv")
    csv = ResultStore(str(tmp_path / "c"), "csv")
    csv.append({"run_id": "a", "index": 0, "x": 0.1})
    csv.merge()
    assert csv.read()["x"].iloc[0] == 0.1


def test_wilson_intervals_against_hand_computed_values():
    # k = 5 of n = 10 at z = 1.96: 0.5 ± (1.96 / 1.38416) sqrt(0.025 + 0.009604).
    low, high = wilson_interval(5, 10, z=1.96)
    half = 1.96 / (1 + 1.96**2 / 10) * math.sqrt(0.025 + 1.96**2 / 400)
    assert (low, high) == pytest.approx((0.5 - half, 0.5 + half), abs=1e-12)
    assert (low, high) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    # k = 0: the upper end is z² / (n + z²).
    assert wilson_interval(0, 10, z=1.96) == pytest.approx(
        (0.0, 1.96**2 / (10 + 1.96**2))
    )
    assert all(math.isnan(v) for v in wilson_interval(0, 0))
    rates = success_rates(
        pd.DataFrame(
            {
                "controller": ["A"] * 4,
                "status": ["ok", "ok", "failed", "not_converged"],
                "settling_time_s": [1.0, 3.0, None, None],
            }
        )
    )
    assert rates.iloc[0]["success_rate"] == 0.5
    assert rates.iloc[0]["median_settling_time_s"] == 2.0


def test_margins_walk_from_nominal_in_the_harder_direction():
    friction = GridAxis(
        path="plant.friction", name="mu", values=[0.3, 0.6, 1.0], harder="smaller"
    )
    friction.nominal = 1.0
    limit = GridAxis(path="torque_limit.limit", name="limit", values=[2.0, 3.0])
    # A tracks down to mu = 0.6 at limit 2 (nominal), everywhere at limit 3;
    # in the worst case (both limits) down to 0.6 as well. B fails at 0.6 and
    # limit 3, so its worst case stops at 1.0.
    status = {
        ("A", 1.0, 2.0): "ok",
        ("A", 0.6, 2.0): "ok",
        ("A", 0.3, 2.0): "failed",
        ("A", 1.0, 3.0): "ok",
        ("A", 0.6, 3.0): "ok",
        ("A", 0.3, 3.0): "ok",
        ("B", 1.0, 2.0): "ok",
        ("B", 0.6, 2.0): "ok",
        ("B", 0.3, 2.0): "ok",
        ("B", 1.0, 3.0): "ok",
        ("B", 0.6, 3.0): "not_converged",
        ("B", 0.3, 3.0): "ok",
        # C does not track at the nominal friction: no margin, even though
        # it tracks at the harder values beyond.
        ("C", 1.0, 2.0): "failed",
        ("C", 1.0, 3.0): "not_converged",
        ("C", 0.6, 2.0): "ok",
        ("C", 0.6, 3.0): "ok",
        ("C", 0.3, 2.0): "ok",
        ("C", 0.3, 3.0): "ok",
    }
    table = pd.DataFrame(
        [
            {"controller": c, "mu": m, "limit": l, "status": s}
            for (c, m, l), s in status.items()
        ]
    )
    found = margins(table, [friction, limit]).set_index("controller")
    assert found.loc["A", "one_at_a_time"] == 0.6
    assert found.loc["A", "worst_case"] == 0.6
    assert found.loc["B", "one_at_a_time"] == 0.3
    assert found.loc["B", "worst_case"] == 1.0
    # Majority: over both limits, A tracks 2/2 at mu 1.0, 2/2 at 0.6, 1/2 at
    # 0.3 (>= 50 %): 0.3; B 2/2, 1/2, 2/2: 0.3; C 0/2 at nominal: none.
    assert found.loc["A", "majority"] == 0.3
    assert found.loc["B", "majority"] == 0.3
    assert found.loc["C", ["one_at_a_time", "worst_case", "majority"]].isna().all()
    assert list(found["axis"]) == ["mu"] * 3  # the limit has no harder
    # A stricter share: A stops at 0.6 (1/2 < 75 %), B at 1.0 (0.6: 1/2).
    strict = margins(table, [friction, limit], share=0.75).set_index("controller")
    assert strict.loc["A", "majority"] == 0.6
    assert strict.loc["B", "majority"] == 1.0
    shares = success_shares(table, [friction, limit])
    a = shares[shares["controller"] == "A"]
    assert list(a["value"]) == [1.0, 0.6, 0.3]  # nominal first, toward harder
    assert list(a["runs"]) == [2, 2, 2]
    assert list(a["ok"]) == [2, 2, 1]
    assert list(a["share"]) == [1.0, 1.0, 0.5]
    c = shares[shares["controller"] == "C"]
    assert list(c["share"]) == [0.0, 1.0, 1.0]
    with pytest.raises(ConfigError, match=r"share must be in \(0, 1\], got share=1\.5"):
        margins(table, [friction, limit], share=1.5)
