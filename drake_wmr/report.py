"""The study's report: metrics tables, the finite-time table, the ablation, verdicts."""

import os

from drake_wmr.claims import CLAIM_TEXT
from drake_wmr.results import atomic_write
from drake_wmr.runs import RunSummary, fmt, max_of, mean_of


def write_report(runs, verdicts, scenarios, out, wall, ablations=()) -> str:
    """Write ``out/report.md``: metrics tables, verdicts, figures, failures.

    Args:
        runs: the :class:`~drake_wmr.runs.RunSummary` of every non-ablation
            run; grouped by (scenario, plant) in order of first appearance,
            one section each. The first run of a group carries the group's
            figure and replay paths in ``files``.
        verdicts: ``"<scenario>/<plant>"`` -> the
            :func:`~drake_wmr.claims.judge_claims` verdicts of that group;
            one entry for every group of ``runs``.
        scenarios: the scenarios studied; only their ``name`` and
            ``description`` are read.
        out: the study's output directory; the report is written there and
            figure links are made relative to it.
        wall: wall-clock time of the whole study [s].
        ablations: the RunSummary of every ablation run, shown in each
            group's ablation table.
    """
    lines = [
        "# drake-wmr study report",
        "",
        f"{len(runs)} runs (+{len(ablations)} ablation runs) in {wall:.1f} s. "
        "Every number below was measured in "
        "this run; `metrics.json` has them all.",
        "",
    ]
    descriptions = {s.name: s.description for s in scenarios}
    groups = list(dict.fromkeys((r.scenario, r.plant) for r in runs))
    for scenario, plant in groups:
        group = [r for r in runs if r.scenario == scenario and r.plant == plant]
        lines += [f"## {scenario} scenario on the {plant} plant", ""]
        if descriptions.get(scenario):
            lines += [descriptions[scenario], ""]
        lines += [summary_table(group, markdown=True), ""]
        lines += [finite_time_table(group), ""]
        mine = [a for a in ablations if a.scenario == scenario and a.plant == plant]
        if mine:
            lines += [ablation_table(group, mine), ""]
        lines += ["Claims of the paper:", ""]
        for claim, verdict in verdicts[f"{scenario}/{plant}"].items():
            mark = {True: "held", False: "did NOT hold", None: "not judged"}[
                verdict["held"]
            ]
            lines.append(f"- **{CLAIM_TEXT[claim]}**: {mark}. {verdict['why']}.")
        lines.append("")
        failed = [r for r in group if r.status != "ok"]
        for run in failed:
            lines.append(f"- {failure_story(run)}")
        if failed:
            lines.append("")
        figures = group[0].files.get("figures", {})
        for name, path in figures.items():
            rel = os.path.relpath(path, out)
            lines.append(f"![{name}]({rel})")
        if group[0].files.get("replay_all"):
            rel = os.path.relpath(group[0].files["replay_all"], out)
            lines += ["", f"Replay of the robots overlaid: [{rel}]({rel})"]
        lines.append("")
    path = os.path.join(out, "report.md")
    atomic_write(path, lambda h: h.write("\n".join(lines) + "\n"), binary=False)
    return path


