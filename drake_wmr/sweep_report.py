"""What a sweep found: success maps, Monte Carlo rates, robustness margins, report.md.

Margins, shares and maps are over the axes the runs actually varied
(:func:`varied_axes`): a sweep cut short by ``limit`` or stopped early may
hold an axis at one value, and the report says so instead of giving it a
margin.

- **Grid parts**: a success map per pair of varied axes, one panel per
  controller, the other axes held at their nominal values; each cell is
  coloured by its status (:data:`STATUS_COLORS`, named in the legend by
  :data:`STATUS_LABELS`; grey where no run was made) and shows the settling
  time (s) of a run that tracked. A cell of several runs (a part with grid
  and Monte Carlo) is ``ok`` only if all are, ``failed`` if any failed, and
  shows the median settling time of its ``ok`` runs.
- **Robustness margins** per controller and varied axis with a ``harder``
  direction: walking from the nominal value in that direction, the last
  value at which the controller still tracks at every value passed,
  *one at a time* (the other axes at nominal) and in the *worst case* (at
  every combination of the other axes), and by *majority* (at least half
  of the runs over every combination of the other axes track; the share per
  value is :func:`success_shares`).
- **Monte Carlo parts**: the success rate per controller with its Wilson 95 %
  interval, and the distributions of settling time, RMS position error,
  torque total variation and peak torque demand.
"""

import itertools
import math
import os
import shutil

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle

from drake_wmr.controllers import controller_styles
from drake_wmr.plots import save_figure
from drake_wmr.results import atomic_write
from drake_wmr.runs import fmt
from drake_wmr.status import STATUSES
from drake_wmr.sweep_spec import SweepSpec, base_scenario
from drake_wmr.systems.validation import is_finite_number, require

#: Colour of each status in the maps (colour-blind safe), and of a missing run.
STATUS_COLORS = {
    "ok": "#009E73",
    "not_converged": "#E69F00",
    "failed": "#D55E00",
    None: "#DDDDDD",
}
#: What each colour of a map means, as its legend and the report say it.
STATUS_LABELS = {
    "ok": "ok: tracked (the cell shows its settling time [s])",
    "not_converged": "nc: not converged",
    "failed": "F: failed",
    None: "not run (the sweep has no run there yet)",
}
#: The colours' names, for the report's text.
_COLOR_NAMES = {"ok": "green", "not_converged": "orange", "failed": "red", None: "grey"}
#: The Monte Carlo distributions shown: (column or wheel pair, label).
DISTRIBUTIONS = (
    ("settling_time_s", "settling time [s]"),
    ("rms_error_m", "RMS position error, steady part [m]"),
    ("tv_rate_Nm_per_s", "torque total variation, worse wheel [N·m/s]"),
    ("peak_torque_demand_Nm", "peak torque demand [N·m]"),
)
# z of a two-sided 95 % interval.
_Z95 = 1.959963984540054


