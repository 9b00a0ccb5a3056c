"""Tests of drake_wmr.plots on synthetic results (no simulation)."""

import os

import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np
import pytest

from drake_wmr import plots
from drake_wmr.controllers import EXTRA_COLORS, controller_styles
from drake_wmr.results import SimulationResult, make_synthetic_result
from drake_wmr.scenario import default_controllers

CONTROLLERS = ("SMC", "TSMC", "BEL-TSMC")
#: The registry's style of each default entry: what a real run records.
STYLES = controller_styles(default_controllers())
STUDY_FIGURES = (
    "fig04_xy_path",
    "fig05_x",
    "fig06_y",
    "fig07_x_error",
    "fig08_y_error",
    "fig09_left_torque",
    "fig10_right_torque",
    "sliding_variables",
    "bel_mo_vs_ec",
    "wheel_slip",
    "position_error",
)
#: On the ideal plant alone no run slips: no wheel_slip figure.
IDEAL_FIGURES = tuple(name for name in STUDY_FIGURES if name != "wheel_slip")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
REASON = "chassis tilt 0.9 rad > 0.5 rad: robot tipped over"


def three_runs(**kwargs):
    return [make_synthetic_result(controller=c, **kwargs) for c in CONTROLLERS]


def slipping(result):
    """``result`` with a small nonzero wheel slip, as on the contact plant."""
    slip = 0.01 * np.sin(result.t)
    result.signals["wheel_slip"] = np.stack([slip, -slip], axis=1)
    return result


def truncated(result, n, *, status="failed", failure=REASON):
    """``result`` cut to its first ``n`` samples, marked as failed there."""
    return SimulationResult(
        result.scenario,
        result.plant,
        result.controller,
        result.t[:n].copy(),
        {k: v[:n].copy() for k, v in result.signals.items()},
        status=status,
        failure=failure if status == "failed" else None,
        failure_time=float(result.t[n - 1]) if status == "failed" else None,
        metadata=dict(result.metadata),
    )


def lines_labelled(figure, label):
    return [
        line
        for axes in figure.axes
        for line in axes.get_lines()
        if line.get_label() == label
    ]


def failure_markers(figure):
    return [
        line
        for axes in figure.axes
        for line in axes.get_lines()
        if line.get_marker() == "x"
    ]


def legend_texts(figure):
    return [text.get_text() for legend in figure.legends for text in legend.texts]


def assert_png(path, width, height):
    with open(path, "rb") as handle:
        assert handle.read(8) == PNG_SIGNATURE
    image = matplotlib.image.imread(path)
    assert image.shape[:2] == (height, width)
    # Not a blank canvas: some pixels differ from the background.
    assert image[..., :3].std() > 0.01


def write_study(out_dir, plant):
    results = three_runs(plant=plant)
    if plant == "contact":
        results = [slipping(result) for result in results]
    results[1] = truncated(results[1], 120)
    prefix = f"paper scenario, {plant} plant"
    return plots.plot_study(results, str(out_dir), title_prefix=prefix)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out_dir = tmp_path_factory.mktemp("figures")
    return out_dir, write_study(out_dir, "ideal")


@pytest.fixture(scope="module")
def contact_study(tmp_path_factory):
    out_dir = tmp_path_factory.mktemp("contact_figures")
    return out_dir, write_study(out_dir, "contact")


@pytest.mark.parametrize(
    "plant, figures", [("ideal", IDEAL_FIGURES), ("contact", STUDY_FIGURES)]
)
def test_plot_study_writes_every_figure(study, contact_study, plant, figures):
    out_dir, written = study if plant == "ideal" else contact_study
    assert list(written) == list(figures)
    for name, path in written.items():
        assert path == os.path.join(str(out_dir), f"{name}.png")
    # Atomic writes leave no temporary files behind, and nothing unreturned.
    assert sorted(os.listdir(out_dir)) == sorted(f"{n}.png" for n in figures)


