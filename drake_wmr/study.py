"""The paper's study: run each controller on each scenario and plant, measure,
plot, replay, and say plainly which of the paper's claims held.

:func:`run_study` writes, under ``out``::

    <scenario>/<plant>/<controller>.npz, .csv   results (atomic writes)
    <scenario>/<plant>/figures/*.png            Figures 4-10 and more
    <scenario>/<plant>/replay_<controller>.html one Meshcat replay per run
    <scenario>/<plant>/replay_all.html          the three robots side by side
    metrics.json                                every metric of every run
    report.md                                   tables, figures, verdicts
"""

import dataclasses
import json
import math
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from drake_wmr.metrics import compute_metrics, peak_abs
from drake_wmr.results import SimulationResult, atomic_write
from drake_wmr.scenario import Scenario, load_scenario
from drake_wmr.simulation import simulate

CONTROLLER_LABELS = {"smc": "SMC", "tsmc": "TSMC", "bel_tsmc": "BEL-TSMC"}

#: Two values count as "about equal" when they differ by less than this share.
SIMILAR = 0.25

#: MO "approximates f" when RMS(EC − MO) is below this share of RMS(EC).
APPROXIMATES = 0.5


def _tsmc_smoothed(c):
    return dataclasses.replace(
        c, tsmc=dataclasses.replace(c.tsmc, switching="smoothed")
    )


def _bel_off(c):
    # BEL-TSMC's own TSMC part (ρ0, eq. 41) with no learner: BelTsmcGains is
    # a TsmcGains, so it drives the plain TSMC.
    return dataclasses.replace(c, tsmc=c.bel_tsmc)


def _bel_sign(c):
    return dataclasses.replace(
        c, bel_tsmc=dataclasses.replace(c.bel_tsmc, switching="sign")
    )


#: Ablation variants: name -> (controller kind, change of the controllers'
#: config, what it isolates). Together with TSMC and BEL-TSMC they separate
#: the effect of BEL from that of the smoothed switching (41) and of ρ0 < ρ.
ABLATIONS = {
    "tsmc_smoothed": (
        "tsmc",
        _tsmc_smoothed,
        "TSMC with the smoothed switching (41) at its own ρ: the effect of (41)",
    ),
    "bel_off": (
        "tsmc",
        _bel_off,
        "BEL-TSMC with BEL switched off (ρ0, eq. 41, no MO): the effect of BEL",
    ),
    "bel_tsmc_sign": (
        "bel_tsmc",
        _bel_sign,
        "BEL-TSMC with the sign switching (30) at ρ0: BEL without (41)",
    ),
}


@dataclass
class RunSummary:
    """One run of the study: where its files are and what it measured."""

    scenario: str
    plant: str
    controller: str
    status: str
    failure: str | None
    failure_time: float | None
    metrics: dict
    files: dict = field(default_factory=dict)
    wall_time_s: float = math.nan
    # Ablation variant (a key of ABLATIONS), or None for the paper's controller.
    variant: str | None = None


@dataclass
class StudyResult:
    """All runs of a study, the verdicts per (scenario, plant), the report path."""

    runs: list[RunSummary]
    verdicts: dict
    out: str
    report: str
    wall_time_s: float
    # Runs of the ABLATIONS variants (empty when the study ran without them).
    ablations: list[RunSummary] = field(default_factory=list)


