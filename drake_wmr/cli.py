"""The ``drake-wmr`` command.

    drake-wmr paper [--plant contact|ideal|both] [--scenario study|all|NAME]
                    [--out DIR] [--duration S] [--no-replay] [--no-ablation]
                    [--jobs N]
    drake-wmr run SCENARIO.yaml [--controller NAME ...] [--plant ...]
    drake-wmr show SCENARIO [--plant ...]
    drake-wmr sweep SPEC [--out DIR] [--scheduler ADDRESS] [--workers N]
                    [--limit N] [--format parquet|csv] [--no-report]
    drake-wmr tune SPEC [--controller NAME] [--budget N] [--out DIR]
                   [--workers N] [--scheduler ADDRESS] [--seed S]
    drake-wmr bench [--duration S] [--repetitions N] [--plant contact|ideal|both]
                    [--sweep [--runs N]] [--tune]

``paper``, ``run`` and ``show`` take ``--set PATH=VALUE`` (repeatable): a
dotted path into the scenario and a YAML value, e.g.
``--set initial.q=[1,1,0.5236]`` or ``--set plant.friction=0.5``.

Errors are one clear line on stderr and a non-zero exit code.

Each subcommand imports what it uses when it runs: parsing the arguments,
``--help``, ``--version`` and argument errors load neither Drake nor numpy,
and ``show`` loads the scenarios but not dask, pandas or matplotlib
(``tests/test_cli_imports.py`` checks the modules each command loads).
"""

import argparse
import dataclasses
import math
import os
import signal
import sys

from drake_wmr.catalog import (
    BUILT_IN,
    BUILT_IN_SPECS,
    BUILT_IN_TUNINGS,
    FORMATS,
    PAPER_STUDY,
    versions,
)

PLANT_CHOICES = {
    "contact": ["contact"],
    "ideal": ["ideal"],
    "both": ["contact", "ideal"],
}
SCENARIO_CHOICES = (
    {name: [name] for name in BUILT_IN}
    | {"study": list(PAPER_STUDY)}
    | {"all": list(BUILT_IN)}
)


