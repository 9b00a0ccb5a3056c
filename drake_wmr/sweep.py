"""Sweeps: many runs of a sweep spec on dask.distributed, into one table.

:func:`run_sweep` expands a :class:`~drake_wmr.sweep_spec.SweepSpec` into its
runs, skips those already in the store under ``out``, and runs the rest on a
dask cluster: by default a ``LocalCluster`` of one single-threaded worker
process per CPU (the Python controllers hold the GIL, so threads would not
help), or an existing cluster by its scheduler's address. Workers receive
plain scenario data and build their diagrams themselves; nothing of Meshcat
runs on them.

Each run is isolated:

- a run that raises, or that the failure monitor stops, is a ``failed`` row
  with its message;
- a run still running after its wall-time limit is a ``failed`` row ("took
  longer than ...") and its worker is restarted (that stops it);
- a run whose worker dies is run once more; if its worker dies again it is a
  ``failed`` row ("its worker died twice ...");
- a run waiting behind another on its worker dies with it, but that death is
  not counted against it (nor any when the sweep restarted the worker): it is
  run again as it was;
- a cluster with no worker alive for two minutes gets new workers (the
  sweep's own LocalCluster) or stops the sweep (``scheduler``:
  :class:`NoWorkersLeft`, every finished run stored).

Every finished run is stored at once (:class:`~drake_wmr.sweep_store.ResultStore`),
so a sweep that is killed, even by SIGKILL, resumes where it stopped when run
again into the same ``out``: stored runs are skipped, none is run twice. On
Ctrl-C (or SIGTERM through ``drake-wmr``) the sweep cancels its queued runs,
closes its cluster within a few seconds and raises :class:`SweepInterrupted`;
while the cluster runs the signal is held and raised in the sweep's own loop
(:mod:`drake_wmr.interrupts`), and its workers start with SIGINT blocked.

One sweep at a time writes into an ``out`` (:meth:`ResultStore.lock`); a
store file that cannot be read is moved aside and its runs run again. The
cluster listens on 127.0.0.1 only, its dashboard too.
"""

import contextlib
import gc
import json
import logging
import math
import os
import signal
import time
from collections.abc import Callable
from typing import NamedTuple

import dask
import pandas as pd
from distributed import Client, LocalCluster, wait
from distributed.client import FutureCancelledError
from tqdm import tqdm

from drake_wmr.interrupts import HeldInterrupts, sigint_blocked
from drake_wmr.limits import process_count, read_input
from drake_wmr.results import SimulationResult
from drake_wmr.runs import run_metrics
from drake_wmr.scenario import Scenario
from drake_wmr.simulation import simulate
from drake_wmr.status import STATUSES
from drake_wmr.study import versions
from drake_wmr.sweep_report import write_sweep_report
from drake_wmr.sweep_spec import (
    RunTask,
    SweepSpec,
    expand,
    load_sweep_spec,
    run_wall_time_limit,
    validated_spec,
)
from drake_wmr.sweep_store import ResultStore
from drake_wmr.systems.validation import fail, require
from drake_wmr.tables import metrics_table

#: Columns every row has, first in the table, in this order.
ROW_COLUMNS = (
    "run_id",
    "index",
    "sweep",
    "part",
    "controller",
    "sample",
    "status",
    "reason",
    "failure",
    "failure_time_s",
    "wall_time_s",
    "seed",
    "scenario_hash",
    "overrides",
)
#: Columns that measure this machine, not the run: they differ between reruns.
TIMING_COLUMNS = ("wall_time_s", "real_time_factor")

# How often the sweep looks for runs past their wall-time limit [s].
_POLL_PERIOD = 0.5
# How long closing the client, then the cluster, may take before the
# workers are killed [s].
_CLOSE_TIMEOUT = 3.0
# How long fetching a finished run's row may take [s] before the run is taken
# as lost with its worker (see _outcome): a row, even with its arrays on a
# loaded machine, comes in well under a second.
_FETCH_TIMEOUT = 30.0
# How long a sweep waits with no worker alive before it starts new ones (on
# its own LocalCluster) or stops (NoWorkersLeft, on a --scheduler) [s]: as
# long as dask waits for restarted workers (Client.restart_workers: 4x its 30 s
# connect timeout), twice the slowest restart seen (60 s, a worker importing
# Drake beside 8 busy processes on 2 CPUs).
_NO_WORKER_GRACE = 120.0
# The statuses whose arrays come back, by the spec's ``arrays``.
_KEEP = {"none": (), "failed": ("failed",), "not_ok": ("failed", "not_converged")}


