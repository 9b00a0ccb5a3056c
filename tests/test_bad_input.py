"""Bad input through the command line: one clear line naming field, value and
rule, exit status 2, and nothing written (the table of the faults issue)."""

import os
import stat

import pytest
from pydrake.common import RandomGenerator
from pydrake.common.schema import Gaussian

from drake_wmr import study
from drake_wmr.cli import main
from drake_wmr.scenario import load_scenario
from drake_wmr.sweep_spec import sample_seed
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
        "'plant.friction' is not one; fields here: payload",
    ),
    (
        "--set into a part without fields",
        None,
        ["--set", "disturbance=!NoDisturbance {}", "--set", "disturbance.magnitude=1"],
        "'disturbance' is a NoDisturbance, which has no fields",
    ),
    ("--set unknown tag", None, ["--set", "plant=!WoodenPlant {}"], "WoodenPlant"),
    ("--jobs 0", None, ["--jobs", "0"], "--jobs must be at least 1"),
    # Values Drake or numpy would refuse mid-run (a raw abort, a TypeError,
    # an OverflowError), refused at load instead.
    (
        "start time after 0",
        "simulator: {start_time: 1.0}\n",
        [],
        "simulator.start_time must be 0",
    ),
    (
        "nan start time",
        "simulator: {start_time: .nan}\n",
        [],
        "simulator.start_time must be 0",
    ),
    (
        "--set negative start time",
        None,
        ["--set", "simulator.start_time=-2"],
        "simulator.start_time must be 0",
    ),
    (
        "unknown integrator",
        "simulator: {integration_scheme: bogus}\n",
        [],
        "simulator.integration_scheme must be one of bogacki_shampine3",
    ),
    (
        "sensor delay of a billion samples",
        "sensor_delay: 1000000000\n",
        [],
        "sensor_delay must be at most 1000 samples",
    ),
    (
        "sensor delay longer than the run",
        "duration: 0.05\nsensor_delay: 100\n",
        [],
        "sensor_delay must be shorter than the run (0.05 s; it is 0.1 s)",
    ),
    (
        "--duration 1e308",
        None,
        ["--duration", "1e308"],
        "control_period must give at most 100,000,000 samples per run "
        "(duration / control_period: inf for duration=1e+308 s)",
    ),
    (
        "--duration 1e308 with a log period",
        "log_period: 0.001\n",
        ["--duration", "1e308"],
        "log_period must keep the log of a run within 128.0 MiB: this run would "
        "log an unbounded amount",
    ),
    (
        "duration beyond a billion samples",
        "duration: 2.0e+6\nlog_period: 0.001\n",
        [],
        "log_period must keep the log of a run within 128.0 MiB: this run would "
        "log 610.9 GiB (2e+09 samples of duration=2e+06 s x 41 columns x 8 bytes)",
    ),
    (
        "subnormal log period",
        "log_period: 5.0e-324\n",
        [],
        "log_period must be at least 1e-06 s",
    ),
    (
        "subnormal control period",
        "control_period: 5.0e-324\n",
        [],
        "control_period must be at least 1e-06 s",
    ),
    (
        "check period under a sample",
        "failure: {check_period: 5.0e-324}\n",
        [],
        "failure.check_period must be at least the control_period",
    ),
    (
        "friction 1e300",
        "plant: !ContactPlant {friction: 1.0e+300}\n",
        [],
        "plant.friction must lie in [0.01, 10]",
    ),
    (
        "subnormal friction",
        "plant: !ContactPlant {friction: 5.0e-324}\n",
        [],
        "plant.friction must lie in [0.01, 10]",
    ),
    (
        "assumed friction 1e300",
        "torque_limit: {limit: 2.0, traction_margin: 0.8, friction: 1.0e+300}\n",
        [],
        "torque_limit.friction must lie in [0.01, 10]",
    ),
    (
        "disturbance 1e300",
        "disturbance: !StepDisturbance {magnitude: [1.0e+300, 0]}\n",
        [],
        "disturbance.magnitude must stay within ±10000 N and N m",
    ),
    (
        "--set sinusoid of 1e5 N m",
        None,
        ["--set", "disturbance=!SinusoidDisturbance {magnitude: [0, -1e5]}"],
        "(entry 1)",
    ),
    (
        "5000-character name",
        "name: " + "a" * 5000 + "\n",
        [],
        "name must be at most 64 characters long (it names files)",
    ),
    (
        "1000-character controller name",
        "controllers: {" + "T" * 1000 + ": !Tsmc {}}\n",
        [],
        "controllers must have names of letters, digits",
    ),
    ("NUL byte", "name: ab\0\n", [], "#x0000 at line 1, column 9 is not allowed"),
    (
        "5000-deep list",
        "duration: " + "[" * 5000 + "]" * 5000 + "\n",
        [],
        "line 1: values nest more than 50 deep",
    ),
    (
        "60-deep block mapping",
        "controllers:\n"
        + "".join("  " * i + f" k{i}:\n" for i in range(1, 60))
        + "  " * 60
        + " x: 1\n",
        [],
        "values nest more than 50 deep",
    ),
    # Values that run but say nothing true: refused at load.
    (
        "inertia scale 1e-300",
        "robot: {inertia_scale: 1.0e-300}\n",
        [],
        "robot.inertia_scale must lie in [0.1, 10]",
    ),
    (
        "mass scale 1e300",
        "robot: {mass_scale: 1.0e+300}\n",
        [],
        "robot.mass_scale must lie in [0.1, 10]",
    ),
    (
        "chassis left without mass",
        "robot: {mass_scale: 0.1}\nplant: !IdealPlant {}\n",
        [],
        "scenario.robot.mass_scale must leave the chassis a positive mass",
    ),
    (
        "centre of mass a metre ahead",
        "robot: {com_offset: 1.0}\n",
        [],
        "robot.inertia_scale must leave the chassis a physically valid inertia, "
        "with com_offset=1 m",
    ),
    (
        "motor gain 1e300",
        "robot: {motor_gain: [1.0e+300, 1]}\n",
        [],
        "robot.motor_gain must lie in [0, 10]",
    ),
    (
        "drag 1e300",
        "robot: {viscous_friction: [0, 1.0e+300]}\n",
        [],
        "robot.viscous_friction must lie in [0, 1000]",
    ),
    (
        "initial speed 1e300",
        "initial: {V: [1.0e+300, 0]}\n",
        [],
        "initial.V must have |v| within failure.max_speed (30 m/s)",
    ),
    (
        "initial spin beyond the wheels",
        "initial: {V: [0, 200]}\n",
        [],
        "initial.V must give wheel rim speeds |v ± R w| within "
        "failure.max_wheel_speed (30 m/s, R = 0.25 m); they reach 50 m/s",
    ),
    (
        "initial pose far from the reference",
        "initial: {q: [1.0e+300, 0, 0]}\n",
        [],
        "initial.q must lie within 1000 m of the reference's start (0, 0); it is "
        "1e+300 m away",
    ),
    (
        "initial heading 1e300",
        "initial: {q: [0, 0, 1.0e+300]}\n",
        [],
        "initial.q must have a heading |θ| <= 1000 rad",
    ),
    (
        "negative real-time rate",
        "simulator: {target_realtime_rate: -1}\n",
        [],
        "simulator.target_realtime_rate must be 0",
    ),
    (
        "chassis of negative mass",
        "robot: {urdf: NEGMASS}\n",
        [],
        "robot.urdf must give every <inertial> a finite mass > 0 [kg]",
    ),
    (
        "wheel of zero mass",
        "robot: {urdf: ZEROWHEEL}\n",
        [],
        "(link 'wheel_right', line",
    ),
    (
        "nominal chassis of nan mass",
        "nominal: {urdf: NANMASS}\n",
        [],
        "nominal.urdf must give every <inertial> a finite mass > 0 [kg]",
    ),
    (
        "chassis without inertial",
        "robot: {urdf: NOINERTIAL}\n",
        [],
        "robot.urdf must give link 'base_link' an <inertial>",
    ),
    (
        "invalid inertia",
        "robot: {urdf: BADINERTIA}\n",
        [],
        "robot.urdf must give every <inertial> a physically valid rotational inertia",
    ),
    (
        "mesh file:///etc/shadow",
        "robot: {urdf: SHADOWMESH}\n",
        [],
        "robot.urdf must keep its meshes inside its package directory",
    ),
    (
        "mesh package://drake_wmr/../..",
        "robot: {urdf: DOTSMESH}\n",
        [],
        "(mesh 'package://drake_wmr/../../../../etc/passwd', line",
    ),
    (
        "relative mesh out of the directory",
        "nominal: {urdf: RELMESH}\n",
        [],
        "nominal.urdf must keep its meshes inside its package directory",
    ),
    (
        "mesh through a symbolic link",
        "robot: {urdf: LINKMESH}\n",
        [],
        "must keep its meshes inside its package directory",
    ),
    (
        "another package's mesh",
        "robot: {urdf: OTHERPKG}\n",
        [],
        "must name meshes by package://drake_wmr/ or by a path in its package",
    ),
    (
        "an SDFormat file",
        "robot: {urdf: SDFFILE}\n",
        [],
        "robot.urdf must be a URDF Drake can parse (a file ending in .urdf)",
    ),
]

