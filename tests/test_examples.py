"""Each example runs, with a tiny duration, as a smoke test."""

import importlib.util
import os

import numpy as np
import pytest

EXAMPLES = os.path.join(os.path.dirname(os.path.dirname(__file__)), "examples")


def load(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(EXAMPLES, name))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_drive_open_loop(capsys):
    module = load("drive_open_loop.py")
    assert module.main(["--duration", "0.3", "--torque", "0.2", "0.2"]) == 0
    out = capsys.readouterr().out
    assert "contact" in out and "ideal" in out
    # Equal torques from rest: straight ahead, a = 2 τ / (r m̄) = 0.762 m/s².
    result = module.simulate(plant="ideal", duration=0.3, torque=[0.2, 0.2])
    a = 2 * 0.2 / 0.05 / 10.5
    np.testing.assert_allclose(result["q"][-1], [0.5 * a * 0.3**2, 0, 0], atol=1e-6)


def test_paper_study_script(tmp_path, capsys):
    module = load("paper_study.py")
    out = tmp_path / "study"
    argv = ["--duration", "0.2", "--out", str(out), "--no-replay", "--no-ablation"]
    assert module.main(argv) == 0
    printed = capsys.readouterr().out
    assert "BEL-TSMC" in printed and "report:" in printed
    assert (out / "paper" / "ideal" / "BEL-TSMC.npz").is_file()


def test_larger_diagram_runs_two_loops(capsys):
    module = load("larger_diagram.py")
    errors = module.simulate(duration=0.3, noise=0.01)
    # Both start 1.41 m off the reference and are still closing in at 0.3 s.
    assert set(errors) == {"clean", "noisy"}
    assert all(0.0 < error < 1.42 for error in errors.values())
    # Same seed, same noise: the composed diagram is repeatable.
    assert module.simulate(duration=0.3, noise=0.01) == errors
    assert module.main(["--duration", "0.1"]) == 0
    assert "BEL-TSMC, noisy V" in capsys.readouterr().out


def test_figure_eight(tmp_path):
    module = load("figure_eight.py")
    scenario = module.figure_eight_scenario("ideal")
    q_r0, _, _ = scenario.trajectory.evaluate(0.0)
    np.testing.assert_allclose(
        scenario.initial.q, [q_r0[0] - 0.1, q_r0[1] + 0.1, q_r0[2]]
    )
    argv = ["--plant", "ideal", "--duration", "0.2", "--out", str(tmp_path)]
    assert module.main(argv + ["--no-replay"]) == 0
    assert (tmp_path / "figure_eight" / "ideal" / "TSMC.npz").is_file()


def test_small_sweep(tmp_path, capsys):
    module = load("small_sweep.py")
    out = tmp_path / "sweep"
    assert module.main(["--duration", "0.2", "--out", str(out), "--workers", "2"]) == 0
    printed = capsys.readouterr().out
    assert "18 runs" in printed and "map:" in printed
    assert (out / "friction_by_limit.png").is_file()
    assert (out / "runs.parquet").is_file()