def run_sweep(
    spec: SweepSpec | str,
    out: str,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    limit: int | None = None,
    store_format: str = "parquet",
    bar: bool = False,
    progress: Callable[[str], None] | None = None,
    report: bool = True,
    run_function: Callable[[Scenario, str], SimulationResult] | None = None,
    cluster: "SweepCluster | None" = None,
) -> pd.DataFrame:
    """Run every run of ``spec`` not yet stored under ``out``; return the table.

    Args:
        spec: a :class:`SweepSpec`, a built-in spec name (``robustness``) or
            the path of a spec YAML file.
        out: the sweep's directory: the store (``runs.parquet``), the arrays
            (``arrays/<run_id>.npz``), ``report.md`` and ``figures/``. Run
            again into the same ``out``, a sweep skips the runs it holds.
        scheduler: address of a running dask scheduler
            (``tcp://host:8786``); None starts a LocalCluster.
        workers: worker processes of the LocalCluster (default: the number
            of CPUs), at most one per run to do and
            :func:`~drake_wmr.limits.max_processes`; not allowed with
            ``scheduler``.
        limit: run only the first ``limit`` runs of the spec (a quick look);
            the runs after them are not even made.
        store_format: ``"parquet"`` or ``"csv"``.
        bar: show a progress bar (tqdm) on stderr: done of total, counts per
            status, runs per minute, time left.
        progress: called with a line per event (runs skipped, cluster
            started, the end); None: silent.
        report: write ``report.md`` and its figures at the end.
        run_function: ``f(scenario, controller) -> SimulationResult`` run on
            the workers (default: :func:`drake_wmr.simulation.simulate`
            without raising); it must be importable there, like any function
            a dask task calls.
        cluster: a :class:`SweepCluster` kept open across several sweeps (a
            tuning's candidates): the sweep runs on it and leaves it open
            (an interrupt closes it); not allowed with ``scheduler`` or
            ``workers``, which it has already.

    Returns:
        One row per run of the spec (up to ``limit``), in the spec's order:
        :data:`ROW_COLUMNS`, the swept values (one column per axis name and
        Monte Carlo path), every metric and the versions. Its
        ``attrs["timing"]`` holds ``cluster_start_s`` (starting or reaching
        the cluster), ``runs_s`` (first submission to last stored run) and
        ``runs`` (runs made in this call); zeros when none was to run.

    Raises:
        SweepInterrupted: on Ctrl-C (KeyboardInterrupt, or SIGTERM made one
            by ``drake-wmr``), after cancelling the queued runs and closing
            the cluster (its workers killed if they do not stop within a few
            seconds); every run that finished is in the store.
        NoWorkersLeft: the cluster at ``scheduler`` had no worker for two
            minutes (every run that finished is in the store). The sweep's
            own LocalCluster has its workers replaced instead.
        ConfigError: another sweep (another process, or another call in
            this one) is writing into ``out``: it holds ``out/.lock``.
        OSError: the store could not be written; its ``filename`` is the
            file (or ``out``).
    """
    source_text = None
    if not isinstance(spec, SweepSpec):
        spec, path = load_sweep_spec(spec)
        source_text = read_input(path, "sweep")
    validated_spec(spec)
    if limit is not None:
        require(
            isinstance(limit, int) and limit >= 1, "--limit", limit, "be at least 1"
        )
    _validate_workers(workers, scheduler)
    if cluster is not None:
        require(
            scheduler is None and workers is None,
            "cluster",
            cluster,
            "not be given with --scheduler or --workers (it has its own)",
        )
    say = progress or (lambda line: None)
    options = {
        "scheduler": scheduler,
        "workers": workers,
        "bar": bar,
        "run_function": run_function,
        "cluster": cluster,
    }
    tasks = expand(spec, limit)
    _check_columns(tasks)
    store = ResultStore(out, store_format)
    with store.lock():
        return _sweep(spec, tasks, store, source_text, say, report, options)


