"""Tuning: a controller entry's gains found by CMA-ES over a set of runs.

:func:`run_tuning` resolves a :class:`~drake_wmr.tune_spec.TuningSpec`,
then evaluates candidates: the start gains first, then CMA-ES's (the ``cma``
package, ask/tell, searching the unit coordinates of the tuned values within
their bounds). A candidate's objective is the mean cost of its runs of the
training set (:class:`~drake_wmr.tune_spec.Objective`); each candidate is a
sweep on the sweep engine (:func:`drake_wmr.sweep.run_sweep`, into
``out/runs``: its isolation, wall-time limits and store), all on one dask
cluster kept open (:class:`~drake_wmr.sweep.SweepCluster`).

Every evaluation is a row of ``out/evaluations.parquet``, rewritten
atomically after each. Run again into the same ``out``, a tuning replays
CMA-ES from the stored rows: the same seed asks the same candidates, a
stored candidate's objective is told without running it, and the search
goes on from the first candidate not stored (a killed candidate's runs
that finished are in the run store and are not run again either). The same
spec and seed give the same sequence of candidates. A larger ``budget``
continues a finished tuning.

At the end it runs the start and the best gains on the validation set, the
objective one step either side of the best along each coordinate
(sensitivity) and writes ``best.yaml`` (the base scenario with the tuned
entry) and ``report.md`` (:mod:`drake_wmr.tune_report`).
"""

import dataclasses
import functools
import hashlib
import json
import math
import os
import time
import warnings

import cma
import numpy as np
import pandas as pd
from tqdm import tqdm

from drake_wmr.catalog import versions
from drake_wmr.results import atomic_write
from drake_wmr.scenario import apply_overrides, dump_scenario
from drake_wmr.sweep import SweepCluster, run_sweep
from drake_wmr.sweep_spec import SweepSpec, expand
from drake_wmr.sweep_store import directory_lock
from drake_wmr.systems.validation import ConfigError, fail, require
from drake_wmr.tune_report import write_tuning_report
from drake_wmr.tune_spec import (
    WEIGHTS,
    Problem,
    TuningSpec,
    candidate_cost,
    load_tuning_spec,
    resolve,
    validated_tuning_spec,
)

#: The objective's parts: the weights of :class:`~drake_wmr.tune_spec.Objective`.
COST_PARTS = WEIGHTS
#: Kinds of evaluation rows.
KINDS = ("start", "search", "sensitivity", "validation")


@dataclasses.dataclass
class TuningResult:
    """What :func:`run_tuning` found and wrote."""

    # The controller entry tuned.
    controller: str
    # Tuned value per dimension label, at the best candidate.
    best: dict
    # Its training objective.
    best_objective: float
    # The start values and their training objective.
    start: dict
    start_objective: float
    # Every evaluation row (evaluations.parquet).
    evaluations: pd.DataFrame
    # The validation runs of the start and the best gains (their rows).
    validation: dict
    # Files written.
    best_yaml: str
    report: str
    # Runs made in this call, and the CPU seconds this process spent per run.
    runs: int
    parent_cpu_per_run_s: float