def test_targets_table(tmp_path, capsys):
    module = load("targets.py")
    argv = ["--case", "field", "--case", "mass_1.3", "--duration", "0.4"]
    assert module.main(argv + ["--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    lines = [line for line in printed.splitlines() if line.startswith("| ")]
    assert len(lines) == 1 + 6  # the header and 2 cases x 3 controllers
    assert (tmp_path / "targets.md").read_text() == printed
    import pandas as pd

    table = pd.read_csv(tmp_path / "targets.csv")
    assert list(table["case"]) == ["field"] * 3 + ["mass_1.3"] * 3
    # The rows are the runs: the same scenario simulated here gives the same.
    from drake_wmr.scenario import load_scenario
    from drake_wmr.simulation import simulate

    scenario = load_scenario("field", ["robot.mass_scale=1.3"])
    run = simulate(scenario, "TSMC", duration=0.4, raise_on_failure=False)
    row = table[(table["case"] == "mass_1.3") & (table["controller"] == "TSMC")]
    assert row["status"].item() == run.status
    assert row["peak_slip_m_s"].item() == np.abs(run.signals["wheel_slip"]).max()


def test_compare_studies(tmp_path, capsys):
    import json

    module = load("compare_studies.py")
    run = {"scenario": "field", "plant": "ideal", "controller": "TSMC",
           "status": "ok", "wall_time_s": 1.0, "step": "compiled",
           "metrics": {"rms": 0.25, "peak": [1.0, 2.0], "settle": None}}  # fmt: skip
    study = {"runs": [run], "ablations": [], "verdicts": {"field/ideal": {"a": 1}}}
    before = tmp_path / "before.json"
    before.write_text(json.dumps(study))
    # How it ran (wall time, the kernels' form) is not a result.
    same = dict(run, wall_time_s=9.0, step="python")
    (tmp_path / "same.json").write_text(json.dumps(dict(study, runs=[same])))
    assert module.main([str(before), str(tmp_path / "same.json")]) == 0
    assert "field/ideal/TSMC: identical" in capsys.readouterr().out
    # One ulp in one metric is a difference, unless --rel allows it.
    nudged = dict(run, metrics=dict(run["metrics"], peak=[1.0, 2.0000000000000004]))
    (tmp_path / "nudged.json").write_text(json.dumps(dict(study, runs=[nudged])))
    assert module.main([str(before), str(tmp_path / "nudged.json")]) == 1
    assert "/metrics/peak[1]" in capsys.readouterr().out
    assert (
        module.main([str(before), str(tmp_path / "nudged.json"), "--rel", "1e-15"]) == 0
    )


def test_instructions_inner_run_and_reader(tmp_path):
    module = load("instructions.py")
    # The inner run (what valgrind counts): a loop, and the plant alone.
    assert module.run("field", [], "ideal", "TSMC", 0.05) == "compiled"
    assert module.run("field", [], "contact", module.PLANT, 0.05) == "plant alone"
    # The callgrind output's total.
    out = tmp_path / "callgrind.out"
    out.write_text("version: 1\ncmd: python\nevents: Ir\nsummary: 123456789\n")
    assert module.callgrind_total(out) == 123456789
    (tmp_path / "other.txt").write_text("no counts here\n")
    with pytest.raises(ValueError, match="no summary line"):
        module.callgrind_total(tmp_path / "other.txt")


FAIR_SPEC = """\
name: fair_tiny
base: field
set: [duration=0.4, "plant=!IdealPlant {}"]
controller: TSMC
budget: 2
population: 2
parameters:
  SMC:
    - {path: K_r, min: 1.0, max: 30.0, scale: log}
  TSMC:
    - {path: rho, min: 1.0, max: 30.0, scale: log}
training:
  seed: 1
  parts:
    mc:
      monte_carlo:
        samples: 2
        parameters:
          robot.mass_scale: !Uniform {min: 0.8, max: 1.4}
validation:
  seed: 2
  parts:
    mc:
      monte_carlo:
        samples: 3
        parameters:
          robot.mass_scale: !Uniform {min: 0.8, max: 1.4}
"""


def test_fair_comparison_tunes_every_entry_and_ranks_them(tmp_path, capsys):
    import pandas as pd

    module = load("fair_comparison.py")
    spec_path = tmp_path / "fair_tiny.yaml"
    spec_path.write_text(FAIR_SPEC)
    out = tmp_path / "fair"
    argv = ["--spec", str(spec_path), "--out", str(out), "--budget", "2"]
    assert module.main(argv + ["--workers", "1"]) == 0
    printed = capsys.readouterr().out
    table = pd.read_csv(out / "fair_comparison.csv")
    # Every entry of the spec (its order), hand then tuned, each on 3 runs.
    assert list(table["controller"]) == ["SMC", "SMC", "TSMC", "TSMC"]
    assert list(table["gains"]) == ["hand", "tuned"] * 2
    assert list(table["runs"]) == [3] * 4
    # Each row's objective is the cost of that tuning's stored validation runs.
    for row in table.itertuples():
        runs = pd.read_parquet(out / row.controller / "runs" / "runs.parquet")
        evaluations = pd.read_parquet(out / row.controller / "evaluations.parquet")
        which = {"hand": "start", "tuned": "best"}[row.gains]
        stored = evaluations[
            (evaluations["kind"] == "validation") & (evaluations["probe"] == which)
        ]
        assert row.objective == pytest.approx(stored["objective"].item())
        assert len(runs) > 0
    hand = table[table["gains"] == "hand"].sort_values("objective")
    expected = " < ".join(
        f"{r.controller} ({r.objective:.3g})" for r in hand.itertuples()
    )
    assert f"- hand gains: {expected}" in printed
    assert (out / "fair_comparison.md").read_text() in printed
    # Run again: every tuning is read back, no run is made.
    assert module.main(argv + ["--workers", "1"]) == 0
    assert "0 runs made in this call" in capsys.readouterr().out


def test_fair_comparison_names_a_bad_entry_in_one_line(tmp_path, capsys):
    module = load("fair_comparison.py")
    argv = ["--out", str(tmp_path / "fair"), "--controller", "NOPE", "--budget", "2"]
    assert module.main(argv) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1
    assert error[0].startswith("fair_comparison: --controller must be one of SMC")
    assert "got --controller='NOPE'" in error[0]
    assert not (tmp_path / "fair" / "fair_comparison.csv").exists()