def _sweep(spec, tasks, store, source_text, say, report, options) -> pd.DataFrame:
    """:func:`run_sweep` once it holds the store's lock."""
    if source_text is not None:
        store.write_file("spec.yaml", source_text)
    stored = store.run_ids()
    for line in store.quarantined:
        say(line)
    todo = [task for task in tasks if task.run_id not in stored]
    say(
        f"sweep {spec.name}: {len(tasks)} runs, {len(tasks) - len(todo)} already "
        f"stored in {store.out}, {len(todo)} to run"
    )
    start = time.perf_counter()
    timing = {"cluster_start_s": 0.0, "runs_s": 0.0, "runs": len(todo)}
    if todo:
        if options["scheduler"] is None and options["cluster"] is None:
            # no more workers than runs to do
            options = dict(options)
            options["workers"] = process_count(
                "--workers", options["workers"] or os.cpu_count() or 1, len(todo)
            )
        # A worker restarted on a loaded machine can take a minute to come
        # back; the LocalCluster would close it after 15 s without (dask's
        # lost-worker-timeout) and never start it again.
        patience = {"distributed.deploy.lost-worker-timeout": f"{_NO_WORKER_GRACE}s"}
        try:
            with HeldInterrupts() as interrupts, dask.config.set(patience):
                finished = _execute(
                    spec, todo, len(tasks), store, interrupts, timing, say, options
                )
        except KeyboardInterrupt:  # held while the cluster closed: all stored
            finished = len(todo)
        if finished is not None:  # interrupted: the cluster is closed
            raise SweepInterrupted(
                len(tasks) - len(todo) + finished, len(tasks), store.out
            )
    try:
        return _finish_sweep(spec, tasks, store, say, report, start, timing, todo)
    except SweepInterrupted:
        raise
    except KeyboardInterrupt:  # while merging or reporting: every run is stored
        raise SweepInterrupted(len(tasks), len(tasks), store.out) from None


def _finish_sweep(spec, tasks, store, say, report, start, timing, todo):
    """Merge the store, make the table, write the report."""
    store.merge()
    table = sweep_table(store.read(), tasks)
    table.attrs["timing"] = timing
    wall = time.perf_counter() - start
    say(f"sweep {spec.name}: {_tally(table)}; {len(todo)} runs in {wall:.1f} s")
    if report:
        report_path = store.writing(
            lambda: write_sweep_report(table, spec, store.out, wall, len(todo))
        )
        say(f"report: {report_path}")
    return table


def _execute(spec, todo, total, store, interrupts, timing, say, options) -> int | None:
    """Run ``todo`` on the cluster; None, or the runs stored if interrupted.

    Signals are held (``interrupts``) from the start of the cluster to its
    close: an interrupt is raised only where the sweep waits for its runs,
    never inside dask's waiting, and not in the workers while they start
    (they inherit SIGINT blocked, and then ignore it).
    """
    start = time.perf_counter()
    kept = options["cluster"]
    if kept is None:
        with sigint_blocked():
            client = _client(options["scheduler"], options["workers"])
    else:
        client = kept.client
    timing["cluster_start_s"] = time.perf_counter() - start
    run, stopped = None, False
    try:
        run = _Execution(client, spec, todo, total, store, options, interrupts, say)
        interrupts.check()  # Ctrl-C while the cluster started
        if kept is None:
            say(f"dask: {_describe(client)}")
        run.execute()
        interrupts.check()
    except KeyboardInterrupt:  # Ctrl-C, or SIGTERM through drake-wmr
        stopped = True
        if run is not None:
            run.stop()
    except BaseException:
        if kept is None:
            _close(client, timeout=_CLOSE_TIMEOUT)
        raise
    if kept is None:
        _close(client, timeout=_CLOSE_TIMEOUT, kill=stopped)
    elif stopped:
        kept.close(kill=True)
    timing["runs_s"] = run.runs_s if run is not None else 0.0
    if not stopped:
        return None
    finished = run.finished if run is not None else 0
    # The nannies of an interrupted cluster keep multiprocessing queues (named
    # semaphores) in reference cycles; free them now, so that none is left for
    # multiprocessing's resource tracker to report as leaked however this
    # process ends (drake-wmr leaves by os._exit after an interrupt).
    del run, client
    gc.collect()
    return finished


class SweepInterrupted(KeyboardInterrupt):
    """A sweep stopped by Ctrl-C or SIGTERM, after keeping every finished run.

    Its queued runs were cancelled and its cluster closed; running the same
    sweep into the same ``out`` again resumes it. Its arguments are kept as
    attributes of the same names.

    Args:
        stored: runs of the sweep (up to its ``limit``) now in the store.
        total: runs of the sweep (up to its ``limit``).
        out: the sweep's directory.
    """

    def __init__(self, stored: int, total: int, out: str):
        super().__init__(
            f"interrupted: {stored} of {total} runs stored in {out}; run the same "
            "sweep again to resume"
        )
        self.stored, self.total, self.out = stored, total, out


