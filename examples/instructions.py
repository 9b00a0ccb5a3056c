"""Instructions per control sample, counted by valgrind: the loop against the plant.

Wall-clock figures move with the machine's load; instruction counts do not.
For each case this runs itself twice under ``valgrind --tool=callgrind``,
simulating to 1.0 s and to 0.5 s, and reports (I(1.0) − I(0.5)) / 500, the
instructions of one 1 ms sample (building, imports and the first half second
cancel). The plant alone replays the torques of the scenario's first
controller (``drake_wmr.bench``: the contact MultibodyPlant in C++; the ideal
plant under Drake's fixed-step RK3), its reference run the same in both
counts.

    python examples/instructions.py --scenario field --plant contact --entry TSMC
    python examples/instructions.py --table        # issue 18's table (slow: ~1 h)

Needs valgrind (Debian's package). ``--run T`` is the inner run (no valgrind).
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile

#: Issue 18's cases: (label, scenario, --set overrides, entries).
TABLE = (
    ("field", "field", (), ("SMC", "TSMC", "BEL-TSMC")),
    ("learning", "learning", (), ("STA", "NFTSM", "DOB-TSMC", "BEL-TSMC-learns")),
    ("field_sensed", "field_sensed", (), ("SMC", "TSMC", "BEL-TSMC")),
    (
        "field + encoders",
        "field",
        ("encoders.counts_per_revolution=16384",),
        ("TSMC", "BEL-TSMC"),
    ),
)
#: The plant alone, as an entry name.
PLANT = "plant"


def run(scenario_name, overrides, plant, entry, duration) -> str:
    """Simulate one case to ``duration``; return which form of the kernels ran.

    Args:
        scenario_name: a built-in scenario or a YAML file.
        overrides: ``--set`` strings.
        plant: "contact" or "ideal".
        entry: a controller entry, or :data:`PLANT` for the plant alone.
        duration: simulated time [s].
    """
    from drake_wmr.bench import fixed_step_ideal_time, plant_only_time
    from drake_wmr.scenario import load_scenario
    from drake_wmr.simulation import simulate

    scenario = load_scenario(scenario_name, list(overrides)).with_plant(plant)
    if entry != PLANT:
        result = simulate(scenario, entry, duration=duration, raise_on_failure=False)
        return result.metadata.get("fused_step", result.metadata["structure"])
    first = next(iter(scenario.controllers))
    reference = simulate(scenario, first, duration=1.0, raise_on_failure=False)
    alone = fixed_step_ideal_time if plant == "ideal" else plant_only_time
    alone(scenario, reference, duration)
    return "plant alone"


def callgrind_total(path) -> int:
    """The total instruction count of a callgrind output file.

    Args:
        path: the ``--callgrind-out-file``.
    """
    with open(path, encoding="utf-8") as file:
        for line in file:
            match = re.match(r"(summary|totals):\s*(\d+)", line)
            if match:
                return int(match.group(2))
    raise ValueError(f"{path} has no summary line: not a callgrind output")


def count(scenario_name, overrides, plant, entry, period=1e-3) -> tuple[float, str]:
    """Instructions per sample of one case: ``(count, form that ran)``.

    Args:
        scenario_name: a built-in scenario or a YAML file.
        overrides: ``--set`` strings.
        plant: "contact" or "ideal".
        entry: a controller entry, or :data:`PLANT`.
        period: the control period [s] (the samples between the two runs).
    """
    totals, form = {}, ""
    with tempfile.TemporaryDirectory(prefix="drake_wmr_callgrind_") as directory:
        for duration in (1.0, 0.5):
            out = os.path.join(directory, f"{duration}.out")
            command = [
                "valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                sys.executable, os.path.abspath(__file__), "--run", str(duration),
                "--scenario", scenario_name, "--plant", plant, "--entry", entry,
                *(a for o in overrides for a in ("--set", o)),
            ]  # fmt: skip
            done = subprocess.run(command, capture_output=True, text=True, check=False)
            if done.returncode != 0:
                raise RuntimeError(
                    f"{' '.join(command)} failed:\n{done.stderr[-2000:]}"
                )
            form = done.stdout.strip().splitlines()[-1]
            totals[duration] = callgrind_total(out)
    return (totals[1.0] - totals[0.5]) / round(0.5 / period), form


def main(argv=None) -> int:
    """Count one case or the table and print it.

    Args:
        argv: the command-line arguments (default: ``sys.argv[1:]``).
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="field")
    parser.add_argument("--plant", choices=("contact", "ideal"), default="contact")
    parser.add_argument("--entry", default="TSMC", help=f"an entry, or {PLANT!r}")
    parser.add_argument("--set", action="append", default=[], help="an override")
    parser.add_argument("--table", action="store_true", help="issue 18's cases")
    parser.add_argument("--run", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.run is not None:
        print(run(args.scenario, args.set, args.plant, args.entry, args.run))
        return 0
    if not args.table:
        value, form = count(args.scenario, args.set, args.plant, args.entry)
        print(
            f"{args.scenario} {args.plant} {args.entry} ({form}): {value / 1e3:.1f} k"
        )
        return 0
    print("| case | plant | entry | kernels | instr/sample | plant/loop |")
    print("|---|---|---|---|---|---|")
    for plant in ("contact", "ideal"):
        alone, _ = count("field", (), plant, PLANT)
        print(
            f"| plant alone | {plant} | (field's torques) | | {alone / 1e3:.0f} k | |"
        )
        for label, name, overrides, entries in TABLE:
            for entry in entries:
                value, form = count(name, overrides, plant, entry)
                print(
                    f"| {label} | {plant} | {entry} | {form} | {value / 1e3:.0f} k "
                    f"| {alone / value:.2f} |",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