@pytest.mark.parametrize("name", STUDY_FIGURES)
def test_study_figures_are_valid_png_of_the_expected_size(contact_study, name):
    _, written = contact_study
    width, height = (7.0, 6.5) if name == "fig04_xy_path" else plots.FIGSIZE
    if name in ("sliding_variables", "bel_mo_vs_ec", "wheel_slip"):
        height = 6.0
    if name in ("fig09_left_torque", "fig10_right_torque"):
        width, height = plots.TORQUE_FIGSIZE
    assert_png(written[name], round(width * 120), round(height * 120))


def test_plot_overview_writes_a_png_and_no_pyplot_figure(tmp_path):
    path = str(tmp_path / "overview.png")
    assert plots.plot_overview(three_runs(), path, title="demo") == path
    assert_png(path, 14 * 120, 7 * 120)
    assert plt.get_fignums() == []


def test_study_leaves_no_pyplot_figure_open(study):
    assert plt.get_fignums() == []


def test_bel_figure_is_skipped_without_a_bel_run():
    runs = plots._runs(three_runs()[:2])
    assert plots._bel_figure(runs) is None


def test_xy_figure_holds_the_paths_the_reference_and_the_starts():
    results = three_runs()
    figure = plots.make_xy_figure(results)
    (axes,) = figure.axes
    assert axes.get_aspect() == 1.0
    assert axes.get_xlabel() == "x [m]" and axes.get_ylabel() == "y [m]"
    (reference,) = lines_labelled(figure, "reference")
    np.testing.assert_array_equal(reference.get_xdata(), results[0].q_r[:, 0])
    np.testing.assert_array_equal(reference.get_ydata(), results[0].q_r[:, 1])
    assert reference.get_linestyle() == "--"
    (ref_start,) = lines_labelled(figure, "reference start")
    assert (ref_start.get_xdata()[0], ref_start.get_ydata()[0]) == (0.0, 0.0)
    for result in results:
        (path,) = lines_labelled(figure, result.controller)
        np.testing.assert_array_equal(path.get_xdata(), result.q[:, 0])
        np.testing.assert_array_equal(path.get_ydata(), result.q[:, 1])
        assert path.get_color() == STYLES[result.controller].color
        # The synthetic robot starts 1 m off the reference in x and y.
        starts = [
            line
            for line in axes.get_lines()
            if line.get_marker() == "o" and line.get_color() == path.get_color()
        ]
        assert len(starts) == 1
        assert starts[0].get_xdata()[0] == pytest.approx(1.0)
        assert starts[0].get_ydata()[0] == pytest.approx(1.0)
    assert failure_markers(figure) == []
    assert set(legend_texts(figure)) >= {"SMC", "TSMC", "BEL-TSMC", "reference"}


def test_figures_use_the_registry_colours_one_per_entry():
    assert list(STYLES) == list(CONTROLLERS)
    assert [style.label for style in STYLES.values()] == list(CONTROLLERS)
    assert len({style.color for style in STYLES.values()}) == 3
    results = three_runs()
    runs = plots._runs(results)
    assert [run.name for run in runs] == list(CONTROLLERS)
    assert [run.color for run in runs] == [STYLES[c].color for c in CONTROLLERS]
    for figure in (plots.make_xy_figure(results), plots._coordinate_figure(runs, 0)):
        for name in CONTROLLERS:
            (line,) = lines_labelled(figure, name)
            assert line.get_color() == STYLES[name].color


def test_runs_without_a_registry_colour_take_the_extra_colours_in_order():
    results = [make_synthetic_result(controller=c) for c in ("law A", "law B")]
    assert all("color" not in result.metadata for result in results)
    runs = plots._runs([make_synthetic_result("SMC"), *results])
    assert [run.color for run in runs] == [STYLES["SMC"].color, *EXTRA_COLORS[:2]]


