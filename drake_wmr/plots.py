"""PNG figures of a study: the paper's Figures 4-10 and what a reader also wants.

:func:`plot_study` takes the runs of one scenario on one plant (normally SMC,
TSMC and BEL-TSMC) and writes one PNG per figure, the controllers overlaid in
the colours the controller registry gave each run (``metadata["color"]``,
:func:`drake_wmr.controllers.controller_styles`), labelled by name:

========================  ==================================================
``fig04_xy_path``         X-Y path, reference dashed, start markers
``fig05_x``, ``fig06_y``  x(t), y(t) with the reference
``fig07_x_error``         x_r - x (world frame)
``fig08_y_error``         y_r - y (world frame)
``fig09_left_torque``     applied left wheel torque (demand faint if clipped),
                          and below it a zoom on the steady window
``fig10_right_torque``    the same for the right wheel
``sliding_variables``     s_v and s_w, eq. (18)
``bel_mo_vs_ec``          BEL model output MO against emotional cue EC
                          (only if a BEL-TSMC run is present)
``wheel_slip``            rim minus ground speed per wheel (only if some
                          run slips: not written for the ideal plant alone,
                          where rolling is enforced and slip is identically
                          zero; ideal runs among slipping ones are noted)
``position_error``        ||(x_r - x, y_r - y)||, log scale, with the band
========================  ==================================================

The steady window is 0.5 s of the steady part, common to all runs, where a
switching law's chattering is visible (on the whole run it is a solid band):
from the latest time a successful run enters the position-error band for good
(:func:`drake_wmr.metrics.settling_time`), or from the middle of the runs if
none does; moved back to end at the last sample if the runs end sooner. The
zoom's title gives the window and how it was chosen, and the window is shaded
on the full-length torque plot.

:func:`plot_overview` draws one compact figure (path, position error, wheel
torques and their steady-window zooms) for the README, titled
"<scenario> scenario, <plant> plant" like the study figures.

Failed runs and garbage: every curve is drawn from the run's valid part only,
the samples before the first non-finite value of ``t``, ``q``, ``q_r`` or
the plotted signal (a failed run's arrays already end at the failure). A
failed run gets "(failed)" in its label and an ``x`` at its last valid point,
with a legend entry "<controller> failed at t = ... s: <reason>". A run marked
``ok`` that still holds non-finite samples is cut the same way and its label
says so, so that no plot is drawn from garbage and no failure is hidden.

Figures use matplotlib's object API (``Figure`` + ``FigureCanvasAgg``), never
pyplot's global state: plotting is headless, needs no backend set up, leaves
no figure open, and threads or worker processes that each draw their own
figures do not interfere through pyplot (matplotlib as a whole is not
guaranteed thread-safe; for parallel studies prefer processes). Each file is
written atomically (temporary file beside it, then renamed) with
:func:`drake_wmr.results.atomic_write`.
"""

from __future__ import annotations

import gc
import math
import os
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from drake_wmr.controllers import EXTRA_COLORS
from drake_wmr.metrics import position_error, settling_time
from drake_wmr.results import SimulationResult, atomic_write

#: Style of the reference trajectory.
REFERENCE_STYLE = {"color": "black", "linestyle": "--", "linewidth": 1.2}

#: Size of the study figures, inches, and their resolution, dots per inch.
FIGSIZE = (8.0, 5.0)
DPI = 120
#: Size of the torque figures (the full run above its steady-window zoom) and
#: of the overview, inches.
TORQUE_FIGSIZE = (8.0, 7.0)
OVERVIEW_FIGSIZE = (14.0, 7.0)
#: Length of the steady window the torque zooms show, s.
STEADY_WINDOW = 0.5

# Line styles of repeated controller kinds (same kind on two plants, say).
_REPEAT_LINESTYLES = ("-", "-.", ":")
# Characters of a "small" legend label per inch of figure width (estimate),
# and the width failure labels are wrapped to, characters.
_LEGEND_CHARS_PER_INCH = 16
_WRAP = 48
# Width the overview's steady-window note is wrapped to, characters.
_NOTE_WRAP = 34
# Longest failure reason shown in a legend, characters.
_REASON_CHARS = 70
# Errors below this are drawn at it on the log-scale position error, m.
_LOG_FLOOR = 1e-6
# The demand is drawn off scale when its peak exceeds the applied torque's
# range by this factor, so the applied torque stays readable.
_OFF_SCALE = 3.0