class NoWorkersLeft(RuntimeError):
    """A sweep stopped because its ``--scheduler`` had no worker for a while.

    Every finished run is in the store; running the same sweep again, once
    the cluster has workers, resumes it. Its arguments are kept as
    attributes of the same names.

    Args:
        scheduler: the scheduler's address.
        stored: runs of the sweep (up to its ``limit``) now in the store.
        total: runs of the sweep (up to its ``limit``).
        out: the sweep's directory.
        grace: how long the cluster had no worker [s].
    """

    def __init__(self, scheduler: str, stored: int, total: int, out: str, grace: float):
        super().__init__(
            f"the dask scheduler at {scheduler} has had no worker for {grace:g} s: "
            f"stopped with {stored} of {total} runs stored in {out}; run the same "
            "sweep again once it has workers"
        )
        self.scheduler, self.stored, self.total = scheduler, stored, total
        self.out, self.grace = out, grace


def sweep_table(stored: pd.DataFrame, tasks: list[RunTask]) -> pd.DataFrame:
    """The stored rows of ``tasks``, in their order (runs not stored are left out).

    Args:
        stored: every stored row (:meth:`ResultStore.read`).
        tasks: the runs wanted.
    """
    order = {task.run_id: task.index for task in tasks}
    if not len(stored):
        return stored
    table = stored[stored["run_id"].isin(order)].copy()
    table["index"] = table["run_id"].map(order)
    return table.sort_values("index", kind="stable").reset_index(drop=True)


def execute_run(task: dict) -> dict:
    """Run one task on a worker; its outcome as plain data (never raises).

    Args:
        task: ``scenario``, ``controller``, ``keep`` (the statuses whose
            arrays come back, or ``"all"``) and ``run_function`` (None for
            :func:`drake_wmr.simulation.simulate`).

    Returns:
        ``status``, ``reason``, ``failure``, ``failure_time_s``,
        ``wall_time_s``, ``metrics`` (flat: one value per column) and
        ``result`` (the :class:`SimulationResult`, or None unless kept).
    """
    scenario, controller = task["scenario"], task["controller"]
    function = task["run_function"] or _simulate
    start = time.perf_counter()
    try:
        result = function(scenario, controller)
    except Exception as error:  # noqa: BLE001 (any error of one run fails that run)
        message = (
            f"the run raised {type(error).__name__}: {' '.join(str(error).split())}"
        )
        return {
            "status": "failed",
            "reason": message,
            "failure": message,
            "failure_time_s": None,
            "wall_time_s": time.perf_counter() - start,
            "metrics": {},
            "result": None,
        }
    entry = scenario.all_controllers()[result.controller]
    metrics = run_metrics(result, entry, scenario.tracking, scenario.change_times())
    keep = task["keep"] == "all" or result.status in task["keep"]
    return {
        "status": result.status,
        "reason": result.reason,
        "failure": result.failure,
        "failure_time_s": result.failure_time,
        "wall_time_s": result.metadata.get("wall_time_s", time.perf_counter() - start),
        "metrics": _flat_metrics(metrics),
        "result": result if keep else None,
    }


def _simulate(scenario: Scenario, controller: str) -> SimulationResult:
    return simulate(scenario, controller, raise_on_failure=False)


def _flat_metrics(metrics: dict) -> dict:
    """One value per table column (per-wheel metrics as ``_R``, ``_L``)."""
    record = {"metrics": metrics}
    record.update(dict.fromkeys(("scenario", "plant", "controller"), ""))
    record.update(dict.fromkeys(("controller_type", "status", "reason"), ""))
    record.update(dict.fromkeys(("failure", "failure_time_s", "wall_time_s")))
    table = metrics_table([record])
    skip = {*table.columns[:9], "finite_time"}  # nested: no flat form
    return {k: v for k, v in table.iloc[0].items() if k not in skip}


class SweepCluster:
    """A dask cluster (or a client of one) kept open across several sweeps.

    :func:`run_sweep` starts and closes its cluster on every call (1.5 to
    3 s, more on a loaded machine); a caller that runs many small sweeps in
    turn (:func:`drake_wmr.tune.run_tuning`, one per candidate) keeps one
    open instead and passes it as ``cluster``. Used as a context manager, it
    closes on leaving (its own LocalCluster's workers killed if they do not
    stop within a few seconds).

    Args:
        scheduler: address of a running dask scheduler; None starts a
            LocalCluster (:func:`local_cluster`).
        workers: worker processes of that LocalCluster (default: the number
            of CPUs), at most :func:`~drake_wmr.limits.max_processes`; not
            allowed with ``scheduler``.
    """

    def __init__(self, scheduler: str | None = None, workers: int | None = None):
        _validate_workers(workers, scheduler)
        start = time.perf_counter()
        with sigint_blocked():
            self.client = _client(scheduler, workers)
        #: Time to start or reach the cluster [s].
        self.start_s = time.perf_counter() - start
        self.closed = False

    def describe(self) -> str:
        """``N workers, T threads at ADDRESS``."""
        return _describe(self.client)

    def close(self, *, kill: bool = False) -> None:
        """Close the client and its own cluster (once; ``kill``: at once).

        Args:
            kill: kill the own cluster's workers before closing (an
                interrupt: their runs are cancelled anyway).
        """
        if not self.closed:
            self.closed = True
            _close(self.client, timeout=_CLOSE_TIMEOUT, kill=kill)

    def __enter__(self) -> "SweepCluster":
        return self

    def __exit__(self, kind, error, traceback) -> None:
        self.close(kill=kind is not None and issubclass(kind, KeyboardInterrupt))


