"""Sweep throughput: runs per minute with 1 and 2 workers, and the scaling.

``drake-wmr bench --sweep`` runs the same small sweep (``runs`` runs of TSMC on
the ``field`` scenario, each with its own ``random_seed`` so none is skipped)
on the ideal and the contact plant, on a LocalCluster of 1 and then 2 workers
(:func:`drake_wmr.sweep.local_cluster`, as a sweep starts it), into a
temporary directory, and reports three things apart:

- **cluster start**: starting the LocalCluster and connecting to it;
- **first runs**: a warm-up sweep of one run per worker (each worker's first
  imports and first diagram);
- **steady state**: the timed sweep on the warm workers, from its first
  submission to its last stored run (``run_sweep``'s ``timing``), in runs per
  minute, and the scaling efficiency (rate with 2 workers / (2 × rate with
  1)).

On a shared machine the figures move with what else runs: where
``/proc/stat`` exists, each line also says how many cores other processes
kept busy during the steady-state window on average (the machine's busy CPU
time less that of the sweep's own processes, parent and workers).
"""

import os
import resource
import tempfile
import time

from distributed import Client

from drake_wmr import scenario as scenario_module
from drake_wmr.sweep import local_cluster, run_sweep
from drake_wmr.sweep_spec import GridAxis, SweepPart, SweepSpec
from drake_wmr.tune import run_tuning


def bench_spec(plant: str, seeds: range, *, duration: float, scenario: str = "field"):
    """The bench's sweep: TSMC on ``scenario`` once per seed in ``seeds``.

    Args:
        plant: "contact" or "ideal".
        seeds: the ``random_seed`` of each run (distinct seeds, distinct runs).
        duration: simulated time per run [s].
        scenario: the base scenario (its TSMC entry is run).
    """
    plant_tag = "!ContactPlant {}" if plant == "contact" else "!IdealPlant {}"
    return SweepSpec(
        name=f"bench_{plant}",
        base=scenario,
        set=[f"duration={duration!r}", f"plant={plant_tag}"],
        controllers=["TSMC"],
        parts={
            "seeds": SweepPart(grid=[GridAxis(path="random_seed", values=list(seeds))])
        },
    )


def sweep_throughput(
    plant: str, workers: int, *, runs: int, duration: float, scenario: str = "field"
) -> dict:
    """Time a sweep of ``runs`` runs on a new LocalCluster of ``workers``.

    Args:
        plant: "contact" or "ideal".
        workers: worker processes of the LocalCluster.
        runs: runs in the timed sweep.
        duration: simulated time per run [s].
        scenario: the base scenario (its TSMC entry is run).

    Returns:
        ``cluster_start_s`` (start the cluster and connect), ``first_runs_s``
        (the warm-up sweep, one run per worker), ``steady_s`` (first
        submission to last stored run of the timed sweep),
        ``runs_per_min`` (``runs`` / ``steady_s``) and ``other_cores``
        (cores other processes kept busy meanwhile, on average; None
        without ``/proc/stat``).
    """
    start = time.perf_counter()
    cluster = local_cluster(workers)
    try:
        with Client(cluster) as client:
            client.wait_for_workers(workers)
            cluster_start = time.perf_counter() - start
            address = cluster.scheduler_address
            with tempfile.TemporaryDirectory(prefix="drake_wmr_sweep_bench_") as out:
                warm = bench_spec(
                    plant,
                    range(runs, runs + workers),
                    duration=duration,
                    scenario=scenario,
                )
                first = run_sweep(warm, out, scheduler=address, report=False)
                timed = bench_spec(
                    plant, range(runs), duration=duration, scenario=scenario
                )
                before = _busy_cpu_s(), _own_cpu_s(client)
                table = run_sweep(timed, out, scheduler=address, report=False)
                after = _busy_cpu_s(), _own_cpu_s(client)
    finally:
        cluster.close()
    steady = table.attrs["timing"]["runs_s"]
    others = None
    if before[0] is not None and after[0] is not None:
        busy = after[0] - before[0]
        others = max(0.0, busy - (after[1] - before[1])) / steady
    return {
        "cluster_start_s": cluster_start,
        "first_runs_s": first.attrs["timing"]["runs_s"],
        "steady_s": steady,
        "runs_per_min": runs / steady * 60,
        "other_cores": others,
    }


def _busy_cpu_s() -> float | None:
    """CPU time the whole machine has been busy [s] (None without /proc/stat)."""
    try:
        with open("/proc/stat", encoding="ascii") as handle:
            fields = [int(v) for v in handle.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)  # idle + iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def _own_cpu_s(client) -> float:
    """CPU time used so far by this process and the cluster's workers [s]."""
    usage = [_cpu_s(), *client.run(_cpu_s).values()]
    return sum(usage)


