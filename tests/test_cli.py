"""The drake-wmr command: help, errors as one line, a user scenario, bench."""

import os

import pytest

from drake_wmr.cli import main
from drake_wmr.scenario import load_scenario


@pytest.mark.parametrize(
    "argv", [["--help"], ["paper", "--help"], ["run", "--help"], ["show", "--help"]]
)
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
    path.write_text("controllers: {TSMC: !Tsmc {alpha: 4}}\n")
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("drake-wmr: error: scenario.controllers.TSMC.alpha")
    assert not os.path.exists(tmp_path / "out")


def test_run_user_scenario(tmp_path, capsys):
    path = tmp_path / "mine.yaml"
    path.write_text(
        "name: mine\nplant: !IdealPlant {}\ntrajectory: !LineTrajectory {}\n"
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
    assert "[1/1] mine/ideal/TSMC: 0.20 s simulated" in printed
    assert os.path.isfile(out / "mine" / "ideal" / "TSMC.npz")
    assert os.path.isfile(out / "report.md")


def test_show_prints_the_resolved_scenario_that_loads_back(tmp_path, capsys):
    assert main(["show", "field", "--set", "initial.q=[1, 1, 0.5236]"]) == 0
    text = capsys.readouterr().out
    path = tmp_path / "shown.yaml"
    path.write_text(text)
    again = load_scenario(str(path))
    assert again.initial.q == [1.0, 1.0, 0.5236]
    assert again.controllers == load_scenario("field").controllers
    # Tags name the types (YAML leaves out the tag of each union's first
    # type: ContactPlant, Smc, CircleTrajectory, NoDisturbance).
    assert "BEL-TSMC: !BelTsmc" in text and "TSMC: !Tsmc" in text
    assert "disturbance: !SinusoidDisturbance" in text


def test_set_with_an_unknown_path_is_one_clear_line(capsys):
    assert main(["show", "paper", "--set", "initial.qq=[0, 0, 0]"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'initial.qq' is not one" in err[0]


def test_unknown_controller_name_lists_the_scenarios(tmp_path, capsys):
    code = main(["run", "field", "--controller", "PID", "--out", str(tmp_path / "o")])
    assert code == 2
    err = capsys.readouterr().err
    assert "controller must be one of SMC, TSMC, BEL-TSMC" in err


def test_version_names_the_versions(capsys):
    with pytest.raises(SystemExit) as caught:
        main(["--version"])
    assert caught.value.code == 0
    printed = capsys.readouterr().out
    assert printed.startswith("drake-wmr 0.1.0 (Drake 1.51") and "numpy" in printed


def test_help_shows_the_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["paper", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "(default: drake_wmr_study)" in text
    assert f"(default: {os.cpu_count() or 1})" in text or "number of CPUs" in text


def test_scenario_may_follow_the_controller_option(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["run", "--controller", "tsmc", "paper", "--plant", "ideal"]
    argv += ["--duration", "0.05", "--out", str(out), "--no-replay", "--jobs", "1"]
    assert main(argv) == 0
    assert (out / "paper" / "ideal" / "TSMC.npz").is_file()
    assert not (out / "paper" / "ideal" / "SMC.npz").exists()


def test_a_second_run_into_the_same_out_is_refused_then_overwritten(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["run", "paper", "--controller", "TSMC", "--plant", "ideal"]
    argv += ["--duration", "0.05", "--out", str(out), "--no-replay", "--jobs", "1"]
    assert main(argv) == 0
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out must be a new or empty directory" in err[0]
    assert main([*argv, "--overwrite"]) == 0


def test_the_same_controller_twice_is_an_error(tmp_path, capsys):
    argv = ["run", "paper", "--controller", "TSMC,tsmc", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    assert "--controller must name each controller once" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["show", "sweep"])
def test_a_file_yaml_cannot_read_is_one_line_naming_file_and_line(
    tmp_path, capsys, command
):
    path = tmp_path / "bad.yaml"
    path.write_bytes(b"name: secret-words\nbase: fi\x00eld\n")  # a NUL byte
    out = tmp_path / "out"
    argv = [command, str(path)] + (["--out", str(out)] if command == "sweep" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith(f"drake-wmr: error: {path}: not valid YAML: ")
    assert "#x0000 at line 2, column 9" in err[0]  # "fi" + NUL: column 9
    assert "secret-words" not in err[0]
    assert not out.exists()


def test_a_file_nested_too_deeply_is_one_line_naming_it(tmp_path, capsys):
    path = tmp_path / "deep.yaml"
    path.write_text("name: deep\ndescription: " + "[" * 5000 + "]" * 5000 + "\n")
    assert main(["show", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"drake-wmr: error: {path} line 2: values nest more than 50 deep "
        "(mappings and lists in one another)"
    ]
