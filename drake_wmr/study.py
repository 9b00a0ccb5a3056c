"""The paper's study: run each controller on each scenario and plant, measure,
plot, replay, and say plainly which of the paper's claims held.

This module runs the study; :mod:`drake_wmr.claims` judges the claims and
:mod:`drake_wmr.report` writes the report. :func:`run_study` writes, under
``out``::

    <scenario>/<plant>/<controller>.npz, .csv   results (atomic writes)
    <scenario>/<plant>/figures/*.png            Figures 4-10 and more
    <scenario>/<plant>/replay_<controller>.html one Meshcat replay per run
    <scenario>/<plant>/replay_all.html          the robots overlaid
    <scenario>/<plant>/ablation/                the scenario's ablation entries
    metrics.json                                every metric of every run
    report.md                                   tables, figures, verdicts

The controllers compared are the scenario's named ``controllers`` entries;
its ``ablation`` entries run on the scenario's own plant and are tabled
apart.
"""

import gc
import json
import math
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams

from drake_wmr.claims import judge_claims
from drake_wmr.metrics import compute_metrics, peak_abs
from drake_wmr.plots import plot_overview, plot_study
from drake_wmr.replay import write_replay
from drake_wmr.report import write_report
from drake_wmr.results import SimulationResult, atomic_write
from drake_wmr.runs import RunSummary, max_of
from drake_wmr.scenario import Scenario, load_scenario
from drake_wmr.simulation import simulate


