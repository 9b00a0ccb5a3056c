"""The study's report: the claims and statuses first, then per group the metrics
tables, the finite-time table, the ablation and the estimates."""

import os

from drake_wmr.claims import CLAIM_RULE, CLAIM_TEXT
from drake_wmr.feasibility import check_reference
from drake_wmr.results import atomic_write
from drake_wmr.runs import RunSummary, ec_estimate_error, fmt, max_of, mean_of
from drake_wmr.scenario import describe_scenario


def write_report(runs, verdicts, scenarios, out, wall, ablations=(), note=None) -> str:
    """Write ``out/report.md``: the answer first, then the evidence per group.

    The report opens with :func:`claims_table` (each claim of the paper on
    each (scenario, plant) group, with the number behind it) and
    :func:`status_table` (every run's status and its reason), then one
    section per scenario (its description) with one per plant: metrics,
    finite-time check, ablation and estimates, figures and replay. Each
    claim, status and description is told once.

    Args:
        runs: the :class:`~drake_wmr.runs.RunSummary` of every non-ablation
            run; grouped by (scenario, plant) in order of first appearance,
            one section each. The first run of a group carries the group's
            figure and replay paths in ``files``.
        verdicts: ``"<scenario>/<plant>"`` -> the
            :func:`~drake_wmr.claims.judge_claims` verdicts of that group;
            one entry for every group of ``runs``.
        scenarios: the :class:`~drake_wmr.scenario.Scenario` objects
            studied; each group's section opens with
            :func:`~drake_wmr.scenario.describe_scenario` of its scenario on
            its plant.
        out: the study's output directory; the report is written there and
            figure links are made relative to it.
        wall: wall-clock time of the whole study [s].
        ablations: the RunSummary of every ablation run, shown in each
            group's ablation table.
        note: a paragraph put first (e.g. that the study was interrupted).
    """
    lines = [
        "# drake-wmr study report",
        "",
        f"{len(runs)} runs (+{len(ablations)} ablation runs) in {wall:.1f} s. "
        "Every number below was measured in "
        "this run; `metrics.json` has them all.",
        "",
    ]
    if note:
        lines += [f"**{note}**", ""]
    loops = {}
    for r in [*runs, *ablations]:
        name = f"{r.structure}, {r.step} kernels" if r.step else r.structure
        loops[name or "unknown"] = loops.get(name or "unknown", 0) + 1
    lines += [
        "Loops that ran: "
        + "; ".join(f"{n} runs {name}" for name, n in loops.items())
        + ".",
        "",
    ]
    groups = list(dict.fromkeys((r.scenario, r.plant) for r in runs))
    lines += ["## Claims of the paper", ""]
    claims = claims_table(groups, verdicts)
    if claims:
        lines += [claims, ""]
    else:
        lines += [
            "None applies: each is about controllers of the paper (SMC, TSMC, "
            "BEL-TSMC, found by entry type) that did not run here.",
            "",
        ]
    lines += ["## Status of each run", "", status_table(runs), ""]
    if any(r.status == "failed" for r in runs):
        lines += ["The plots of a failed run show only its valid part, marked.", ""]
    studied = {s.name: s for s in scenarios}
    explained = False  # the finite-time table's reading, told once
    for scenario in dict.fromkeys(name for name, _ in groups):
        lines += [f"## {scenario} scenario", ""]
        for plant in (p for name, p in groups if name == scenario):
            group = [r for r in runs if (r.scenario, r.plant) == (scenario, plant)]
            lines += [f"### {scenario} on the {plant} plant", ""]
            if scenario in studied:  # from the resolved values of this plant
                on_plant = studied[scenario].with_plant(plant)
                lines += [describe_scenario(on_plant), ""]
                lines += [check_reference(on_plant).sentence(), ""]
            lines += [summary_table(group, markdown=True), ""]
            if any(r.metrics.get("finite_time") and r.status == "ok" for r in group):
                lines += [finite_time_table(group, explain=not explained), ""]
                explained = True
            mine = [a for a in ablations if (a.scenario, a.plant) == (scenario, plant)]
            if mine:
                lines += [ablation_table(group, mine), ""]
            estimates = estimate_table(group + mine)
            if estimates:
                lines += [estimates, ""]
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


