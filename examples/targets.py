"""Robustness targets: SMC, TSMC and BEL-TSMC on the contact robot off the tuned case.

Each case is the ``field`` scenario (10 kg contact robot, 2 N m motors, the
bounded kinematic law, the traction-aware wheel limit) with one thing changed:
the paper's full initial offset or twice it, a μ = 0.5 floor, a payload that
makes the true mass 0.8x or 1.3x the nominal, a figure-eight or a waypoint
path, the sensors of ``field_sensed``, or the velocity from wheel encoders;
and (issue 21) 4096-count encoders read through the Kalman filter, floors
the controllers are told wrong with traction control on, and μ = 0.3 with
the feedback fitted to the traction and the reference governor.
It prints one Markdown table (status, settle time, peak wheel slip, RMS
error, torque TV per controller and case) and with ``--out`` writes it and a
CSV of every metric there (each written to a temporary file, then renamed).

    python examples/targets.py                 # the table in docs/study.md
    python examples/targets.py --case field --case mu05_full --duration 4
"""

import argparse
import dataclasses
import math
import os
import sys

from drake_wmr.results import atomic_write
from drake_wmr.runs import max_of, run_metrics
from drake_wmr.scenario import load_scenario, validated
from drake_wmr.simulation import simulate
from drake_wmr.systems.trajectories import FigureEightTrajectory, WaypointTrajectory

CONTROLLERS = ("SMC", "TSMC", "BEL-TSMC")
#: The paper's q(0) − q_r(0) = [1, 1, −π/12] from q_r(0) = [0, 0, π/4].
FULL = "initial.q=[1.0, 1.0, 0.5235987756]"
TWICE = "initial.q=[2.0, 2.0, 0.2617993878]"
#: The field scenario's offset (a quarter of the paper's) from a path's start.
FIELD_OFFSET = (0.25, 0.25, -math.pi / 48)


def on_path(trajectory):
    """``field`` on another path, starting at its start plus field's offset."""

    def make(extra=()):
        base = load_scenario("field", list(extra))
        q_r0, _, _ = trajectory.evaluate(0.0)
        q0 = [q_r0[i] + FIELD_OFFSET[i] for i in range(3)]
        initial = dataclasses.replace(base.initial, q=q0)
        return validated(
            dataclasses.replace(base, trajectory=trajectory, initial=initial)
        )

    return make


def on_field(*overrides, base="field"):
    """A built-in scenario with dotted-path overrides."""
    return lambda extra=(): load_scenario(base, [*overrides, *extra])


LOOP = WaypointTrajectory(
    waypoints=[[0.0, 0.0], [4.0, 0.5], [5.0, 3.0], [1.0, 3.5]], speed=1.5, closed=True
)
MU_05 = "plant.friction=0.5"
ENCODERS = "encoders.counts_per_revolution=16384"
ENCODERS_4096 = "encoders.counts_per_revolution=4096"
TRACTION = "traction_control.enabled=true"
#: A floor of mu = 0.3, and the controllers told so.
MU_03 = ("plant.friction=0.3", "torque_limit.friction=0.3")

#: name -> (what it is, a function making its scenario).
CASES = {
    "field": ("field as it ships (a quarter of the paper's offset)", on_field()),
    "full_offset": ("the paper's offset [1, 1, -pi/12]", on_field(FULL)),
    "twice_offset": ("twice the paper's offset", on_field(TWICE)),
    "mu05_full": ("mu = 0.5, the paper's offset", on_field(FULL, MU_05)),
    "mu05_twice": ("mu = 0.5, twice the offset", on_field(TWICE, MU_05)),
    "mass_0.8": ("true mass 0.8x nominal", on_field("robot.mass_scale=0.8")),
    "mass_1.3": ("true mass 1.3x nominal", on_field("robot.mass_scale=1.3")),
    "figure_eight": ("figure eight (size 2 m, 12 s)", on_path(FigureEightTrajectory())),
    "waypoints": ("closed waypoint loop at 1.5 m/s", on_path(LOOP)),
    "field_sensed": (
        "pose noise, 4096-count encoders and a biased gyro (Kalman), a 2 ms delay",
        on_field(base="field_sensed"),
    ),
    "encoders": ("V from 16384-count wheel encoders", on_field(ENCODERS)),
    # Issue 21: what a real robot senses, and floors it is not told.
    "encoders_4096": ("4096-count encoders, Kalman filter", on_field(ENCODERS_4096)),
    "encoders_4096_gyro": (
        "4096-count encoders, Kalman filter with a gyro",
        on_field(ENCODERS_4096, "gyro.enabled=true"),
    ),
    "sensed_no_gyro": (
        "field_sensed without its gyro (encoders alone, Kalman)",
        on_field("gyro.enabled=false", base="field_sensed"),
    ),
    "sensed_gaussian": (
        "field_sensed as it was before the estimator: Gaussian V noise of the "
        "encoders' size, no encoders, no gyro, no filter",
        on_field(
            "encoders.counts_per_revolution=0",
            "gyro.enabled=false",
            "sensor_noise.V=[0.016, 0.063]",
            base="field_sensed",
        ),
    ),
    "told_1_on_06": (
        "told mu = 1.0 on a 0.6 floor, traction control",
        on_field("plant.friction=0.6", "torque_limit.friction=1.0", TRACTION),
    ),
    "told_1_on_05": (
        "told mu = 1.0 on a 0.5 floor, traction control",
        on_field("plant.friction=0.5", "torque_limit.friction=1.0", TRACTION),
    ),
    "mu03_heavy_sensed": (
        "mu = 0.3, mass 1.3x, field_sensed's sensors, a feasible slow circle, "
        "feedback fitted to the traction",
        on_field(
            *MU_03,
            "robot.mass_scale=1.3",
            "trajectory.v=1.0",
            "trajectory.w=0.5",
            "torque_limit.switching_share=0.5",
            base="field_sensed",
        ),
    ),
    "mu03_governor": (
        "mu = 0.3 on field's circle, the reference governor and fitted feedback",
        on_field(
            *MU_03,
            "trajectory_governor.enabled=true",
            "trajectory_governor.margin=0.5",
            "torque_limit.switching_share=0.7",
        ),
    ),
}