def run_study(
    scenarios: list[str | Scenario],
    plants: list[str],
    out: str,
    *,
    duration: float | None = None,
    replay: bool = True,
    ablation: bool = True,
    jobs: int = 1,
    progress: Callable[[str], None] | None = print,
) -> StudyResult:
    """Run every controller of every scenario on every plant; write all outputs.

    Args:
        scenarios: built-in names ("paper", "field"), YAML paths or Scenarios.
        plants: any of "contact", "ideal".
        out: output directory (created).
        duration: override every scenario's run length [s].
        replay: write Meshcat HTML replays.
        ablation: also run the variants of :data:`ABLATIONS` (results under
            ``<scenario>/<plant>/ablation/``, a table in the report).
        jobs: simulations run in this many processes at once.
        progress: called with one line per finished run (None: silent).
    """
    start = time.perf_counter()
    loaded = [s if isinstance(s, Scenario) else load_scenario(s) for s in scenarios]
    tasks = [
        (scenario.with_plant(plant), controller, duration, None)
        for scenario in loaded
        for plant in plants
        for controller in scenario.compare
    ]
    if ablation:
        # On each scenario's own plant (paper: ideal, field: contact), where
        # its comparison is meant to be made.
        tasks += [
            (_variant(scenario, change), kind, duration, name)
            for scenario in loaded
            if scenario.robot.plant in plants
            for name, (kind, change, _) in ABLATIONS.items()
        ]
    say = progress or (lambda line: None)
    results: list[SimulationResult] = []
    groups = [(scenario, plant) for scenario in loaded for plant in plants]
    pool = ProcessPoolExecutor(max_workers=jobs) if jobs > 1 else _InlinePool()
    try:
        futures = [pool.submit(_run_task, task) for task in tasks]
        # Scenarios are dataclasses (unhashable): groups are known by position.
        members = [
            [i for i, task in enumerate(tasks) if _task_in_group(task, *group)]
            for group in groups
        ]
        done: dict[int, SimulationResult] = {}
        renders = []
        # Render each (scenario, plant) as soon as its runs are in, while the
        # other groups still simulate.
        for (scenario, plant), indices in zip(groups, members, strict=True):
            for index in indices:
                if index not in done:
                    done[index] = futures[index].result()
                    results.append(done[index])
                    say(_progress_line(done[index], len(results), len(tasks)))
            group = [done[i] for i in indices if "variant" not in done[i].metadata]
            folder = os.path.join(out, scenario.name, plant)
            title = f"{scenario.name} scenario, {plant} plant"
            renders.append(pool.submit(_render_group, (group, folder, title, replay)))
        outputs = [render.result() for render in renders]
        groups = [
            (scenario, plant, [r for r in results if _in_group(r, scenario, plant)])
            for scenario, plant in groups
        ]
    finally:
        pool.shutdown()

    runs, verdicts, ablations = [], {}, []
    for (scenario, plant, mine), files in zip(groups, outputs, strict=True):
        folder = os.path.join(out, scenario.name, plant)
        gains = _surface_gains(scenario)
        group = [r for r in mine if "variant" not in r.metadata]
        group_runs = [_summarize(r, folder, gains, None) for r in group]
        ablations += [
            _summarize(
                r, os.path.join(folder, "ablation"), gains, r.metadata["variant"]
            )
            for r in mine
            if "variant" in r.metadata
        ]
        for run in group_runs:
            run.files["figures"] = files["figures"]
            if replay:
                run.files["replay"] = files["replays"][run.controller]
                run.files["replay_all"] = files["replay_all"]
        verdicts[f"{scenario.name}/{plant}"] = judge_claims(group_runs)
        runs.extend(group_runs)

    wall = time.perf_counter() - start
    payload = {
        "runs": [_run_record(r) for r in runs],
        "ablations": [
            {**_run_record(r), "variant": r.variant, "meaning": ABLATIONS[r.variant][2]}
            for r in ablations
        ],
        "verdicts": verdicts,
    }
    atomic_write(
        os.path.join(out, "metrics.json"),
        lambda handle: json.dump(_jsonable(payload), handle, indent=2),
        binary=False,
    )
    report = write_report(runs, verdicts, loaded, out, wall, ablations)
    return StudyResult(runs, verdicts, out, report, wall, ablations)


class _InlinePool:
    """The part of an executor run_study uses, running each call at once."""

    class _Done:
        def __init__(self, value):
            self._value = value

        def result(self):
            return self._value

    def submit(self, function, argument):
        return self._Done(function(argument))

    def shutdown(self):
        pass


def _task_in_group(task, scenario: Scenario, plant: str) -> bool:
    return task[0].name == scenario.name and task[0].robot.plant == plant


def _in_group(result: SimulationResult, scenario: Scenario, plant: str) -> bool:
    return result.scenario == scenario.name and result.plant == plant


def _render_group(task) -> dict:
    """Figures (and replays) of one (scenario, plant) group; returns the paths."""
    from drake_wmr.plots import plot_overview, plot_study

    group, folder, title, replay = task
    figures = plot_study(group, os.path.join(folder, "figures"), title_prefix=title)
    figures["overview"] = plot_overview(
        group, os.path.join(folder, "figures", "overview.png")
    )
    files = {"figures": figures}
    if replay:
        import gc

        from pydrake.geometry import Meshcat, MeshcatParams

        from drake_wmr.replay import write_replay

        # One Meshcat for the group's replays: starting one costs ~0.6 s.
        meshcat = Meshcat(MeshcatParams(host="localhost", port=0))
        try:
            files["replays"] = {
                result.controller: write_replay(
                    [result],
                    os.path.join(folder, f"replay_{result.controller}.html"),
                    meshcat=meshcat,
                )
                for result in group
            }
            files["replay_all"] = write_replay(
                group, os.path.join(folder, "replay_all.html"), meshcat=meshcat
            )
        finally:
            del meshcat
            gc.collect()
    return files