@dataclass
class StudyResult:
    """All runs of a study, the verdicts per (scenario, plant), the report path."""

    runs: list[RunSummary]
    verdicts: dict
    out: str
    report: str
    wall_time_s: float
    # Runs of the scenarios' ablation entries (empty without them).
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
        ablation: also run each scenario's ``ablation`` entries, on the
            scenario's own plant (results under ``<scenario>/<plant>/ablation/``,
            a table in the report).
        jobs: simulations run in this many processes at once.
        progress: called with one line per finished run (None: silent).
    """
    start = time.perf_counter()
    loaded = [s if isinstance(s, Scenario) else load_scenario(s) for s in scenarios]
    tasks = [
        (scenario.with_plant(plant), name, duration, False)
        for scenario in loaded
        for plant in plants
        for name in scenario.controllers
    ]
    if ablation:
        # On each scenario's own plant (paper: ideal, field: contact), where
        # its comparison is meant to be made.
        tasks += [
            (scenario, name, duration, True)
            for scenario in loaded
            if scenario.plant_name in plants
            for name in scenario.ablation
        ]
    say = progress or (lambda line: None)
    groups = [(scenario, plant) for scenario in loaded for plant in plants]
    members = [
        [i for i, task in enumerate(tasks) if _in_group(task, scenario, plant)]
        for scenario, plant in groups
    ]
    pool = ProcessPoolExecutor(max_workers=jobs) if jobs > 1 else _InlinePool()
    done: dict[int, SimulationResult] = {}
    try:
        futures = [pool.submit(_run_task, task) for task in tasks]
        renders = []
        # Render each (scenario, plant) as soon as its runs are in, while the
        # other groups still simulate.
        for (scenario, plant), indices in zip(groups, members, strict=True):
            for index in indices:
                done[index] = futures[index].result()
                say(_progress_line(done[index], tasks[index][3], len(done), len(tasks)))
            group = [done[i] for i in indices if not tasks[i][3]]
            folder = os.path.join(out, scenario.name, plant)
            title = f"{scenario.name} scenario, {plant} plant"
            renders.append(pool.submit(_render_group, (group, folder, title, replay)))
        outputs = [render.result() for render in renders]
    finally:
        pool.shutdown()

    runs, verdicts, ablations = [], {}, []
    for (scenario, plant), indices, files in zip(groups, members, outputs, strict=True):
        folder = os.path.join(out, scenario.name, plant)
        entries = scenario.all_controllers()
        group_runs = []
        for index in indices:
            result, variant = done[index], tasks[index][3]
            where = os.path.join(folder, "ablation") if variant else folder
            summary = _summarize(result, where, entries[result.controller], variant)
            (ablations if variant else group_runs).append(summary)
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
        "ablations": [{**_run_record(r), "meaning": r.description} for r in ablations],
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


def _in_group(task, scenario: Scenario, plant: str) -> bool:
    # Scenarios are dataclasses (unhashable): groups are known by name.
    return task[0].name == scenario.name and task[0].plant_name == plant


def _render_group(task) -> dict:
    """Figures (and replays) of one (scenario, plant) group; returns the paths."""
    group, folder, title, replay = task
    figures = plot_study(group, os.path.join(folder, "figures"), title_prefix=title)
    figures["overview"] = plot_overview(
        group, os.path.join(folder, "figures", "overview.png")
    )
    files = {"figures": figures}
    if replay:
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


def _run_record(run: RunSummary) -> dict:
    return {
        "scenario": run.scenario,
        "plant": run.plant,
        "controller": run.controller,
        "controller_type": run.controller_type,
        "status": run.status,
        "failure": run.failure,
        "failure_time_s": run.failure_time,
        "wall_time_s": run.wall_time_s,
        "metrics": run.metrics,
    }


def _summarize(result: SimulationResult, folder: str, entry, variant: bool):
    """Save one result, compute its metrics, return its RunSummary."""
    files = {
        "npz": result.save(os.path.join(folder, f"{result.controller}.npz")),
        "csv": result.save_csv(os.path.join(folder, f"{result.controller}.csv")),
    }
    surface = entry.terminal_surface()
    metrics = compute_metrics(result.as_mapping(), **(surface or {}))
    if surface is None:  # eq. (34) is about terminal surfaces only
        metrics["finite_time"] = None
    if not result.metadata.get("learner"):  # no MO, EC: no BEL metrics
        metrics["bel_rms_approx_error"] = None
        metrics["bel_rms_approx_error_full"] = None
    metrics["traction_limit_Nm"] = result.metadata.get("traction_limit_Nm")
    metrics["torque_limit_Nm"] = result.metadata.get("torque_limit")
    metrics["peak_torque_demand_Nm"] = max_of(
        peak_abs(result.signals["wheel_torque_demand"])
    )
    metrics["real_time_factor"] = result.metadata.get("real_time_factor")
    metrics["bel_rms_ec"] = _rms_after(
        result.t, result.signals["ec"], metrics.get("steady_from_s")
    )
    return RunSummary(
        scenario=result.scenario,
        plant=result.plant,
        controller=result.controller,
        controller_type=result.metadata.get("controller_type", ""),
        status=result.status,
        failure=result.failure,
        failure_time=result.failure_time,
        metrics=metrics,
        files=files,
        wall_time_s=result.metadata.get("wall_time_s", math.nan),
        variant=variant,
        description=entry.description,
        paper_role=result.metadata.get("paper_role"),
    )


def _rms_after(t, values, t0) -> float | None:
    """RMS of the vector norm of ``values`` over t ≥ t0 (None if all zero)."""
    if t0 is None or not len(t):
        return None
    rows = np.asarray(values)[np.asarray(t) >= t0]
    if not len(rows) or not np.any(rows):
        return None
    return float(np.sqrt(np.mean(np.sum(rows.reshape(len(rows), -1) ** 2, axis=1))))


def _run_task(task) -> SimulationResult:
    scenario, controller, duration, _ = task
    return simulate(scenario, controller, duration=duration, raise_on_failure=False)


def _progress_line(result: SimulationResult, variant: bool, index: int, total: int):
    end = result.t[-1] if len(result.t) else 0.0
    label = f"{result.label} [ablation]" if variant else result.label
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


__all__ = ["StudyResult", "run_study"]