def claims_table(groups: list[tuple[str, str]], verdicts: dict) -> str:
    """The paper's claims (rows) on each (scenario, plant) group (columns).

    A cell is the verdict's mark and its ``number``; "–" where the claim is
    left out because a controller it is about did not run in that group.
    Under the table: how each claim is judged. "" when no group has a claim.

    Args:
        groups: the (scenario, plant) groups, in column order.
        verdicts: ``"<scenario>/<plant>"`` -> that group's
            :func:`~drake_wmr.claims.judge_claims` verdicts.
    """
    mine = [verdicts.get(f"{scenario}/{plant}", {}) for scenario, plant in groups]
    claims = [c for c in CLAIM_TEXT if any(c in v for v in mine)]
    if not claims:
        return ""
    header = ["claim", *(f"{scenario}, {plant}" for scenario, plant in groups)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for claim in claims:
        cells = [CLAIM_TEXT[claim]]
        for group in mine:
            verdict = group.get(claim)
            cells.append("–" if verdict is None else _verdict_cell(verdict))
        lines.append("| " + " | ".join(_escape(c) for c in cells) + " |")
    lines += [
        "",
        "A claim is judged only on runs that tracked; the status table below says "
        "why the others did not.",
    ]
    if any(claim not in group for claim in claims for group in mine):
        lines[-1] += " –: a controller the claim is about did not run there."
    lines += [""]
    lines += [f"- {CLAIM_TEXT[c]}: {CLAIM_RULE[c]}." for c in claims]
    return "\n".join(lines)


def status_table(runs: list[RunSummary]) -> str:
    """Every run's status and its reason, one row per run (Markdown).

    Args:
        runs: the runs, in row order.
    """
    lines = [
        "| scenario | plant | controller | status | reason |",
        "|---|---|---|---|---|",
    ]
    for run in runs:
        cells = [run.scenario, run.plant, run.controller, run.status, _reason(run)]
        lines.append("| " + " | ".join(_escape(c) for c in cells) + " |")
    return "\n".join(lines)


def _verdict_cell(verdict: dict) -> str:
    mark = verdict["mark"]
    if verdict["held"] is False:
        mark = f"**{mark}**"
    return f"{mark}: {verdict['number']}" if verdict.get("number") else mark


def _reason(run: RunSummary) -> str:
    """The status's reason; for a failure, with the traction numbers."""
    reason = run.reason.removeprefix("tracked: ")
    traction = _traction(run) if run.status == "failed" else ""
    return f"{reason}; it {traction}" if traction else reason


def _traction(run: RunSummary) -> str:
    """What a run demanded against the wheels' traction, and when they slipped."""
    m = run.metrics
    traction = m.get("traction_limit_Nm")
    demand = m.get("peak_torque_demand_Nm")
    if traction is None or demand is None:
        return ""
    text = (
        f"demanded up to {demand:.3g} N m per wheel against a traction limit "
        f"of {traction:.3g} N m"
    )
    onset = m.get("slip_onset_s")
    if onset is not None:
        text += (
            f"; the wheels lost traction at t = {onset:.3f} s (slip up to "
            f"{max_of(m.get('peak_slip_m_s')):.3g} m/s)"
        )
    return text


def _escape(text: str) -> str:
    """Text for a Markdown table cell (its "|" would end the cell)."""
    return str(text).replace("|", "\\|")


def finite_time_table(runs: list[RunSummary], *, explain: bool = True) -> str:
    """Eq. (34) per channel: time from reaching |s| ≤ band to |e| ≤ tol.

    Args:
        runs: the runs of one group; only successful runs with a
            ``finite_time`` metric (the terminal controllers) get rows.
        explain: open with how to read it (False: a title line only, for a
            report that told it before).
    """
    lines = [
        "Finite-time check, eq. (34): once the sliding variable is in its band "
        "(t_reach), |e| should reach zero within t_s = β/(l(β−α)) "
        "|e(t_reach)|^(1−α/β); the last column is the time eq. (34) gives to the "
        "tolerance the measurement stops at."
        if explain
        else "Finite-time check, eq. (34):",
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


def estimate_table(runs: list[RunSummary]) -> str:
    """The controllers that estimate f, against TSMC: what the estimate buys.

    One row per run that logs an estimate of the lumped uncertainty (a BEL's
    MO, an observer's f̂): the EC-based RMS(EC − estimate) / RMS(EC) over
    the steady part (1 for an estimate that stays zero), when the runs
    logged the true f (``log.f_true``) also RMS(f − estimate) / RMS(f) and
    the best constant's RMS(f − mean f) / RMS(f), and its chattering (TV)
    and RMS tracking error relative to the group's first TSMC run. "" when
    the group has no such run or no TSMC run.

    Args:
        runs: the runs of one (scenario, plant) group, ablations included.
    """
    tsmc = next((r for r in runs if r.paper_role == "tsmc" and r.status == "ok"), None)
    estimating = [r for r in runs if ec_estimate_error(r.metrics) is not None]
    if tsmc is None or not estimating:
        return ""
    tv0 = mean_of(tsmc.metrics.get("tv_rate_Nm_per_s"))
    err0 = tsmc.metrics.get("rms_error_m")
    # Against the true f too when a run logged it (a record written before
    # the EC-based error had its own name holds that as f_estimate_error).
    true_f = any(
        "f_estimate_error_ec" in r.metrics
        and r.metrics.get("f_estimate_error") is not None
        for r in estimating
    )
    extra = " | RMS(f − estimate) / RMS(f) | RMS(f − mean f) / RMS(f)" if true_f else ""
    lines = [
        f"Estimates of the lumped uncertainty f, against {tsmc.controller} "
        "(steady part; EC, eq. 33, is the controller's measured f"
        + ("; f the true f, log.f_true" if true_f else "")
        + "):",
        "",
        f"| run | status | RMS(EC − estimate) / RMS(EC){extra} | TV / "
        f"{tsmc.controller}'s | RMS err / {tsmc.controller}'s |",
        "|---|---|---|---|---|" + ("---|---|" if true_f else ""),
    ]
    for run in estimating:
        m = run.metrics
        tv = mean_of(m.get("tv_rate_Nm_per_s"))
        err = m.get("rms_error_m")
        cells = ""
        if true_f:
            cells = (
                f"| {fmt(m.get('f_estimate_error'), '{:.3f}')} "
                f"| {fmt(m.get('f_constant_error'), '{:.3f}')} "
            )
        lines.append(
            f"| {run.controller} | {_status_cell(run)} "
            f"| {fmt(ec_estimate_error(m), '{:.2f}')} "
            f"{cells}"
            f"| {fmt(_ratio(tv, tv0), '{:.3g}')} "
            f"| {fmt(_ratio(err, err0), '{:.2f}')} |"
        )
    return "\n".join(lines)


def _ratio(value, reference):
    if value is None or not reference:
        return None
    return float(value) / float(reference)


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
        status = _status_cell(run)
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
    text = (
        f"{run.controller} **failed** at t = {run.failure_time:.3f} s: {run.failure}."
    )
    traction = _traction(run)
    if traction:
        text += f" It {traction}."
    return text + " Its plots show only the valid part, marked."


def status_story(run: RunSummary) -> str:
    """One line on a run's status and its reason (failures with traction numbers).

    Args:
        run: the run.
    """
    if run.status == "failed":
        return failure_story(run)
    word = {"ok": "tracked", "not_converged": "**did not converge**"}[run.status]
    reason = run.reason.removeprefix("tracked: ")
    return f"{run.controller} {word}: {reason}."


def _status_cell(run: RunSummary) -> str:
    """ "ok", "not_converged" or "failed <t> s"."""
    if run.status == "failed" and run.failure_time is not None:
        return f"failed {run.failure_time:.3f} s"
    return run.status


#: The summary table's columns: header, unit, metric, format.
_COLUMNS = (
    ("settle", "[s]", "settling_time_s", "{:.2f}"),
    ("RMS err", "[m]", "rms_error_m", "{:.3g}"),
    ("final err", "[m]", "final_error_m", "{:.3g}"),
    ("peak τ", "[N m]", "peak_torque_Nm", "{:.3g}"),
    ("demand", "[N m]", "peak_torque_demand_Nm", "{:.3g}"),
    ("TV", "[N m/s]", "tv_rate_Nm_per_s", "{:.3g}"),
    ("HF share", "[-]", "hf_power_share", "{:.2f}"),
    ("sat", "[s]", "time_saturated_s", "{:.2f}"),
    ("slip", "[m/s]", "peak_slip_m_s", "{:.3g}"),
)
# Per-wheel metrics shown by their largest wheel, the others by their mean.
_LARGEST = {"peak_torque_Nm", "peak_slip_m_s"}


def summary_table(runs: list[RunSummary], *, markdown: bool = False) -> str:
    """The metrics that matter, one row per run (Markdown or plain text).

    The plain text table fits 100 columns: one block per (scenario, plant),
    headers over units, no HF share. The Markdown table has scenario and
    plant columns only when the runs are of more than one group. A metric
    that does not apply (slip on the ideal plant, which has none) shows "–".

    Args:
        runs: the runs to list, in row order.
        markdown: a Markdown table if True; otherwise plain text with
            space-padded columns.
    """
    columns = _COLUMNS if markdown else [c for c in _COLUMNS if c[0] != "HF share"]

    def cells(run):
        m = run.metrics
        row = []
        for _, _, key, pattern in columns:
            value = m.get(key)
            if isinstance(value, list):
                value = max_of(value) if key in _LARGEST else mean_of(value)
            row.append(fmt(value, pattern))
        return row

    if markdown:
        # Under a group's heading its scenario and plant go without saying.
        where = len({(r.scenario, r.plant) for r in runs}) > 1
        header = [*(["scenario", "plant"] if where else []), "controller", "status"]
        header += [f"{name} {unit}" for name, unit, _, _ in columns]
        out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        for run in runs:
            row = [run.scenario, run.plant] if where else []
            row += [run.controller, _status_cell(run), *cells(run)]
            out.append("| " + " | ".join(row) + " |")
        return "\n".join(out)
    names = ["controller", "status"] + [c[0] for c in columns]
    units = ["", ""] + [c[1] for c in columns]
    blocks = []
    for group in dict.fromkeys((r.scenario, r.plant) for r in runs):
        mine = [r for r in runs if (r.scenario, r.plant) == group]
        rows = [[r.controller, _status_cell(r), *cells(r)] for r in mine]
        widths = [
            max(len(n), len(u), *(len(row[i]) for row in rows))
            for i, (n, u) in enumerate(zip(names, units, strict=True))
        ]
        lines = [f"{group[0]} scenario, {group[1]} plant"]
        for values in (names, units, *rows):
            lines.append(
                "  ".join(
                    v.ljust(w) for v, w in zip(values, widths, strict=True)
                ).rstrip()
            )
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


__all__ = [
    "ablation_table",
    "claims_table",
    "estimate_table",
    "failure_story",
    "finite_time_table",
    "status_story",
    "status_table",
    "summary_table",
    "write_report",
]