def _run_record(run: "RunSummary") -> dict:
    return {
        "scenario": run.scenario,
        "plant": run.plant,
        "controller": run.controller,
        "status": run.status,
        "failure": run.failure,
        "failure_time_s": run.failure_time,
        "wall_time_s": run.wall_time_s,
        "metrics": run.metrics,
    }


def _variant(scenario: Scenario, change) -> Scenario:
    return dataclasses.replace(scenario, controllers=change(scenario.controllers))


def _summarize(result: SimulationResult, folder: str, gains: dict, variant):
    """Save one result, compute its metrics, return its RunSummary."""
    stem = result.controller if variant is None else variant
    files = {
        "npz": result.save(os.path.join(folder, f"{stem}.npz")),
        "csv": result.save_csv(os.path.join(folder, f"{stem}.csv")),
    }
    metrics = compute_metrics(result.as_mapping(), **gains[result.controller])
    metrics["traction_limit_Nm"] = result.metadata.get("traction_limit_Nm")
    metrics["torque_limit_Nm"] = result.metadata.get("torque_limit")
    metrics["peak_torque_demand_Nm"] = _max(
        peak_abs(result.signals["wheel_torque_demand"])
    )
    metrics["real_time_factor"] = result.metadata.get("real_time_factor")
    metrics["bel_rms_ec"] = _rms_after(
        result.t, result.signals["ec"], metrics.get("steady_from_s")
    )
    return RunSummary(
        result.scenario,
        result.plant,
        result.controller,
        result.status,
        result.failure,
        result.failure_time,
        metrics,
        files,
        result.metadata.get("wall_time_s", math.nan),
        variant,
    )


def _rms_after(t, values, t0) -> float | None:
    """RMS of the vector norm of ``values`` over t ≥ t0 (None if all zero)."""
    if t0 is None or not len(t):
        return None
    rows = np.asarray(values)[np.asarray(t) >= t0]
    if not len(rows) or not np.any(rows):
        return None
    return float(np.sqrt(np.mean(np.sum(rows.reshape(len(rows), -1) ** 2, axis=1))))