def _client(scheduler: str | None, workers: int | None):
    """A dask Client: to ``scheduler``, or to a new LocalCluster it closes."""
    if scheduler is not None:
        try:
            return Client(scheduler, timeout="30s")
        except OSError as error:
            fail("--scheduler", scheduler, f"be a reachable dask scheduler ({error})")
    return _OwnedClient(local_cluster(workers or os.cpu_count() or 1))


def local_cluster(workers: int) -> LocalCluster:
    """The LocalCluster a sweep starts: ``workers`` single-threaded processes.

    A worker's death reaches the sweep after one try (it retries the run once
    itself), and while many runs are in flight each worker is given one at a
    time. With fewer (the end of a sweep) dask gives a worker more, which
    wait behind its run; the sweep counts a worker's death against the run
    it was running only.

    Args:
        workers: worker processes.
    """
    settings = {
        "distributed.scheduler.allowed-failures": 0,
        "distributed.scheduler.worker-saturation": 1.0,
    }
    with dask.config.set(settings):
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            # Any free port (never a clash), on loopback only: its HTTP server
            # (dask starts one even without bokeh) answers anyone, no auth.
            dashboard_address="127.0.0.1:0",
            silence_logs=logging.CRITICAL,
            preload=["drake_wmr.sweep_worker"],  # workers leave Ctrl-C to us
        )


class _OwnedClient(Client):
    """A Client of the LocalCluster it started (closed by :func:`_close`)."""

    def __init__(self, cluster):
        super().__init__(cluster)
        self.own_cluster = cluster


def _close(client: Client, *, timeout: float, kill: bool = False) -> None:
    """Close ``client`` and its own cluster, if any, within about ``timeout``.

    The nannies of an own cluster are told first not to restart a worker
    that ends. Its workers still running after the close are killed (a run
    holding its worker's thread does not let it close), or before it with
    ``kill`` (an interrupt: their runs are cancelled anyway), and the cluster
    is closed once more, which then ends at once: the nannies, seeing their
    workers gone, close and release what they hold (multiprocessing queues,
    whose named semaphores would otherwise be reported leaked at exit).
    """
    if kill:  # the comms the kill cuts are logged as errors: not ours to show
        _silence_dask_logs()
    cluster = getattr(client, "own_cluster", None)
    processes = _worker_processes(cluster) if cluster is not None else []
    if cluster is not None:
        for nanny in list(getattr(cluster, "workers", {}).values()):
            if hasattr(nanny, "close_gracefully"):
                with contextlib.suppress(Exception):
                    cluster.loop.add_callback(nanny.close_gracefully)
        if kill:
            _kill(processes)
    with contextlib.suppress(Exception):  # closing what is broken: go on
        client.close(timeout=timeout)
    if cluster is None:
        return
    with contextlib.suppress(Exception):  # a timeout: the kill below ends it
        cluster.close(timeout=timeout)
    if _kill(processes):
        with contextlib.suppress(Exception):
            cluster.close(timeout=timeout)


def _silence_dask_logs() -> None:
    """Silence dask's and tornado's loggers in this process for good (after an
    interrupt: the sweep's one line is what remains to say)."""
    names = [
        name
        for name in logging.root.manager.loggerDict
        if name.split(".")[0] in ("distributed", "tornado", "asyncio")
    ]
    for name in {"distributed", "tornado", "asyncio", *names}:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def _kill(processes) -> bool:
    """SIGKILL each of ``processes`` still running; whether any was."""
    killed = False
    for process in processes:
        # Only a process dask has not seen end: its pid is still its own.
        if process.is_alive() and process.pid:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.kill(process.pid, signal.SIGKILL)
                killed = True
    return killed


def _worker_processes(cluster) -> list:
    """The worker processes of a LocalCluster (dask's ``AsyncProcess``)."""
    found = []
    for nanny in list(getattr(cluster, "workers", {}).values()):
        process = getattr(getattr(nanny, "process", None), "process", None)
        if process is not None and hasattr(process, "is_alive"):
            found.append(process)
    return found