def finite_time_table(runs: list[RunSummary]) -> str:
    """Eq. (34) per channel: time from reaching |s| ≤ band to |e| ≤ tol.

    Args:
        runs: the runs of one group; only successful runs with a
            ``finite_time`` metric (the terminal controllers) get rows.
    """
    lines = [
        "Finite-time check, eq. (34): once the sliding variable is in its band "
        "(t_reach), |e| should reach zero within t_s = β/(l(β−α)) "
        "|e(t_reach)|^(1−α/β); the last column is the time eq. (34) gives to the "
        "tolerance the measurement stops at.",
        "",
        "| controller | channel | t_reach [s] | e(t_reach) | measured [s] "
        "| eq. (34) t_s [s] | eq. (34) to tolerance [s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for run in runs:
        checks = run.metrics.get("finite_time")
        if checks is None or run.status != "ok":  # only terminal controllers
            continue
        for channel, check in zip(("v", "w"), checks, strict=False):
            lines.append(
                f"| {run.controller} | {channel} "
                f"| {fmt(check.get('t_reach_s'), '{:.3f}')} "
                f"| {fmt(check.get('e_at_reach'), '{:.3g}')} "
                f"| {fmt(check.get('measured_s'), '{:.3f}')} "
                f"| {fmt(check.get('predicted_s'), '{:.3f}')} "
                f"| {fmt(check.get('predicted_to_tol_s'), '{:.3f}')} |"
            )
    return "\n".join(lines)


def ablation_table(runs: list[RunSummary], ablations: list[RunSummary]) -> str:
    """TSMC, BEL-TSMC and their variants side by side (what causes what).

    Args:
        runs: the scenario's runs of one group; those with a
            ``finite_time`` metric (the terminal controllers) are the
            baseline rows.
        ablations: the ablation runs of the same group, one row each,
            described by their entry's ``description``.
    """
    lines = [
        "Ablation: where the chattering reduction and the speed come from.",
        "",
        "| run | what it isolates | status | settle 1 cm [s] | TV [N m/s] "
        "| HF share | final err [m] |",
        "|---|---|---|---|---|---|---|",
    ]
    rows = [
        (r.controller, r.description or "the scenario's controller", r)
        for r in runs
        if r.metrics.get("finite_time") is not None
    ]
    rows += [(a.controller, a.description, a) for a in ablations]
    for name, meaning, run in rows:
        m = run.metrics
        status = (
            run.status if run.status == "ok" else f"failed {run.failure_time:.2f} s"
        )
        lines.append(
            f"| {name} | {meaning} | {status} | {fmt(m.get('settling_time_s'))} "
            f"| {fmt(mean_of(m.get('tv_rate_Nm_per_s')), '{:.3g}')} "
            f"| {fmt(mean_of(m.get('hf_power_share')), '{:.2f}')} "
            f"| {fmt(m.get('final_error_m'), '{:.3g}')} |"
        )
    return "\n".join(lines)


def failure_story(run: RunSummary) -> str:
    """What happened to a failed run, with the traction numbers of the contact plant.

    Args:
        run: a failed run (``failure_time`` and ``failure`` set); traction
            and slip are told when its metrics hold ``traction_limit_Nm``
            and ``peak_torque_demand_Nm``.
    """
    m = run.metrics
    text = (
        f"{run.controller} **failed** at t = {run.failure_time:.3f} s: {run.failure}."
    )
    traction = m.get("traction_limit_Nm")
    demand = m.get("peak_torque_demand_Nm")
    if traction is not None and demand is not None:
        text += (
            f" It demanded up to {demand:.3g} N m per wheel against a traction limit "
            f"of {traction:.3g} N m"
        )
        onset = m.get("slip_onset_s")
        peak_slip = max_of(m.get("peak_slip_m_s"))
        if onset is not None:
            text += (
                f"; the wheels lost traction at t = {onset:.3f} s (slip up to "
                f"{peak_slip:.3g} m/s)"
            )
        text += "."
    return text + " Its plots show only the valid part, marked."


def summary_table(runs: list[RunSummary], *, markdown: bool = False) -> str:
    """The metrics that matter, one row per run (Markdown or plain text).

    Args:
        runs: the runs to list, in row order.
        markdown: a Markdown table if True; otherwise plain text with
            space-padded columns.
    """
    header = [
        "scenario",
        "plant",
        "controller",
        "status",
        "settle 1 cm [s]",
        "RMS err [m]",
        "final err [m]",
        "peak τ [N m]",
        "peak demand [N m]",
        "TV [N m/s]",
        "HF share",
        "sat [s]",
        "peak slip [m/s]",
    ]
    rows = []
    for run in runs:
        m = run.metrics
        status = (
            run.status if run.status == "ok" else f"failed {run.failure_time:.2f} s"
        )
        rows.append(
            [
                run.scenario,
                run.plant,
                run.controller,
                status,
                fmt(m.get("settling_time_s")),
                fmt(m.get("rms_error_m"), "{:.3g}"),
                fmt(m.get("final_error_m"), "{:.3g}"),
                fmt(max_of(m.get("peak_torque_Nm")), "{:.3g}"),
                fmt(m.get("peak_torque_demand_Nm"), "{:.3g}"),
                fmt(mean_of(m.get("tv_rate_Nm_per_s")), "{:.3g}"),
                fmt(mean_of(m.get("hf_power_share")), "{:.2f}"),
                fmt(m.get("time_saturated_s"), "{:.2f}"),
                fmt(max_of(m.get("peak_slip_m_s")), "{:.3g}"),
            ]
        )
    if markdown:
        out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        out += ["| " + " | ".join(row) + " |" for row in rows]
        return "\n".join(out)
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    out = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    out += [
        "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)) for row in rows
    ]
    return "\n".join(out)


__all__ = [
    "ablation_table",
    "failure_story",
    "finite_time_table",
    "summary_table",
    "write_report",
]
