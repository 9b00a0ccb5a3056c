"""Bad input through the command line: one clear line naming field, value and
rule, exit status 2, and nothing written (the table of the faults issue)."""

import os
import stat

import pytest

from drake_wmr.cli import main
from drake_wmr.wmr_plant import resolve_model_path

URDF = resolve_model_path("package://drake_wmr/wmr.urdf")

#: (id, scenario YAML or None for the built-in "paper", extra argv, words).
CASES = [
    (
        "missing file",
        None,
        ["--scenario-file", "/no/such.yaml"],
        "scenario must be one of",
    ),
    (
        "duplicate key",
        "controllers:\n  TSMC: !Tsmc {rho: [6, 6], rho: [1, 1]}\n",
        [],
        "key 'rho' appears twice in controllers.TSMC",
    ),
    ("malformed YAML", "duration: [1, 2\n", [], "not valid YAML"),
    ("empty file", "", [], "must hold a mapping of scenario keys"),
    ("unknown key", "durration: 3\n", [], "durration"),
    ("unknown tag", "plant: !WoodenPlant {}\n", [], "WoodenPlant"),
    ("unknown controller tag", "controllers: {P: !Pid {}}\n", [], "Pid"),
    (
        "bool gain",
        "controllers: {SMC: !Smc {K_r: [true, 6]}}\n",
        [],
        "K_r[0] must be a number, got K_r[0]=true",
    ),
    (
        "scalar for a pair",
        "controllers: {SMC: !Smc {K_r: 60}}\n",
        [],
        "controllers.SMC.K_r must be a list, got K_r=60",
    ),
    (
        "pair of 3",
        "controllers: {SMC: !Smc {K_r: [1, 2, 3]}}\n",
        [],
        "K_r must have 2 entries",
    ),
    (
        "negative gain",
        "controllers: {SMC: !Smc {K_r: [-1, 6]}}\n",
        [],
        "K_r must contain only positive gains",
    ),
    (
        "even alpha",
        "controllers: {TSMC: !Tsmc {alpha: 4}}\n",
        [],
        "alpha must be odd and smaller than beta",
    ),
    (
        "nan gain",
        "controllers: {TSMC: !Tsmc {rho: [.nan, 6]}}\n",
        [],
        "rho must contain only finite numbers",
    ),
    ("infinite duration", "duration: .inf\n", [], "duration must be a finite number"),
    ("negative duration", "duration: -1\n", [], "duration must be positive"),
    ("zero duration", "duration: 0\n", [], "duration must be positive"),
    (
        "run shorter than a sample",
        "duration: 1.0e-9\n",
        [],
        "duration must be at least the control_period",
    ),
    (
        "log period longer than the run",
        "log_period: 20\n",
        [],
        "must be at least the log_period",
    ),
    (
        "control period longer than the run",
        "control_period: 20\n",
        [],
        "must be at least the control_period",
    ),
    (
        "zero control period",
        "control_period: 0\n",
        [],
        "control_period must be positive",
    ),
    (
        "bool duration",
        "duration: true\n",
        [],
        "duration must be a number, got duration=true",
    ),
    (
        "string friction",
        "plant: !ContactPlant {friction: high}\n",
        [],
        "plant.friction must be a number",
    ),
    (
        "zero friction",
        "plant: !ContactPlant {friction: 0}\n",
        [],
        "plant.friction must be positive",
    ),
    (
        "bad contact approximation",
        "plant: !ContactPlant {multibody: {discrete_contact_approximation: x}}\n",
        [],
        "discrete_contact_approximation must be one of",
    ),
    (
        "negative time step",
        "plant: !ContactPlant {multibody: {time_step: -1.0}}\n",
        [],
        "time_step must be non-negative",
    ),
    (
        "zero mass scale",
        "robot: {mass_scale: 0}\n",
        [],
        "robot.mass_scale must be positive",
    ),
    (
        "negative drag",
        "robot: {viscous_friction: [-1, 0]}\n",
        [],
        "viscous_friction must be non-negative",
    ),
    (
        "no such URDF",
        "robot: {urdf: /no/such.urdf}\n",
        [],
        "robot.urdf must name an existing file",
    ),
    (
        "not a URDF",
        "robot: {urdf: /etc/hostname}\n",
        [],
        "robot.urdf must be a URDF Drake can parse",
    ),
    (
        "URDF without a wheel",
        "robot: {urdf: WHEELLESS}\n",
        [],
        "must have a link named 'wheel_left'",
    ),
    (
        "no such nominal URDF",
        "nominal: {urdf: /no/such.urdf}\n",
        [],
        "nominal.urdf must name an existing file",
    ),
    (
        "negative seed",
        "random_seed: -3\n",
        [],
        "random_seed must be an integer in [0, 2**32)",
    ),
    (
        "bool seed",
        "random_seed: true\n",
        [],
        "random_seed must be a number, got random_seed=true",
    ),
    (
        "no controllers",
        "controllers: {}\n",
        [],
        "controllers must name at least one controller",
    ),
    (
        "ablation repeats a name",
        "ablation: {SMC: !Smc {}}\n",
        [],
        "ablation must not repeat a controllers name",
    ),
    ("bad name", "name: my run\n", [], "name must be a non-empty word"),
    ("bad band", "tracking: {band: 0}\n", [], "tracking.band must be positive"),
    (
        "one waypoint",
        "trajectory: !WaypointTrajectory {waypoints: [[0, 0]]}\n",
        [],
        "waypoints",
    ),
    (
        "negative frequency",
        "disturbance: !SinusoidDisturbance {magnitude: [1, 1], frequency: -1}\n",
        [],
        "frequency must be non-negative",
    ),
    (
        "bad failure limit",
        "failure: {max_tilt: -0.1}\n",
        [],
        "failure.max_tilt must be positive",
    ),
    (
        "--duration inf",
        None,
        ["--duration", "inf"],
        "must be a finite number, got 'inf'",
    ),
    (
        "--duration nan",
        None,
        ["--duration", "nan"],
        "must be a finite number, got 'nan'",
    ),
    ("--duration 0", None, ["--duration", "0"], "must be positive, got '0'"),
    (
        "--duration 1e-9",
        None,
        ["--duration", "1e-9"],
        "duration must be at least the control_period",
    ),
    ("--out empty", None, ["--out", ""], "--out must name a directory"),
    (
        "--out a file",
        None,
        ["--out", "FILE"],
        "--out must name a directory, not an existing file",
    ),
    (
        "--out holds results",
        None,
        ["--out", "FULL"],
        "--out must be a new or empty directory",
    ),
    (
        "--out cannot be made",
        None,
        ["--out", "/proc/drake-wmr/out"],
        "--out must be in a directory that can be made",
    ),
    (
        "--controller twice",
        None,
        ["--controller", "SMC,smc"],
        "--controller must name each controller once",
    ),
    (
        "--controller unknown",
        None,
        ["--controller", "PID"],
        "controller must be one of SMC, TSMC, BEL-TSMC",
    ),
    (
        "--set unknown path",
        None,
        ["--set", "initial.qq=[0, 0, 0]"],
        "'initial.qq' is not one",
    ),
    ("--set without =", None, ["--set", "duration"], "have the form dotted.path=value"),
    ("--set wrong kind", None, ["--set", "duration=true"], "duration must be a number"),
    (
        "--set short pose",
        None,
        ["--set", "initial.q=[1, 2]"],
        "initial.q must have 3 entries",
    ),
    (
        "--set bad value",
        None,
        ["--set", "kinematic.k1=-1"],
        "kinematic.k1 must be positive",
    ),
    (
        "--set into a part without it",
        None,
        ["--set", "plant.friction=0.5"],
        "'plant' is a IdealPlant, which has no fields",
    ),
    ("--set unknown tag", None, ["--set", "plant=!WoodenPlant {}"], "WoodenPlant"),
    ("--jobs 0", None, ["--jobs", "0"], "--jobs must be at least 1"),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_clear_line_and_writes_nothing(tmp_path, capsys, case):
    _, text, extra, words = case
    urdf = tmp_path / "wheelless.urdf"
    with open(URDF, encoding="utf-8") as handle:
        urdf.write_text(handle.read().replace('"wheel_left"', '"wheel_lft"'))
    (tmp_path / "file").write_text("not a directory")
    full = tmp_path / "full"
    full.mkdir()
    (full / "old.txt").write_text("earlier results")
    out = tmp_path / "out"
    if text is None:
        scenario = "paper"
    else:
        path = tmp_path / "mine.yaml"
        path.write_text(text.replace("WHEELLESS", str(urdf)))
        scenario = str(path)
    if "--scenario-file" in extra:
        scenario, extra = extra[1], []
    replace = {"FILE": str(tmp_path / "file"), "FULL": str(full)}
    extra = [replace.get(arg, arg) for arg in extra]
    argv = ["run", scenario, "--no-replay", "--jobs", "1", "--duration", "0.05"]
    if "--out" not in extra:
        argv += ["--out", str(out)]
    argv += extra
    if "--duration" in extra:
        argv.remove("0.05")
        argv.remove("--duration")
    try:
        code = main(argv)
    except SystemExit as caught:  # argparse refuses the value itself
        code = caught.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, err
    assert len(err) == 1 or err[0].startswith("usage:"), err
    assert words in err[-1], err[-1]
    assert "Traceback" not in "\n".join(err)
    assert not out.exists()
    assert os.listdir(full) == ["old.txt"]
    assert [n for n in os.listdir(tmp_path) if n.startswith(".")] == []


def test_a_failure_inside_one_run_fails_that_run_not_the_study(tmp_path, capsys):
    # A chassis left with no mass shows only when the true model is applied,
    # inside the run: that run fails with the reason, the others finish.
    path = tmp_path / "light.yaml"
    path.write_text("robot: {mass_scale: 0.05}\nplant: !ContactPlant {}\n")
    out = tmp_path / "out"
    argv = ["run", str(path), "--duration", "0.05", "--out", str(out)]
    assert main([*argv, "--no-replay", "--jobs", "1"]) == 0
    printed = capsys.readouterr().out
    assert "FAILED at 0.00 s: the run raised ConfigError: robot.mass_scale" in printed
    assert (out / "metrics.json").is_file()


def test_read_only_output_parent_is_refused(tmp_path, capsys):
    if os.geteuid() == 0:
        pytest.skip("root writes anywhere: the /proc case covers this")
    parent = tmp_path / "ro"
    parent.mkdir()
    parent.chmod(stat.S_IRUSR | stat.S_IXUSR)
    argv = ["run", "paper", "--out", str(parent / "out"), "--duration", "0.05"]
    assert main(argv) == 2
    assert "--out must be in a writable directory" in capsys.readouterr().err
