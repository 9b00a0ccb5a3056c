"""The fused loop (one callback per sample) against the modular diagram and physics."""

import dataclasses
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_wmr.controllers.tsmc import Tsmc
from drake_wmr.fast_loop import add_fused_loop, build_fused_diagram
from drake_wmr.results import SIGNALS
from drake_wmr.scenario import BUILT_IN, apply_overrides, load_scenario
from drake_wmr.simulation import add_tracking_loop, check_times, simulate
from drake_wmr.systems import kernels
from drake_wmr.systems.disturbances import StepDisturbance
from drake_wmr.systems.fused_loop import LOGGED
from drake_wmr.systems.ideal_plant import IdealDynamics, rk3_step
from drake_wmr.systems.sliding_mode import TerminalSlidingModeController
from drake_wmr.systems.trajectories import (
    FigureEightTrajectory,
    LineTrajectory,
    WaypointTrajectory,
)
from drake_wmr.systems.trajectory_ellipse import EllipseTrajectory
from drake_wmr.systems.validation import ConfigError

CASES = [
    (scenario, plant, controller)
    for scenario in BUILT_IN
    for plant in ("contact", "ideal")
    for controller in load_scenario(scenario).all_controllers()
]


@pytest.mark.parametrize("scenario, plant, controller", CASES)
def test_fused_and_modular_give_equal_runs(scenario, plant, controller):
    sc = load_scenario(scenario).with_plant(plant)
    modular = simulate(
        sc, controller, duration=1.0, raise_on_failure=False, structure="modular"
    )
    fused = simulate(sc, controller, duration=1.0, raise_on_failure=False)
    assert fused.metadata["structure"] == "fused"
    assert modular.metadata["structure"] == "modular"
    assert (fused.status, fused.failure_time, fused.failure) == (
        modular.status,
        modular.failure_time,
        modular.failure,
    )
    assert np.array_equal(fused.t, modular.t)
    for name in SIGNALS:
        a = np.asarray(modular.signals[name])
        b = np.asarray(fused.signals[name])
        if plant == "contact":
            # The same arithmetic in the same order on the same plant steps.
            assert np.array_equal(a, b), name
        else:
            # Fixed RK3 steps against Drake's error-controlled RK3 (which
            # takes the same full steps here): round-off, amplified by the
            # switching gains.
            scale = 1.0 + float(np.max(np.abs(a))) if a.size else 1.0
            assert np.max(np.abs(a - b), initial=0.0) <= 1e-6 * scale, name
    if plant == "ideal":
        error = np.max(np.abs(modular.signals["q"] - fused.signals["q"]), initial=0.0)
        assert error < 1e-7


#: Runs every case in a fresh interpreter that loads the kernels' ``.py``
#: sources (``DRAKE_WMR_FUSED_STEP=python`` is read once, at import) and saves
#: the runs' arrays.
_INTERPRETED = """
import sys
import numpy as np
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate

out, cases = sys.argv[1], sys.argv[2:]
arrays = {}
for case in cases:
    scenario, plant, controller, *overrides = case.split("|")
    sc = load_scenario(scenario, overrides).with_plant(plant)
    r = simulate(sc, controller, duration=1.0, raise_on_failure=False)
    arrays[case + "|fused_step"] = np.array(r.metadata["fused_step"])
    arrays[case + "|status"] = np.array(repr((r.status, r.failure_time, r.failure)))
    arrays[case + "|t"] = r.t
    for name, value in r.signals.items():
        arrays[case + "|" + name] = value
np.savez(out, **arrays)
"""


def _case(scenario, plant, controller, overrides=()):
    return "|".join([scenario, plant, controller, *overrides])