def run_tuning(
    spec: TuningSpec | str,
    out: str,
    *,
    controller: str | None = None,
    budget: int | None = None,
    seed: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    bar: bool = False,
    progress=None,
    run_function=None,
) -> TuningResult:
    """Tune ``spec``'s controller entry; write ``out``; return the result.

    Args:
        spec: a :class:`TuningSpec`, a built-in spec name (``field_robust``)
            or the path of a tuning spec YAML file.
        out: the tuning's directory: ``evaluations.parquet``, ``runs/`` (the
            run store), ``start.yaml``, ``best.yaml``, ``report.md`` and
            ``figures/``; run again into it, a tuning resumes.
        controller: the entry to tune (default: the spec's).
        budget: candidates to evaluate, the start included (default: the
            spec's).
        seed: the search's seed (default: the spec's).
        workers: worker processes of the LocalCluster (default: the CPUs).
        scheduler: address of a running dask scheduler instead.
        bar: show a progress bar (candidates, best so far) on stderr.
        progress: called with a line per event; None: silent.
        run_function: as for :func:`drake_wmr.sweep.run_sweep` (tests).

    Raises:
        TuningInterrupted: on Ctrl-C or SIGTERM through ``drake-wmr``;
            every finished evaluation and run is stored.
        ConfigError: a bad spec or option, or ``out`` holds evaluations of
            another spec or seed, or another tuning is writing into it.
    """
    cpu_start = time.process_time()
    spec_text = None
    if not isinstance(spec, TuningSpec):
        spec, path = load_tuning_spec(spec)
        with open(path, encoding="utf-8") as handle:
            spec_text = handle.read()
    spec = dataclasses.replace(spec)
    if budget is not None:
        require(
            isinstance(budget, int) and budget >= 1, "--budget", budget, "be at least 1"
        )
        spec.budget = budget
    if seed is not None:
        spec.seed = seed
    validated_tuning_spec(spec)
    problem = resolve(spec, controller)
    say = progress or (lambda line: None)
    out = os.path.abspath(out)
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as error:
        fail("--out", out, f"be a directory that can be made ({error.strerror})")
    notes: list[str] = []
    with directory_lock(out, out, notes, "tuning"):
        for line in notes:
            say(line)
        tuning = _Tuning(problem, out, say, run_function)
        if spec_text is not None:
            _write_text(os.path.join(out, "spec.yaml"), spec_text)
        _write_text(os.path.join(out, "start.yaml"), dump_scenario(problem.start))
        try:
            with SweepCluster(scheduler, workers) as cluster:
                tuning.cluster = cluster
                say(f"dask: {cluster.describe()}")
                tuning.search(bar)
                tuning.finish()
        except KeyboardInterrupt:
            raise TuningInterrupted(tuning.searched(), spec.budget, out) from None
        cpu = time.process_time() - cpu_start
        per_run = cpu / tuning.runs_made if tuning.runs_made else math.nan
        best_yaml = os.path.join(out, "best.yaml")
        _write_text(best_yaml, dump_scenario(tuning.best_scenario()))
        report = write_tuning_report(tuning, out, per_run)
        say(
            f"tuning {spec.name} ({problem.controller}): best objective "
            f"{tuning.best_row()['objective']:.4g} (start "
            f"{tuning.start_row()['objective']:.4g}); {tuning.runs_made} runs; "
            f"parent CPU {1000 * per_run:.1f} ms per run; report: {report}"
        )
        best, start = tuning.best_row(), tuning.start_row()
        return TuningResult(
            controller=problem.controller,
            best={d.label: float(best[d.label]) for d in problem.dimensions},
            best_objective=float(best["objective"]),
            start={d.label: float(start[d.label]) for d in problem.dimensions},
            start_objective=float(start["objective"]),
            evaluations=tuning.table(),
            validation=tuning.validation,
            best_yaml=best_yaml,
            report=report,
            runs=tuning.runs_made,
            parent_cpu_per_run_s=per_run,
        )


class TuningInterrupted(KeyboardInterrupt):
    """A tuning stopped by Ctrl-C or SIGTERM; every finished evaluation kept.

    Args:
        stored: search candidates in ``evaluations.parquet``.
        budget: the candidates asked for.
        out: the tuning's directory.
    """

    def __init__(self, stored: int, budget: int, out: str):
        super().__init__(
            f"interrupted: {stored} of {budget} candidates stored in {out}; run the "
            "same tuning again to resume"
        )
        self.stored, self.budget, self.out = stored, budget, out