def write_sweep_report(
    table: pd.DataFrame, spec: SweepSpec, out: str, wall: float, ran: int
) -> str:
    """``report.md`` and ``figures/`` of a sweep under ``out``; the report's path.

    Args:
        table: the sweep's rows (:func:`drake_wmr.sweep.run_sweep`).
        spec: the spec.
        out: the sweep's directory.
        wall: wall time of this session of the sweep [s].
        ran: runs made in this session (the others were stored before).
    """
    figures = os.path.join(out, "figures")
    if os.path.isdir(figures):
        shutil.rmtree(figures)
    entries = base_scenario(spec).all_controllers()
    colors = {n: s.color for n, s in controller_styles(entries).items()}
    lines = [f"# Sweep `{spec.name}`", ""]
    if spec.description:
        lines += [spec.description, ""]
    rate = ran / wall * 60 if wall > 0 and ran else math.nan
    lines += [
        f"{len(table)} runs in the table; {ran} run in this session in "
        f"{wall:.1f} s ({fmt(rate, '{:.1f}')} runs/min). One row per run in "
        "`runs.parquet` (or `runs.csv`).",
        "",
        "## Statuses",
        "",
        _markdown(status_counts(table)),
        "",
    ]
    for name, part in spec.parts.items():
        rows = table[table["part"] == name] if len(table) else table
        if not len(rows):
            continue
        lines += [f"## Part `{name}`", ""]
        if part.grid:
            varied = varied_axes(rows, part.grid)
            names = {a.label for a in varied}
            fixed = [a for a in part.grid if a.label not in names]
            if fixed:
                lines += [
                    "Not varied in these runs, so no margin or map over them: "
                    + "; ".join(_held_text(rows, a) for a in fixed)
                    + ".",
                    "",
                ]
            found = margins(rows, part.grid)
            if len(found):
                lines += [
                    "### Robustness margins",
                    "",
                    "The last value, walking from the nominal one in the harder "
                    "direction, at which the controller tracks at every value "
                    "passed: one at a time (the other axes at nominal), in "
                    "the worst case (at every combination of the other axes), "
                    "and by majority (at least half of the runs over every "
                    "combination of the other axes track). '–': not even at "
                    "the nominal value.",
                    "",
                    _markdown(found),
                    "",
                    "Share of runs that track at each value, over every "
                    "combination of the other axes (the majority margin is the "
                    "last value, from nominal, with at least 50 %):",
                    "",
                    _markdown(_share_table(rows, part.grid)),
                    "",
                ]
                if (success_shares(rows, part.grid)["runs"] == 0).any():
                    lines += [
                        "A value with no run yet ('–' above) ends the walk: a "
                        "margin that stops there is as far as the runs went, "
                        "not where the controller stops tracking.",
                        "",
                    ]
            pairs = [i for i, a in enumerate(part.grid) if a.label in names]
            if len(pairs) >= 2:
                lines += ["### Success maps", "", _legend_text(), ""]
                for a, b in itertools.combinations(pairs, 2):
                    path = os.path.join(
                        figures,
                        f"{name}_map_{part.grid[a].label}_{part.grid[b].label}.png",
                    )
                    save_figure(success_map(rows, part.grid, a, b), path)
                    rel = os.path.relpath(path, out)
                    lines += [f"![{part.grid[a].label} × {part.grid[b].label}]({rel})"]
                lines += [""]
        if part.monte_carlo.samples:
            lines += [
                "### Success rate",
                "",
                "Share of runs that tracked, with the Wilson 95 % interval.",
                "",
                _markdown(success_rates(rows)),
                "",
            ]
            path = os.path.join(figures, f"{name}_distributions.png")
            save_figure(distribution_figure(rows, colors), path)
            lines += [f"![distributions]({os.path.relpath(path, out)})", ""]
        if spec.metrics:
            lines += _declared_metrics_text(rows, spec)
    text = "\n".join(lines)
    return atomic_write(
        os.path.join(out, "report.md"),
        lambda handle: handle.write(text),
        binary=False,
    )


def _declared_metrics_text(rows: pd.DataFrame, spec: SweepSpec) -> list[str]:
    """The report's section on the spec's declared metrics (one part's rows)."""
    lines = [
        "### Declared metrics",
        "",
        "Each controller's median over its runs that did not fail, with the "
        "distribution-free 95 % interval of the median (order statistics; "
        "`–` below 6 runs); n: the runs with a finite value.",
        "",
        _markdown(metric_medians(rows, spec.metrics)),
        "",
    ]
    missing = [m for m in spec.metrics if m not in rows.columns]
    if missing:
        lines += [f"Not columns of the table (no such metric): {missing}.", ""]
    reference = _controller_named(rows, spec.reference_controller)
    if reference is not None:
        lines += [
            f"Paired against `{reference}` (the same sample, so the same "
            "initial offset and disturbance phase): the median of each run's "
            "difference (controller − reference) with its 95 % interval, and "
            "in how many pairs the controller's value was lower.",
            "",
            _markdown(paired_differences(rows, spec.metrics, reference)),
            "",
        ]
    return lines


def _controller_named(rows: pd.DataFrame, name: str) -> str | None:
    """The table's name of controller ``name`` (matched ignoring case), or None."""
    if not name or not len(rows):
        return None
    for controller in rows["controller"].unique():
        if str(controller).lower() == name.lower():
            return str(controller)
    return None