def _describe(client: Client) -> str:
    info = client.scheduler_info()
    threads = sum(w["nthreads"] for w in info["workers"].values())
    return f"{len(info['workers'])} workers, {threads} threads at {info['address']}"


class _Execution:
    """Runs ``todo`` on ``client``, storing each outcome as it comes.

    At most a few runs per worker are submitted at a time (more are
    submitted as runs finish; the number follows the cluster's workers): the
    scheduler holds little, an interrupt has little to cancel, and waiting
    looks at few futures.
    """

    def __init__(self, client, spec, todo, total, store, options, interrupts, say):
        self.client, self.spec, self.store = client, spec, store
        self.todo, self.total, self.bar = list(todo), total, options["bar"]
        self.interrupts, self.say = interrupts, say
        self.scheduler = options["scheduler"]
        self.no_worker_since = None  # the first poll that saw no worker alive
        keep = {
            "none": (),
            "failed": ("failed",),
            "not_ok": ("failed", "not_converged"),
        }
        self.keep = keep.get(spec.arrays, "all")
        self.run_function = options["run_function"]
        self.stopped = False  # by an interrupt
        self.arrays = os.path.join(store.out, "arrays")
        self.counts = dict.fromkeys(STATUSES, 0)
        self.versions = {
            f"version_{k.replace('-', '_')}": v for k, v in versions().items()
        }
        self.pending: dict = {}  # future -> _Submitted
        self.submitted = 0  # submissions so far
        self.restarted: set[str] = set()  # workers the sweep restarted
        self.held: dict = {}  # (worker, key) -> first poll that saw it there
        self.running: dict = {}  # (worker, key) -> first poll that saw it run
        self.finished = 0  # runs stored by this execution
        self.runs_s = 0.0  # first submission to last stored run [s]
        workers = len(client.scheduler_info().get("workers", {})) or 1
        self.window = 2 * workers + 2

    def execute(self) -> None:
        queue = iter(self.todo)
        start = time.perf_counter()
        self._fill(queue)
        last_check = start
        with tqdm(
            total=self.total,
            initial=self.total - len(self.todo),
            unit="run",
            desc=self.spec.name,
            disable=None if self.bar else True,
            leave=False,
        ) as meter:
            while self.pending:
                self.interrupts.check()  # the one place an interrupt is raised
                try:
                    done, _ = wait(
                        list(self.pending),
                        timeout=_POLL_PERIOD,
                        return_when="FIRST_COMPLETED",
                    )
                except TimeoutError:  # none finished: look at the running ones
                    done = []
                self._collect(done, meter, start)
                self._fill(queue)
                now = time.perf_counter()
                if now - last_check < _POLL_PERIOD:
                    continue
                last_check = now
                processing = self.client.processing()  # every worker, its runs
                self._check_workers(processing, now)
                self.window = 2 * max(len(processing), 1) + 2  # it may grow
                for worker, future, since in self._running(processing, now):
                    task = self.pending[future].task
                    limit = run_wall_time_limit(self.spec, task.scenario)
                    if now - since > limit:
                        self._restart(worker, future)
                        self._finish(task, _timed_out(limit), meter, start)
                        self._fill(queue)
        self.runs_s = time.perf_counter() - start

    def stop(self) -> None:
        """Cancel every submitted run (the store keeps what finished)."""
        self.stopped = True
        futures, self.pending = list(self.pending), {}
        with contextlib.suppress(Exception):
            self.client.cancel(futures, force=True)

    def _fill(self, queue) -> None:
        while len(self.pending) < self.window:
            task = next(queue, None)
            if task is None:
                return
            self._submit(task, 0)

    def _submit(self, task, attempt, spared=0) -> None:
        payload = {
            "scenario": task.scenario,
            "controller": task.controller,
            "keep": "all" if task.keep_arrays else self.keep,
            "run_function": self.run_function,
        }
        # A key of its own for each submission: dask may still hold the last.
        key = f"run-{task.run_id}-{attempt}" + (f"-spared{spared}" if spared else "")
        future = self.client.submit(execute_run, payload, key=key, pure=False)
        self.submitted += 1
        self.pending[future] = _Submitted(task, attempt, spared, self.submitted)

    def _collect(self, done, meter, start) -> None:
        """Store the runs of the finished futures ``done``, or submit them again.

        A worker that dies takes every run it holds with it: the one it was
        running and any waiting behind it. Its death counts against one of
        them only, the one it was running (:meth:`_first`), and against none
        if the sweep restarted it (to stop a run past its wall-time limit,
        already a row). The others are spared: submitted again as they were.
        """
        died = {}  # worker -> [(key, _Submitted)] of the runs that died with it
        for future in done:
            outcome = _outcome(future)
            if outcome is _LOST:  # dask runs it again: wait for it again
                continue
            submitted = self.pending.pop(future)
            if isinstance(outcome, _WorkerDied):
                died.setdefault(outcome.worker, []).append((future.key, submitted))
            else:
                self._finish(submitted.task, outcome, meter, start)
        for worker, runs in died.items():
            blamed = None if worker in self.restarted else self._first(worker, runs)
            for key, (task, attempt, spared, _) in runs:
                if key != blamed:
                    self._submit(task, attempt, spared + 1)
                elif attempt == 0:  # once more
                    self._submit(task, attempt + 1)
                else:
                    self._finish(task, _died_twice(), meter, start)

    def _first(self, worker: str, runs: list) -> str:
        """The key of the run ``worker`` runs first of ``runs`` (key, _Submitted).

        A worker runs one run at a time, and dask may give it more, which
        wait behind it. The one it runs is the one it has held longest (by
        the polls that saw it there), and of those it took at once the
        first submitted: a worker runs its tasks in the order they were
        submitted.
        """
        never = math.inf  # not seen there: it came after the ones seen
        key, _ = min(
            runs,
            key=lambda run: (self.held.get((worker, run[0]), never), run[1].number),
        )
        return key

    def _running(self, processing: dict, now: float) -> list:
        """(worker, future, since) of the run each worker is running.

        The run a worker is running is the one it runs first of ours
        (:meth:`_first`); ``since`` is the first poll that saw it so. The
        wall time of the runs waiting behind it has not started.

        Args:
            processing: :meth:`Client.processing` (worker -> its keys).
            now: the time of this poll [s].
        """
        by_key = {future.key: future for future in self.pending}
        ours = {
            worker: [(key, self.pending[by_key[key]]) for key in keys if key in by_key]
            for worker, keys in processing.items()
        }
        self.held = {
            (worker, key): self.held.get((worker, key), now)
            for worker, runs in ours.items()
            for key, _ in runs
        }
        running = {}
        for worker, runs in ours.items():
            if runs:
                first = (worker, self._first(worker, runs))
                running[first] = self.running.get(first, now)
        self.running = running
        return [(w, by_key[key], since) for (w, key), since in running.items()]

    def _check_workers(self, processing: dict, now: float) -> None:
        """Never wait on a cluster without workers.

        After :data:`_NO_WORKER_GRACE` with no worker alive (none with the
        scheduler, and on the sweep's own LocalCluster none still starting),
        the LocalCluster's workers are replaced (their nannies closed, as
        many new ones started), or on a ``--scheduler`` the sweep stops
        (:class:`NoWorkersLeft`).

        Args:
            processing: :meth:`Client.processing` (worker -> its keys).
            now: the time of this poll [s].
        """
        cluster = getattr(self.client, "own_cluster", None)
        starting = cluster is not None and any(
            process.is_alive() for process in _worker_processes(cluster)
        )
        if processing or starting:
            self.no_worker_since = None
            return
        if self.no_worker_since is None:
            self.no_worker_since = now
        if now - self.no_worker_since < _NO_WORKER_GRACE:
            return
        if cluster is None:
            stored = self.total - len(self.todo) + self.finished
            raise NoWorkersLeft(
                self.scheduler, stored, self.total, self.store.out, _NO_WORKER_GRACE
            )
        workers = max(len(cluster.worker_spec), 1)  # as many as it started with
        new = f"{workers} new worker" + ("s" if workers > 1 else "")
        self.say(f"dask: no worker alive for {_NO_WORKER_GRACE:g} s; starting {new}")
        cluster.scale(0)
        cluster.scale(workers)
        self.no_worker_since = now  # the new ones have as long to start

    def _restart(self, worker: str, future) -> None:
        """Stop the run of ``future`` on ``worker``: restart the worker.

        The runs waiting behind it on that worker die with it, spared
        (:meth:`_collect`: the worker is in ``restarted``).
        """
        self.pending.pop(future)
        future.cancel()
        self.restarted.add(worker)
        # Not raising if it comes back late (a loaded machine): its runs wait
        # for it, or go to the other workers. A worker gone since the poll
        # (dask then raises KeyError) has stopped the run already.
        with contextlib.suppress(KeyError):
            self.client.restart_workers([worker], raise_for_error=False)

    def _finish(self, task, outcome, meter, start) -> None:
        result = outcome.pop("result", None)
        if result is not None:
            path = os.path.join(self.arrays, f"{task.run_id}.npz")
            self.store.writing(lambda: result.save(path), path)
        self.store.append(_row(self.spec, task, outcome, self.versions))
        self.finished += 1
        self.counts[outcome["status"]] += 1
        minutes = (time.perf_counter() - start) / 60
        rate = self.finished / minutes if minutes > 0 else math.nan
        meter.set_postfix({**self.counts, "runs/min": f"{rate:.1f}"}, refresh=False)
        meter.update(1)


