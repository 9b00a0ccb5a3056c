"""The report of a tuning: ``report.md`` and its convergence figure.

It shows the search (objective of each candidate against the evaluations,
and the best so far), the start and the best gains side by side, the two on
the validation set (success rate with its Wilson 95 % interval; medians of
settling time, RMS error and torque TV rate with seeded bootstrap 95 %
intervals) and the sensitivity of the objective to each tuned coordinate
one step either side of the best.
"""

import math
import os

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from drake_wmr.plots import save_figure
from drake_wmr.results import atomic_write
from drake_wmr.sweep_report import markdown_table, wilson_interval
from drake_wmr.tune_spec import candidate_cost


def write_tuning_report(tuning, out: str, parent_cpu_per_run: float) -> str:
    """Write ``out/report.md`` and ``out/figures/convergence.png``; return the
    report's path.

    Args:
        tuning: the finished tuning (``drake_wmr.tune._Tuning``).
        out: the tuning's directory.
        parent_cpu_per_run: CPU seconds of the tuning's own process per run
            made in this call (NaN when none was made).
    """
    spec, problem = tuning.spec, tuning.problem
    rows = tuning.search_rows()
    figure = convergence_figure(rows, problem.controller)
    save_figure(figure, os.path.join(out, "figures", "convergence.png"))
    best, start = tuning.best_row(), tuning.start_row()
    lines = [
        f"# Tuning {spec.name}: {problem.controller}",
        "",
        spec.description.strip(),
        "",
        f"{len(rows)} candidates (budget {spec.budget}, seed {spec.seed}, "
        f"CMA-ES sigma0 {spec.sigma0} in unit coordinates), each the mean cost "
        f"of its {int(start['runs'])} training runs (training seed "
        f"{spec.training.seed}); the validation set (seed {spec.validation.seed}) "
        "is never seen by the search. Best: candidate "
        f"{best['candidate']}, objective {best['objective']:.4g} (start "
        f"{start['objective']:.4g}).",
        "",
        "![convergence](figures/convergence.png)",
        "",
        "## Gains",
        "",
        _markdown(_gains_table(problem, start, best)),
        "",
        "## Training objective and its parts",
        "",
        _markdown(_parts_table(start, best)),
        "",
        "## Start against tuned gains on the validation set",
        "",
        "Success: runs with status ok, Wilson 95 % interval. Medians with "
        f"bootstrap 95 % intervals ({spec.bootstrap} resamples of the runs, "
        "numpy seed 0): settling time over the runs that settled, RMS error "
        "and TV rate (mean of the two wheels) over the runs that finished.",
        "",
        _markdown(validation_table(tuning.validation, spec.objective, spec.bootstrap)),
        "",
        "## Sensitivity near the best",
        "",
        f"The training objective with one coordinate moved by "
        f"{spec.sensitivity_step} in unit coordinates either way (clipped to the "
        "bounds; none that way at a bound), the others held at the best.",
        "",
        _markdown(_sensitivity_table(tuning, best)),
        "",
        "## Cost",
        "",
        f"{tuning.runs_made} runs made in this call; CPU of the tuning's own "
        f"process {_ms(parent_cpu_per_run)} per run (the dask workers' not "
        "counted).",
        "",
    ]
    path = os.path.join(out, "report.md")
    atomic_write(path, lambda handle: handle.write("\n".join(lines)), binary=False)
    return path


def convergence_figure(rows: list[dict], controller: str) -> Figure:
    """Objective of each candidate against the evaluations, and the best so far.

    Args:
        rows: the search's rows in candidate order.
        controller: the entry's name, for the title.
    """
    objective = np.array([r["objective"] for r in rows], dtype=float)
    count = np.arange(1, len(objective) + 1)
    figure = Figure(figsize=(6.4, 3.6))
    axes = figure.add_subplot()
    axes.plot(count, objective, "o", color="#8888aa", label="candidate")
    axes.step(count, np.minimum.accumulate(objective), where="post", color="#cc3311")
    axes.lines[-1].set_label("best so far")
    axes.plot([1], objective[:1], "s", color="#000000", label="start gains")
    axes.set_xlabel("evaluations (candidates)")
    axes.set_ylabel("training objective")
    if np.all(objective > 0) and objective.max() / objective.min() > 30:
        axes.set_yscale("log")
    axes.set_title(f"{controller}: CMA-ES search")
    axes.legend()
    figure.tight_layout()
    return figure