def plot_study(
    results: Sequence[SimulationResult],
    out_dir: str,
    *,
    title_prefix: str = "",
    band: float = 0.01,
) -> dict[str, str]:
    """Write the study's figures as PNG files into ``out_dir``.

    Args:
        results: the runs to overlay, normally SMC, TSMC and BEL-TSMC of one
            scenario on one plant; failed runs included (see module doc).
        out_dir: directory of the figures, created if missing.
        title_prefix: text put before every figure title (for example
            ``"paper / contact"``; joined to the title by a colon).
        band: position-error band drawn on ``position_error``, m (> 0); the
            steady window of the torque zooms starts when runs settle in it.

    Returns:
        Figure name -> path of its PNG file (``<out_dir>/<name>.png``), in the
        order of the table in the module docstring; ``bel_mo_vs_ec`` is
        missing when no run is a learner (BEL-TSMC) run, ``wheel_slip`` when
        no run slips (all on the ideal plant).
    """
    if not (isinstance(band, int | float) and math.isfinite(band) and band > 0):
        raise ValueError(f"band must be a finite number > 0, got band={band!r}")
    runs = _runs(results)
    builders: dict[str, Callable[[], Figure | None]] = {
        "fig04_xy_path": lambda: _xy_figure(runs),
        "fig05_x": lambda: _coordinate_figure(runs, 0),
        "fig06_y": lambda: _coordinate_figure(runs, 1),
        "fig07_x_error": lambda: _coordinate_error_figure(runs, 0),
        "fig08_y_error": lambda: _coordinate_error_figure(runs, 1),
        "fig09_left_torque": lambda: _torque_figure(runs, _LEFT, band),
        "fig10_right_torque": lambda: _torque_figure(runs, _RIGHT, band),
        "sliding_variables": lambda: _sliding_figure(runs),
        "bel_mo_vs_ec": lambda: _bel_figure(runs),
        "wheel_slip": lambda: _slip_figure(runs),
        "position_error": lambda: _position_error_figure(runs, band),
    }
    written = {}
    for name, build in builders.items():
        figure = build()
        if figure is None:
            continue
        if title_prefix:
            title = figure.get_suptitle()
            figure.suptitle(f"{title_prefix}: {title}" if title else title_prefix)
        written[name] = save_figure(figure, os.path.join(out_dir, f"{name}.png"))
    return written


def plot_overview(
    results: Sequence[SimulationResult], path: str, *, title: str = ""
) -> str:
    """Write one compact figure (path, position error, wheel torques) to ``path``.

    Left: the X-Y path with the reference; middle, stacked on one time axis:
    the position error (log scale, 1 cm band), right and left wheel torque;
    right of each torque, its zoom on the steady window (module doc). Meant
    for the README. Returns ``path``.

    Args:
        results: the runs to overlay (at least one), failed runs included;
            each is coloured by its ``metadata["color"]``, as in
            :func:`plot_study`.
        path: the PNG file to write; its directory is created if missing.
        title: the figure title; empty for the runs' scenario and plant,
            ``"<scenario> scenario, <plant> plant: tracking overview"``.
    """
    return save_figure(make_overview_figure(results, title=title), path)


def make_xy_figure(results: Sequence[SimulationResult]) -> Figure:
    """The X-Y path figure (Figure 4) of ``results``, not saved.

    Args:
        results: the runs to overlay (at least one), failed runs included;
            each is coloured by its ``metadata["color"]``, as in
            :func:`plot_study`.
    """
    return _xy_figure(_runs(results))