def test_failed_run_is_marked_at_its_last_valid_point():
    results = three_runs()
    results[1] = truncated(results[1], 120)  # t = 0 ... 1.19 s
    q = results[1].q
    figure = plots.make_xy_figure(results)
    (path,) = lines_labelled(figure, "TSMC (failed)")
    assert len(path.get_xdata()) == 120
    (marker,) = failure_markers(figure)
    assert marker.get_xdata()[0] == q[119, 0]
    assert marker.get_ydata()[0] == q[119, 1]
    assert marker.get_color() == STYLES["TSMC"].color
    assert "TSMC failed at t = 1.190 s" in marker.get_label()
    assert "tipped" in marker.get_label()
    assert any("failed at t = 1.190 s" in text for text in legend_texts(figure))
    assert lines_labelled(figure, "TSMC") == []

    # On a time plot the marker sits at (t, value) of the last valid sample.
    figure = plots._coordinate_error_figure(plots._runs(results), 0)
    (marker,) = failure_markers(figure)
    assert marker.get_xdata()[0] == pytest.approx(1.19)
    assert marker.get_ydata()[0] == results[1].q_r[119, 0] - q[119, 0]


def test_failed_run_without_valid_samples_is_still_reported():
    results = three_runs()
    results[2] = truncated(results[2], 1)
    results[2].signals["q"][:] = np.nan
    figure = plots.make_xy_figure(results)
    (path,) = lines_labelled(figure, "BEL-TSMC (failed)")
    assert len(path.get_xdata()) == 0
    (marker,) = failure_markers(figure)
    assert len(marker.get_xdata()) == 0
    assert "BEL-TSMC failed at t = 0.000 s" in marker.get_label()


@pytest.mark.parametrize(
    "status, label",
    [("failed", "TSMC (failed)"), ("ok", "TSMC (non-finite samples cut)")],
)
def test_non_finite_tail_is_cut_from_every_figure(status, label):
    results = three_runs()
    results[1] = truncated(results[1], 180, status=status)
    results[1].signals["q"][150:] = np.nan
    results[1].signals["wheel_torque"][150:, 0] = np.inf
    runs = plots._runs(results)
    figures = [
        plots._xy_figure(runs),
        plots._coordinate_figure(runs, 0),
        plots._coordinate_error_figure(runs, 1),
        plots._torque_figure(runs, plots._RIGHT),
        plots._sliding_figure(runs),
        plots._position_error_figure(runs, 0.01),
    ]
    for figure in figures:
        cut = lines_labelled(figure, label)
        assert cut, figure.get_suptitle()
        for line in cut:
            assert len(line.get_xdata()) == 150
        for axes in figure.axes:
            for line in axes.get_lines():
                assert np.isfinite(np.asarray(line.get_xydata(), dtype=float)).all()
    markers = failure_markers(figures[1])
    assert len(markers) == (1 if status == "failed" else 0)
    if markers:
        # Marked at the last finite sample (t = 1.49 s), labelled with the
        # reported failure time.
        assert markers[0].get_xdata()[0] == pytest.approx(1.49)
        assert "failed at t = 1.790 s" in markers[0].get_label()


def test_torque_figures_show_applied_torque_of_the_right_wheel():
    results = three_runs()
    runs = plots._runs(results)
    for wheel, column in ((plots._RIGHT, 0), (plots._LEFT, 1)):
        figure = plots._torque_figure(runs, wheel)
        for result in results:
            (line,) = lines_labelled(figure, result.controller)
            np.testing.assert_array_equal(
                line.get_ydata(), result.wheel_torque[:, column]
            )
        # Demand equals applied and no limit is set: neither is drawn.
        texts = legend_texts(figure)
        assert not any("demanded" in t or "limit" in t for t in texts)