def median_interval(values, level: float = 0.95) -> tuple[float, float, float]:
    """``(median, low, high)``: the median and its distribution-free interval.

    The interval is ``[x_(j), x_(n+1-j)]`` of the sorted values (1-based),
    with j the largest integer such that P(B <= j - 1) <= (1 - level) / 2
    for B ~ Binomial(n, 1/2): it holds the true median with probability at
    least ``level`` whatever the distribution (n = 20: j = 6, x_(6) to x_(15),
    95.9 %). NaN values are left out; too few values for any such j (n < 6
    at 95 %) give a NaN interval.

    Args:
        values: the sample.
        level: the interval's coverage, in (0, 1).
    """
    x = np.sort(np.asarray([v for v in values if not _is_nan(v)], dtype=float))
    n = len(x)
    if not n:
        return math.nan, math.nan, math.nan
    median = float(np.median(x))
    tail = (1.0 - level) / 2.0
    cumulative, j = 0.0, 0
    for k in range(n + 1):
        cumulative += math.comb(n, k) / 2.0**n
        if cumulative > tail:
            break
        j = k + 1
    if j < 1:
        return median, math.nan, math.nan
    return median, float(x[j - 1]), float(x[n - j])


def metric_medians(table: pd.DataFrame, metrics: list[str]) -> pd.DataFrame:
    """Per controller and metric: n, the median and its 95 % interval.

    Over the controller's runs that did not fail (``status`` not
    ``failed``) and have a finite value; :func:`median_interval`.

    Args:
        table: rows of one part.
        metrics: the metric columns (those not in the table are left out).
    """
    rows = []
    kept = table[table["status"] != "failed"] if len(table) else table
    for controller, group in kept.groupby("controller", sort=False):
        for metric in metrics:
            if metric not in group.columns:
                continue
            values = pd.to_numeric(group[metric], errors="coerce")
            values = values[np.isfinite(values)]
            median, low, high = median_interval(values)
            rows.append(
                {
                    "controller": controller,
                    "metric": metric,
                    "n": len(values),
                    "median": median,
                    "ci95_low": low,
                    "ci95_high": high,
                }
            )
    return pd.DataFrame(
        rows, columns=["controller", "metric", "n", "median", "ci95_low", "ci95_high"]
    )


def paired_differences(
    table: pd.DataFrame, metrics: list[str], reference: str
) -> pd.DataFrame:
    """Per controller and metric: the paired difference to ``reference``.

    Runs are paired by ``scenario_hash`` (the scenario a sample's
    controllers share); a pair counts when neither run failed and both
    values are finite. Gives the pairs, the median difference (controller −
    reference) with its 95 % interval (:func:`median_interval`) and how many
    differences are negative (the controller lower).

    Args:
        table: rows of one part.
        metrics: the metric columns.
        reference: the controller compared with (its name in the table).
    """
    rows = []
    kept = table[table["status"] != "failed"] if len(table) else table
    base = kept[kept["controller"] == reference].set_index("scenario_hash")
    for controller, group in kept.groupby("controller", sort=False):
        if controller == reference:
            continue
        other = group.set_index("scenario_hash")
        common = other.index.intersection(base.index)
        for metric in metrics:
            if metric not in kept.columns:
                continue
            mine = pd.to_numeric(other.loc[common, metric], errors="coerce")
            theirs = pd.to_numeric(base.loc[common, metric], errors="coerce")
            difference = (mine - theirs).to_numpy(dtype=float)
            difference = difference[np.isfinite(difference)]
            median, low, high = median_interval(difference)
            rows.append(
                {
                    "controller": controller,
                    "metric": metric,
                    "pairs": len(difference),
                    "median_difference": median,
                    "ci95_low": low,
                    "ci95_high": high,
                    "lower_in": int((difference < 0).sum()),
                }
            )
    return pd.DataFrame(
        rows,
        columns=[
            "controller",
            "metric",
            "pairs",
            "median_difference",
            "ci95_low",
            "ci95_high",
            "lower_in",
        ],
    )


def _is_nan(value) -> bool:
    try:
        return math.isnan(float(value))
    except (TypeError, ValueError):
        return True


def status_counts(table: pd.DataFrame) -> pd.DataFrame:
    """Runs per part, controller and status.

    Args:
        table: the sweep's rows.
    """
    rows = []
    for (part, controller), group in table.groupby(["part", "controller"], sort=False):
        counts = group["status"].value_counts()
        rows.append(
            {
                "part": part,
                "controller": controller,
                **{s: int(counts.get(s, 0)) for s in STATUSES},
            }
        )
    return pd.DataFrame(rows, columns=["part", "controller", *STATUSES])