def make_overview_figure(
    results: Sequence[SimulationResult], *, title: str = ""
) -> Figure:
    """The figure of :func:`plot_overview`, not saved.

    Args:
        results: the runs to overlay (at least one), failed runs included;
            each is coloured by its ``metadata["color"]``, as in
            :func:`plot_study`.
        title: the figure title; empty for the runs' scenario and plant,
            ``"<scenario> scenario, <plant> plant: tracking overview"``.
    """
    runs = _runs(results)
    band = 0.01
    window = _steady_window(runs, band)
    figure = _new_figure(OVERVIEW_FIGSIZE)
    grid = figure.add_gridspec(3, 3, width_ratios=(1.0, 1.3, 0.6))
    xy = figure.add_subplot(grid[:, 0])
    _draw_xy(xy, runs)
    _legend(figure, xy)
    error = figure.add_subplot(grid[0, 1])
    right = figure.add_subplot(grid[1, 1], sharex=error)
    left = figure.add_subplot(grid[2, 1], sharex=error)
    _draw_position_error(error, runs, band)
    for row, (axes, wheel) in enumerate(((right, _RIGHT), (left, _LEFT)), start=1):
        _draw_torque(axes, runs, wheel, with_demand=False)
        if window is not None:
            _shade_window(axes, window, label=False)
            zoom = figure.add_subplot(grid[row, 2])
            _draw_torque_zoom(zoom, runs, wheel, window, title=window.span)
    if window is not None:
        # The zooms' column is narrow: their window is explained above them.
        note = figure.add_subplot(grid[0, 2])
        note.set_axis_off()
        why = textwrap.fill(f"({window.why})", _NOTE_WRAP)
        note.text(
            0.0,
            0.5,
            f"Below: each torque over the\nsteady window {window.span}\n{why}",
            transform=note.transAxes,
            va="center",
            fontsize="small",
        )
    for axes in (error, right):
        axes.tick_params(labelbottom=False)
        axes.set_xlabel("")
    figure.suptitle(title or f"{_group_name(runs)}: tracking overview")
    return figure


def save_figure(figure: Figure, path: str) -> str:
    """Write ``figure`` to ``path`` as PNG, atomically; return ``path``.

    Args:
        figure: a matplotlib Figure (given an Agg canvas if it has none).
        path: the PNG file to write; its directory is created if missing.
    """
    if figure.canvas is None or not isinstance(figure.canvas, FigureCanvasAgg):
        FigureCanvasAgg(figure)

    def write(handle):
        figure.savefig(handle, format="png", dpi=DPI)

    written = atomic_write(path, write, binary=True)
    # Figures hold their lines' data in reference cycles: let the next one
    # reuse the memory instead of piling up until a garbage collection.
    figure.clear()
    gc.collect()
    return written


# --- one run, prepared for plotting ------------------------------------------

_RIGHT, _LEFT = 0, 1  # columns of wheel_torque and wheel_slip: [right, left]
_WHEEL_NAME = {_RIGHT: "right", _LEFT: "left"}
# Signals whose non-finite samples end every curve of a run.
_CORE = ("q", "q_r")


class _Run:
    """A result with its style, label and valid-part bookkeeping."""

    def __init__(self, result: SimulationResult, color: str, linestyle: str, name):
        self.result = result
        self.color = color
        self.linestyle = linestyle
        self.name = name  # controller label, e.g. "BEL-TSMC"
        self.failed = result.status != "ok"

    def signal(self, name: str) -> np.ndarray | None:
        value = self.result.signals.get(name)
        if value is None:
            return None
        value = np.asarray(value, dtype=float)
        return value.reshape(len(value), -1)

    def valid(self, *names: str) -> int:
        """Number of leading samples where t, q, q_r and ``names`` are finite."""
        t = np.asarray(self.result.t, dtype=float)
        finite = np.isfinite(t)
        for name in (*_CORE, *names):
            value = self.signal(name)
            if value is not None:
                # A signal shorter than t is invalid where it has no samples.
                m = min(len(value), len(t))
                finite[m:] = False
                finite[:m] &= np.isfinite(value[:m]).all(axis=1)
        bad = np.flatnonzero(~finite)
        return int(bad[0]) if bad.size else len(t)

    def series(self, name: str, column: int) -> tuple[np.ndarray, np.ndarray]:
        """(t, signal[:, column]) over the valid part; empty if not logged."""
        value = self.signal(name)
        if value is None:
            return np.zeros(0), np.zeros(0)
        n = self.valid(name)
        return np.asarray(self.result.t[:n], dtype=float), value[:n, column]

    @property
    def cut(self) -> bool:
        """True if the run holds non-finite samples (beyond its core signals)."""
        return self.valid(*self.result.signals) < len(self.result.t)

    @property
    def label(self) -> str:
        if self.failed:
            return f"{self.name} (failed)"
        if self.cut:
            return f"{self.name} (non-finite samples cut)"
        return self.name

    def failure_label(self, t_last: float) -> str:
        when = self.result.failure_time
        when = t_last if when is None or not math.isfinite(when) else when
        reason = (self.result.failure or "unknown reason").strip().splitlines()[0]
        if len(reason) > _REASON_CHARS:
            reason = reason[: _REASON_CHARS - 1] + "…"
        text = f"{self.name} failed at t = {when:.3f} s: {reason}"
        return textwrap.fill(text, _WRAP, subsequent_indent="  ")

    def line(self, axes, x, y, *, label: bool | str = True, **style):
        """Draw (x, y) in the run's style; mark the failure at the last point.

        ``label``: True for the run's label, a string for that text, False for
        no legend entry (of the line and of its failure marker).
        """
        kwargs = {"color": self.color, "linestyle": self.linestyle, "lw": 1.4}
        kwargs.update(style)
        text = self.label if label is True else (label or None)
        axes.plot(*envelope(x, y), label=text, **kwargs)
        if self.failed:
            end = (x[-1], y[-1]) if len(x) else None
            self.mark_failure(axes, end, x[-1] if len(x) else 0.0, label=label)

    def mark_failure(self, axes, point, t_last: float, *, label=True):
        """An ``x`` at ``point`` (None: no valid sample, legend entry only)."""
        axes.plot(
            [] if point is None else [point[0]],
            [] if point is None else [point[1]],
            linestyle="none",
            marker="x",
            markersize=10,
            markeredgewidth=2.5,
            color=self.color,
            label=self.failure_label(float(t_last)) if label is not False else None,
            zorder=5,
        )


