"""The drake-wmr command: help, errors as one line, a user scenario, bench."""

import os

import pytest

from drake_wmr.cli import main


@pytest.mark.parametrize("argv", [["--help"], ["paper", "--help"], ["run", "--help"]])
def test_help(argv, capsys):
    with pytest.raises(SystemExit) as caught:
        main(argv)
    assert caught.value.code == 0
    assert "usage: drake-wmr" in capsys.readouterr().out


def test_bad_option_value_exits_nonzero(capsys):
    with pytest.raises(SystemExit) as caught:
        main(["paper", "--plant", "wooden"])
    assert caught.value.code == 2
    assert "invalid choice: 'wooden'" in capsys.readouterr().err


def test_bad_scenario_is_one_clear_line(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("controllers: {tsmc: {alpha: 4}}\n")
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("drake-wmr: error: scenario.controllers.tsmc.alpha")
    assert not os.path.exists(tmp_path / "out")


def test_run_user_scenario(tmp_path, capsys):
    path = tmp_path / "mine.yaml"
    path.write_text(
        "name: mine\nrobot: {plant: ideal}\ntrajectory: {kind: line}\n"
        "initial: {q: [0, 0.1, 0], V: [0.5, 0]}\n"
    )
    out = tmp_path / "out"
    code = main(
        [
            "run",
            str(path),
            "--controller",
            "tsmc",
            "--duration",
            "0.2",
            "--out",
            str(out),
        ]
        + ["--no-replay", "--jobs", "1"]
    )
    assert code == 0
    printed = capsys.readouterr().out
    assert "[1/1] mine/ideal/tsmc: 0.20 s simulated" in printed
    assert os.path.isfile(out / "mine" / "ideal" / "tsmc.npz")
    assert os.path.isfile(out / "report.md")


def test_bench_prints_ratios(capsys):
    from drake_wmr.bench import run_bench

    lines = []
    figures = run_bench(duration=0.05, out=lines.append)
    assert set(figures) == {"contact", "ideal"}
    assert set(figures["contact"]) == {"plant_only", "smc", "tsmc", "bel_tsmc"}
    assert sum("ratio to plant only" in line for line in lines) == 6
    assert all(value > 0 for row in figures.values() for value in row.values())