class _Tuning:
    """The state of one tuning: its problem, rows, and evaluations."""

    def __init__(self, problem: Problem, out: str, say, run_function):
        self.problem, self.spec, self.out, self.say = problem, problem.spec, out, say
        self.run_function = run_function
        self.cluster = None
        self.path = os.path.join(out, "evaluations.parquet")
        self.store = os.path.join(out, "runs")
        self.runs_made = 0
        self.validation: dict = {}  # start, best -> validation runs
        self.sensitivity: dict = {}  # probe name -> its row
        self.labels = [d.label for d in problem.dimensions]
        self.spec_hash = self._spec_hash()
        self.versions = {
            f"version_{k.replace('-', '_')}": v for k, v in versions().items()
        }
        self.rows = self._stored_rows()
        self.best_value = math.inf

    # -- the search -------------------------------------------------------

    def search(self, bar: bool) -> None:
        """Evaluate the budget's candidates (stored ones are replayed)."""
        spec, problem = self.spec, self.problem
        x0 = problem.units([d.start for d in problem.dimensions])
        with tqdm(
            total=spec.budget,
            unit="candidate",
            desc=f"tune {problem.controller}",
            disable=None if bar else True,
            leave=False,
        ) as meter:
            self._candidate(0, "start", 0, x0, meter, start=True)
            if spec.budget == 1:
                return
            options = {
                "seed": spec.seed + 1,  # cma takes 0 as "seed from the clock"
                "bounds": [0.0, 1.0],
                "verbose": -9,
                "verb_log": 0,
                "verb_disp": 0,
            }
            if spec.population:
                options["popsize"] = spec.population
            strategy = _quiet(
                lambda: cma.CMAEvolutionStrategy(x0, spec.sigma0, options)
            )
            index, generation = 1, 1
            while index < spec.budget:
                asked = _seeded(spec.seed, generation, strategy.ask)
                values = []
                for x in asked[: spec.budget - index]:
                    row = self._candidate(index, "search", generation, list(x), meter)
                    values.append(row["objective"])
                    index += 1
                if len(values) == len(asked):
                    tell = functools.partial(strategy.tell, asked, values)
                    _seeded(spec.seed, -generation, tell)
                generation += 1

    def finish(self) -> None:
        """Sensitivity around the best, then start and best on validation."""
        best = self.best_row()
        units = json.loads(best["unit_coordinates"])
        step = self.spec.sensitivity_step
        for i, label in enumerate(self.labels):
            for sign, suffix in ((-1, "-"), (1, "+")):
                probe = list(units)
                probe[i] = min(max(units[i] + sign * step, 0.0), 1.0)
                if probe[i] == units[i]:
                    continue  # at the bound: no step that way
                name = f"{label}{suffix}"
                self.sensitivity[name] = self._evaluate(
                    "sensitivity", probe, probe=name
                )[0]
        for which, row in (("start", self.start_row()), ("best", best)):
            units = json.loads(row["unit_coordinates"])
            values = [float(row[label]) for label in self.labels]
            _, table = self._evaluate(
                "validation", units, probe=which, training=False, values=values
            )
            self.validation[which] = table

    # -- evaluations ------------------------------------------------------

    def _candidate(self, index, kind, generation, units, meter, start=False):
        stored = [r for r in self.rows if r["kind"] in ("start", "search")]
        stored = [r for r in stored if r["candidate"] == index]
        if stored:
            row = stored[0]
            if not np.allclose(json.loads(row["unit_coordinates"]), units, atol=1e-9):
                fail(
                    "--out",
                    self.out,
                    f"hold the evaluations of this spec and seed (its candidate "
                    f"{index} differs from the one this search asks; choose "
                    "another --out)",
                )
        else:
            exact = [d.start for d in self.problem.dimensions] if start else None
            row = self._evaluate(
                kind, units, candidate=index, generation=generation, values=exact
            )[0]
        self.best_value = min(self.best_value, row["objective"])
        meter.set_postfix({"best": f"{self.best_value:.4g}"}, refresh=False)
        meter.update(1)
        return row

    def _evaluate(
        self,
        kind,
        units,
        *,
        candidate=None,
        generation=None,
        probe=None,
        training=True,
        values=None,
    ):
        """(row, runs table) of the gains at ``units`` (or exactly ``values``,
        the start's: no round trip through the unit coordinates); a stored
        row is reused."""
        if values is None:
            values = self.problem.values(units)
        overrides = self.problem.overrides(values)
        key = _digest(json.dumps([kind, probe, overrides]))
        for row in self.rows:
            if kind in ("sensitivity", "validation") and row["key"] == key:
                if not training:  # its runs are stored: read them back
                    return row, self._runs(overrides, training)
                return row, None
        table = self._runs(overrides, training)
        cost = candidate_cost(table, self.spec.objective)
        row = {
            "candidate": candidate,
            "kind": kind,
            "generation": generation,
            "probe": probe,
            **dict(zip(self.labels, values, strict=True)),
            **cost,
            "runs": len(table),
            "unit_coordinates": json.dumps([float(u) for u in units]),
            "overrides": json.dumps(overrides),
            "key": key,
            "seed": self.spec.seed,
            "spec_hash": self.spec_hash,
            "controller": self.problem.controller,
            **self.versions,
        }
        self.rows.append(row)
        atomic_write(
            self.path,
            lambda handle: self.table().to_parquet(handle, index=False),
            binary=True,
        )
        if kind in ("search", "start"):
            shown = zip(self.labels, values, strict=True)
            self.say(
                f"candidate {candidate}: objective {row['objective']:.4g} "
                f"({', '.join(f'{n}={v:.4g}' for n, v in shown)})"
            )
        return row, table

    def _runs(self, overrides, training: bool) -> pd.DataFrame:
        tuning_set = self.spec.training if training else self.spec.validation
        sweep = SweepSpec(
            name=f"{self.spec.name}_{'training' if training else 'validation'}",
            base=os.path.join(self.out, "start.yaml"),
            set=[f"random_seed={tuning_set.seed}", *overrides],
            controllers=[self.problem.controller],
            parts=tuning_set.parts,
            wall_time_limit=self.spec.wall_time_limit,
        )
        table = run_sweep(
            sweep,
            self.store,
            cluster=self.cluster,
            report=False,
            run_function=self.run_function,
        )
        self.runs_made += table.attrs.get("timing", {}).get("runs", 0)
        return table

    # -- rows -------------------------------------------------------------

    def table(self) -> pd.DataFrame:
        """Every evaluation row, as stored."""
        return pd.DataFrame(self.rows)

    def searched(self) -> int:
        return sum(r["kind"] in ("start", "search") for r in self.rows)

    def search_rows(self) -> list[dict]:
        rows = [r for r in self.rows if r["kind"] in ("start", "search")]
        rows = [r for r in rows if r["candidate"] < self.spec.budget]
        return sorted(rows, key=lambda r: r["candidate"])

    def best_row(self) -> dict:
        """The search's best candidate (the first of equal objectives)."""
        return min(self.search_rows(), key=lambda r: (r["objective"], r["candidate"]))

    def start_row(self) -> dict:
        return next(r for r in self.rows if r["kind"] == "start")

    def best_scenario(self):
        best = self.best_row()
        scenario = apply_overrides(self.problem.start, json.loads(best["overrides"]))
        values = ", ".join(f"{n} = {float(best[n]):.4g}" for n in self.labels)
        scenario.description = (
            f"{scenario.description.strip()} Controller {self.problem.controller} "
            f"tuned by drake-wmr tune ({self.spec.name}, seed {self.spec.seed}, "
            f"budget {self.spec.budget}): {values}; training objective "
            f"{best['objective']:.4g}."
        ).strip()
        return scenario

    def _stored_rows(self) -> list[dict]:
        if not os.path.exists(self.path):
            return []
        try:
            frame = pd.read_parquet(self.path)
        except (OSError, ValueError) as error:
            raise ConfigError(
                f"--out {self.out}: {self.path} cannot be read ({error}); move it "
                "aside to start again"
            ) from None
        rows = [
            {k: (None if _missing(v) else v) for k, v in row.items()}
            for row in frame.to_dict("records")
        ]
        for row in rows:
            if row.get("spec_hash") != self.spec_hash:
                fail(
                    "--out",
                    self.out,
                    "hold the evaluations of this spec, controller and seed (its "
                    f"evaluations.parquet was made by another, {row.get('spec_hash')}"
                    f" against {self.spec_hash}; choose another --out)",
                )
            if row.get("candidate") is not None:
                row["candidate"] = int(row["candidate"])
        return rows

    def _spec_hash(self) -> str:
        """What makes the search's sequence: the start scenario, the training
        runs at the start, the dimensions, the objective and the search's
        settings (not the budget, which may grow, nor the validation set)."""
        spec = self.spec
        overrides = self.problem.overrides([d.start for d in self.problem.dimensions])
        scenario = dataclasses.replace(
            self.problem.start, random_seed=spec.training.seed
        )
        text = dump_scenario(apply_overrides(scenario, overrides))
        training = [
            (t.part, t.overrides) for t in _tasks_of(scenario, spec.training.parts)
        ]
        content = {
            "start": text,
            "training": training,
            "dimensions": [
                [d.label, dataclasses.asdict(d.parameter)]
                for d in self.problem.dimensions
            ],
            "objective": dataclasses.asdict(spec.objective),
            "seed": spec.seed,
            "sigma0": spec.sigma0,
            "population": spec.population,
        }
        return _digest(json.dumps(content, sort_keys=True))