def wilson_interval(successes: int, n: int, z: float = _Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (nan, nan for n = 0).

    Args:
        successes: number of successes k.
        n: number of trials.
        z: the normal quantile (1.96 for 95 %).
    """
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def success_rates(table: pd.DataFrame) -> pd.DataFrame:
    """Per controller: runs, ``ok`` runs, the rate and its Wilson 95 % interval.

    Args:
        table: rows of one part.
    """
    rows = []
    for controller, group in table.groupby("controller", sort=False):
        n, ok = len(group), int((group["status"] == "ok").sum())
        low, high = wilson_interval(ok, n)
        settle = pd.to_numeric(group["settling_time_s"], errors="coerce")
        rows.append(
            {
                "controller": controller,
                "runs": n,
                "ok": ok,
                "success_rate": ok / n,
                "ci95_low": low,
                "ci95_high": high,
                "median_settling_time_s": settle[group["status"] == "ok"].median(),
            }
        )
    return pd.DataFrame(rows)


def margins(table: pd.DataFrame, axes: list, *, share: float = 0.5) -> pd.DataFrame:
    """Robustness margins of each controller along each axis with a ``harder``.

    Walking from the axis' nominal value in its harder direction, the last
    value reached while every value passed meets a condition (None when the
    nominal value does not). Only axes the table varies (:func:`varied_axes`)
    get a margin; an axis it holds at one value is held there for the others.

    - ``one_at_a_time``: every run tracks (``ok``) with the other axes at
      their nominal values;
    - ``worst_case``: every run tracks, at every combination of the other
      axes;
    - ``majority``: at least ``share`` of the runs at that value, over every
      combination of the other axes, track (:func:`success_shares`). Softer
      than the worst case, which one bad corner of the grid empties.

    Args:
        table: rows of one grid part.
        axes: the part's :class:`~drake_wmr.sweep_spec.GridAxis` list.
        share: the ``majority`` threshold, in (0, 1].
    """
    require(is_finite_number(share) and 0 < share <= 1, "share", share, "be in (0, 1]")
    varied = {axis.label for axis in varied_axes(table, axes)}
    rows = []
    for controller, group in table.groupby("controller", sort=False):
        for index, axis in enumerate(axes):
            if not axis.harder or axis.label not in varied:
                continue
            others = [a for i, a in enumerate(axes) if i != index]
            at_nominal = group
            for other in others:
                at_nominal = at_nominal[
                    at_nominal[other.label] == _held_coordinate(table, other)
                ]
            rows.append(
                {
                    "controller": controller,
                    "axis": axis.label,
                    "harder": axis.harder,
                    "nominal": axis.nominal_coordinate(),
                    "one_at_a_time": _walk(at_nominal, axis, 1.0),
                    "worst_case": _walk(group, axis, 1.0),
                    "majority": _walk(group, axis, share),
                }
            )
    return pd.DataFrame(rows, columns=MARGIN_COLUMNS)


def success_shares(table: pd.DataFrame, axes: list) -> pd.DataFrame:
    """Per controller, axis and value: the share of runs that track (``ok``)
    over every combination of the other axes (and every sample).

    Args:
        table: rows of one grid part.
        axes: the part's axes (those with a ``harder`` direction that the
            table varies are shown).

    Returns:
        ``controller``, ``axis``, ``value`` (its coordinate, from nominal
        toward harder), ``runs``, ``ok`` and ``share`` (ok / runs).
    """
    varied = {axis.label for axis in varied_axes(table, axes)}
    rows = []
    for controller, group in table.groupby("controller", sort=False):
        for axis in axes:
            if not axis.harder or axis.label not in varied:
                continue
            for value in _harder_path(axis):
                here = group[group[axis.label] == value]
                ok = int((here["status"] == "ok").sum())
                rows.append(
                    {
                        "controller": controller,
                        "axis": axis.label,
                        "value": value,
                        "runs": len(here),
                        "ok": ok,
                        "share": ok / len(here) if len(here) else math.nan,
                    }
                )
    return pd.DataFrame(
        rows, columns=["controller", "axis", "value", "runs", "ok", "share"]
    )


#: The columns of :func:`margins`.
MARGIN_COLUMNS = (
    "controller",
    "axis",
    "harder",
    "nominal",
    "one_at_a_time",
    "worst_case",
    "majority",
)


def varied_axes(table: pd.DataFrame, axes: list) -> list:
    """The axes along which the rows take more than one value, in order.

    A sweep run with ``limit``, or stopped early, may hold an axis at one
    value: a margin or a map over it would say nothing.

    Args:
        table: rows of one grid part.
        axes: the part's :class:`~drake_wmr.sweep_spec.GridAxis` list.
    """
    return [
        axis
        for axis in axes
        if axis.label in table and table[axis.label].nunique(dropna=False) > 1
    ]


def _held_coordinate(table: pd.DataFrame, axis):
    """Where the other axes' margins and maps hold ``axis``: its nominal
    coordinate, or the one value the table has."""
    if axis.label in table and table[axis.label].nunique(dropna=False) == 1:
        return table[axis.label].iloc[0]
    return axis.nominal_coordinate()


def _held_text(table: pd.DataFrame, axis) -> str:
    """``"offset = 0.25 (1 of the spec's 4 values)"``."""
    text = f"{axis.label} = {_tick(_held_coordinate(table, axis))}"
    if len(axis.values) > 1:
        text += f" (1 of the spec's {len(axis.values)} values)"
    return text


def _legend_text() -> str:
    """The maps' colours, as a sentence."""
    return (
        "Colours: "
        + "; ".join(
            f"{_COLOR_NAMES[status]} = {label}"
            for status, label in STATUS_LABELS.items()
        )
        + "."
    )