def main(argv=None) -> int:
    """The ``drake-wmr`` command: parse ``argv``, run the subcommand.

    Returns the exit status: the subcommand's; 2 when no subcommand is given
    (the help is printed) or for a configuration, value or missing-file error
    or a sweep's ``--scheduler`` left without workers (printed to stderr as
    one line); 1 for any other error (one line; the
    traceback only with ``--debug``); 130 when interrupted (Ctrl-C or
    SIGTERM, after writing what finished). Errors argparse finds in the
    arguments exit with status 2 instead (``SystemExit``).

    Args:
        argv: the arguments after the program name, e.g.
            ``["paper", "--out", "results"]``; None for ``sys.argv[1:]``.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "handler"):
        parser.print_help()
        return 2
    debug = getattr(args, "debug", False)
    # Ctrl-C (even if a parent shell ignored it) and SIGTERM stop a study
    # cleanly: it writes what finished.
    previous = {
        signal.SIGTERM: signal.signal(signal.SIGTERM, _interrupt),
        signal.SIGINT: signal.signal(signal.SIGINT, signal.default_int_handler),
    }
    try:
        return args.handler(args)
    # A ConfigError is a ValueError (naming it would import the systems).
    except (ValueError, FileNotFoundError) as error:
        if debug:
            raise
        print(f"drake-wmr: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("drake-wmr: interrupted", file=sys.stderr)
        return 130
    except Exception as error:  # noqa: BLE001 (one line for a user; --debug for more)
        if debug:
            raise
        line, code = _error_line(error, args)
        if line is not None:
            print(f"drake-wmr: error: {line}", file=sys.stderr)
            return code
        detail = " ".join(str(error).split())
        print(
            f"drake-wmr: error: {type(error).__name__}: {detail} "
            "(run with --debug for the traceback)",
            file=sys.stderr,
        )
        return 1
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def _error_line(error: Exception, args) -> tuple[str | None, int]:
    """One line for an error of a known class, and its exit status; else (None, 1).

    An OSError names its path (a full disk or a read-only ``--out``: 1); a
    YAML reader error names the file and line (2); a file nested too deeply
    to read says so (2). None of them repeats the file's content.
    """
    if isinstance(error, OSError):
        where = error.filename or getattr(args, "out", None)
        reason = error.strerror or " ".join(str(error).split())
        if error.filename2:
            where = f"{where} -> {error.filename2}"
        return (f"{where}: {reason}" if where else reason), 1
    source = next(
        (
            path
            for path in (getattr(args, "scenario", None), getattr(args, "spec", None))
            if isinstance(path, str) and os.path.isfile(path)
        ),
        None,
    )
    if type(error).__module__.split(".")[0] == "yaml":
        return _yaml_error_line(error, source), 2
    if isinstance(error, RecursionError):
        what = source or "the input"
        return f"{what}: nested too deeply to read (lists or mappings within)", 2
    return None, 1


def _yaml_error_line(error, source: str | None) -> str:
    """``FILE: line L, column C: not valid YAML: PROBLEM`` (no content repeated)."""
    mark = getattr(error, "problem_mark", None)
    problem = getattr(error, "problem", None) or getattr(error, "reason", None)
    problem = " ".join(str(problem or type(error).__name__).split())
    if isinstance(getattr(error, "character", None), int):
        problem = f"unacceptable character #x{error.character:04x}: {problem}"
    name = getattr(error, "name", None) or getattr(mark, "name", None)
    where = source if name in (None, "<unicode string>", "<file>") else name
    line = column = None
    if mark is not None:
        line, column = mark.line + 1, mark.column + 1
    elif getattr(error, "position", None) is not None and where is not None:
        # A reader error (e.g. a NUL byte) gives only the character's offset.
        try:
            with open(where, encoding="utf-8", errors="replace") as handle:
                text = handle.read()
        except OSError:
            text = ""
        position = error.position
        character = getattr(error, "character", None)
        if position < len(text) and (
            not isinstance(character, int) or ord(text[position]) == character
        ):
            line = text.count("\n", 0, position) + 1
            column = position - (text.rfind("\n", 0, position) + 1) + 1
    at = f"line {line}, column {column}: " if line is not None else ""
    return f"{where or 'a --set value'}: {at}not valid YAML: {problem}"


def _interrupt(signum, frame):
    """SIGTERM: stop like Ctrl-C (the study writes what finished)."""
    raise KeyboardInterrupt


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``drake-wmr`` (defaults shown in each ``--help``)."""
    formatter = _HelpFormatter
    scenario_help = (
        f"path of a scenario YAML file, or a built-in one: {_names(BUILT_IN, 'or')}"
    )
    parser = argparse.ArgumentParser(
        prog="drake-wmr",
        description="BEL-TSMC, TSMC and SMC tracking of a two-wheeled mobile robot "
        "in Drake: the paper's study, your scenarios, benchmarks.",
        formatter_class=formatter,
    )
    parser.add_argument(
        "--version",
        action=_Version,
        help="print the versions of drake-wmr, Drake, numpy and Python, and exit",
    )
    parser.add_argument(
        "--debug", action="store_true", help="show tracebacks of errors"
    )
    commands = parser.add_subparsers(title="commands")

    paper = commands.add_parser(
        "paper",
        help=f"run the paper's study: the scenarios {_names(PAPER_STUDY)} on both "
        "plants",
        description=f"Run each scenario's controllers (SMC, TSMC and BEL-TSMC in "
        f"the paper's study) and write results, metrics, figures, replays and "
        f"report.md. Default: the paper's study, the built-in scenarios "
        f"{_names(PAPER_STUDY)} (of {_names(BUILT_IN)}), on both plants, each "
        "with its ablation entries on its own plant.",
        formatter_class=formatter,
    )
    paper.add_argument(
        "--plant",
        choices=list(PLANT_CHOICES),
        default="both",
        help="plant(s) to run on",
    )
    paper.add_argument(
        "--scenario",
        choices=list(SCENARIO_CHOICES),
        default="study",
        help=f"'study': the paper's study ({_names(PAPER_STUDY)}); one built-in "
        f"scenario ({_names(BUILT_IN, 'or')}); or 'all' of them",
    )
    _common_options(paper, default_out="drake_wmr_study", ablation=True)
    paper.set_defaults(handler=_cmd_paper)

    run = commands.add_parser(
        "run",
        help="run a scenario of your own from a YAML file",
        description="Run the controllers of a scenario YAML file (keys missing from "
        "the file keep the paper's values). The scenario may come before or "
        "after the options.",
        formatter_class=formatter,
    )
    run.add_argument("scenario", help=scenario_help)
    run.add_argument(
        "--controller",
        action="append",
        default=None,
        metavar="NAME[,NAME]",
        help="a controller entry of the scenario to run, by name (repeatable, or "
        "comma-separated; names match ignoring case) (default: all of its "
        "`controllers`)",
    )
    run.add_argument(
        "--plant",
        choices=list(PLANT_CHOICES) + ["scenario"],
        default="scenario",
        help="plant(s) to run on ('scenario': the scenario's own)",
    )
    run.add_argument(
        "--meshcat",
        action="store_true",
        help="watch each run live in a browser (Drake's Meshcat on localhost; "
        "prints its URL; the contact plant only; runs one at a time, writes no "
        "study), then keep serving the last run's recording until Ctrl-C",
    )
    run.add_argument(
        "--realtime",
        action="store_true",
        help="with --meshcat, pace the simulation to real time",
    )
    _common_options(run, default_out="drake_wmr_run", ablation=False)
    run.set_defaults(handler=_cmd_run)

    show = commands.add_parser(
        "show",
        help="print a scenario fully resolved, as YAML",
        description="Print the scenario with every default filled in, as YAML that "
        "`drake-wmr run` reads back (after any --set).",
        formatter_class=formatter,
    )
    show.add_argument("scenario", help=scenario_help)
    show.add_argument(
        "--plant",
        choices=["contact", "ideal"],
        help="show it on this plant (default: the scenario's own)",
    )
    _set_option(show)
    show.set_defaults(handler=_cmd_show)

    sweep = commands.add_parser(
        "sweep",
        help="run a parameter sweep or Monte Carlo study on dask",
        description="Run every run of a sweep spec (a YAML file, or the built-in "
        f"{_names(BUILT_IN_SPECS, 'or')}) on a dask cluster and write one row per "
        "run to DIR/runs.parquet, with report.md and figures. Runs already "
        "stored in DIR are skipped, so a sweep that was stopped resumes.",
        formatter_class=formatter,
    )
    sweep.add_argument(
        "spec",
        help="path of a sweep YAML file, or a built-in spec: "
        f"{_names(BUILT_IN_SPECS, 'or')}",
    )
    sweep.add_argument(
        "--out",
        default=None,
        help="sweep directory (default: drake_wmr_sweep_<spec name>)",
    )
    sweep.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of a running dask scheduler (default: start a LocalCluster)",
    )
    sweep.add_argument(
        "--workers",
        type=_positive_int,
        help="worker processes of the LocalCluster, at most one per run to do "
        "and 4 per CPU (default: the number of CPUs)",
    )
    sweep.add_argument(
        "--limit",
        type=_positive_int,
        help="run only the first N runs of the spec (default: every run)",
    )
    sweep.add_argument(
        "--format", choices=FORMATS, default=FORMATS[0], help="format of the table"
    )
    sweep.add_argument(
        "--no-report", action="store_true", help="skip report.md and the figures"
    )
    sweep.set_defaults(handler=_cmd_sweep)

    tune = commands.add_parser(
        "tune",
        help="tune a controller entry's gains by CMA-ES over a set of runs",
        description="Search the gains of a controller entry (CMA-ES) that minimise "
        "the objective over the tuning spec's training runs, each candidate a "
        "batch of runs on dask; then compare the start and tuned gains on its "
        "validation runs. Writes DIR/evaluations.parquet, best.yaml and "
        "report.md. A tuning that was stopped resumes in the same DIR without "
        "evaluating a stored candidate again. Built-in spec: "
        f"{_names(BUILT_IN_TUNINGS, 'or')}.",
        formatter_class=formatter,
    )
    tune.add_argument(
        "spec",
        help="path of a tuning YAML file, or a built-in spec: "
        f"{_names(BUILT_IN_TUNINGS, 'or')}",
    )
    tune.add_argument(
        "--controller",
        metavar="NAME",
        help="the controller entry to tune (default: the spec's)",
    )
    tune.add_argument(
        "--budget",
        type=_positive_int,
        help="candidates to evaluate, the start gains included (default: the spec's)",
    )
    tune.add_argument(
        "--out",
        default=None,
        help="tuning directory (default: drake_wmr_tune_<spec name>_<controller>)",
    )
    tune.add_argument(
        "--workers",
        type=_positive_int,
        help="worker processes of the LocalCluster, at most 4 per CPU (default: "
        "the number of CPUs)",
    )
    tune.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of a running dask scheduler (default: start a LocalCluster)",
    )
    tune.add_argument(
        "--seed",
        type=_seed,
        help="seed of the search (default: the spec's)",
    )
    tune.set_defaults(handler=_cmd_tune)

    bench = commands.add_parser(
        "bench",
        help="measure the closed loops against the plant alone",
        description="µs per sample of the plant alone (replaying the loop's own "
        "torques), the fused loop (compiled kernels, and interpreted in a fresh "
        "process) and the modular closed loop, for every controller entry of the "
        "scenario on the contact and the ideal plant, with interleaved "
        "repetitions (min and median) in one run on this machine.",
        formatter_class=formatter,
    )
    bench.add_argument(
        "--scenario",
        default="field",
        help=f"a built-in scenario ({_names(BUILT_IN, 'or')}) or a scenario YAML file",
    )
    bench.add_argument(
        "--duration", type=_positive_float, default=5.0, help="simulated seconds"
    )
    bench.add_argument(
        "--repetitions",
        type=_positive_int,
        default=3,
        help="interleaved repetitions of each path",
    )
    bench.add_argument(
        "--plant",
        choices=("contact", "ideal", "both"),
        default="both",
        help="which plants to measure",
    )
    bench.add_argument(
        "--sweep",
        action="store_true",
        help="measure sweep throughput instead: runs/min with 1 and 2 workers",
    )
    bench.add_argument(
        "--tune",
        action="store_true",
        help="measure a small tuning's parent CPU per run instead, the "
        "scenario-file cache on and off",
    )
    bench.add_argument(
        "--runs", type=_positive_int, default=8, help="runs per sweep (--sweep)"
    )
    bench.set_defaults(handler=_cmd_bench)
    return parser


