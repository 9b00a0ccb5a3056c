"""drake-wmr bench: the rows it prints and the table it returns."""

import numpy as np

from drake_wmr.bench import replayed_torques, run_bench
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate


def test_bench_measures_every_path_of_every_controller():
    lines = []
    table = run_bench(duration=0.05, repetitions=2, out=lines.append)
    expected = {
        "contact": {"plant", "fused", "fused_python", "modular"},
        "ideal": {"plant", "plant_callback", "fused", "fused_python", "modular"},
    }
    for plant, paths in expected.items():
        rows = table[table.plant == plant]
        assert set(rows.controller) == {"SMC", "TSMC", "BEL-TSMC"}
        for _, group in rows.groupby("controller"):
            assert set(group.path) == paths
            floor = group[group.path == "plant"].us_per_step_min.iloc[0]
            # The ratio is the plant's minimum over each path's minimum.
            assert np.allclose(group.ratio_to_plant, floor / group.us_per_step_min)
    assert (table.us_per_step_min > 0).all()
    assert (table.us_per_step_median >= table.us_per_step_min).all()
    assert len(lines) == 1 + len(table)


def test_the_replayed_torques_are_the_loops_own():
    result = simulate(load_scenario("field"), "TSMC", duration=0.05)
    torque = result.signals["wheel_torque"]
    replay = replayed_torques(result)
    for k in (0, 7, len(result.t) - 1):
        # Held over [t_k, t_k+1): the value at and just after t_k.
        t = result.t[k]
        assert np.array_equal(replay.value(t).ravel(), torque[k])
        assert np.array_equal(replay.value(t + 0.4e-3).ravel(), torque[k])
    shifted = replayed_torques(result, shift=1)
    assert np.array_equal(shifted.value(result.t[3]).ravel(), torque[4])


def test_the_tuning_bench_measures_the_parent_with_and_without_the_cache():
    from drake_wmr import scenario as scenario_module
    from drake_wmr.sweep_bench import run_tune_bench

    limit = scenario_module._PARSED_LIMIT
    lines = []
    figures = run_tune_bench(budget=1, samples=1, repetitions=1, out=lines.append)
    assert scenario_module._PARSED_LIMIT == limit  # given back
    assert [len(figures[m]) for m in ("cache", "no cache")] == [1, 1]
    assert all(ms > 0 for values in figures.values() for ms in values)
    # One line per tuning (the order alternates per repetition), then the best.
    import re

    found = [
        re.match(r"repetition (\d)  (cache|no cache) +(\d+) runs  parent CPU", line)
        for line in lines[1:-1]
    ]
    assert [(m.group(1), m.group(2)) for m in found] == [
        ("1", "cache"),
        ("1", "no cache"),
    ]
    assert len({m.group(3) for m in found}) == 1  # the same runs each time
    cached, uncached = min(figures["cache"]), min(figures["no cache"])
    assert lines[-1] == (
        f"best of 1: {cached:.1f} ms per run with the cache, "
        f"{uncached:.1f} without ({uncached / cached:.2f}x)"
    )