def _harder_path(axis) -> list:
    """The axis' coordinates from its nominal value toward harder."""
    coordinates = sorted(set(axis.axis_coordinates()))
    if axis.harder == "smaller":
        coordinates = coordinates[::-1]
    return coordinates[coordinates.index(axis.nominal_coordinate()) :]


def _walk(rows: pd.DataFrame, axis, share: float):
    """The last coordinate from nominal toward harder at which at least
    ``share`` of the runs track, at it and every coordinate before it."""
    last = None
    for value in _harder_path(axis):
        here = rows[rows[axis.label] == value]
        if not len(here) or (here["status"] == "ok").mean() < share:
            break
        last = value
    return last


def success_map(table: pd.DataFrame, axes: list, a: int, b: int) -> Figure:
    """Status and settling time over axes ``a`` (rows) and ``b`` (columns).

    One panel per controller; the other axes at their nominal values (or at
    the one value the table has); a legend names every colour shown
    (:data:`STATUS_LABELS`).

    Args:
        table: rows of one grid part.
        axes: the part's axes.
        a: index of the axis along the rows.
        b: index of the axis along the columns.
    """
    rows_axis, cols_axis = axes[a], axes[b]
    held = table
    for i, other in enumerate(axes):
        if i not in (a, b):
            held = held[held[other.label] == _held_coordinate(table, other)]
    controllers = list(dict.fromkeys(table["controller"]))
    ys, xs = _ordered(rows_axis), _ordered(cols_axis)
    figure = Figure(figsize=(3.2 * len(controllers) + 0.6, 0.5 * len(ys) + 2.2))
    panels = figure.subplots(1, len(controllers), squeeze=False)[0]
    shown = set()
    for panel, controller in zip(panels, controllers, strict=True):
        mine = held[held["controller"] == controller]
        for i, y in enumerate(ys):
            for j, x in enumerate(xs):
                cell = mine[(mine[rows_axis.label] == y) & (mine[cols_axis.label] == x)]
                status, settle = _cell(cell)
                shown.add(status)
                panel.add_patch(
                    _rectangle(j, i, STATUS_COLORS[status]),
                )
                text = fmt(settle, "{:.2f}") if status == "ok" else _short(status)
                panel.text(j, i, text, ha="center", va="center", fontsize=8)
        panel.set_xlim(-0.5, len(xs) - 0.5)
        panel.set_ylim(-0.5, len(ys) - 0.5)
        panel.set_xticks(range(len(xs)), [_tick(x) for x in xs])
        panel.set_yticks(range(len(ys)), [_tick(y) for y in ys])
        panel.set_xlabel(cols_axis.label)
        panel.set_ylabel(rows_axis.label)
        panel.set_title(controller)
    held_text = ", ".join(
        f"{o.label} = {_tick(_held_coordinate(table, o))}"
        for i, o in enumerate(axes)
        if i not in (a, b)
    )
    if held_text:
        figure.suptitle(f"at {held_text}", fontsize=9)
    # A legend entry for every colour the panels show.
    handles = [
        Patch(facecolor=STATUS_COLORS[status], edgecolor="grey", label=label)
        for status, label in STATUS_LABELS.items()
        if status in shown
    ]
    figure.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8)
    figure.tight_layout(rect=(0, 0.1, 1, 1))
    return figure