class _Submitted(NamedTuple):
    """A run submitted to the cluster, as :class:`_Execution` keeps it."""

    task: RunTask
    # Deaths of its worker counted against the run so far (0 or 1).
    attempt: int
    # Times it was spared: submitted again because its worker died for
    # another run's sake (see _Execution._collect).
    spared: int
    # Submissions of the execution up to this one: their order.
    number: int


class _WorkerDied(NamedTuple):
    """What :func:`_outcome` gives for a run whose worker died."""

    # The worker's address (None if dask did not say).
    worker: str | None


# What _outcome gives for a run whose result was lost with its worker before
# it was fetched: dask runs it again (its future is pending again).
_LOST = object()


def _outcome(future) -> dict | _WorkerDied | object:
    """The outcome of a finished future, :class:`_WorkerDied` or :data:`_LOST`.

    Args:
        future: a finished future of :func:`execute_run`.
    """
    try:
        # A result lost with its worker is computed again, and fetching it
        # would wait for that, with no worker maybe, and nothing else looked
        # after meanwhile (a hung run beside it, a cluster without workers).
        return future.result(timeout=_FETCH_TIMEOUT)
    except TimeoutError:
        return _LOST
    except FutureCancelledError as error:
        message = f"the run was cancelled ({error})"
    except Exception as error:  # noqa: BLE001 (a worker that died, or any other)
        if type(error).__name__ == "KilledWorker":
            worker = getattr(error, "last_worker", None)
            return _WorkerDied(getattr(worker, "address", None))
        detail = " ".join(str(error).split())
        message = f"the run raised {type(error).__name__}: {detail}"
    return _failed(message)