#: URDF variants of the shipped robot: placeholder -> (text replaced, by what).
_MESH = '<geometry><box size="0.50 0.40 0.08"/></geometry>'
URDF_VARIANTS = {
    "NEGMASS": ('<mass value="9.0"/>', '<mass value="-9.0"/>'),
    "NANMASS": ('<mass value="9.0"/>', '<mass value="nan"/>'),
    "ZEROWHEEL": ('<mass value="0.5"/>', '<mass value="0"/>'),
    "BADINERTIA": ('izz="4.9368"', 'izz="-4.9368"'),
    "SHADOWMESH": (_MESH, '<geometry><mesh filename="file:///etc/shadow"/></geometry>'),
    "DOTSMESH": (
        _MESH,
        '<geometry><mesh filename="package://drake_wmr/../../../../etc/passwd"/>'
        "</geometry>",
    ),
    "RELMESH": (_MESH, '<geometry><mesh filename="../outside.obj"/></geometry>'),
    "LINKMESH": (_MESH, '<geometry><mesh filename="link/outside.obj"/></geometry>'),
    "OTHERPKG": (
        _MESH,
        '<geometry><mesh filename="package://other/m.obj"/></geometry>',
    ),
}


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_clear_line_and_writes_nothing(tmp_path, capsys, case):
    _, text, extra, words = case
    urdf = tmp_path / "wheelless.urdf"
    with open(URDF, encoding="utf-8") as handle:
        shipped = handle.read()
    urdf.write_text(shipped.replace('"wheel_left"', '"wheel_lft"'))
    robots = tmp_path / "robots"
    robots.mkdir()
    (tmp_path / "outside.obj").write_text("v 0 0 0\n")
    (robots / "link").symlink_to(tmp_path)
    variants = {"WHEELLESS": str(urdf), "SDFFILE": str(robots / "robot.sdf")}
    (robots / "robot.sdf").write_text(shipped)
    for name, (old, new) in URDF_VARIANTS.items():
        assert old in shipped, name
        path = robots / f"{name.lower()}.urdf"
        path.write_text(shipped.replace(old, new, 1))
        variants[name] = str(path)
    start = shipped.index("<inertial>")
    end = shipped.index("</inertial>") + len("</inertial>")
    (robots / "noinertial.urdf").write_text(shipped[:start] + shipped[end:])
    variants["NOINERTIAL"] = str(robots / "noinertial.urdf")
    (tmp_path / "file").write_text("not a directory")
    full = tmp_path / "full"
    full.mkdir()
    (full / "old.txt").write_text("earlier results")
    out = tmp_path / "out"
    if text is None:
        scenario = "paper"
    else:
        path = tmp_path / "mine.yaml"
        for name, variant in variants.items():
            text = text.replace(f"{{urdf: {name}}}", f"{{urdf: {variant}}}")
        path.write_bytes(text.encode())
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
    assert len(err[-1]) < 600, err[-1]  # a value shown cut, not a whole file
    assert "Traceback" not in "\n".join(err)
    assert not out.exists()
    assert os.listdir(full) == ["old.txt"]
    assert [n for n in os.listdir(tmp_path) if n.startswith(".")] == []


