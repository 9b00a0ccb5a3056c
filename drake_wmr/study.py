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

With ``jobs > 1`` the parent only schedules: the worker that simulates a run
writes its ``.npz`` and ``.csv`` and computes its metrics, and a group's
figures and replays are drawn by a worker as soon as its compared runs are
done, ahead of the runs still queued.
"""

import ctypes
import dataclasses
import datetime
import gc
import json
import logging
import math
import os
import shutil
import signal
import tempfile
import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams
from tqdm import tqdm

from drake_wmr.catalog import versions
from drake_wmr.claims import judge_claims
from drake_wmr.controllers import controller_metadata
from drake_wmr.interrupts import HeldInterrupts
from drake_wmr.plots import plot_overview, plot_study
from drake_wmr.replay import write_replay
from drake_wmr.report import write_report
from drake_wmr.results import (
    SimulationResult,
    atomic_write,
    empty_signals,
    remove_temporary_files,
)
from drake_wmr.runs import RunSummary, run_metrics
from drake_wmr.scenario import Scenario, dump_scenario, load_scenario, validated
from drake_wmr.simulation import controller_entry, simulate
from drake_wmr.status import STATUSES
from drake_wmr.systems.validation import fail
from drake_wmr.tables import write_metrics_csv

# How long the study waits for a run before it looks for an interrupt [s].
_POLL_PERIOD = 0.2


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
    # True if Ctrl-C or SIGTERM stopped the study (what finished is written).
    interrupted: bool = False
    # How many runs the study had (finished or not).
    tasks: int = 0


class ResultWriteError(RuntimeError):
    """A run's result file could not be written: ``path`` and ``reason``.

    Args:
        path: the file that could not be written.
        reason: why (the OS error, as text).
    """

    def __init__(self, path: str, reason: str):
        super().__init__(path, reason)  # args survive the trip from a worker
        self.path, self.reason = path, reason

    def __str__(self) -> str:
        return f"could not write {self.path}: {self.reason}"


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
    bar: bool = False,
    overwrite: bool = False,
    command: list[str] | None = None,
) -> StudyResult:
    """Run every controller of every scenario on every plant; write all outputs.

    Everything is written into a fresh directory beside ``out`` and moved to
    ``out`` only when complete, so ``out`` never holds a half-written study.
    An existing non-empty ``out`` is refused unless ``overwrite``.

    Args:
        scenarios: built-in names ("paper", "field"), YAML paths or Scenarios.
        plants: any of "contact", "ideal".
        out: output directory (created; refused if it is a file, or a
            non-empty directory without ``overwrite``).
        duration: override every scenario's run length [s] (the scenario
            files written with the results say so).
        replay: write Meshcat HTML replays.
        ablation: also run each scenario's ``ablation`` entries, on the
            scenario's own plant (results under ``<scenario>/<plant>/ablation/``,
            a table in the report).
        jobs: simulations run in this many processes at once.
        progress: called with one line per finished run, in the order they
            finish (None: silent).
        bar: show a progress bar (tqdm) on stderr: runs done of the total,
            statuses so far, the time left; with ``jobs=1`` also each run's
            simulated time.
        overwrite: replace an existing non-empty ``out``.
        command: the command line to record in ``provenance.json``.
    """
    start = time.perf_counter()
    loaded = [s if isinstance(s, Scenario) else load_scenario(s) for s in scenarios]
    if duration is not None:
        loaded = [validated(dataclasses.replace(s, duration=duration)) for s in loaded]
    final = prepare_output(out, overwrite)
    work = tempfile.mkdtemp(
        prefix=f".{os.path.basename(final)}.partial-{os.getpid()}-",
        dir=os.path.dirname(final),
    )
    try:
        study = _run_study(loaded, plants, work, replay, ablation, jobs, progress, bar)
        _write_provenance(work, loaded, plants, command)
        _move_into_place(work, final)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    for run in study.runs + study.ablations:
        run.files = _relocated(run.files, work, final)
    wall = time.perf_counter() - start
    return StudyResult(
        study.runs,
        study.verdicts,
        final,
        os.path.join(final, "report.md"),
        wall,
        study.ablations,
        study.interrupted,
        study.tasks,
    )


def prepare_output(out: str, overwrite: bool = False) -> str:
    """The absolute path of the study's output directory, checked before any work.

    Args:
        out: the directory asked for.
        overwrite: accept an existing non-empty directory (it is replaced).
    """
    if not isinstance(out, str) or not out.strip():
        fail("--out", out, "name a directory")
    final = os.path.abspath(out)
    if os.path.exists(final) and not os.path.isdir(final):
        fail("--out", out, "name a directory, not an existing file")
    if os.path.isdir(final) and os.listdir(final) and not overwrite:
        fail(
            "--out",
            out,
            "be a new or empty directory (it holds earlier results; pass "
            "--overwrite to replace them, or choose another --out)",
        )
    parent = os.path.dirname(final)
    try:
        os.makedirs(parent, exist_ok=True)
    except OSError as error:
        fail("--out", out, f"be in a directory that can be made ({error.strerror})")
    if not os.access(parent, os.W_OK):
        fail("--out", out, f"be in a writable directory ({parent} is not)")
    _remove_leftovers(final)
    return final


def _remove_leftovers(final: str) -> None:
    """Remove the partial directories of earlier studies into ``final`` that died.

    A study killed outright (SIGKILL) cannot clean up: its
    ``.<out>.partial-<pid>-*`` directory stays. The next study into the same
    ``out`` removes every one whose process is gone.
    """
    parent, base = os.path.dirname(final), os.path.basename(final)
    for name in os.listdir(parent):
        for kind in ("partial", "old"):
            prefix = f".{base}.{kind}-"
            if not name.startswith(prefix):
                continue
            pid = name[len(prefix) :].split("-", 1)[0]
            if pid.isdigit() and not _alive(int(pid)):
                shutil.rmtree(os.path.join(parent, name), ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _run_study(loaded, plants, out, replay, ablation, jobs, progress, bar):
    start = time.perf_counter()
    tasks = [
        (scenario.with_plant(plant), name, False)
        for scenario in loaded
        for plant in plants
        for name in scenario.controllers
    ]
    if ablation:
        # On each scenario's own plant (paper: ideal, field: contact), where
        # its comparison is meant to be made.
        tasks += [
            (scenario, name, True)
            for scenario in loaded
            if scenario.plant_name in plants
            for name in scenario.ablation
        ]
    groups = [(scenario, plant) for scenario in loaded for plant in plants]
    members = [
        [i for i, task in enumerate(tasks) if _in_group(task, scenario, plant)]
        for scenario, plant in groups
    ]
    done: dict[int, SimulationResult] = {}
    summaries: dict[int, RunSummary] = {}
    outputs: dict[int, dict] = {}
    counts = dict.fromkeys(STATUSES, 0)
    total = len(tasks) + len(groups)
    with tqdm(
        total=total,
        unit="step",
        desc="simulating",
        disable=None if bar else True,
        leave=False,
    ) as meter:

        def say(line):
            if progress is not None:
                (meter.write if bar else progress)(line)

        pool = (
            ProcessPoolExecutor(max_workers=jobs, initializer=_worker_init)
            if jobs > 1
            else None
        )
        interrupted = False
        # A group's figures need its compared runs only, not its ablation.
        remaining = [{i for i in indices if not tasks[i][2]} for indices in members]
        renders = deque()  # (group, job) ready to draw, taken before runs
        started = set()

        def queue_ready_renders():
            for g, left in enumerate(remaining):
                if not left and g not in started:
                    started.add(g)
                    job = _render_job(groups[g], members[g], tasks, done, out, replay)
                    renders.append((g, job))

        # With a pool, Ctrl-C and SIGTERM are held and raised where the loop
        # waits (drake_wmr.interrupts); without one, the run in this process
        # is interrupted at once.
        interrupts = HeldInterrupts()
        if pool is not None:
            interrupts.hold()
        try:
            queue_ready_renders()
            events = _scheduled(
                pool, jobs, tasks, out, renders, meter if bar else None, interrupts
            )
            for kind, key, value in events:
                meter.update(1)
                if kind == "render":
                    outputs[key] = value
                    continue
                # The worker wrote the run's files and measured it: a run
                # counts as done once its files are there.
                done[key], summaries[key] = value
                counts[value[0].status] += 1
                meter.set_postfix(counts, refresh=False)
                say(_progress_line(value[0], tasks[key][2], len(done), len(tasks)))
                if len(done) == len(tasks):
                    meter.set_description("figures and replays")
                for left in remaining:
                    left.discard(key)
                queue_ready_renders()
        except KeyboardInterrupt:
            # Ctrl-C or SIGTERM: stop at once, keep what is finished.
            interrupted = True
        finally:
            try:
                if pool is not None:
                    _stop_pool(pool)
                # What a killed worker left: its temporary files, and the
                # files of a run it wrote but could not report.
                remove_temporary_files(out)
                for index in set(range(len(tasks))) - set(done):
                    for path in _result_paths(tasks[index], out).values():
                        if os.path.exists(path):
                            os.unlink(path)
            finally:
                # The handlers are given back even when the clean-up fails;
                # a signal that came as the pool stopped after the last run
                # counts.
                interrupted = interrupts.release() or interrupted

    runs, verdicts, ablations = [], {}, []
    for g, ((scenario, plant), indices) in enumerate(zip(groups, members, strict=True)):
        folder = os.path.join(out, scenario.name, plant)
        files = outputs.get(g, {"figures": {}})
        group_runs = []
        finished = [i for i in indices if i in done]
        if not finished:
            continue
        os.makedirs(folder, exist_ok=True)
        for index in finished:
            variant = tasks[index][2]
            (ablations if variant else group_runs).append(summaries[index])
        for run in group_runs:
            run.files["figures"] = files["figures"]
            if replay and run.controller in files.get("replays", {}):
                run.files["replay"] = files["replays"][run.controller]
                run.files["replay_all"] = files["replay_all"]
        verdicts[f"{scenario.name}/{plant}"] = judge_claims(group_runs)
        runs.extend(group_runs)
        text = dump_scenario(scenario.with_plant(plant))
        atomic_write(
            os.path.join(folder, "scenario.yaml"),
            lambda handle, text=text: handle.write(text),
            binary=False,
        )

    wall = time.perf_counter() - start
    records = [_run_record(r) for r in runs]
    ablation_records = [{**_run_record(r), "meaning": r.description} for r in ablations]
    payload = {"runs": records, "ablations": ablation_records, "verdicts": verdicts}
    atomic_write(
        os.path.join(out, "metrics.json"),
        lambda handle: json.dump(_jsonable(payload), handle, indent=2),
        binary=False,
    )
    if records or ablation_records:
        write_metrics_csv(records + ablation_records, os.path.join(out, "metrics.csv"))
    note = (
        f"Interrupted: {len(done)} of {len(tasks)} runs finished; only those are "
        "here, and groups cut short have no figures."
        if interrupted
        else None
    )
    report = write_report(runs, verdicts, loaded, out, wall, ablations, note=note)
    study = StudyResult(runs, verdicts, out, report, wall, ablations)
    study.interrupted, study.tasks = interrupted, len(tasks)
    return study


def _worker_init() -> None:
    """In each worker: die with the parent, leave Ctrl-C to the parent.

    On Linux the kernel sends the worker SIGKILL when its parent dies, even
    by SIGKILL; elsewhere a watchdog thread exits when the parent is gone.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (AttributeError, OSError):
        pass

    def watchdog():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watchdog, daemon=True).start()