def distribution_figure(table: pd.DataFrame, colors: dict) -> Figure:
    """Histograms of settling time, RMS error, torque TV, peak demand per controller.

    Settling time and RMS error are of the runs that settled (a run that
    never did has none); the torque metrics are of every run with samples.

    Args:
        table: rows of one Monte Carlo part.
        colors: controller name -> colour.
    """
    figure = Figure(figsize=(11, 7))
    panels = figure.subplots(2, 2).ravel()
    for panel, (column, label) in zip(panels, DISTRIBUTIONS, strict=True):
        for controller, group in table.groupby("controller", sort=False):
            values = _metric(group, column)
            values = values[np.isfinite(values)]
            if column in ("settling_time_s", "rms_error_m"):
                settled = pd.to_numeric(group["settling_time_s"], errors="coerce")
                values = _metric(group[settled.notna()], column)
                values = values[np.isfinite(values)]
            if not len(values):
                continue
            panel.hist(
                values,
                bins=20,
                histtype="step",
                linewidth=1.5,
                color=colors.get(controller),
                label=f"{controller} (n = {len(values)})",
            )
        panel.set_xlabel(label)
        panel.set_ylabel("runs")
        if panel.get_legend_handles_labels()[0]:
            panel.legend(fontsize=8)
    figure.tight_layout()
    return figure


def _metric(group: pd.DataFrame, column: str) -> np.ndarray:
    """A metric column as floats; a per-wheel metric as its worse wheel."""
    if column in group:
        return pd.to_numeric(group[column], errors="coerce").to_numpy(dtype=float)
    pair = [f"{column}_R", f"{column}_L"]
    if all(c in group for c in pair):
        values = group[pair].apply(pd.to_numeric, errors="coerce")
        return values.max(axis=1, skipna=True).to_numpy(dtype=float)
    return np.zeros(0)


def _cell(cell: pd.DataFrame):
    """(status, settling time) of the runs of one map cell (None: no run)."""
    if not len(cell):
        return None, None
    statuses = set(cell["status"])
    if statuses == {"ok"}:
        settle = pd.to_numeric(cell["settling_time_s"], errors="coerce").median()
        return "ok", settle
    return ("failed" if "failed" in statuses else "not_converged"), None


def _rectangle(x, y, color) -> Rectangle:
    return Rectangle((x - 0.5, y - 0.5), 1.0, 1.0, facecolor=color, edgecolor="white")


def _short(status) -> str:
    return {"not_converged": "nc", "failed": "F", None: ""}[status]


def _ordered(axis) -> list:
    coordinates = list(dict.fromkeys(axis.axis_coordinates()))
    if all(isinstance(c, (int, float)) for c in coordinates):
        return sorted(coordinates)
    return coordinates


def _tick(value) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


def _share_table(rows: pd.DataFrame, axes: list) -> pd.DataFrame:
    """:func:`success_shares` as one row per controller and axis: each value
    from nominal toward harder with ``ok/runs (share)``."""
    shares = success_shares(rows, axes)
    table = []
    for (controller, axis), group in shares.groupby(["controller", "axis"], sort=False):
        steps = [
            f"{_tick(v)}: {ok}/{n} ({share:.0%})" if n else f"{_tick(v)}: –"
            for v, ok, n, share in zip(
                group["value"],
                group["ok"],
                group["runs"],
                group["share"],
                strict=True,
            )
        ]
        table.append(
            {
                "controller": controller,
                "axis": axis,
                "nominal → harder: ok/runs": " · ".join(steps),
            }
        )
    return pd.DataFrame(table)


def markdown_table(frame: pd.DataFrame, digits: int = 3) -> str:
    """A small table as markdown: floats to ``digits`` significant digits,
    None and NaN as "–", "(none)" for no rows (the sweep and tuning reports).

    Args:
        frame: the table.
        digits: significant digits of a float.
    """
    if not len(frame):
        return "(none)"
    header = "| " + " | ".join(str(c) for c in frame.columns) + " |"
    rule = "|" + "---|" * len(frame.columns)
    body = [
        "| " + " | ".join(_text(v, digits) for v in row) + " |"
        for row in frame.itertuples(index=False)
    ]
    return "\n".join([header, rule, *body])


_markdown = markdown_table


def _text(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


__all__ = [
    "DISTRIBUTIONS",
    "STATUS_COLORS",
    "STATUS_LABELS",
    "distribution_figure",
    "MARGIN_COLUMNS",
    "margins",
    "markdown_table",
    "status_counts",
    "success_shares",
    "success_map",
    "success_rates",
    "varied_axes",
    "median_interval",
    "metric_medians",
    "paired_differences",
    "wilson_interval",
    "write_sweep_report",
]