def _cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def run_sweep_bench(*, duration: float = 10.0, runs: int = 8, out=print) -> dict:
    """Measure and print; return {plant: {1: figures, 2: figures, "scaling": x}}.

    Args:
        duration: simulated time per run [s].
        runs: runs of the timed sweep (per plant and worker count).
        out: called with each printed line.

    Returns:
        Per plant: the :func:`sweep_throughput` figures with 1 and 2 workers
        and ``scaling``, the steady-state efficiency.
    """
    figures = {}
    out(
        f"drake-wmr bench --sweep: {runs} runs of {duration:g} s (TSMC, field) on "
        "warm workers, after a warm-up of one run per worker"
    )
    for plant in ("ideal", "contact"):
        row = {
            n: sweep_throughput(plant, n, runs=runs, duration=duration) for n in (1, 2)
        }
        row["scaling"] = row[2]["runs_per_min"] / (2 * row[1]["runs_per_min"])
        for n in (1, 2):
            f = row[n]
            others = (
                ""
                if f["other_cores"] is None
                else f"; other processes {f['other_cores']:.2f} cores"
            )
            out(
                f"{plant:8s} {n} worker{'s' if n > 1 else ' '}  cluster start "
                f"{f['cluster_start_s']:5.1f} s  first runs {f['first_runs_s']:5.1f} s"
                f"  steady {f['runs_per_min']:7.1f} runs/min ({runs} runs in "
                f"{f['steady_s']:.1f} s{others})"
            )
        out(
            f"{plant:8s} steady-state speed-up "
            f"{row[2]['runs_per_min'] / row[1]['runs_per_min']:4.2f}x, efficiency "
            f"{row['scaling']:4.0%}"
        )
        figures[plant] = row
    return figures


#: The tuning :func:`run_tune_bench` measures: TSMC's rho and K_p over a
#: Monte Carlo of the true mass, 0.5 s runs on the ideal plant (so the runs
#: are short and the parent's own work shows).
TUNE_BENCH_SPEC = """\
name: bench_tuning
base: field
set: [duration=0.5, "plant=!IdealPlant {{}}"]
controller: TSMC
budget: {budget}
population: 3
parameters:
  TSMC:
    - {{path: rho, min: 1.0, max: 30.0, scale: log, per_channel: false}}
    - {{path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}}
training:
  seed: 1
  parts:
    mc:
      monte_carlo:
        samples: {samples}
        parameters:
          robot.mass_scale: !Uniform {{min: 0.8, max: 1.4}}
validation:
  seed: 2
  parts:
    mc:
      monte_carlo:
        samples: {samples}
        parameters:
          robot.mass_scale: !Uniform {{min: 0.8, max: 1.4}}
"""


def run_tune_bench(
    *, budget: int = 6, samples: int = 8, repetitions: int = 2, out=print
) -> dict:
    """A small tuning's parent CPU per run, with the scenario-file cache
    (:data:`drake_wmr.scenario._PARSED`) on and off, interleaved.

    Each repetition runs the same tuning (:data:`TUNE_BENCH_SPEC`, 2 workers)
    into a fresh temporary directory once with the cache and once without
    (the order alternating), and prints the CPU seconds of this process per
    run made (``TuningResult.parent_cpu_per_run_s``: cluster start, the
    search, expanding each batch, the store; not the workers').

    Args:
        budget: candidates of each tuning.
        samples: training (and validation) runs per candidate.
        repetitions: pairs of tunings, with and without the cache.
        out: called with each printed line.

    Returns:
        ``{"cache": [ms per run, ...], "no cache": [...]}``.
    """
    figures = {"cache": [], "no cache": []}
    out(
        f"drake-wmr bench --tune: a tuning of TSMC (budget {budget}, {samples} "
        "runs per candidate, 0.5 s on the ideal plant, 2 workers), the parent "
        "process's CPU per run, the scenario-file cache on and off"
    )
    limit = scenario_module._PARSED_LIMIT
    with tempfile.TemporaryDirectory(prefix="drake_wmr_tune_bench_") as tmp:
        path = os.path.join(tmp, "bench_tuning.yaml")
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(TUNE_BENCH_SPEC.format(budget=budget, samples=samples))
        for repetition in range(repetitions):
            order = ("cache", "no cache")
            for mode in order if repetition % 2 == 0 else order[::-1]:
                scenario_module._PARSED.clear()
                scenario_module._PARSED_LIMIT = limit if mode == "cache" else 0
                try:
                    result = run_tuning(
                        path, os.path.join(tmp, f"{mode}-{repetition}"), workers=2
                    )
                finally:
                    scenario_module._PARSED_LIMIT = limit
                ms = 1000 * result.parent_cpu_per_run_s
                figures[mode].append(ms)
                out(
                    f"repetition {repetition + 1}  {mode:8s}  {result.runs} runs  "
                    f"parent CPU {ms:6.1f} ms per run"
                )
    cached, uncached = (min(figures[m]) for m in ("cache", "no cache"))
    out(
        f"best of {repetitions}: {cached:.1f} ms per run with the cache, "
        f"{uncached:.1f} without ({uncached / cached:.2f}x)"
    )
    return figures


__all__ = ["bench_spec", "run_sweep_bench", "run_tune_bench", "sweep_throughput"]