def bootstrap_median(values, resamples: int, seed: int = 0) -> tuple:
    """(median, low, high): the median and its percentile-bootstrap 95 %
    interval (``resamples`` resamples with replacement, numpy's
    ``default_rng(seed)``); NaNs for no values.

    Args:
        values: the sample.
        resamples: number of bootstrap resamples.
        seed: the generator's seed.
    """
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if not len(values):
        return math.nan, math.nan, math.nan
    rng = np.random.default_rng(seed)
    draws = rng.choice(values, size=(resamples, len(values)), replace=True)
    medians = np.median(draws, axis=1)
    low, high = np.percentile(medians, [2.5, 97.5])
    return float(np.median(values)), float(low), float(high)


def validation_table(validation: dict, objective, resamples: int) -> pd.DataFrame:
    """One row per gains (start, best) on the validation set.

    Args:
        validation: ``"start"``/``"best"`` -> their validation runs' rows.
        objective: the :class:`~drake_wmr.tune_spec.Objective`.
        resamples: bootstrap resamples.
    """
    rows = []
    for which, table in validation.items():
        n = len(table)
        ok = int((table["status"] == "ok").sum())
        low, high = wilson_interval(ok, n)
        finished = table[table["status"] != "failed"]
        tv = (
            pd.to_numeric(finished["tv_rate_Nm_per_s_R"], errors="coerce")
            + pd.to_numeric(finished["tv_rate_Nm_per_s_L"], errors="coerce")
        ) / 2
        row = {
            "gains": which,
            "runs": n,
            "ok": ok,
            "not_converged": int((table["status"] == "not_converged").sum()),
            "failed": int((table["status"] == "failed").sum()),
            "success": f"{ok / n:.2f} [{low:.2f}, {high:.2f}]",
            "objective": candidate_cost(table, objective)["objective"],
        }
        for name, values in (
            ("settling_time_s", finished.get("settling_time_s")),
            (objective.rms_metric, finished.get(objective.rms_metric)),
            ("tv_rate_Nm_per_s", tv),
        ):
            values = (
                pd.to_numeric(values, errors="coerce") if values is not None else []
            )
            median, lo, hi = bootstrap_median(values, resamples)
            row[f"median {name}"] = f"{_g(median)} [{_g(lo)}, {_g(hi)}]"
        rows.append(row)
    return pd.DataFrame(rows)


def _gains_table(problem, start, best) -> pd.DataFrame:
    rows = []
    for d in problem.dimensions:
        p = d.parameter
        rows.append(
            {
                "parameter": d.label,
                "bounds": f"[{p.min:g}, {p.max:g}] {p.scale}",
                "start": float(start[d.label]),
                "tuned": float(best[d.label]),
            }
        )
    return pd.DataFrame(rows)


def _parts_table(start, best) -> pd.DataFrame:
    names = ["objective"] + [k for k in start if k.startswith("cost_")]
    names += [k for k in start if k.startswith("n_")]
    return pd.DataFrame(
        [
            {"gains": w, **{n: r[n] for n in names}}
            for w, r in (("start", start), ("tuned", best))
        ]
    )


def _sensitivity_table(tuning, best) -> pd.DataFrame:
    rows = []
    for label in tuning.labels:
        row = {"parameter": label, "best": float(best[label])}
        for suffix in ("-", "+"):
            probe = tuning.sensitivity.get(f"{label}{suffix}")
            row[f"value {suffix}"] = math.nan if probe is None else float(probe[label])
            row[f"objective {suffix}"] = (
                math.nan if probe is None else float(probe["objective"])
            )
        row["objective at best"] = float(best["objective"])
        rows.append(row)
    return pd.DataFrame(rows)


def _markdown(frame: pd.DataFrame) -> str:
    return markdown_table(frame, digits=4)


def _g(value) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    return f"{value:.4g}"


def _ms(seconds: float) -> str:
    return "-" if math.isnan(seconds) else f"{1000 * seconds:.1f} ms"


__all__ = [
    "bootstrap_median",
    "convergence_figure",
    "validation_table",
    "write_tuning_report",
]