def test_saturated_torque_shows_demand_faintly_and_the_limit():
    results = three_runs()
    limit = 0.5
    for result in results:
        demand = 4.0 * result.wheel_torque
        result.signals["wheel_torque_demand"] = demand
        result.signals["wheel_torque"] = np.clip(demand, -limit, limit)
        result.metadata["torque_limit"] = limit
    figure = plots._torque_figure(plots._runs(results), plots._LEFT)
    axes = figure.axes[0]  # the whole run; figure.axes[1] is the zoom
    (demand,) = [
        line
        for line in axes.get_lines()
        if line.get_label().startswith("TSMC demanded")
    ]
    np.testing.assert_array_equal(
        demand.get_ydata(), 4.0 * make_synthetic_result("TSMC").wheel_torque[:, 1]
    )
    assert demand.get_alpha() < 0.5
    limit_lines = [
        line
        for line in axes.get_lines()
        if line.get_linestyle() == ":" and len(set(line.get_ydata())) == 1
    ]
    assert sorted(line.get_ydata()[0] for line in limit_lines) == [-limit, limit]
    assert "torque limit ±0.5 N·m" in legend_texts(figure)
    # Peak demand 4 x 1.2 = 4.8 N m is > 3 x the 0.5 N m range: off scale, and
    # the axis shows the applied torque and the limits with a margin.
    assert "off scale" in demand.get_label()
    low, high = axes.get_ylim()
    assert low == pytest.approx(-0.65) and high == pytest.approx(0.65)


def test_position_error_is_the_planar_distance_on_a_log_axis():
    results = three_runs()
    figure = plots._position_error_figure(plots._runs(results), 0.01)
    (axes,) = figure.axes
    assert axes.get_yscale() == "log"
    for result in results:
        (line,) = lines_labelled(figure, result.controller)
        dx = result.q_r[:, 0] - result.q[:, 0]
        dy = result.q_r[:, 1] - result.q[:, 1]
        np.testing.assert_allclose(line.get_ydata(), np.sqrt(dx**2 + dy**2))
    (band,) = lines_labelled(figure, "1 cm band")
    assert list(band.get_ydata()) == [0.01, 0.01]


def test_no_wheel_slip_figure_when_no_run_slips():
    # The ideal plant enforces rolling: its slip is logged as zeros.
    results = three_runs(plant="ideal")
    assert all(np.all(result.wheel_slip == 0) for result in results)
    assert plots._slip_figure(plots._runs(results)) is None


def test_wheel_slip_figure_draws_the_slip_of_contact_runs():
    results = [slipping(result) for result in three_runs(plant="contact")]
    figure = plots._slip_figure(plots._runs(results))
    top, bottom = figure.axes
    for result in results:
        (right,) = lines_labelled(figure, result.controller)
        assert right.axes is top
        np.testing.assert_array_equal(right.get_ydata(), result.wheel_slip[:, 0])
    assert [text.get_text() for axes in figure.axes for text in axes.texts] == []


def test_wheel_slip_figure_notes_the_ideal_runs_beside_slipping_ones():
    results = [slipping(make_synthetic_result("SMC", plant="contact"))]
    results.append(make_synthetic_result("TSMC", plant="ideal"))
    figure = plots._slip_figure(plots._runs(results))
    (note,) = figure.axes[0].texts
    assert note.get_text() == "ideal plant: rolling enforced, slip ≡ 0 (TSMC)"


def test_bel_figure_draws_mo_and_ec_of_the_bel_run():
    results = three_runs()
    bel = results[2]
    bel.signals["mo"] = 0.5 * bel.tau_bar
    bel.signals["ec"] = bel.tau_bar
    figure = plots._bel_figure(plots._runs(results))
    (mo,) = lines_labelled(figure, "MO (eq. 1) BEL-TSMC")
    (ec,) = lines_labelled(figure, "EC (eq. 33) BEL-TSMC")
    np.testing.assert_array_equal(mo.get_ydata(), 0.5 * bel.tau_bar[:, 0])
    np.testing.assert_array_equal(ec.get_ydata(), bel.tau_bar[:, 0])
    # Only the BEL run is drawn: two lines (MO, EC) per channel.
    assert [len(axes.get_lines()) for axes in figure.axes] == [2, 2]