def _stop_pool(pool) -> None:
    """Cancel queued runs and kill running ones: nothing waits for them."""
    # The executor keeps its worker processes in _processes (and forgets them
    # on shutdown); kill them so a simulation in progress does not hold the
    # shutdown, or outlive us.
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.kill()
    for process in processes:
        process.join(timeout=5)


def _scheduled(pool, jobs, tasks, out, renders, meter, interrupts):
    """Run the tasks, and the renders the caller queues, as workers come free.

    Yields ``("run", index, (result, summary))`` as each run finishes (its
    files written by whoever ran it) and ``("render", group, files)`` as each
    render does. ``renders`` is a deque of ``(group, job)`` the caller appends
    to between yields; a queued render goes before any run not yet started,
    so a group's figures are drawn while the other runs simulate instead of
    after all of them. Without a pool, everything runs here in order; with
    one, a held interrupt (``interrupts``) is raised between waits.

    Raises:
        ResultWriteError: a run's file could not be written (its path named).
    """
    pending = deque(range(len(tasks)))
    if pool is None:
        while pending or renders:
            if renders:
                g, job = renders.popleft()
                yield "render", g, _render_group(job)
            else:
                index = pending.popleft()
                task = tasks[index]
                yield "run", index, _run_and_write(task, out, _time_meter(meter, task))
        return
    # At most one job per worker is handed to the pool: a render queued
    # later must not wait behind runs already submitted.
    running = {}
    while pending or renders or running:
        while len(running) < jobs and (pending or renders):
            if renders:
                g, job = renders.popleft()
                try:
                    running[pool.submit(_render_group, job)] = ("render", g, job)
                except BrokenProcessPool:  # a worker died: draw here instead
                    yield "render", g, _render_group(job)
            else:
                index = pending.popleft()
                try:
                    future = pool.submit(_run_and_write, tasks[index], out)
                except BrokenProcessPool as error:
                    yield "run", index, _failed_and_written(tasks[index], error, out)
                else:
                    running[future] = ("run", index, None)
        if not running:
            continue
        interrupts.check()
        finished, _ = wait(running, _POLL_PERIOD, FIRST_COMPLETED)
        for future in finished:
            kind, key, job = running.pop(future)
            try:
                value = future.result()
            except ResultWriteError:
                raise
            except Exception as error:  # noqa: BLE001 (e.g. its worker died)
                if kind == "run":
                    value = _failed_and_written(tasks[key], error, out)
                elif isinstance(error, BrokenProcessPool):  # draw here instead
                    value = _render_group(job)
                else:
                    raise
            yield kind, key, value