def test_a_failure_inside_one_run_fails_that_run_not_the_study(
    tmp_path, capsys, monkeypatch
):
    # What no check at load can foresee (Drake refusing to go on inside one
    # run) fails that run with the reason; the others finish.
    real = study.simulate

    def simulate(scenario, controller, **kwargs):
        if controller == "TSMC":
            raise RuntimeError("the solver gave up")
        return real(scenario, controller, **kwargs)

    monkeypatch.setattr(study, "simulate", simulate)
    out = tmp_path / "out"
    argv = ["run", "field", "--duration", "0.05", "--out", str(out)]
    assert main([*argv, "--no-replay", "--jobs", "1"]) == 0
    printed = capsys.readouterr().out
    assert "FAILED at 0.00 s: the run raised RuntimeError: the solver gave up" in (
        printed
    )
    assert "BEL-TSMC: not_converged" in printed or "BEL-TSMC: ok" in printed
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


SPEC = """name: mc
base: field
set: [duration=0.05]
controllers: [TSMC]
parts:
  mc:
    monte_carlo:
      samples: 20
      parameters:
        PARAMETER
"""

#: (id, the Monte Carlo parameter, words of the one line).
SPEC_CASES = [
    (
        "uniform with min > max",
        "robot.mass_scale: !Uniform {min: 1.4, max: 0.8}",
        "sweep.parts.mc.monte_carlo.parameters.robot.mass_scale must have min <= "
        "max, got min=1.4, max=0.8",
    ),
    (
        "negative stddev",
        "robot.mass_scale: !Gaussian {mean: 1.0, stddev: -0.1}",
        "parameters.robot.mass_scale.stddev must be >= 0, got "
        "parameters.robot.mass_scale.stddev=-0.1",
    ),
    (
        "nan mean",
        "robot.mass_scale: !Gaussian {mean: .nan, stddev: 0.1}",
        "parameters.robot.mass_scale.mean must contain only finite numbers",
    ),
    (
        "vector with min > max",
        "initial.V: !UniformVector {min: [0, 1], max: [1, 0.5]}",
        "parameters.initial.V must have min <= max, got min=[0.0, 1.0], "
        "max=[1.0, 0.5] (entry 1)",
    ),
    (
        "vector ends of two lengths",
        "initial.V: !UniformVector {min: [0, 0, 0], max: [1, 0.5]}",
        "parameters.initial.V.max must have as many entries as min (3)",
    ),
    (
        "a choice of nothing",
        "plant.friction: !UniformDiscrete {values: []}",
        "parameters.plant.friction.values must hold at least one value",
    ),
    (
        "a range beyond its field",
        "plant.friction: !Uniform {min: 0.005, max: 1.0}",
        "sweep.parts.mc.monte_carlo.parameters.plant.friction: "
        "scenario.plant.friction must lie in [0.01, 10]",
    ),
    (
        "a choice beyond its field",
        "robot.mass_scale: !UniformDiscrete {values: [1.0, 20.0]}",
        "parameters.robot.mass_scale: scenario.robot.mass_scale must lie in [0.1, 10]",
    ),
]