def _set_option(parser):
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="set a dotted path of the scenario to a YAML value, e.g. "
        "--set initial.q=[1,1,0.5236] (repeatable)",
    )


def _common_options(parser, *, default_out, ablation):
    _set_option(parser)
    parser.add_argument("--out", default=default_out, help="output directory")
    parser.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an existing, non-empty --out (without it, it is refused)",
    )
    parser.add_argument(
        "--duration",
        type=_positive_float,
        help="run length [s] (default: the scenario's)",
    )
    parser.add_argument(
        "--no-replay", action="store_true", help="skip the Meshcat HTML replays"
    )
    parser.add_argument(
        "--ablation",
        action=argparse.BooleanOptionalAction,
        default=ablation,
        help="also run the scenario's ablation entries, on its own plant",
    )
    parser.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="simulations in parallel processes, at most one per run and 4 per "
        "CPU (default: the number of CPUs)",
    )


def _versions_line() -> str:
    v = versions()
    return (
        f"{v['drake-wmr']} (Drake {v['drake']}, numpy {v['numpy']}, "
        f"Python {v['python']})"
    )


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Each option's default once: its value, unless the help says it in words.

    An option that is off or unset by default (a flag, ``--set``, an optional
    value) shows no ``(default: False)`` or ``(default: None)``; a
    ``--x/--no-x`` pair shows which one is the default.
    """

    def _get_help_string(self, action):
        text = action.help or ""
        pair = isinstance(action, argparse.BooleanOptionalAction)
        if "(default" in text or (action.default in (None, False, []) and not pair):
            return text
        return super()._get_help_string(action)


class _Version(argparse.Action):
    """``--version``: print the versions (looked up only when asked) and exit."""

    def __init__(self, option_strings, dest, help=None):
        super().__init__(
            option_strings, dest=dest, nargs=0, default=argparse.SUPPRESS, help=help
        )

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"{parser.prog} {_versions_line()}")
        parser.exit()


def _names(names, conjunction="and") -> str:
    """``a, b and c`` (or another conjunction)."""
    if len(names) < 2:
        return ", ".join(names)
    return f"{', '.join(names[:-1])} {conjunction} {names[-1]}"


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text!r}")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a whole number, got {text!r}"
        ) from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {text!r}")
    return value


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a whole number, got {text!r}"
        ) from None
    if not 0 <= value < 2**31:
        raise argparse.ArgumentTypeError(f"must be in [0, 2^31), got {text!r}")
    return value


def _cmd_paper(args) -> int:
    from drake_wmr.scenario import load_scenario

    scenarios = [
        load_scenario(name, args.set) for name in SCENARIO_CHOICES[args.scenario]
    ]
    return _study(scenarios, PLANT_CHOICES[args.plant], args)


def _cmd_run(args) -> int:
    from drake_wmr.scenario import load_scenario
    from drake_wmr.simulation import controller_entry
    from drake_wmr.systems.validation import ConfigError

    scenario = load_scenario(args.scenario, args.set)
    if args.controller:
        wanted = [n.strip() for item in args.controller for n in item.split(",")]
        names = [controller_entry(scenario, name)[0] for name in wanted if name]
        if len(set(names)) != len(names):
            raise ConfigError(
                f"--controller must name each controller once, got {wanted}"
            )
        entries = scenario.all_controllers()
        scenario = dataclasses.replace(
            scenario, controllers={name: entries[name] for name in names}, ablation={}
        )
    plants = (
        [scenario.plant_name] if args.plant == "scenario" else PLANT_CHOICES[args.plant]
    )
    if args.meshcat:
        return _watch(scenario, plants, args)
    return _study([scenario], plants, args)


def _watch(scenario, plants, args) -> int:
    """Run each controller live in Meshcat, then serve the last run's recording
    until Ctrl-C."""
    from drake_wmr.watch import watch

    watch(scenario, plants, duration=args.duration, realtime=args.realtime)
    return 0


def _cmd_show(args) -> int:
    from drake_wmr.scenario import dump_scenario, load_scenario

    scenario = load_scenario(args.scenario, args.set)
    if args.plant:
        scenario = scenario.with_plant(args.plant)
    print(dump_scenario(scenario), end="")
    _feasibility_lines([scenario], [scenario.plant_name])
    return 0


def _feasibility_lines(scenarios, plants, duration=None) -> None:
    """One line on stderr for each scenario and plant whose reference exceeds
    the torque limit or the friction circle (or that the governor slows)."""
    from drake_wmr.feasibility import check_reference
    from drake_wmr.scenario import validated

    said = set()
    for scenario in scenarios:
        if duration is not None:  # checked as the study checks it
            scenario = validated(dataclasses.replace(scenario, duration=duration))
        for plant in plants:
            line = check_reference(scenario.with_plant(plant)).line()
            if line is not None and (scenario.name, line) not in said:
                said.add((scenario.name, line))
                where = f"{scenario.name} on the {plant} plant"
                print(f"drake-wmr: {where}: {line}", file=sys.stderr, flush=True)


def _study(scenarios, plants, args) -> int:
    from drake_wmr.claims import CLAIM_TEXT
    from drake_wmr.limits import process_count
    from drake_wmr.report import summary_table
    from drake_wmr.status import STATUSES
    from drake_wmr.study import run_study

    runs = sum(
        len(plants) * len(s.controllers) + args.ablation * len(s.ablation)
        for s in scenarios
    )
    jobs = process_count("--jobs", args.jobs, runs)
    _feasibility_lines(scenarios, plants, args.duration)
    study = run_study(
        scenarios,
        plants,
        args.out,
        duration=args.duration,
        replay=not args.no_replay,
        ablation=args.ablation,
        jobs=jobs,
        progress=lambda line: print(line, flush=True),
        bar=True,
        overwrite=args.overwrite,
        command=["drake-wmr", *sys.argv[1:]],
    )
    print()
    print(summary_table(study.runs))
    print()
    for group, verdicts in study.verdicts.items():
        print(f"{group}:")
        for run in (r for r in study.runs if f"{r.scenario}/{r.plant}" == group):
            print(f"  {run.controller}: {run.status} ({run.reason})")
        for claim, verdict in verdicts.items():
            print(f"  {CLAIM_TEXT[claim]}: {verdict['mark']} ({verdict['why']})")
    if study.interrupted:
        print(
            f"drake-wmr: interrupted: {len(study.runs) + len(study.ablations)} of "
            f"{study.tasks} runs finished, written to {study.out}",
            file=sys.stderr,
        )
        return 130
    counts = {status: 0 for status in STATUSES}
    for run in study.runs:
        counts[run.status] += 1
    print()
    extra = f" (+{len(study.ablations)} ablation runs)" if study.ablations else ""
    tally = ", ".join(f"{n} {status}" for status, n in counts.items())
    print(
        f"{len(study.runs)} runs{extra}: {tally}, in {study.wall_time_s:.1f} s. "
        f"Report: {study.report}"
    )
    return 0


def _cmd_sweep(args) -> int:
    from drake_wmr.sweep import NoWorkersLeft, SweepInterrupted, run_sweep

    out = args.out
    if out is None:
        name = os.path.splitext(os.path.basename(args.spec))[0]
        out = f"drake_wmr_sweep_{name}"
    try:
        table = run_sweep(
            args.spec,
            out,
            scheduler=args.scheduler,
            workers=args.workers,
            limit=args.limit,
            store_format=args.format,
            bar=True,
            progress=lambda line: print(line, flush=True),
            report=not args.no_report,
        )
    except SweepInterrupted as stopped:
        print(f"drake-wmr: {stopped}", file=sys.stderr, flush=True)
        return 130
    except NoWorkersLeft as stopped:
        print(f"drake-wmr: error: {stopped}", file=sys.stderr, flush=True)
        return 2
    print(f"{len(table)} rows in {os.path.abspath(out)}", flush=True)
    return 0


def _cmd_tune(args) -> int:
    from drake_wmr.tune import TuningInterrupted, run_tuning

    out = args.out
    if out is None:
        name = os.path.splitext(os.path.basename(args.spec))[0]
        which = (args.controller or "default").replace("/", "_")
        out = f"drake_wmr_tune_{name}_{which}"
    try:
        result = run_tuning(
            args.spec,
            out,
            controller=args.controller,
            budget=args.budget,
            seed=args.seed,
            workers=args.workers,
            scheduler=args.scheduler,
            bar=True,
            progress=lambda line: print(line, flush=True),
        )
    except TuningInterrupted as stopped:
        print(f"drake-wmr: {stopped}", file=sys.stderr, flush=True)
        return 130
    values = ", ".join(f"{k} = {v:.4g}" for k, v in result.best.items())
    print(f"{result.controller}: {values}; scenario: {result.best_yaml}", flush=True)
    return 0


def _cmd_bench(args) -> int:
    if args.tune:
        from drake_wmr.sweep_bench import run_tune_bench

        run_tune_bench(repetitions=args.repetitions, out=print)
    elif args.sweep:
        from drake_wmr.sweep_bench import run_sweep_bench

        run_sweep_bench(duration=args.duration, runs=args.runs, out=print)
    else:
        from drake_wmr.bench import run_bench

        run_bench(
            duration=args.duration,
            scenario=args.scenario,
            repetitions=args.repetitions,
            plants=("contact", "ideal") if args.plant == "both" else (args.plant,),
            out=lambda line: print(line, flush=True),
        )
    return 0


def run() -> None:
    """The console entry point: :func:`main`, then exit with its status.

    After an interrupt the study has written what finished and its workers
    are killed; the process then leaves at once (``os._exit``), because the
    interpreter's exit handlers would join the process pool's threads, which
    can wait on workers that no longer exist.
    """
    code = main()
    if code == 130:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    raise SystemExit(code)


if __name__ == "__main__":
    run()