def _run_and_write(task, out: str, on_time=None):
    """Simulate one task, write its files and measure it (in a worker).

    Returns the result and its :class:`RunSummary`. A run that raises becomes
    a failed result; a file that cannot be written raises
    :class:`ResultWriteError` naming it.
    """
    result = _run_task(task, on_time)
    return result, _written(task, result, out)


def _failed_and_written(task, error, out: str):
    """(result, summary) of a run whose worker died with ``error``."""
    result = _failed_result(task, error)
    return result, _written(task, result, out)


def _written(task, result: SimulationResult, out: str) -> RunSummary:
    """Write ``result`` where its group's files go; return its RunSummary."""
    scenario, name, variant = task
    files = {}
    for kind, path in _result_paths(task, out).items():
        save = result.save if kind == "npz" else result.save_csv
        try:
            files[kind] = save(path)
        except (OSError, ValueError) as error:
            raise ResultWriteError(path, f"{type(error).__name__}: {error}") from error
    entry = scenario.all_controllers()[name]
    return _summarize(result, files, entry, variant, scenario)


def _result_paths(task, out: str) -> dict[str, str]:
    """The .npz and .csv files of one task's result under ``out``."""
    scenario, name, variant = task
    folder = os.path.join(out, scenario.name, scenario.plant_name)
    if variant:
        folder = os.path.join(folder, "ablation")
    return {ext: os.path.join(folder, f"{name}.{ext}") for ext in ("npz", "csv")}


