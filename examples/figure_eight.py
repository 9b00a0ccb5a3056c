"""Track a figure-eight (lemniscate) with each controller on either plant.

    python examples/figure_eight.py [--plant ideal|contact] [--duration S]
        [--out DIR] [--no-replay]

Uses the ``field`` scenario's feasible gains and limits with the reference
replaced by a figure-eight of 2 m half-width and a 16 s period.
"""

import argparse
import dataclasses

from drake_wmr.report import summary_table
from drake_wmr.scenario import load_scenario
from drake_wmr.study import run_study
from drake_wmr.systems.trajectories import FigureEightTrajectory


def figure_eight_scenario(plant: str = "contact"):
    """The field scenario, on a figure-eight starting near its centre."""
    base = load_scenario("field").with_plant(plant)
    trajectory = FigureEightTrajectory(size=2.0, period=16.0)
    q_r0, V_r0, _ = trajectory.evaluate(0.0)
    initial = dataclasses.replace(
        base.initial, q=[q_r0[0] - 0.1, q_r0[1] + 0.1, q_r0[2]], V=[0.0, 0.0]
    )
    return dataclasses.replace(
        base, name="figure_eight", trajectory=trajectory, initial=initial
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plant", choices=["ideal", "contact"], default="contact")
    parser.add_argument("--duration", type=float, default=16.0)
    parser.add_argument("--out", default="figure_eight")
    parser.add_argument("--no-replay", action="store_true")
    args = parser.parse_args(argv)
    study = run_study(
        [figure_eight_scenario(args.plant)],
        [args.plant],
        args.out,
        duration=args.duration,
        replay=not args.no_replay,
        ablation=False,
    )
    print(summary_table(study.runs))
    print(f"report: {study.report}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
