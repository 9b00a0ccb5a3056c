"""The sweep report: margins and maps over the axes the runs varied, a legend
for every colour of a map."""

import os
from pathlib import Path

import pandas as pd
from matplotlib.colors import to_hex

from drake_wmr.sweep_report import (
    STATUS_COLORS,
    STATUS_LABELS,
    margins,
    success_map,
    success_shares,
    varied_axes,
    write_sweep_report,
)
from drake_wmr.sweep_spec import expand, load_sweep_spec

SPEC = """\
name: limited
base: field
set: [duration=0.5]
controllers: [TSMC, SMC]
parts:
  grid:
    grid:
      - {path: plant.friction, name: friction, values: [1.0, 0.3], harder: smaller}
      - {path: robot.mass_scale, name: mass, values: [1.1, 0.8, 1.4], harder: larger}
      - {path: torque_limit.limit, name: limit, values: [2.0, 1.5], harder: smaller}
"""


def limited_table(tmp_path, limit):
    """The rows of the spec's first ``limit`` runs (never simulated): a run
    tracks unless its limit is 1.5 N m and its mass 1.1 (TSMC only)."""
    path = tmp_path / "spec.yaml"
    path.write_text(SPEC)
    spec, _ = load_sweep_spec(str(path))
    rows = []
    for task in expand(spec, limit=limit):
        bad = task.swept["limit"] == 1.5 and task.swept["mass"] == 1.1
        status = "failed" if bad and task.controller == "TSMC" else "ok"
        rows.append(
            {
                "part": task.part,
                "controller": task.controller,
                **task.swept,
                "status": status,
                "settling_time_s": 1.0 if status == "ok" else None,
            }
        )
    return spec, pd.DataFrame(rows)


def test_unvaried_axes_get_no_margin_share_or_map(tmp_path):
    # Product order, the last axis fastest: 8 runs are 4 grid points, all at
    # friction 1.0, mass 1.1 and 0.8, limit 2.0 and 1.5.
    spec, table = limited_table(tmp_path, 8)
    axes = spec.parts["grid"].grid
    held = {
        label for label in ("friction", "mass", "limit") if table[label].nunique() == 1
    }
    assert held == {"friction"}
    assert [a.label for a in varied_axes(table, axes)] == ["mass", "limit"]
    found = margins(table, axes)
    assert set(found["axis"]) == {"mass", "limit"}
    assert set(success_shares(table, axes)["axis"]) == {"mass", "limit"}
    # TSMC fails at limit 1.5 with mass 1.1 (nominal): no step past nominal.
    tsmc = found[found["controller"] == "TSMC"].set_index("axis")
    assert tsmc.loc["limit", "one_at_a_time"] == 2.0
    smc = found[found["controller"] == "SMC"].set_index("axis")
    assert smc.loc["limit", "one_at_a_time"] == 1.5

    out = tmp_path / "sweep"
    out.mkdir()
    report = Path(write_sweep_report(table, spec, str(out), 1.0, 8)).read_text()
    margin_rows = [line for line in report.splitlines() if line.startswith("| TSMC |")]
    assert margin_rows and not any("| friction |" in row for row in margin_rows)
    assert "Not varied in these runs, so no margin or map over them: friction = 1 " in (
        report
    )
    # One map, over the two varied axes, none over friction.
    assert os.listdir(out / "figures") == ["grid_map_mass_limit.png"]
    # The report names every colour of the maps, grey (not run) included.
    for status, label in STATUS_LABELS.items():
        assert label in report, status
    # Mass 1.4 was never run: the share says so.
    assert "1.4: –" in report


def test_a_full_grid_reports_every_axis(tmp_path):
    spec, table = limited_table(tmp_path, None)
    axes = spec.parts["grid"].grid
    assert len(table) == 2 * 3 * 2 * 2
    assert varied_axes(table, axes) == axes
    assert set(margins(table, axes)["axis"]) == {"friction", "mass", "limit"}
    out = tmp_path / "sweep"
    out.mkdir()
    report = Path(
        write_sweep_report(table, spec, str(out), 1.0, len(table))
    ).read_text()
    assert "Not varied" not in report
    assert len(os.listdir(out / "figures")) == 3


def test_every_colour_of_a_map_is_in_its_legend(tmp_path):
    spec, table = limited_table(tmp_path, 8)
    axes = spec.parts["grid"].grid
    figure = success_map(table, axes, 1, 2)
    (legend,) = figure.legends
    entries = {
        text.get_text(): to_hex(patch.get_facecolor())
        for text, patch in zip(legend.get_texts(), legend.get_patches(), strict=True)
    }
    # Mass 1.4 has no run (grey), TSMC failed once (red), the rest is ok.
    cells = {
        to_hex(patch.get_facecolor())
        for panel in figure.axes
        for patch in panel.patches
    }
    assert cells == {to_hex(STATUS_COLORS[s]) for s in ("ok", "failed", None)}
    assert entries == {
        STATUS_LABELS[s]: to_hex(STATUS_COLORS[s]) for s in ("ok", "failed", None)
    }
    # Friction is held at the one value the runs have.
    assert figure._suptitle.get_text() == "at friction = 1"