@pytest.mark.parametrize("case", SPEC_CASES, ids=[c[0] for c in SPEC_CASES])
def test_bad_monte_carlo_is_one_clear_line_and_starts_nothing(tmp_path, capsys, case):
    _, parameter, words = case
    spec = tmp_path / "mc.yaml"
    spec.write_text(SPEC.replace("PARAMETER", parameter))
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert words in err[0], err[0]
    assert not out.exists()


def test_a_draw_out_of_its_field_names_its_part_and_sample(tmp_path, capsys):
    # A Gaussian has no bound: the first sample whose draw leaves μ's range
    # [0.01, 10] is named, with its value, before any run starts.
    spec = tmp_path / "mc.yaml"
    parameter = "plant.friction: !Gaussian {mean: 0.05, stddev: 0.05}"
    spec.write_text(SPEC.replace("PARAMETER", parameter))
    seed = load_scenario("field").random_seed
    draws = [
        Gaussian(mean=0.05, stddev=0.05).Sample(
            RandomGenerator(sample_seed(seed, "mc", k))
        )
        for k in range(20)
    ]
    first = next(k for k, mu in enumerate(draws) if mu < 0.01)
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert f"sweep.parts.mc.monte_carlo sample {first}: " in err[0], err[0]
    assert f"got friction={draws[first]!r}" in err[0], err[0]
    assert not out.exists()


@pytest.mark.parametrize(
    "contents",
    [
        b"root:$6$Zq9sEcReT$h4sh:19000:0:99999:7:::\ndaemon:*:19000:0:99999:7:::\n",
        b"root:x:0:0:Zq9sEcReT:/root:/bin/bash\nbin:x:2:2:bin:/bin:/sbin/nologin\n",
        b"Zq9sEcReT\n",
        b"- Zq9sEcReT\n- more\n",
        b"api_key: Zq9sEcReT\n",
        b"[Zq9sEcReT, {a: b}]\n",
        b"\x7fELF\x02\x01Zq9sEcReT\x00\x00",
        b"Zq9sEcReT \x00\n",
    ],
    ids=["shadow", "passwd", "token", "list", "key", "flow", "binary", "nul"],
)
def test_a_file_that_is_not_a_scenario_is_named_not_shown(tmp_path, capsys, contents):
    path = tmp_path / "secret"
    path.write_bytes(contents)
    assert main(["show", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert str(path) in err[0]
    said = err[0].replace(str(path), "")
    assert "Zq9sEcReT" not in said, said
    assert "root" not in said, said