def judge_claims(runs: list[RunSummary]) -> dict:
    """The paper's claims checked on one (scenario, plant) group of runs.

    Returns claim -> {"held": True | False | None, "why": text with numbers}.
    ``None`` means the claim could not be judged (a run is missing or failed).

    Claims (section 5 and the abstract):
      finite_time: TSMC and BEL-TSMC bring the position error into the band
          and keep it there (settling time exists) before the run ends.
      chattering_order: chattering (total variation of the wheel torques per
          second, over the steady part) is BEL-TSMC < TSMC < SMC.
      bel_as_fast_as_tsmc: BEL-TSMC settles within 25 % of TSMC's time.
      faster_than_smc: both terminal controllers settle before SMC.
      bel_learns_f: MO approximates f (Remark 4.2): over the steady part,
          RMS(EC − MO) < 50 % of RMS(EC), EC being the estimate of f (33).
    """
    by = {r.controller: r for r in runs}
    verdicts = {}
    failed = [r for r in runs if r.status != "ok"]
    failed_note = (
        (
            "cannot compare: "
            + ", ".join(
                f"{CONTROLLER_LABELS.get(r.controller, r.controller)} failed at "
                f"t = {r.failure_time:.2f} s"
                for r in failed
            )
        )
        if failed
        else None
    )

    def settle(kind):
        run = by.get(kind)
        if run is None or run.status != "ok":
            return None
        return run.metrics.get("settling_time_s")

    def chatter(kind):
        run = by.get(kind)
        if run is None or run.status != "ok":
            return None
        values = run.metrics.get("tv_rate_Nm_per_s")
        return None if values is None else sum(values) / len(values)

    terminal = [k for k in ("tsmc", "bel_tsmc") if k in by]
    if not terminal:
        verdicts["finite_time"] = {"held": None, "why": "no terminal controller ran"}
    else:
        parts, held = [], True
        for kind in terminal:
            run = by[kind]
            t_settle = settle(kind)
            label = CONTROLLER_LABELS[kind]
            if run.status != "ok":
                held = False
                parts.append(f"{label} failed at t = {run.failure_time:.2f} s")
            elif t_settle is None:
                held = False
                final = run.metrics.get("final_error_m")
                parts.append(
                    f"{label} never stayed within the band (final {final:.3g} m)"
                )
            else:
                parts.append(f"{label} within the band from t = {t_settle:.2f} s")
        verdicts["finite_time"] = {"held": held, "why": "; ".join(parts)}

    values = {k: chatter(k) for k in ("smc", "tsmc", "bel_tsmc")}
    if any(v is None for v in values.values()):
        verdicts["chattering_order"] = {
            "held": None,
            "why": failed_note or "a run is missing: cannot compare chattering",
        }
    else:
        held = values["bel_tsmc"] < values["tsmc"] < values["smc"]
        verdicts["chattering_order"] = {
            "held": held,
            "why": "torque total variation per second (mean of both wheels): "
            + ", ".join(
                f"{CONTROLLER_LABELS[k]} {v:.1f} N m/s" for k, v in values.items()
            ),
        }

    t_bel, t_tsmc, t_smc = settle("bel_tsmc"), settle("tsmc"), settle("smc")
    if t_bel is None or t_tsmc is None:
        verdicts["bel_as_fast_as_tsmc"] = {
            "held": None if failed_note else False,
            "why": failed_note
            or f"settling times: BEL-TSMC {_fmt(t_bel)}, TSMC {_fmt(t_tsmc)}",
        }
    else:
        held = abs(t_bel - t_tsmc) <= SIMILAR * max(t_tsmc, 1e-9)
        verdicts["bel_as_fast_as_tsmc"] = {
            "held": held,
            "why": f"settling times: BEL-TSMC {t_bel:.2f} s, TSMC {t_tsmc:.2f} s",
        }
    if t_bel is None or t_tsmc is None:
        verdicts["faster_than_smc"] = {
            "held": None if failed_note else False,
            "why": failed_note or "a terminal controller did not settle",
        }
    else:
        held = t_smc is None or (t_bel < t_smc and t_tsmc < t_smc)
        verdicts["faster_than_smc"] = {
            "held": held,
            "why": f"settling times: SMC {_fmt(t_smc)}, TSMC {t_tsmc:.2f} s, "
            f"BEL-TSMC {t_bel:.2f} s",
        }
    bel = by.get("bel_tsmc")
    error = size = None
    if bel is not None and bel.status == "ok":
        error = bel.metrics.get("bel_rms_approx_error")
        size = bel.metrics.get("bel_rms_ec")
    if error is None or size is None:
        verdicts["bel_learns_f"] = {
            "held": None,
            "why": failed_note or "no BEL-TSMC run with a non-zero EC",
        }
    else:
        verdicts["bel_learns_f"] = {
            "held": error < APPROXIMATES * size,
            "why": f"steady part: RMS(EC − MO) = {error:.3g} against "
            f"RMS(EC) = {size:.3g} (N, N m)",
        }
    return verdicts


CLAIM_TEXT = {
    "finite_time": "TSMC and BEL-TSMC converge in finite time",
    "chattering_order": "BEL-TSMC chatters less than TSMC, both less than SMC",
    "bel_as_fast_as_tsmc": "BEL-TSMC converges about as fast as TSMC",
    "faster_than_smc": "TSMC and BEL-TSMC converge faster than SMC",
    "bel_learns_f": "BEL's output MO approximates the lumped uncertainty f",
}


def write_report(runs, verdicts, scenarios, out, wall, ablations=()) -> str:
    """Write ``out/report.md``: metrics tables, verdicts, figures, failures."""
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
            lines += ["", f"Replay of the three robots side by side: [{rel}]({rel})"]
        lines.append("")
    path = os.path.join(out, "report.md")
    atomic_write(path, lambda h: h.write("\n".join(lines) + "\n"), binary=False)
    return path


def finite_time_table(runs: list[RunSummary]) -> str:
    """Eq. (34) per channel: time from reaching |s| ≤ band to |e| ≤ tol."""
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
        if run.controller == "smc" or run.status != "ok":
            continue
        checks = run.metrics.get("finite_time") or []
        for channel, check in zip(("v", "w"), checks, strict=False):
            lines.append(
                f"| {CONTROLLER_LABELS[run.controller]} | {channel} "
                f"| {_fmt(check.get('t_reach_s'), '{:.3f}')} "
                f"| {_fmt(check.get('e_at_reach'), '{:.3g}')} "
                f"| {_fmt(check.get('measured_s'), '{:.3f}')} "
                f"| {_fmt(check.get('predicted_s'), '{:.3f}')} "
                f"| {_fmt(check.get('predicted_to_tol_s'), '{:.3f}')} |"
            )
    return "\n".join(lines)


