"""The paper's study as a script: SMC, TSMC and BEL-TSMC on one scenario.

    python examples/paper_study.py [--scenario paper|field|FILE.yaml]
        [--plant ideal|contact] [--duration S] [--out DIR] [--no-replay]
        [--no-ablation]

The same as ``drake-wmr paper`` for one scenario and one plant, written out
with the library's functions so you can change any step.
"""

import argparse

from drake_wmr.claims import CLAIM_TEXT
from drake_wmr.report import summary_table
from drake_wmr.study import run_study


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper")
    parser.add_argument("--plant", choices=["ideal", "contact"], default="ideal")
    parser.add_argument("--duration", type=float, default=None)
    parser.add_argument("--out", default="paper_study")
    parser.add_argument("--no-replay", action="store_true")
    parser.add_argument("--no-ablation", action="store_true")
    args = parser.parse_args(argv)
    study = run_study(
        [args.scenario],
        [args.plant],
        args.out,
        duration=args.duration,
        replay=not args.no_replay,
        ablation=not args.no_ablation,
    )
    print(summary_table(study.runs))
    for verdicts in study.verdicts.values():
        for claim, verdict in verdicts.items():
            state = {True: "held", False: "did NOT hold", None: "not judged"}
            print(f"{CLAIM_TEXT[claim]}: {state[verdict['held']]} ({verdict['why']})")
    print(f"report: {study.report}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
