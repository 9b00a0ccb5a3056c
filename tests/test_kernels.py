"""The kernels: one source, compiled and interpreted giving the same doubles."""

import os
import subprocess
import sys
from pathlib import Path

import kernel_cases
import numpy as np
import pytest

from drake_wmr.systems import kernels
from drake_wmr.systems.trajectories import WaypointTrajectory

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def both_forms(tmp_path_factory):
    """``(in-process outputs, interpreted outputs)`` of every kernel case."""
    out = tmp_path_factory.mktemp("kernels") / "interpreted.npz"
    done = subprocess.run(
        [sys.executable, str(HERE / "kernel_cases.py"), str(out)],
        env={**os.environ, "DRAKE_WMR_FUSED_STEP": "python"},
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    with np.load(out) as interpreted:
        return kernel_cases.evaluate(), {k: interpreted[k] for k in interpreted.files}


def test_every_kernel_gives_the_same_doubles_in_both_forms(both_forms):
    here, interpreted = both_forms
    assert set(here) == set(interpreted)
    differing = [
        case
        for case in here
        if here[case].shape != interpreted[case].shape
        or not np.array_equal(
            here[case].view(np.uint64), interpreted[case].view(np.uint64)
        )
    ]
    assert differing == []
    # Every controller configuration and every other law took part.
    assert len([c for c in here if c.startswith("bel/")]) == 2**6
    assert len([c for c in here if c.startswith("tsmc/")]) == 2**5 + 2  # + mo input


def test_the_cases_reach_every_branch(both_forms):
    here, _ = both_forms
    # The torque map: inside and beyond the limit, in both modes.
    for mode in ("scale", "clip"):
        saturated = here[f"torque_map/1.5/{mode}"][:, 4]
        assert 0 < saturated.sum() < len(saturated)
    assert not here["torque_map/None/scale"][:, 4].any()
    # Per-wheel limits: inside and beyond them.
    for mode in ("scale", "clip"):
        saturated = here[f"torque_map_limited/{mode}"][:, 4]
        assert 0 < saturated.sum() < len(saturated)
    # Traction control: wheels slipping and rolling; cut, held and recovering.
    traction = here["traction"]
    assert 0 < traction[:, 2].sum() < len(traction)
    k_R, hold_R = traction[:, 0], traction[:, 6]
    assert np.any(k_R == 0.3) and np.any(k_R == 1.0)  # at the floor, recovered
    assert np.any((traction[:, 2] == 0) & (hold_R > 0))  # holding
    # The bounded law: its clips act on some samples and not on others.
    v_d = here["kinematic/True/True"][:, 3]
    assert 0 < np.sum(np.abs(v_d) == 3.0) < len(v_d)
    # The capped singular term is at its cap somewhere.
    assert np.any(np.abs(here["terminal_term"]) == 1.0)
    # The encoders: counts that moved and counts that did not.
    moved = here["sensors"][:, 0] != 0.0
    assert 0 < moved.sum() < len(moved)
    # The open spline before its start, along it and after its end (straight:
    # w = 0 exactly); the closed ones over laps before and after the first.
    duration = WaypointTrajectory([[0, 0], [2, 1], [4, 0], [6, 1.5]], 1.3).duration
    t, v, w = here["reference/spline_open"][:, [0, 4, 5]].T
    # The natural spline's ends (t = 0 and its duration) have no curvature.
    straight = (t <= 0.0) | (t >= duration)
    assert (t < 0.0).any() and (t > duration).any() and (~straight).any()
    assert np.all((w == 0.0) == straight)
    assert np.all(v[(t < 0.0) | (t > duration)] == 1.3)
    for name in ("spline_closed", "spline_clockwise"):
        t = here[f"reference/{name}"][:, 0]
        laps = np.unique(np.floor(t / t[1]))  # t[1] is one lap
        assert laps.min() <= -2 and laps.max() >= 2
    # The line: cruising from t = 0, and resting, ramping and cruising.
    v_dot = here["reference/line_ramp"][:, 6]
    assert {0.0, 0.7} == set(v_dot)
    v = here["reference/line_ramp"][:, 4]
    assert {0.0, 2.0} < set(v)
    # The governor: slows the figure eight (ṡ < 1, recovering to 1 somewhere
    # after its lowest), never the circle (its own samples).
    rate = here["governor/figure_eight"][:, 9]
    assert rate.min() < 0.9 and (rate == 1.0).any()
    assert np.all(here["governor/circle"][:, 9] == 1.0)
    ratio = here["governor/demand/1.7"][:, 8]
    assert (ratio > 1.0).any() and (ratio < 1.0).any()
    # The true f over a period: zero before the first stored sample only.
    stepped = here["uncertainty"][:, 2:4]
    first = np.all(stepped == 0.0, axis=1)
    assert 0 < first.sum() < len(first)
    # The step and the sinusoid: off before their start, on after.
    for name in ("step", "sinusoid"):
        t, F = here[f"disturbance/{name}"][:, :2].T
        assert np.all((F == 0.0) == (t < 1.0)) and (t < 1.0).any()


def test_the_form_loaded_is_reported():
    form, reason = kernels.implementation()
    assert form in kernels.IMPLEMENTATIONS
    assert (reason == "") == (form == "compiled")


def test_a_forced_interpreted_form_says_why():
    done = subprocess.run(
        [sys.executable, "-c",
         "from drake_wmr.systems import kernels; print(kernels.implementation())"],
        env={**os.environ, "DRAKE_WMR_FUSED_STEP": "python"},
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert done.stdout.strip() == "('python', 'DRAKE_WMR_FUSED_STEP=python')"
