"""The ``drake-wmr`` command.

    drake-wmr paper [--plant contact|ideal|both] [--scenario paper|field|all]
                    [--out DIR] [--duration S] [--no-replay] [--no-ablation]
                    [--jobs N]
    drake-wmr run SCENARIO.yaml [--controller smc tsmc bel_tsmc] [--plant ...]
    drake-wmr bench [--duration S]

Errors are one clear line on stderr and a non-zero exit code.
"""

import argparse
import os
import sys

from drake_wmr.systems.validation import ConfigError

PLANT_CHOICES = {
    "contact": ["contact"],
    "ideal": ["ideal"],
    "both": ["contact", "ideal"],
}
SCENARIO_CHOICES = {"paper": ["paper"], "field": ["field"], "all": ["paper", "field"]}


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "handler"):
        parser.print_help()
        return 2
    try:
        return args.handler(args)
    except (ConfigError, ValueError, FileNotFoundError) as error:
        print(f"drake-wmr: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("drake-wmr: interrupted", file=sys.stderr)
        return 130


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-wmr",
        description="BEL-TSMC, TSMC and SMC tracking of a two-wheeled mobile robot "
        "in Drake: the paper's study, your scenarios, benchmarks.",
    )
    commands = parser.add_subparsers(title="commands")

    paper = commands.add_parser(
        "paper",
        help="run the paper's study (SMC, TSMC, BEL-TSMC) on the built-in scenarios",
        description="Run the three controllers on the built-in scenarios and write "
        "results, metrics, figures, replays and report.md. Default: every "
        "scenario on both plants.",
    )
    paper.add_argument("--plant", choices=list(PLANT_CHOICES), default="both")
    paper.add_argument("--scenario", choices=list(SCENARIO_CHOICES), default="all")
    _common_options(paper, default_out="drake_wmr_study", ablation=True)
    paper.set_defaults(handler=_cmd_paper)

    run = commands.add_parser(
        "run",
        help="run a scenario of your own from a YAML file",
        description="Run the controllers of a scenario YAML file (keys missing from "
        "the file keep the paper's values).",
    )
    run.add_argument("scenario", help="path of a scenario YAML file, or paper / field")
    run.add_argument(
        "--controller",
        nargs="+",
        choices=["smc", "tsmc", "bel_tsmc"],
        help="controllers to run (default: the scenario's `compare` list)",
    )
    run.add_argument(
        "--plant",
        choices=list(PLANT_CHOICES) + ["scenario"],
        default="scenario",
        help="plant(s) to run on (default: the scenario's own)",
    )
    _common_options(run, default_out="drake_wmr_run", ablation=False)
    run.set_defaults(handler=_cmd_run)

    bench = commands.add_parser(
        "bench",
        help="measure real-time factors of the plants and the closed loops",
        description="Plant-only and closed-loop real-time factors for each controller "
        "on the contact and the ideal plant, measured in one run on this machine.",
    )
    bench.add_argument("--duration", type=_positive_float, default=5.0, help="seconds")
    bench.set_defaults(handler=_cmd_bench)
    return parser


def _common_options(parser, *, default_out, ablation):
    parser.add_argument("--out", default=default_out, help="output directory")
    parser.add_argument(
        "--duration", type=_positive_float, help="run length [s] (default: scenario's)"
    )
    parser.add_argument(
        "--no-replay", action="store_true", help="skip the Meshcat HTML replays"
    )
    parser.add_argument(
        "--ablation",
        action=argparse.BooleanOptionalAction,
        default=ablation,
        help="also run the ablation variants (TSMC with eq. 41, BEL-TSMC without "
        f"BEL, BEL-TSMC with sign switching); default: {'on' if ablation else 'off'}",
    )
    parser.add_argument(
        "--jobs",
        type=int,
        default=min(2, os.cpu_count() or 1),
        help="simulations in parallel processes (default: up to 2)",
    )


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text!r}")
    return value


def _cmd_paper(args) -> int:
    return _study(SCENARIO_CHOICES[args.scenario], PLANT_CHOICES[args.plant], args)


def _cmd_run(args) -> int:
    import dataclasses

    from drake_wmr.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    if args.controller:
        scenario = dataclasses.replace(scenario, compare=list(args.controller))
    plants = (
        [scenario.robot.plant]
        if args.plant == "scenario"
        else PLANT_CHOICES[args.plant]
    )
    return _study([scenario], plants, args)


def _study(scenarios, plants, args) -> int:
    from drake_wmr.study import CLAIM_TEXT, run_study, summary_table

    if args.jobs < 1:
        raise ValueError(f"--jobs must be at least 1, got --jobs={args.jobs}")
    study = run_study(
        scenarios,
        plants,
        args.out,
        duration=args.duration,
        replay=not args.no_replay,
        ablation=args.ablation,
        jobs=args.jobs,
        progress=lambda line: print(line, flush=True),
    )
    print()
    print(summary_table(study.runs))
    print()
    for group, verdicts in study.verdicts.items():
        print(f"{group}:")
        for claim, verdict in verdicts.items():
            mark = {True: "held", False: "did NOT hold", None: "not judged"}[
                verdict["held"]
            ]
            print(f"  {CLAIM_TEXT[claim]}: {mark} ({verdict['why']})")
    failed = [r for r in study.runs if r.status != "ok"]
    print()
    extra = f" (+{len(study.ablations)} ablation runs)" if study.ablations else ""
    print(
        f"{len(study.runs)} runs{extra}, {len(failed)} failed, in "
        f"{study.wall_time_s:.1f} s. Report: {study.report}"
    )
    return 0


def _cmd_bench(args) -> int:
    from drake_wmr.bench import run_bench

    run_bench(duration=args.duration, out=print)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