@pytest.fixture(scope="module")
def interpreted(tmp_path_factory):
    """Every case's arrays from the interpreted kernels (one subprocess)."""
    cases = [_case(*c) for c in CASES]
    cases += [_case("field", "contact", c, FAR) for c in ("SMC", "TSMC", "BEL-TSMC")]
    out = tmp_path_factory.mktemp("interpreted") / "runs.npz"
    env = {**os.environ, "DRAKE_WMR_FUSED_STEP": "python"}
    done = subprocess.run(
        [sys.executable, "-c", _INTERPRETED, str(out), *cases],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    with np.load(out) as runs:
        return {name: runs[name] for name in runs.files}


def _assert_equal_to_interpreted(run, interpreted, case):
    assert str(interpreted[case + "|fused_step"]) == "python"
    assert str(interpreted[case + "|status"]) == repr(
        (run.status, run.failure_time, run.failure)
    )
    assert np.array_equal(interpreted[case + "|t"], run.t)
    for name in SIGNALS:
        assert np.array_equal(interpreted[case + "|" + name], run.signals[name]), name


@pytest.mark.parametrize("scenario, plant, controller", CASES)
def test_the_compiled_kernels_give_the_interpreted_kernels_doubles(
    scenario, plant, controller, interpreted
):
    sc = load_scenario(scenario).with_plant(plant)
    compiled = simulate(sc, controller, duration=1.0, raise_on_failure=False)
    # Every built-in entry runs the kernels (compiled where they are built).
    assert compiled.metadata["fused_step"] == kernels.implementation()[0]
    _assert_equal_to_interpreted(
        compiled, interpreted, _case(scenario, plant, controller)
    )


#: The shapes the built-in scenarios (circles) do not run, each with a step.
OTHER_SHAPES = {
    "figure_eight": FigureEightTrajectory(size=1.0, period=8.0),
    "line_ramp": LineTrajectory(speed=1.0, acceleration=2.0),
    "open_waypoints": WaypointTrajectory(
        waypoints=[[0, 0], [1, 0.5], [2, 0], [3, 0.5]], speed=1.5
    ),
    "closed_waypoints": WaypointTrajectory(
        waypoints=[[0, 0], [1, 0], [1.2, 1], [0, 1]], speed=1.5, closed=True
    ),
    "ellipse": EllipseTrajectory(semi_axes=[1.0, 0.6], period=4.0),
}


class _InPython:
    """A shape and profile of the user's: a built-in one's methods, in Python."""

    def __init__(self, config):
        self.config = config

    def evaluate(self, t):
        return self.config.evaluate(t)

    def force(self, t):
        return self.config.force(t)


@pytest.mark.parametrize("shape", sorted(OTHER_SHAPES))
def test_every_shape_runs_equal_modular_fused_and_through_python(shape):
    sc = dataclasses.replace(
        load_scenario("field"),
        trajectory=OTHER_SHAPES[shape],
        disturbance=StepDisturbance([2.0, 0.5], 0.2),
    )
    runs = [
        simulate(sc, "TSMC", duration=0.5, structure="modular"),
        simulate(sc, "TSMC", duration=0.5),
        simulate(
            dataclasses.replace(
                sc,
                trajectory=_InPython(sc.trajectory),
                disturbance=_InPython(sc.disturbance),
            ),
            "TSMC",
            duration=0.5,
        ),
    ]
    # Python's shape and profile run through the kernels' Python wrappers.
    assert runs[2].metadata["fused_step"] == runs[1].metadata["fused_step"]
    for name in SIGNALS:
        assert np.array_equal(runs[0].signals[name], runs[1].signals[name]), name
        assert np.array_equal(runs[1].signals[name], runs[2].signals[name]), name


#: Far from the reference the bounded law's square-root branch and speed clip act.
FAR = ["initial.q=[2.0, 2.0, 0.2617993878]"]


@pytest.mark.parametrize("controller", ["SMC", "TSMC", "BEL-TSMC"])
def test_the_bounded_law_far_off_is_equal_in_every_structure_and_step(
    controller, interpreted
):
    sc = load_scenario("field", FAR)
    runs = {}
    runs["compiled"] = simulate(sc, controller, duration=1.0, raise_on_failure=False)
    runs["modular"] = simulate(
        sc, controller, duration=1.0, raise_on_failure=False, structure="modular"
    )
    _assert_equal_to_interpreted(
        runs["compiled"], interpreted, _case("field", "contact", controller, FAR)
    )
    V_d = runs["compiled"].signals["V_d"]
    gains = sc.kinematic_gains()
    assert np.any(np.abs(V_d[:, 0]) == gains.max_speed)  # the speed clip acted
    # and the along-track term ran on its square-root branch (|e1| > a/k1²).
    e1 = runs["compiled"].signals["pose_error"][:, 0]
    assert np.any(np.abs(e1) * gains.k1**2 > gains.max_acceleration)
    for other in ("modular",):
        for name in SIGNALS:
            assert np.array_equal(
                runs["compiled"].signals[name], runs[other].signals[name]
            ), (other, name)


@pytest.mark.skipif(
    os.environ.get("DRAKE_WMR_REQUIRE_COMPILED") != "1",
    reason="set DRAKE_WMR_REQUIRE_COMPILED=1 (CI does) to require the build",
)
def test_the_kernels_are_compiled():
    assert kernels.implementation() == ("compiled", "")


def test_a_kernel_the_compiled_step_does_not_know_runs_in_python():
    sc = load_scenario("field")

    @dataclasses.dataclass
    class Wrapped(Tsmc):
        def build(self, M0, *, control_period):
            return _Counted(super().build(M0, control_period=control_period), [])

    sc = dataclasses.replace(
        sc, controllers={"wrapped": Wrapped(**_fields(sc.controllers["TSMC"]))}
    )
    result = simulate(sc, "wrapped", duration=0.05)
    # The counting wrapper's kernel is Python: run through PythonKernel.
    assert result.metadata["fused_step"] == "python"
    assert "is Python" in result.metadata["fused_step_reason"]


@pytest.mark.parametrize("scenario", ["paper", "field"])
def test_the_fixed_rk3_step_is_as_accurate_as_a_tight_continuous_integration(
    scenario,
):
    sc = load_scenario(scenario).with_plant("ideal")
    tight = apply_overrides(sc, ["simulator.accuracy=1e-10"])
    fused = simulate(sc, "TSMC", duration=2.0)
    reference = simulate(tight, "TSMC", duration=2.0, structure="modular")
    assert fused.status == reference.status == "ok"
    # Measured 1.7e-8 m (paper) and 2.7e-10 m (field) over 2 s.
    assert np.max(np.abs(fused.signals["q"] - reference.signals["q"])) < 1e-7


def test_rk3_step_integrates_a_cubic_motion_exactly():
    # θ = 0, w = 0, no drag, no offset, constant torques and F_d = a + b t:
    # v' = (F - a - b t) / m, so v is quadratic and x cubic, which a third
    # order Runge-Kutta rule integrates without error.
    m, r = 12.0, 0.05
    model = IdealDynamics(m=m, I=0.5, md=0.0, bv=0.0, bw=0.0, r=r, R=0.25)
    tau = (0.3, 0.3)
    F = 0.6 / r
    a, b = 1.5, -4.0

    def force(t):
        return a + b * t, 0.0

    h, v0 = 0.01, 0.4
    x = [0.0, 0.0, 0.0, v0, 0.0]
    t = 0.0
    for _ in range(50):
        x = rk3_step(x, t, h, tau, force, model)
        t += h
    expected_v = v0 + ((F - a) * t - b * t * t / 2) / m
    expected_x = v0 * t + ((F - a) * t * t / 2 - b * t**3 / 6) / m
    assert x[3] == pytest.approx(expected_v, abs=1e-12)
    assert x[0] == pytest.approx(expected_x, abs=1e-12)
    assert x[1] == x[2] == x[4] == 0.0


def test_rk3_step_converges_at_third_order():
    # Turning with drag and an offset centre of mass: no closed form, so the
    # global error against a 64x finer run must fall 8x per halving of h.
    model = IdealDynamics(m=12.0, I=0.6, md=0.24, bv=0.5, bw=0.1, r=0.05, R=0.25)

    def force(t):
        return 2.0 * math.sin(3.0 * t), 0.5 * math.cos(3.0 * t)

    def run(h, duration=1.0):
        x = [0.0, 0.0, 0.3, 0.5, 0.8]
        for k in range(round(duration / h)):
            x = rk3_step(x, k * h, h, (0.4, 0.1), force, model)
        return np.array(x)

    reference = run(0.04 / 64)
    errors = [np.max(np.abs(run(h) - reference)) for h in (0.04, 0.02, 0.01)]
    for coarse, fine in zip(errors, errors[1:], strict=False):
        assert 6.0 < coarse / fine < 10.0


def test_one_step_evaluation_per_sample():
    calls = []

    @dataclasses.dataclass
    class CountingTsmc(Tsmc):
        def build(self, M0, *, control_period):
            system = super().build(M0, control_period=control_period)
            return _Counted(system, calls)

    sc = load_scenario("field")
    sc = dataclasses.replace(
        sc, controllers={"counted": CountingTsmc(**_fields(sc.controllers["TSMC"]))}
    )
    result = simulate(sc, "counted", duration=0.25)
    assert result.metadata["structure"] == "fused"
    # One evaluation of the whole controller at each sample instant, the
    # first at t = 0 and the last at t = 0.25 (the logged ends): Drake's cache
    # serves the plant, the hold and the logger from it.
    assert len(result.t) == 251
    assert len(calls) == len(result.t)


class _Counted:
    """A TSMC whose kernel counts its samples: a Python kernel around the
    wrapped one's (``size``, ``initial_state()``, ``step``)."""

    def __init__(self, system, calls):
        self._system = system
        self._calls = calls

    def kernel(self):
        kernel = self._system.kernel()
        calls = self._calls

        class Counting:
            size = kernel.size

            def initial_state(self):
                return kernel.initial_state()

            def step(self, *args):
                calls.append(args)
                return kernel.step(*args)

        return Counting()


def _fields(entry):
    return {f.name: getattr(entry, f.name) for f in dataclasses.fields(entry)}


def test_named_ports_read_the_logged_signals():
    sc = load_scenario("field")
    diagram, loop, log = build_fused_diagram(sc, "BEL-TSMC")
    log.reserve(0.3)
    context = diagram.CreateDefaultContext()
    loop.set_initial_state(context)
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(0.3)
    _, logged = log.read(context)
    for name, width in LOGGED:
        port = diagram.GetOutputPort(name)
        assert port.size() == width
        assert np.array_equal(port.Eval(context), logged[name][-1]), name


def test_two_fused_loops_in_one_diagram_run_as_they_run_alone():
    sc = load_scenario("field")
    builder = DiagramBuilder()
    loops = {
        name: add_fused_loop(builder, sc, controller, name=name)
        for name, controller in (("left", "SMC"), ("right", "TSMC"))
    }
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    for loop in loops.values():
        loop.set_initial_state(context)
    Simulator(diagram, context).AdvanceTo(0.2)
    for name, controller in (("left", "SMC"), ("right", "TSMC")):
        alone = simulate(sc, controller, duration=0.2)
        port = loops[name].signals["q"]
        q = port.Eval(port.get_system().GetMyContextFromRoot(context))
        assert np.array_equal(q, alone.signals["q"][-1]), name


@pytest.mark.parametrize("plant", ["contact", "ideal"])
def test_both_loops_give_the_same_robot_on_either_plant(plant):
    """add_fused_loop and add_tracking_loop return robots with the same
    outputs, which read the same state after the same run (bit-equal on the
    contact plant, to round-off on the ideal one); simulate() agrees."""
    sc = load_scenario("field").with_plant(plant)
    values = {}
    for add in (add_fused_loop, add_tracking_loop):
        builder = DiagramBuilder()
        loop = add(builder, sc, "TSMC", name="wmr")
        assert set(loop.robot.output_ports()) == {
            "q", "V", "wheel_slip", "chassis_height", "chassis_tilt"
        }  # fmt: skip
        assert all(port is not None for port in loop.robot.output_ports().values())
        diagram = builder.Build()
        context = diagram.CreateDefaultContext()
        loop.set_initial_state(context)
        Simulator(diagram, context).AdvanceTo(0.2)
        values[add.__name__] = {
            s: loop.robot.eval(s, context) for s in loop.robot.output_ports()
        }
    alone = simulate(sc, "TSMC", duration=0.2)
    for signal, fused in values["add_fused_loop"].items():
        modular = values["add_tracking_loop"][signal]
        last = np.atleast_1d(alone.signals[signal][-1])
        if plant == "contact":
            assert np.array_equal(fused, modular), signal
            assert np.array_equal(fused, last), signal
        else:
            np.testing.assert_allclose(fused, modular, rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(fused, last, rtol=1e-9, atol=1e-12)
    with pytest.raises(ConfigError, match="signal must be one of q, V"):
        loop.robot.eval("tau_bar", context)


def test_check_times_sit_on_the_sample_grid():
    assert check_times(0.35, 0.1, h=1e-3) == [100 * 1e-3, 200 * 1e-3, 300 * 1e-3, 0.35]
    assert check_times(0.2, 0.1, h=1e-3) == [100 * 1e-3, 0.2]
    # Not a whole number of samples: the check period itself.
    assert check_times(0.25, 0.1, h=0.003) == [0.1, 0.2, 0.25]


def test_structure_is_checked():
    with pytest.raises(ValueError, match="structure"):
        simulate(load_scenario("field"), "TSMC", duration=0.01, structure="fast")


def test_an_entry_without_a_kernel_runs_modular():
    @dataclasses.dataclass
    class NoKernel(Tsmc):
        def build(self, M0, *, control_period):
            return _WithoutKernel(M0, self, control_period=control_period)

    sc = load_scenario("field")
    sc = dataclasses.replace(
        sc, controllers={"plain": NoKernel(**_fields(sc.controllers["TSMC"]))}
    )
    result = simulate(sc, "plain", duration=0.05)
    assert result.metadata["structure"] == "modular"
    with pytest.raises(ValueError, match="structure.*no kernel"):
        simulate(sc, "plain", duration=0.05, structure="fused")


class _WithoutKernel(TerminalSlidingModeController):
    kernel = None


@pytest.mark.parametrize("structure", [None, "fused", "modular"])
def test_a_run_builds_its_controller_once(structure):
    builds = []

    @dataclasses.dataclass
    class CountedBuilds(Tsmc):
        def build(self, M0, *, control_period):
            builds.append(control_period)
            return super().build(M0, control_period=control_period)

    sc = load_scenario("field")
    sc = dataclasses.replace(
        sc, controllers={"counted": CountedBuilds(**_fields(sc.controllers["TSMC"]))}
    )
    result = simulate(sc, "counted", duration=0.01, structure=structure)
    assert result.metadata["structure"] == (structure or "fused")
    assert len(builds) == 1