def _tasks_of(scenario, parts) -> list:
    """The training runs' overrides (part, sample values): part of the hash."""
    path_free = SweepSpec(name="hash", base="field", parts=parts)
    # The base must be a source expand() can load; the draws depend only on
    # the seed and the parts, which the start scenario's text holds.
    path_free.set = [f"random_seed={scenario.random_seed}"]
    return expand(path_free)


def _seeded(seed: int, generation: int, call):
    """``call()`` with numpy's global generator seeded from (seed, generation),
    and restored after: cma samples from it, and whatever else ran between
    two asks (a resumed tuning runs less) must not change what it asks."""
    # cma draws from numpy's legacy global generator: seed it, then restore.
    state = np.random.get_state()  # noqa: NPY002
    digest = hashlib.sha256(f"{seed}/{generation}".encode()).digest()
    np.random.seed(int.from_bytes(digest[:4], "big"))  # noqa: NPY002
    try:
        return call()
    finally:
        np.random.set_state(state)  # noqa: NPY002


def _quiet(call):
    """``call()`` with cma's warnings about its own options not raised."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return call()


def _write_text(path: str, text: str) -> str:
    return atomic_write(path, lambda handle: handle.write(text), binary=False)


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


__all__ = [
    "COST_PARTS",
    "KINDS",
    "TuningInterrupted",
    "TuningResult",
    "run_tuning",
]