def test_bel_figure_follows_the_entry_type_not_the_name():
    results = three_runs()
    results[2].controller = "BEL-TSMC (no OC)"  # an ablation variant's name
    results[2].metadata["color"] = EXTRA_COLORS[0]
    results[1].controller = "BEL-TSMC"  # a name, but a TSMC entry
    figure = plots._bel_figure(plots._runs(results))
    assert lines_labelled(figure, "MO (eq. 1) BEL-TSMC (no OC)")
    assert not lines_labelled(figure, "MO (eq. 1) BEL-TSMC")
    assert [len(axes.get_lines()) for axes in figure.axes] == [2, 2]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"band": 0.0}, "band must be a finite number > 0, got band=0.0"),
        ({"band": float("nan")}, "band must be a finite number > 0"),
    ],
)
def test_plot_study_rejects_a_bad_band(tmp_path, kwargs, message):
    with pytest.raises(ValueError, match=message):
        plots.plot_study(three_runs(), str(tmp_path), **kwargs)
    assert os.listdir(tmp_path) == []


def test_plot_study_rejects_no_results(tmp_path):
    with pytest.raises(ValueError, match="at least one SimulationResult"):
        plots.plot_study([], str(tmp_path))


# --- steady window: the zoom on the chattering -------------------------------

# The synthetic error is sqrt(2) exp(-3 t) m: under 1 cm from
# t = ln(100 sqrt(2)) / 3 = 1.65 s, so from the first sample after, 1.66 s.
SETTLED = 1.66


def zoom_axes(figure):
    return [axes for axes in figure.axes if axes.get_title().startswith(("s", "t ="))]


@pytest.mark.parametrize(
    "duration, offset, window, why",
    [
        (4.0, 0.0, (SETTLED, SETTLED + 0.5), "0.5 s from the latest 1 cm settling"),
        # Settled too late for 0.5 s: the window ends at the last sample.
        (2.0, 0.0, (1.5, 2.0), "the last 0.5 s; latest 1 cm settling time 1.66 s"),
        # 10 cm off for good: never settles, the second half's start.
        (2.0, 0.1, (1.0, 1.5), "no run settles in the 1 cm band: second half"),
    ],
)
def test_steady_window_starts_when_the_runs_settle(duration, offset, window, why):
    results = three_runs(duration=duration)
    for result in results:
        result.signals["q"][:, 0] += offset
    found = plots._steady_window(plots._runs(results), 0.01)
    assert (found.start, found.end) == pytest.approx(window)
    assert found.why.startswith(why)


def test_steady_window_waits_for_the_latest_run_and_ignores_failed_ones():
    results = three_runs(duration=4.0)
    # SMC 1 s late (its error delayed); TSMC failed, its early end not steady.
    smc_t = results[0].t
    late = np.exp(-3 * np.maximum(smc_t - 1.0, 0.0))[:, None]
    results[0].signals["q"][:, :2] = results[0].q_r[:, :2] + late * [1.0, 1.0]
    results[1] = truncated(results[1], 50)
    found = plots._steady_window(plots._runs(results), 0.01)
    assert found.start == pytest.approx(SETTLED + 1.0)


@pytest.mark.parametrize("wheel, column", [(plots._LEFT, 1), (plots._RIGHT, 0)])
def test_torque_figure_zooms_on_the_steady_window_one_line_per_run(wheel, column):
    results = three_runs(duration=4.0)
    figure = plots._torque_figure(plots._runs(results), wheel)
    whole, zoom = figure.axes
    assert zoom.get_xlim() == pytest.approx((SETTLED, SETTLED + 0.5))
    assert zoom.get_title() == (
        "steady window t = 1.66–2.16 s (0.5 s from the latest 1 cm settling time)"
    )
    lines = zoom.get_lines()
    colors = [line.get_color() for line in lines]
    assert colors == [STYLES[c].color for c in CONTROLLERS]
    start, end = zoom.get_xlim()
    for line, result in zip(lines, results, strict=True):
        t = line.get_xdata()
        # The window's samples, and one beyond an edge without a sample on it.
        assert t[0] <= start < t[1] and t[-2] < end <= t[-1]
        keep = (result.t >= t[0]) & (result.t <= t[-1])
        np.testing.assert_array_equal(
            line.get_ydata(), result.wheel_torque[keep, column]
        )
    # The window is shaded on the whole run and named in the legend.
    (span,) = whole.patches
    assert span.get_label() == "steady window (zoomed)"
    assert "steady window (zoomed)" in legend_texts(figure)