def ablation_table(runs: list[RunSummary], ablations: list[RunSummary]) -> str:
    """TSMC, BEL-TSMC and their variants side by side (what causes what)."""
    lines = [
        "Ablation: where the chattering reduction and the speed come from.",
        "",
        "| run | what it isolates | status | settle 1 cm [s] | TV [N m/s] "
        "| HF share | final err [m] |",
        "|---|---|---|---|---|---|---|",
    ]
    rows = [
        (CONTROLLER_LABELS[r.controller], "the paper's controller", r)
        for r in runs
        if r.controller != "smc"
    ]
    rows += [(a.variant, ABLATIONS[a.variant][2], a) for a in ablations]
    for name, meaning, run in rows:
        m = run.metrics
        status = (
            run.status if run.status == "ok" else f"failed {run.failure_time:.2f} s"
        )
        lines.append(
            f"| {name} | {meaning} | {status} | {_fmt(m.get('settling_time_s'))} "
            f"| {_fmt(_mean(m.get('tv_rate_Nm_per_s')), '{:.3g}')} "
            f"| {_fmt(_mean(m.get('hf_power_share')), '{:.2f}')} "
            f"| {_fmt(m.get('final_error_m'), '{:.3g}')} |"
        )
    return "\n".join(lines)


def failure_story(run: RunSummary) -> str:
    """What happened to a failed run, with the traction numbers of the contact plant."""
    m = run.metrics
    text = (
        f"{CONTROLLER_LABELS.get(run.controller, run.controller)} **failed** at "
        f"t = {run.failure_time:.3f} s: {run.failure}."
    )
    traction = m.get("traction_limit_Nm")
    demand = m.get("peak_torque_demand_Nm")
    if traction is not None and demand is not None:
        text += (
            f" It demanded up to {demand:.3g} N m per wheel against a traction limit "
            f"of {traction:.3g} N m"
        )
        onset = m.get("slip_onset_s")
        peak_slip = _max(m.get("peak_slip_m_s"))
        if onset is not None:
            text += (
                f"; the wheels lost traction at t = {onset:.3f} s (slip up to "
                f"{peak_slip:.3g} m/s)"
            )
        text += "."
    return text + " Its plots show only the valid part, marked."


def summary_table(runs: list[RunSummary], *, markdown: bool = False) -> str:
    """The metrics that matter, one row per run (Markdown or plain text)."""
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
                CONTROLLER_LABELS.get(run.controller, run.controller),
                status,
                _fmt(m.get("settling_time_s")),
                _fmt(m.get("rms_error_m"), "{:.3g}"),
                _fmt(m.get("final_error_m"), "{:.3g}"),
                _fmt(_max(m.get("peak_torque_Nm")), "{:.3g}"),
                _fmt(m.get("peak_torque_demand_Nm"), "{:.3g}"),
                _fmt(_mean(m.get("tv_rate_Nm_per_s")), "{:.3g}"),
                _fmt(_mean(m.get("hf_power_share")), "{:.2f}"),
                _fmt(m.get("time_saturated_s"), "{:.2f}"),
                _fmt(_max(m.get("peak_slip_m_s")), "{:.3g}"),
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


def _run_task(task) -> SimulationResult:
    scenario, controller, duration, variant = task
    result = simulate(scenario, controller, duration=duration, raise_on_failure=False)
    if variant is not None:
        result.metadata["variant"] = variant
    return result


def _progress_line(result: SimulationResult, index: int, total: int) -> str:
    end = result.t[-1] if len(result.t) else 0.0
    variant = result.metadata.get("variant")
    label = result.label if variant is None else f"{result.label} [{variant}]"
    status = (
        "ok"
        if result.ok
        else f"FAILED at {result.failure_time:.2f} s: {result.failure}"
    )
    rtf = result.metadata.get("real_time_factor", math.nan)
    return (
        f"[{index}/{total}] {label}: {end:.2f} s simulated, "
        f"{rtf:.1f}x real time, {status}"
    )


def _surface_gains(scenario: Scenario) -> dict:
    """Per controller, the surface parameters the finite-time check needs."""
    c = scenario.controllers
    return {
        "smc": {"l": list(c.smc.l), "alpha": 3, "beta": 5},
        "tsmc": {"l": list(c.tsmc.l), "alpha": c.tsmc.alpha, "beta": c.tsmc.beta},
        "bel_tsmc": {
            "l": list(c.bel_tsmc.l),
            "alpha": c.bel_tsmc.alpha,
            "beta": c.bel_tsmc.beta,
        },
    }


def _max(values):
    if values is None:
        return None
    values = [v for v in values if v is not None and not math.isnan(v)]
    return max(values) if values else None


def _mean(values):
    if values is None:
        return None
    values = [v for v in values if v is not None and not math.isnan(v)]
    return sum(values) / len(values) if values else None


def _fmt(value, pattern: str = "{:.2f}") -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return pattern.format(value)


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value