def _runs(results: Sequence[SimulationResult]) -> list[_Run]:
    results = list(results)
    if not results:
        raise ValueError("results must hold at least one SimulationResult, got []")
    counts: dict[str, int] = {}
    extra = 0
    runs = []
    for result in results:
        # The colour the controller registry gave the run (drake_wmr.controllers).
        color = result.metadata.get("color")
        if color is None:
            color = EXTRA_COLORS[extra % len(EXTRA_COLORS)]
            extra += 1
        name = result.controller
        seen = counts.get(result.controller, 0)
        counts[result.controller] = seen + 1
        repeated = sum(r.controller == result.controller for r in results) > 1
        if repeated:
            name = f"{name} [{result.scenario}/{result.plant}]"
        linestyle = _REPEAT_LINESTYLES[seen % len(_REPEAT_LINESTYLES)]
        runs.append(_Run(result, color, linestyle, name))
    return runs


def _group_name(runs: list[_Run]) -> str:
    """ "<scenario> scenario, <plant> plant", as the study's figure titles."""
    scenarios = list(dict.fromkeys(run.result.scenario for run in runs))
    plants = list(dict.fromkeys(run.result.plant for run in runs))
    return (
        f"{' / '.join(scenarios)} scenario{'s' if len(scenarios) > 1 else ''}, "
        f"{' / '.join(plants)} plant{'s' if len(plants) > 1 else ''}"
    )


def _settling_time(run: _Run, band: float) -> float | None:
    """When a successful run's position error enters ``band`` for good."""
    n = run.valid()
    if run.failed or not n:
        return None
    t = run.result.t[:n]
    error = position_error(t, run.signal("q")[:n], run.signal("q_r")[:n])
    return settling_time(t, error, band)


@dataclass(frozen=True)
class _Window:
    """A time window of the steady part, and how it was chosen."""

    start: float  # s
    end: float  # s
    why: str  # for the zoom's title

    @property
    def span(self) -> str:
        return f"t = {self.start:.2f}–{self.end:.2f} s"

    @property
    def label(self) -> str:
        return f"steady window {self.span} ({self.why})"


def _steady_window(runs: list[_Run], band: float) -> _Window | None:
    """:data:`STEADY_WINDOW` s of the steady part (module doc); None if no time."""
    spans = [run.result.t[: run.valid()] for run in runs]
    spans = [np.asarray(t, dtype=float) for t in spans if len(t)]
    if not spans:
        return None
    first = min(float(t[0]) for t in spans)
    last = max(float(t[-1]) for t in spans)
    if last <= first:
        return None
    settled = [t for run in runs if (t := _settling_time(run, band)) is not None]
    width = min(STEADY_WINDOW, last - first)
    if settled:
        start = max(settled)
        why = f"{width:g} s from the latest {band * 100:g} cm settling time"
    else:
        start = first + 0.5 * (last - first)
        why = f"no run settles in the {band * 100:g} cm band: second half"
    if start + width > last:
        start = last - width
        why = f"the last {width:g} s" + (
            f"; latest {band * 100:g} cm settling time {max(settled):.2f} s"
            if settled
            else f"; no run settles in the {band * 100:g} cm band"
        )
    return _Window(start, start + width, why)