def _time_meter(meter, task):
    """A callback showing a run's simulated time on ``meter`` (None: no meter)."""
    if meter is None:
        return None
    scenario, name, _ = task
    label = f"{scenario.name}/{scenario.plant_name}/{name}"
    duration = scenario.duration

    def show(t):
        meter.set_description(f"{label} {t:5.2f}/{duration:g} s", refresh=True)

    return show


def _render_job(group, indices, tasks, done, out, replay):
    """What :func:`_render_group` needs to draw one group's figures and replays."""
    scenario, plant = group
    # A run that raised before its first sample has nothing to draw.
    results = [done[i] for i in indices if not tasks[i][2] and len(done[i].t)]
    folder = os.path.join(out, scenario.name, plant)
    title = f"{scenario.name} scenario, {plant} plant"
    return results, folder, title, replay


def _write_provenance(out, loaded, plants, command) -> None:
    """``provenance.json``: what made these results (versions, scenarios, seeds)."""
    record = {
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(
            timespec="seconds"
        ),
        "command": list(command) if command is not None else None,
        "versions": versions(),
        "plants": list(plants),
        "scenarios": {
            s.name: {
                "random_seed": s.random_seed,
                "files": {p: f"{s.name}/{p}/scenario.yaml" for p in plants},
            }
            for s in loaded
        },
    }
    atomic_write(
        os.path.join(out, "provenance.json"),
        lambda handle: json.dump(record, handle, indent=2),
        binary=False,
    )


def _move_into_place(work: str, final: str) -> None:
    """Rename the finished ``work`` directory to ``final`` (replacing it)."""
    if os.path.isdir(final):
        old = tempfile.mkdtemp(
            prefix=f".{os.path.basename(final)}.old-{os.getpid()}-",
            dir=os.path.dirname(final),
        )
        os.rename(final, os.path.join(old, "previous"))
        os.rename(work, final)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.rename(work, final)