def _died_twice() -> dict:
    return _failed(
        "its worker died twice (the run kills the process it runs in, e.g. a "
        "crash in native code or running out of memory)"
    )


def _failed(message: str) -> dict:
    return {
        "status": "failed",
        "reason": message,
        "failure": message,
        "failure_time_s": None,
        "wall_time_s": None,
        "metrics": {},
    }


def _timed_out(limit: float) -> dict:
    message = (
        f"took longer than the wall-time limit of {limit:g} s (stopped; its "
        "worker was restarted)"
    )
    return {**_failed(message), "wall_time_s": limit}


def _row(spec: SweepSpec, task: RunTask, outcome: dict, version_columns: dict) -> dict:
    """The table row of one finished run."""
    row = {
        "run_id": task.run_id,
        "index": task.index,
        "sweep": spec.name,
        "part": task.part,
        "controller": task.controller,
        "sample": task.sample,
        **{k: outcome[k] for k in ("status", "reason", "failure", "failure_time_s")},
        "wall_time_s": outcome["wall_time_s"],
        "seed": task.scenario.random_seed,
        "scenario_hash": task.scenario_hash,
        "overrides": json.dumps(task.overrides),
    }
    row.update(task.swept)
    row.update(outcome["metrics"])
    row.update(version_columns)
    return row


def _check_columns(tasks: list[RunTask]) -> None:
    """Swept-value columns must not take the name of a column of every row."""
    for task in tasks[:1]:
        for name in task.swept:
            if name in ROW_COLUMNS:
                fail("grid name", name, f"not be one of {', '.join(ROW_COLUMNS)}")


def _tally(table: pd.DataFrame) -> str:
    if not len(table):
        return "no runs"
    counts = table["status"].value_counts()
    return ", ".join(f"{int(counts.get(s, 0))} {s}" for s in STATUSES)


def _validate_workers(workers: int | None, scheduler: str | None) -> None:
    """Refuse a ``--workers`` below 1, above the maximum, or with a scheduler."""
    if workers is None:
        return
    require(
        isinstance(workers, int) and workers >= 1, "--workers", workers, "be at least 1"
    )
    process_count("--workers", workers, 1)  # refused above the maximum
    require(
        scheduler is None,
        "--workers",
        workers,
        "not be given with --scheduler (the cluster has its own workers)",
    )


__all__ = [
    "ROW_COLUMNS",
    "TIMING_COLUMNS",
    "NoWorkersLeft",
    "SweepCluster",
    "SweepInterrupted",
    "execute_run",
    "local_cluster",
    "run_sweep",
    "sweep_table",
]
