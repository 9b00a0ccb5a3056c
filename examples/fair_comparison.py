"""The fair comparison: every controller of ``learning`` tuned with the same budget.

Each controller entry of the ``learning`` scenario (SMC, TSMC, the paper's
BEL-TSMC, BEL-TSMC-learns, DOB-TSMC, STA, NFTSM) is tuned by
:func:`drake_wmr.tune.run_tuning` on the built-in ``field_robust`` spec: the
same 16 training conditions (seed 1), the same search seed and the same
budget of candidates; then its hand gains and its tuned gains are run on the
same 32 validation conditions (seed 2), which the search never sees. The
script prints one Markdown table (success with Wilson 95 % intervals, the
validation objective, medians with bootstrap 95 % intervals, per controller
and gains) and the ranking by validation objective with hand and with tuned
gains, and writes both to ``OUT/fair_comparison.md`` and every row to
``OUT/fair_comparison.csv`` (each written to a temporary file, then renamed).

Each tuning lives in ``OUT/<controller>/`` (its own ``report.md``,
``best.yaml`` and run store): run the same command again and every finished
tuning and evaluation is read back, not re-run. ``--spec`` compares the
entries of another tuning spec the same way: the built-in
``speed_steps_arms`` tunes the control arms of the speed-steps experiment
(docs/study.md, "Speed steps with tuned gains"). Ctrl-C stops it with the
stored count (exit status 130); a bad option is one line (exit status 2).

    python examples/fair_comparison.py --out /tmp/fair            # docs/study.md
    python examples/fair_comparison.py --out /tmp/fair --budget 4 --controller TSMC
    python examples/fair_comparison.py --spec speed_steps_arms --out /tmp/ssarms
"""

import argparse
import os
import sys

import pandas as pd

from drake_wmr.results import atomic_write
from drake_wmr.sweep_report import markdown_table
from drake_wmr.systems.validation import ConfigError
from drake_wmr.tune import TuningInterrupted, run_tuning
from drake_wmr.tune_report import validation_table
from drake_wmr.tune_spec import load_tuning_spec

SPEC = "field_robust"


def compare(out, controllers, budget, workers, spec_source=SPEC, progress=print):
    """Tune each controller of ``spec_source``; return the validation table
    (one row per controller and gains: hand, tuned) and the runs made.

    Args:
        out: the directory; each tuning in ``out/<controller>``.
        controllers: entry names (default: every entry the spec has
            parameters for, in its order).
        budget: candidates per controller, the same for every one.
        workers: worker processes of each tuning's LocalCluster.
        spec_source: a built-in tuning spec or a YAML file.
        progress: called with each line of the tunings.
    """
    spec, _ = load_tuning_spec(spec_source)
    frames, runs = [], 0
    for name in controllers or list(spec.parameters):
        progress(f"== {name}: tuning {spec.name}, budget {budget}")
        result = run_tuning(
            spec_source,
            os.path.join(out, name),
            controller=name,
            budget=budget,
            workers=workers,
            bar=True,
            progress=progress,
        )
        runs += result.runs
        table = validation_table(result.validation, spec.objective, spec.bootstrap)
        table["gains"] = table["gains"].map({"start": "hand", "best": "tuned"})
        table.insert(0, "controller", name)
        # Each row's own values: the hand ones on the hand row.
        values = {
            gains: ", ".join(f"{k}={v:.3g}" for k, v in found.items())
            for gains, found in (("hand", result.start), ("tuned", result.best))
        }
        table["values"] = table["gains"].map(values)
        frames.append(table)
    return pd.concat(frames, ignore_index=True), runs


def rankings(table: pd.DataFrame) -> str:
    """The controllers ranked by validation objective, hand and tuned."""
    lines = []
    for gains in ("hand", "tuned"):
        rows = table[table["gains"] == gains].sort_values("objective")
        order = " < ".join(
            f"{r.controller} ({r.objective:.3g})" for r in rows.itertuples()
        )
        lines.append(f"- {gains} gains: {order}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="directory of the tunings")
    parser.add_argument(
        "--budget", type=int, default=24, help="candidates per controller (24)"
    )
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument(
        "--spec", default=SPEC, help="tuning spec, built-in or file (field_robust)"
    )
    parser.add_argument(
        "--controller",
        action="append",
        help="tune only this entry (repeatable; default: every entry of the spec)",
    )
    args = parser.parse_args(argv)
    try:
        table, runs = compare(
            args.out, args.controller, args.budget, args.workers, args.spec
        )
    except TuningInterrupted as stopped:
        print(f"fair_comparison: {stopped}", file=sys.stderr)
        return 130
    except ConfigError as error:
        print(f"fair_comparison: {error}", file=sys.stderr)
        return 2
    text = "\n".join(
        [
            f"# Hand against tuned gains on validation ({args.spec}, budget "
            f"{args.budget} each; {runs} runs made in this call)",
            "",
            markdown_table(table, digits=3),
            "",
            "Ranking by validation objective (lower is better):",
            "",
            rankings(table),
            "",
        ]
    )
    print(text)
    os.makedirs(args.out, exist_ok=True)
    atomic_write(
        os.path.join(args.out, "fair_comparison.md"),
        lambda handle: handle.write(text),
        binary=False,
    )
    atomic_write(
        os.path.join(args.out, "fair_comparison.csv"),
        lambda handle: table.to_csv(handle, index=False),
        binary=False,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