def test_torque_zoom_holds_an_empty_line_for_a_run_that_ended_before_it():
    results = three_runs(duration=4.0)
    results[1] = truncated(results[1], 120)  # failed at 1.19 s
    figure = plots._torque_figure(plots._runs(results), plots._LEFT)
    zoom = figure.axes[1]
    assert [len(line.get_xdata()) for line in zoom.get_lines()][1] == 0
    low, high = zoom.get_ylim()
    in_window = results[0].wheel_torque[(results[0].t >= 1.6), 1]
    assert low >= in_window.min() - 0.1 and high <= in_window.max() + 0.1


def test_overview_is_titled_with_scenario_and_plant():
    results = three_runs(scenario="field", plant="contact")
    figure = plots.make_overview_figure(results)
    assert figure.get_suptitle() == "field scenario, contact plant: tracking overview"
    # The study's figures are prefixed the same way (drake_wmr.study).
    assert plots._group_name(plots._runs(results)) == "field scenario, contact plant"
    figure = plots.make_overview_figure(results, title="demo")
    assert figure.get_suptitle() == "demo"


def test_overview_zooms_both_torques_on_the_steady_window():
    results = three_runs(duration=4.0)
    figure = plots.make_overview_figure(results)
    zooms = zoom_axes(figure)
    assert [axes.get_ylabel() for axes in zooms] == ["τ_R [N·m]", "τ_L [N·m]"]
    for axes in zooms:
        assert axes.get_title() == "t = 1.66–2.16 s"
        assert axes.get_xlim() == pytest.approx((SETTLED, SETTLED + 0.5))
        colors = [line.get_color() for line in axes.get_lines()]
        assert colors == [STYLES[c].color for c in CONTROLLERS]
    notes = [text.get_text() for axes in figure.axes for text in axes.texts]
    assert any("steady window t = 1.66–2.16 s" in note for note in notes)


def test_a_long_line_is_drawn_from_each_buckets_lowest_and_highest_sample():
    # A chattering signal of 1 000 001 samples: +-1 alternating, with one
    # spike up and one down that the envelope must keep.
    n = 1_000_001
    t = np.arange(n) * 1e-3
    y = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    y[123_457] = 7.0
    y[876_543] = -9.0
    x_kept, y_kept = plots.envelope(t, y)
    assert len(x_kept) <= plots.MAX_LINE_POINTS
    assert np.all(np.diff(x_kept) > 0)  # in time order, no sample twice
    assert y_kept.max() == 7.0 and y_kept.min() == -9.0
    # Every bucket of the 2000 keeps its own extremes, so the band stays the
    # band: outside the spikes' buckets it spans -1 to +1 everywhere.
    edges = np.linspace(0, n, plots.MAX_LINE_POINTS // 2 + 1).astype(int)
    index = np.searchsorted(t, x_kept)
    bucket = np.searchsorted(edges, index, side="right") - 1
    for b in (0, 500, 1999):
        kept = y_kept[bucket == b]
        chunk = y[edges[b] : edges[b + 1]]
        assert sorted(kept) == sorted({chunk.min(), chunk.max()})
    # A short series is drawn as it is.
    short_t, short_y = plots.envelope(t[:4000], y[:4000])
    assert (short_t == t[:4000]).all() and (short_y == y[:4000]).all()
