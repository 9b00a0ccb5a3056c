"""Compare two studies' metrics.json, metric by metric: what a change did to results.

Every metric, status, reason and verdict of every run (study and ablation)
is compared; the wall time, the real-time factor and which loop ran
(``structure``, ``step``) are not results and are left out. Equal floats must
be equal to the bit unless ``--rel`` allows a relative difference (the ideal
plant's fixed RK3 step against an error-controlled one, for instance).

    drake-wmr paper --out before ...  (on the old code)
    drake-wmr paper --out after  ...  (on the new code)
    python examples/compare_studies.py before/metrics.json after/metrics.json

It prints one line per run (``identical`` or the first differences) and
exits 1 if anything differs beyond ``--rel``.
"""

import argparse
import json
import math
import sys

#: Values that describe how a run ran, not what it measured.
NOT_RESULTS = ("wall_time_s", "real_time_factor", "structure", "step")


def differences(before, after, rel=0.0, path=""):
    """The paths where ``after`` differs from ``before`` (beyond ``rel``).

    Args:
        before: a value read from a metrics.json (dicts, lists, numbers, ...).
        after: the same from the other.
        rel: relative difference allowed between two numbers.
        path: where these values are (for the messages).

    Returns:
        A list of ``(path, before, after)``.
    """
    if isinstance(before, dict) and isinstance(after, dict):
        found = []
        for key in sorted(set(before) | set(after), key=str):
            if key in NOT_RESULTS:
                continue
            if key not in before or key not in after:
                found.append((f"{path}/{key}", before.get(key), after.get(key)))
            else:
                found += differences(before[key], after[key], rel, f"{path}/{key}")
        return found
    if isinstance(before, list) and isinstance(after, list):
        if len(before) != len(after):
            return [(path, f"{len(before)} values", f"{len(after)} values")]
        found = []
        for i, (a, b) in enumerate(zip(before, after, strict=True)):
            found += differences(a, b, rel, f"{path}[{i}]")
        return found
    if _number(before) and _number(after):
        if math.isnan(before) and math.isnan(after):
            return []
        if before == after or abs(before - after) <= rel * max(abs(before), abs(after)):
            return []
        return [(path, before, after)]
    return [] if before == after else [(path, before, after)]


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _runs(study: dict) -> dict:
    return {
        (group, r["scenario"], r["plant"], r["controller"]): r
        for group in ("runs", "ablations")
        for r in study.get(group, [])
    }


def main(argv=None) -> int:
    """Compare, print, and return 0 (the same results) or 1 (they differ).

    Args:
        argv: the command-line arguments (default: ``sys.argv[1:]``).
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", help="the first study's metrics.json")
    parser.add_argument("after", help="the second study's metrics.json")
    parser.add_argument(
        "--rel", type=float, default=0.0, help="relative difference allowed"
    )
    args = parser.parse_args(argv)
    with open(args.before, encoding="utf-8") as file:
        before = json.load(file)
    with open(args.after, encoding="utf-8") as file:
        after = json.load(file)
    runs_before, runs_after = _runs(before), _runs(after)
    differing = 0
    for key in sorted(set(runs_before) | set(runs_after)):
        name = "/".join(key[1:]) + (" [ablation]" if key[0] == "ablations" else "")
        if key not in runs_before or key not in runs_after:
            print(f"{name}: only in {'after' if key in runs_after else 'before'}")
            differing += 1
            continue
        found = differences(runs_before[key], runs_after[key], args.rel)
        differing += bool(found)
        print(f"{name}: " + ("identical" if not found else f"{found[:3]}"))
    verdicts = differences(before.get("verdicts"), after.get("verdicts"), args.rel)
    print("verdicts: " + ("identical" if not verdicts else f"{verdicts[:3]}"))
    differing += bool(verdicts)
    print(
        f"{len(runs_before)} runs before, {len(runs_after)} after; {differing} differ"
    )
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