def _reference_run(runs: list[_Run]) -> _Run:
    """The run with the longest valid reference (failed runs end early)."""
    return max(runs, key=lambda run: run.valid("q_r"))


#: Most points a full-length line is drawn with: the lowest and the highest
#: sample of each of 2000 buckets, about two per pixel column of a figure
#: (8 in at 120 dpi), so nothing visible is lost. A chattering torque drawn
#: from 20 000 points made Agg rasterise 10 000 full-height strokes, 75 MB a
#: figure for a 120 s run; a 600 s run logged at 1 kHz has 600 001 samples.
MAX_LINE_POINTS = 4_000


def envelope(x, y, max_points: int = MAX_LINE_POINTS):
    """(x, y) thinned to at most ``max_points`` samples keeping the envelope.

    Consecutive samples are grouped in buckets; each bucket keeps its lowest
    and its highest sample, in time order, so a chattering signal still
    draws as the band it is. Series of at most ``max_points`` are returned
    as they are.

    Args:
        x: sample times (n,).
        y: values (n,).
        max_points: the most samples to keep (an even number >= 2).
    """
    x, y = np.asarray(x), np.asarray(y)
    n = len(x)
    if n <= max_points:
        return x, y
    buckets = max_points // 2
    edges = np.linspace(0, n, buckets + 1).astype(int)
    keep = []
    for start, stop in zip(edges[:-1], edges[1:], strict=True):
        if stop <= start:
            continue
        chunk = y[start:stop]
        low, high = start + int(np.argmin(chunk)), start + int(np.argmax(chunk))
        keep.extend(sorted({low, high}))
    keep = np.array(keep)
    return x[keep], y[keep]


def thinned(path, max_points: int = MAX_LINE_POINTS):
    """Every k-th row of ``path`` (and the last), at most ``max_points`` rows.

    For x-y paths, where an envelope in time would cut corners.

    Args:
        path: (n, >=2) array of points.
        max_points: the most rows to keep.
    """
    n = len(path)
    if n <= max_points:
        return path
    rows = np.unique(np.r_[np.arange(0, n, int(np.ceil(n / max_points))), n - 1])
    return path[rows]


# --- figures -----------------------------------------------------------------