def _relocated(files, work, final):
    """``files`` (paths, or dicts of them) with the ``work`` prefix made ``final``."""
    if isinstance(files, dict):
        return {k: _relocated(v, work, final) for k, v in files.items()}
    if isinstance(files, str) and files.startswith(work):
        return final + files[len(work) :]
    return files


def _in_group(task, scenario: Scenario, plant: str) -> bool:
    # Scenarios are dataclasses (unhashable): groups are known by name.
    return task[0].name == scenario.name and task[0].plant_name == plant


def _render_group(task) -> dict:
    """Figures (and replays) of one (scenario, plant) group; returns the paths."""
    if not task[0]:  # every run of the group raised before its first sample
        return {"figures": {}}
    # Each saved figure is followed by a full garbage collection
    # (drake_wmr.plots.save_figure), which walks every object of the process,
    # Drake's and matplotlib's included: 0.07 s each here, 12 % of a group's
    # drawing. Frozen, what exists before drawing is not walked again.
    gc.collect()
    gc.freeze()
    try:
        return _draw_group(task)
    finally:
        gc.unfreeze()


def _draw_group(task) -> dict:
    group, folder, title, replay = task
    figures = plot_study(group, os.path.join(folder, "figures"), title_prefix=title)
    figures["overview"] = plot_overview(
        group, os.path.join(folder, "figures", "overview.png")
    )
    files = {"figures": figures}
    if replay:
        # One Meshcat for the group's replays: starting one costs ~0.6 s.
        # It serves nobody (offline rendering): keep its "listening" line quiet.
        drake_log = logging.getLogger("drake")
        level = drake_log.level
        drake_log.setLevel(logging.WARNING)
        try:
            meshcat = Meshcat(MeshcatParams(host="localhost", port=0))
        finally:
            drake_log.setLevel(level)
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
        "reason": run.reason,
        "failure": run.failure,
        "failure_time_s": run.failure_time,
        "wall_time_s": run.wall_time_s,
        "structure": run.structure,
        "step": run.step,
        "metrics": run.metrics,
    }


def _summarize(result: SimulationResult, files: dict, entry, variant: bool, scenario):
    """Compute one result's metrics; return its RunSummary (``files``: its paths)."""
    metrics = run_metrics(result, entry, scenario.tracking, scenario.change_times())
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
        reason=result.reason,
        structure=result.metadata.get("structure", ""),
        step=result.metadata.get("fused_step", ""),
    )


def _run_task(task, on_time=None) -> SimulationResult:
    """Simulate one task; a run that raises becomes a failed result, not a crash."""
    scenario, controller, _ = task
    try:
        return simulate(scenario, controller, raise_on_failure=False, progress=on_time)
    except Exception as error:  # noqa: BLE001 (any error of one run fails that run)
        return _failed_result(task, error)


def _failed_result(task, error) -> SimulationResult:
    """A failed result with no samples for a run that raised ``error``."""
    scenario, controller, _ = task
    message = f"the run raised {type(error).__name__}: {' '.join(str(error).split())}"
    result = SimulationResult(
        scenario=scenario.name,
        plant=scenario.plant_name,
        controller=controller,
        t=np.zeros(0),
        signals=empty_signals(0),
        status="failed",
        failure=message,
        failure_time=0.0,
        reason=message,
    )
    name, _ = controller_entry(scenario, controller)
    result.metadata.update(controller_metadata(scenario.all_controllers(), name))
    return result


def _progress_line(result: SimulationResult, variant: bool, index: int, total: int):
    end = result.t[-1] if len(result.t) else 0.0
    label = f"{result.label} [ablation]" if variant else result.label
    status = (
        f"FAILED at {result.failure_time:.2f} s: {result.reason}"
        if result.status == "failed"
        else f"{result.status}: {result.reason}"
    )
    rtf = result.metadata.get("real_time_factor", math.nan)
    return (
        f"[{index}/{total}] {label}: {end:.2f} s simulated, "
        f"{rtf:.1f}x real time ({_loop_name(result)}), {status}"
    )


def _loop_name(result: SimulationResult) -> str:
    """Which loop ran: "fused, compiled", "fused, python" or "modular"."""
    structure = result.metadata.get("structure", "")
    step = result.metadata.get("fused_step")
    return f"{structure}, {step}" if step else structure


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


__all__ = [
    "ResultWriteError",
    "StudyResult",
    "prepare_output",
    "run_study",
    "versions",
]