def run_case(name, duration=None, controllers=CONTROLLERS, overrides=()):
    """One case's runs: a list of dicts (case, controller, status, metrics).

    Args:
        name: a key of :data:`CASES`.
        duration: run length [s] (None: the scenario's).
        controllers: the controller entries to run.
        overrides: ``dotted.path=value`` strings applied to every case after
            its own.
    """
    scenario = CASES[name][1](overrides)
    rows = []
    for controller in controllers:
        result = simulate(
            scenario, controller, duration=duration, raise_on_failure=False
        )
        entry = scenario.all_controllers()[controller]
        metrics = run_metrics(result, entry, scenario.tracking)
        rows.append(
            {
                "case": name,
                "controller": controller,
                "status": result.status,
                "reason": result.reason,
                "settle_s": metrics["settling_time_s"],
                "peak_slip_m_s": max_of(metrics["peak_slip_m_s"]),
                "rms_error_m": metrics["rms_error_m"],
                "final_error_m": metrics["final_error_m"],
                "torque_tv_Nm_s": max_of(metrics["tv_rate_Nm_per_s"]),
                "time_saturated_s": metrics["time_saturated_s"],
                "steady_at_limit": steady_share(result, metrics["steady_from_s"]),
                "time_slipping_s": metrics.get("time_slipping_s"),
                "governor_min_rate": (result.metadata.get("feasibility") or {}).get(
                    "min_rate"
                ),
            }
        )
    return rows


def steady_share(result, steady_from) -> float | None:
    """The share of the steady part's samples with the torque limit active."""
    if steady_from is None or not len(result.t):
        return None
    flags = result.signals["saturated"][result.t >= steady_from]
    return float(flags.mean()) if len(flags) else None


def _cell(value, pattern):
    return "–" if value is None else pattern.format(value)


def markdown(rows) -> str:
    """The targets table, one line per case and controller."""
    header = ("case", "controller", "status", "settle [s]", "peak slip [m/s]")
    header += ("RMS error [mm]", "TV [N m/s]", "at limit (steady)")
    lines = ["| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
    for row in rows:
        rms = row["rms_error_m"]
        lines.append(
            f"| {row['case']} | {row['controller']} | {row['status']} | "
            f"{_cell(row['settle_s'], '{:.2f}')} | "
            f"{_cell(row['peak_slip_m_s'], '{:.3f}')} | "
            f"{_cell(None if rms is None else 1e3 * rms, '{:.2f}')} | "
            f"{_cell(row['torque_tv_Nm_s'], '{:.1f}')} | "
            f"{_cell(row['steady_at_limit'], '{:.0%}')} |"
        )
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--case", action="append", choices=sorted(CASES), help="a case (repeatable)"
    )
    parser.add_argument("--duration", type=float, default=None, help="run length [s]")
    parser.add_argument("--out", default=None, help="directory for targets.md/.csv")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="an override applied to every case (repeatable)",
    )
    args = parser.parse_args(argv)
    rows = []
    for name in args.case or list(CASES):
        rows += run_case(name, duration=args.duration, overrides=args.set)
        print(f"{name}: done ({CASES[name][0]})", file=sys.stderr, flush=True)
    table = markdown(rows)
    print(table, end="")
    if args.out:
        import pandas as pd

        atomic_write(
            os.path.join(args.out, "targets.md"), lambda h: h.write(table), binary=False
        )
        atomic_write(
            os.path.join(args.out, "targets.csv"),
            lambda h: pd.DataFrame(rows).to_csv(h, index=False),
            binary=False,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