def _new_figure(size=FIGSIZE) -> Figure:
    figure = Figure(figsize=size, dpi=DPI, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _finish(axes, xlabel: str, ylabel: str):
    axes.set_xlabel(xlabel)
    axes.set_ylabel(ylabel)
    axes.grid(True, alpha=0.35)


def _legend(figure: Figure, axes):
    """One legend of ``axes``' labelled artists, below the plots, off the data."""
    handles, labels = axes.get_legend_handles_labels()
    if not handles:
        return
    widest = max(len(line) for label in labels for line in label.splitlines())
    fits = int(figure.get_figwidth() * _LEGEND_CHARS_PER_INCH) // (widest + 5)
    columns = max(1, min(3, fits))
    figure.legend(
        handles, labels, loc="outside lower center", ncols=columns, fontsize="small"
    )


def _xy_figure(runs: list[_Run]) -> Figure:
    figure = _new_figure((7.0, 6.5))
    axes = figure.add_subplot()
    _draw_xy(axes, runs)
    _legend(figure, axes)
    figure.suptitle("X-Y path (Fig. 4)")
    return figure


def _draw_xy(axes, runs: list[_Run]):
    ref = _reference_run(runs)
    n = ref.valid("q_r")
    q_r = ref.signal("q_r")[:n]
    path = thinned(q_r)
    axes.plot(path[:, 0], path[:, 1], label="reference", **REFERENCE_STYLE)
    if n:
        axes.plot(
            q_r[0, 0],
            q_r[0, 1],
            marker="s",
            color="black",
            linestyle="none",
            markersize=7,
            label="reference start",
        )
    for run in runs:
        n = run.valid("q")
        q = run.signal("q")[:n]
        t = run.result.t
        path = thinned(q)
        axes.plot(
            path[:, 0],
            path[:, 1],
            color=run.color,
            linestyle=run.linestyle,
            lw=1.4,
            label=run.label,
        )
        if n:
            axes.plot(
                q[0, 0],
                q[0, 1],
                marker="o",
                color=run.color,
                linestyle="none",
                markersize=7,
                markerfacecolor="none",
                markeredgewidth=2,
            )
        if run.failed:
            end = (q[-1, 0], q[-1, 1]) if n else None
            run.mark_failure(axes, end, t[n - 1] if n else 0.0)
    axes.plot(
        [],
        [],
        marker="o",
        color="0.3",
        linestyle="none",
        markerfacecolor="none",
        markeredgewidth=2,
        label="robot start",
    )
    axes.set_aspect("equal", adjustable="box")
    _finish(axes, "x [m]", "y [m]")


_COORD = {0: "x", 1: "y"}


def _coordinate_figure(runs: list[_Run], column: int) -> Figure:
    c = _COORD[column]
    figure = _new_figure()
    axes = figure.add_subplot()
    ref = _reference_run(runs)
    t, value = ref.series("q_r", column)
    axes.plot(*envelope(t, value), label=f"reference {c}_r", **REFERENCE_STYLE)
    for run in runs:
        run.line(axes, *run.series("q", column))
    _finish(axes, "t [s]", f"{c} [m]")
    _legend(figure, axes)
    figure.suptitle(f"{c}(t) (Fig. {5 + column})")
    return figure


def _coordinate_error_figure(runs: list[_Run], column: int) -> Figure:
    c = _COORD[column]
    figure = _new_figure()
    axes = figure.add_subplot()
    axes.axhline(0.0, color="0.5", lw=0.8)
    for run in runs:
        n = run.valid()
        t = run.result.t[:n]
        error = run.signal("q_r")[:n, column] - run.signal("q")[:n, column]
        run.line(axes, t, error)
    _finish(axes, "t [s]", f"{c}_r − {c} [m]")
    _legend(figure, axes)
    figure.suptitle(f"{c} error in the world frame (Fig. {7 + column})")
    return figure


def _torque_figure(runs: list[_Run], wheel: int, band: float = 0.01) -> Figure:
    """The whole run above, the steady window's zoom below (if there is time)."""
    window = _steady_window(runs, band)
    figure = _new_figure(TORQUE_FIGSIZE)
    if window is None:
        axes = figure.add_subplot()
    else:
        axes, zoom = figure.subplots(2, 1, height_ratios=(1.5, 1.0))
    _draw_torque(axes, runs, wheel, with_demand=True)
    if window is not None:
        _shade_window(axes, window, label=True)
        _draw_torque_zoom(zoom, runs, wheel, window)
    _legend(figure, axes)
    number = 9 if wheel == _LEFT else 10
    figure.suptitle(f"{_WHEEL_NAME[wheel].capitalize()} wheel torque (Fig. {number})")
    return figure


def _shade_window(axes, window: _Window, *, label: bool):
    # Above the lines, translucent: a chattering band would hide it from below.
    axes.axvspan(
        window.start,
        window.end,
        facecolor="0.5",
        alpha=0.3,
        edgecolor="black",
        lw=0.8,
        zorder=4,
        label="steady window (zoomed)" if label else None,
    )


def _draw_torque_zoom(
    axes, runs: list[_Run], wheel: int, window: _Window, *, title: str = ""
):
    """Applied torque of each run over ``window``, y scaled to what is in it.

    Only the samples in the window (and one beyond each edge, so the lines
    reach the edges) are drawn: the y range then fits the chattering, not
    the transient; a run that ended before the window gets an empty line.
    The demand is left out, it would set the scale again. Titled ``title``,
    or the window's label if empty.
    """
    for run in runs:
        t, applied = run.series("wheel_torque", wheel)
        first = max(int(np.searchsorted(t, window.start, side="right")) - 1, 0)
        stop = int(np.searchsorted(t, window.end, side="left")) + 1
        if not len(t) or t[-1] < window.start or t[0] > window.end:
            first = stop = 0  # ended before the window (a failed run): no line
        axes.plot(
            t[first:stop],
            applied[first:stop],
            color=run.color,
            linestyle=run.linestyle,
            lw=1.0,
        )
    axes.set_xlim(window.start, window.end)
    axes.set_title(title or window.label, fontsize="small")
    _finish(axes, "t [s]", f"τ_{_WHEEL_NAME[wheel][0].upper()} [N·m]")


def _draw_torque(axes, runs: list[_Run], wheel: int, *, with_demand: bool):
    """Applied torque; demand faint where clipped; torque limits as lines."""
    applied_range = [0.0, 0.0]
    demand_peak = 0.0
    demands = []
    for run in runs:
        t, applied = run.series("wheel_torque", wheel)
        run.line(axes, t, applied)
        if len(applied):
            applied_range = [
                min(applied_range[0], applied.min()),
                max(applied_range[1], applied.max()),
            ]
        if with_demand and run.signal("wheel_torque_demand") is not None:
            n = run.valid("wheel_torque", "wheel_torque_demand")
            demand = run.signal("wheel_torque_demand")[:n, wheel]
            if n and not np.allclose(demand, run.signal("wheel_torque")[:n, wheel]):
                demands.append((run, run.result.t[:n], demand))
                demand_peak = max(demand_peak, float(np.abs(demand).max()))
    limits = sorted({lim for run in runs if (lim := _torque_limit(run, wheel))})
    for i, limit in enumerate(limits):
        applied_range = [min(applied_range[0], -limit), max(applied_range[1], limit)]
        label = f"torque limit ±{limit:g} N·m"
        for sign in (1, -1):
            axes.axhline(
                sign * limit,
                color="0.35",
                linestyle=":",
                lw=1.2,
                label=label if sign == 1 else None,
                zorder=1 + i,
            )
    span = max(abs(applied_range[0]), abs(applied_range[1]))
    off_scale = span > 0 and demand_peak > _OFF_SCALE * span
    for run, t, demand in demands:
        label = f"{run.name} demanded"
        if off_scale:
            label += f" (peak {float(np.abs(demand).max()):.3g} N·m, off scale)"
        axes.plot(
            *envelope(t, demand), color=run.color, lw=0.8, alpha=0.35, label=label
        )
    if off_scale:
        low, high = applied_range
        margin = 0.15 * (high - low) or 1.0
        axes.set_ylim(low - margin, high + margin)
    _finish(axes, "t [s]", f"τ_{_WHEEL_NAME[wheel][0].upper()} [N·m]")


def _torque_limit(run: _Run, wheel: int) -> float | None:
    limit = run.result.metadata.get("torque_limit")
    if limit is None:
        return None
    if isinstance(limit, list | tuple | np.ndarray):
        limit = limit[wheel] if len(limit) > 1 else limit[0]
    limit = float(limit)
    return abs(limit) if math.isfinite(limit) and limit != 0 else None


def _sliding_figure(runs: list[_Run]) -> Figure:
    figure = _new_figure((8.0, 6.0))
    top = figure.add_subplot(2, 1, 1)
    bottom = figure.add_subplot(2, 1, 2, sharex=top)
    for column, (axes, unit) in enumerate(((top, "m/s"), (bottom, "rad/s"))):
        axes.axhline(0.0, color="0.5", lw=0.8)
        for run in runs:
            run.line(axes, *run.series("s", column), label=column == 0)
        channel = "v" if column == 0 else "w"
        _finish(axes, "t [s]", f"s_{channel} [{unit}]")
    top.set_xlabel("")
    _legend(figure, top)
    figure.suptitle("Sliding variables s = [s_v, s_w] (eq. 18)")
    return figure


def _bel_figure(runs: list[_Run]) -> Figure | None:
    bel = [r for r in runs if r.result.metadata.get("learner")]
    if not bel:
        return None
    figure = _new_figure((8.0, 6.0))
    top = figure.add_subplot(2, 1, 1)
    bottom = figure.add_subplot(2, 1, 2, sharex=top)
    for column, (axes, unit) in enumerate(((top, "N"), (bottom, "N·m"))):
        for run in bel:
            n = run.valid("mo", "ec")
            t = run.result.t[:n]
            ec, mo = run.signal("ec")[:n, column], run.signal("mo")[:n, column]
            axes.plot(
                *envelope(t, ec),
                color=run.color,
                lw=0.8,
                alpha=0.4,
                label=f"EC (eq. 33) {run.label}" if column == 0 else None,
            )
            f_true = run.signal("f_true")  # logged when the scenario asks
            if f_true is not None:
                axes.plot(
                    *envelope(t, f_true[:n, column]),
                    color="0.2",
                    lw=0.6,
                    alpha=0.5,
                    label=f"true f (eq. 26) {run.label}" if column == 0 else None,
                )
            mo_label = f"MO (eq. 1) {run.label}" if column == 0 else False
            run.line(axes, t, mo, label=mo_label, lw=1.6)
        channel = "force channel v" if column == 0 else "moment channel w"
        _finish(axes, "t [s]", f"{channel} [{unit}]")
    top.set_xlabel("")
    _legend(figure, top)
    figure.suptitle("BEL: model output MO against emotional cue EC")
    return figure


def _slip_figure(runs: list[_Run]) -> Figure | None:
    """None if no run slips: a figure of zeros says nothing."""
    if not any(_slips(run) for run in runs):
        return None
    figure = _new_figure((8.0, 6.0))
    top = figure.add_subplot(2, 1, 1)
    bottom = figure.add_subplot(2, 1, 2, sharex=top)
    for axes, wheel in ((top, _RIGHT), (bottom, _LEFT)):
        for run in runs:
            run.line(axes, *run.series("wheel_slip", wheel), label=wheel == _RIGHT)
        _finish(axes, "t [s]", f"{_WHEEL_NAME[wheel]} slip [m/s]")
    ideal = sorted({run.name for run in runs if run.result.plant == "ideal"})
    if ideal:
        note = "ideal plant: rolling enforced, slip ≡ 0"
        if len(ideal) < len(runs):
            note += f" ({', '.join(ideal)})"
        top.text(
            0.02,
            0.95,
            note,
            transform=top.transAxes,
            va="top",
            fontsize="small",
            bbox={"facecolor": "white", "edgecolor": "0.7", "alpha": 0.9},
        )
    top.set_xlabel("")
    _legend(figure, top)
    figure.suptitle("Wheel slip: rim speed minus ground speed")
    return figure


def _slips(run: _Run) -> bool:
    """True if the run's valid part holds a nonzero wheel slip sample."""
    return any(
        np.any(run.series("wheel_slip", wheel)[1] != 0) for wheel in (_RIGHT, _LEFT)
    )


def _position_error_figure(runs: list[_Run], band: float) -> Figure:
    figure = _new_figure()
    axes = figure.add_subplot()
    _draw_position_error(axes, runs, band)
    _legend(figure, axes)
    axes.set_title(
        "dashed vertical: time the error enters and stays in the band",
        fontsize="small",
    )
    figure.suptitle("Position error ‖(x_r − x, y_r − y)‖")
    return figure


def _draw_position_error(axes, runs: list[_Run], band: float):
    """Errors on a log axis, the band shaded below its line, settling times.

    Errors below 1 µm (exact zeros included) are drawn at 1 µm.
    """
    axes.axhline(
        band, color="0.35", linestyle=":", lw=1.2, label=f"{band * 100:g} cm band"
    )
    bottom = band / 10
    for run in runs:
        n = run.valid()
        t = run.result.t[:n]
        error = position_error(t, run.signal("q")[:n], run.signal("q_r")[:n])
        error = np.maximum(error, _LOG_FLOOR)
        run.line(axes, t, error)
        if n:
            bottom = min(bottom, float(error.min()) / 2)
        settled = _settling_time(run, band)
        if settled is not None and settled > t[0]:
            axes.axvline(settled, color=run.color, lw=0.8, linestyle="--", alpha=0.7)
    axes.set_yscale("log")
    bottom = max(bottom, _LOG_FLOOR / 2)
    axes.axhspan(bottom, band, color="0.85", alpha=0.6, lw=0, zorder=0)
    axes.set_ylim(bottom=bottom)
    _finish(axes, "t [s]", "position error [m] (log)")


__all__ = [
    "DPI",
    "FIGSIZE",
    "OVERVIEW_FIGSIZE",
    "REFERENCE_STYLE",
    "STEADY_WINDOW",
    "TORQUE_FIGSIZE",
    "make_overview_figure",
    "make_xy_figure",
    "plot_overview",
    "plot_study",
    "save_figure",
]
