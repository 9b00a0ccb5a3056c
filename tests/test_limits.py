"""The ceilings of drake_wmr.limits, one test per class of input they stop
(exit status 2, one line naming the field, the value and the rule, nothing
written), and the wall-time limit that stops a run whatever its simulated
progress."""

import json
import math
import os
import subprocess
import sys

import pytest

from drake_wmr import limits, sweep
from drake_wmr.cli import main
from drake_wmr.limits import (
    ASKED_LOG_COLUMNS,
    LOG_BUDGET_BYTES,
    LOG_COLUMNS,
    MAX_INPUT_BYTES,
    MAX_YAML_NODES,
    check_log_size,
    max_processes,
    process_count,
)
from drake_wmr.results import ASKED_SIGNALS, SIGNALS
from drake_wmr.scenario import describe_scenario, load_scenario
from drake_wmr.sweep_spec import load_sweep_spec
from drake_wmr.systems.validation import ConfigError

SPEC = """\
name: mine
base: field
set: [duration=0.05]
controllers: [TSMC]
parts:
  grid:
    grid:
      - {path: plant.friction, values: [0.3, 1.0]}
"""


def _refused(argv, capsys, out=None):
    """The one stderr line of a command that must exit 2 and write nothing."""
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("drake-wmr: error: "), err
    if out is not None:
        assert not os.path.exists(out)
    return lines[0]


def _run(path, tmp_path, *extra):
    out = tmp_path / "out"
    argv = ["run", str(path), "--no-replay", "--jobs", "1", "--out", str(out)]
    return [*argv, *extra], out


def test_the_log_columns_are_the_time_and_every_signal():
    assert LOG_COLUMNS == 1 + sum(width for width, _, _ in SIGNALS.values())
    assert ASKED_LOG_COLUMNS == {
        name: width for name, (width, _, _) in ASKED_SIGNALS.items()
    }


def test_signals_asked_for_count_in_the_log_budget():
    # 400 s at 1 ms: 400 001 rows. 41 columns fit 2**27 // (41 * 8) =
    # 409 200 rows, so every sample is logged; with log.f_true the 43
    # columns fit 2**27 // (43 * 8) = 390 167, so every 2nd sample is.
    plain = load_scenario("field", ["duration=400"])
    asked = load_scenario("field", ["duration=400", "log.f_true=true"])
    assert (plain.log_columns, asked.log_columns) == (41, 43)
    assert plain.logged_period == 1e-3
    assert asked.logged_period == pytest.approx(2e-3, rel=1e-12)
    # An explicit 1 ms log period fits without f_true and is refused with it.
    load_scenario("field", ["duration=400", "log_period=0.001"])
    with pytest.raises(ConfigError, match="43 columns x 8 bytes"):
        load_scenario("field", ["duration=400", "log_period=0.001", "log.f_true=true"])


@pytest.mark.parametrize(
    "text, extra, field, value, count",
    [
        ("control_period: 2.0e-6\nduration: 250\n", [], "control_period", 2e-6, 1.25e8),
        (
            "plant: !ContactPlant {multibody: {time_step: 1.0e-9}}\n",
            [],
            "plant.multibody.time_step",
            1e-9,
            1e10,
        ),
        (
            "control_period: 1.0e-6\n",
            ["--duration", "200"],
            "control_period",
            1e-6,
            2e8,
        ),
    ],
    ids=["control samples", "plant steps", "--duration"],
)
def test_runs_of_too_many_samples_are_refused(
    tmp_path, capsys, text, extra, field, value, count
):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    argv, out = _run(path, tmp_path, *extra)
    line = _refused(argv, capsys, out)
    assert f"{field} must give at most {limits.MAX_RUN_SAMPLES:,}" in line
    assert f"got {field}={value!r}" in line
    assert f": {count:.3g} for duration=" in line


@pytest.mark.parametrize(
    "text, extra, duration, log_period",
    [
        ("duration: 1.0e5\nlog_period: 0.001\n", [], 1e5, 1e-3),
        ("log_period: 1.0e-6\n", [], 10.0, 1e-6),
        ("log_period: 0.001\n", ["--duration", "3600"], 3600.0, 1e-3),
    ],
    ids=["duration", "log_period", "--duration"],
)
def test_runs_whose_log_would_not_fit_are_refused_before_running(
    tmp_path, capsys, text, extra, duration, log_period
):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    argv, out = _run(path, tmp_path, "--controller", "TSMC", *extra)
    line = _refused(argv, capsys, out)
    rows = duration / log_period + 1
    gib = rows * LOG_COLUMNS * 8 / 2**30
    assert "log_period must keep the log of a run within 128.0 MiB" in line
    assert f"this run would log {gib:.1f} GiB" in line
    assert f"got log_period={log_period!r}" in line
    # The two ways out it names fit, and one control period (1 ms) or 1 %
    # less does not.
    raise_to = float(line.split("raise log_period to at least ")[1].split(" s")[0])
    lower_to = float(line.split("lower duration to at most ")[1].split(" s")[0])
    assert raise_to / 1e-3 == pytest.approx(round(raise_to / 1e-3))
    check_log_size(duration, raise_to)
    check_log_size(lower_to, log_period)
    fits = duration / raise_to + 1 <= LOG_BUDGET_BYTES / (LOG_COLUMNS * 8)
    assert fits and (raise_to == 1e-3 or not check_fits(duration, raise_to - 1e-3))
    assert not check_fits(lower_to * 1.01, log_period)


def check_fits(duration, log_period):
    try:
        check_log_size(duration, log_period)
    except ConfigError:
        return False
    return True


def test_a_log_within_the_budget_runs(tmp_path):
    # 400 s at 1 ms is 400 001 x 41 x 8 bytes = 125 MiB: allowed as given.
    assert (400 / 1e-3 + 1) * LOG_COLUMNS * 8 < LOG_BUDGET_BYTES
    scenario = load_scenario("field", ["duration=400", "log_period=0.001"])
    assert scenario.logged_period == 1e-3


@pytest.mark.parametrize(
    "duration, every",
    # Rows that fit: 128 MiB / (41 x 8 bytes) = 409 200; a run of n samples
    # logged every k-th has n / k + 1 rows.
    [(10.0, 1), (409.0, 1), (409.2, 2), (600.0, 2), (818.4, 3), (3600.0, 9)],
)
def test_a_run_without_a_log_period_logs_every_nth_sample_to_fit(duration, every):
    most_rows = LOG_BUDGET_BYTES // (LOG_COLUMNS * 8)
    assert most_rows == 409_200
    scenario = load_scenario("field", [f"duration={duration}"])
    assert scenario.log_period is None
    assert scenario.logged_period == pytest.approx(every * scenario.control_period)
    assert duration / scenario.logged_period + 1 <= most_rows
    # The smallest such k: every (k - 1)-th would not fit.
    if every > 1:
        assert duration / ((every - 1) * scenario.control_period) + 1 > most_rows
    words = scenario.logging()
    if every == 1:
        assert words == "every control sample logged"
    else:
        ordinal = {2: "2nd", 3: "3rd", 9: "9th"}[every]
        assert words == (
            f"every {ordinal} control sample logged ({every:g} ms), to keep "
            "the log within 128 MiB"
        )
    assert words in describe_scenario(scenario)


@pytest.mark.parametrize("kind", ["scenario", "sweep"])
def test_input_files_past_the_size_limit_are_refused_unread(tmp_path, capsys, kind):
    path = tmp_path / "big.yaml"
    padding = "# " + "x" * 78 + "\n"
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("duration: 1.0\n" if kind == "scenario" else SPEC)
        handle.write(padding * (MAX_INPUT_BYTES // len(padding) + 1))
    size = os.path.getsize(path)
    assert size > MAX_INPUT_BYTES
    if kind == "scenario":
        argv, out = _run(path, tmp_path)
    else:
        out = tmp_path / "out"
        argv = ["sweep", str(path), "--out", str(out)]
    line = _refused(argv, capsys, out)
    assert f"{kind} must be a file of at most 1.0 MiB" in line
    assert f"this one holds {size / 2**20:.1f} MiB, got {kind}={str(path)!r}" in line


def _bomb(levels=6, width=10):
    """YAML anchors, each a list of ``width`` aliases of the one before:
    ``width ** levels`` values once expanded, in a few hundred bytes."""
    lines = ["- &a0 [1.0, 1.0, 0.5]"]
    for level in range(1, levels + 1):
        items = ", ".join([f"*a{level - 1}"] * width)
        lines.append(f"- &a{level} [{items}]")
    return lines


def test_alias_bombs_are_refused_with_where_they_expand(tmp_path, capsys):
    # In a sweep grid's values (read value by value, so expanded there) ...
    values = "\n".join(f"          {line}" for line in _bomb())
    spec = tmp_path / "spec.yaml"
    spec.write_text(
        SPEC.replace("- {path: plant.friction, values: [0.3, 1.0]}", "")
        + "      - path: initial.q\n        values:\n"
        + values
        + "\n"
    )
    out = tmp_path / "out"
    line = _refused(["sweep", str(spec), "--out", str(out)], capsys, out)
    # Sizes: a0 = 1 + 3 nodes, a(k) = 1 + 10 a(k-1); a5 = 411 111 is the first
    # past the limit, the part named.
    sizes = [4]
    for _ in range(6):
        sizes.append(1 + 10 * sizes[-1])
    assert sizes[4] <= MAX_YAML_NODES < sizes[5]
    assert (
        f"line 16: parts.grid.grid[0].values[5] must hold at most 100,000 values "
        f"with its aliases (*name) expanded, got {sizes[5]:.3g}"
    ) in line
    # ... in a scenario, and in a --set value.
    scenario = tmp_path / "s.yaml"
    scenario.write_text("description: x\nbombs:\n" + "\n".join(_bomb()) + "\n")
    line = _refused(_run(scenario, tmp_path)[0], capsys)
    assert "line 8: bombs[5] must hold at most 100,000 values" in line
    argv = [*_run("field", tmp_path)[0], "--set", "initial.q=" + _flow_bomb()]
    line = _refused(argv, capsys)
    assert "--set initial.q: line 1: initial.q[0] must hold at most 100,000" in line


def _flow_bomb(levels=6, width=10):
    """The same as :func:`_bomb` in one flow-style line."""
    text = "&a0 [1.0, 1.0, 0.5]"
    for level in range(1, levels + 1):
        text = (
            f"&a{level} [{text}, " + ", ".join([f"*a{level - 1}"] * (width - 1)) + "]"
        )
    return text


def test_a_yaml_that_holds_itself_is_refused(tmp_path, capsys):
    scenario = tmp_path / "s.yaml"
    scenario.write_text("initial: {q: &q [1.0, *q, 0.5]}\n")
    line = _refused(_run(scenario, tmp_path)[0], capsys)
    assert "initial.q must not hold itself through an alias" in line


def test_aliases_within_the_node_limit_load(tmp_path):
    # Two grid axes share their values through an anchor: allowed.
    text = SPEC.replace(
        "values: [0.3, 1.0]}",
        "values: &mu [0.3, 1.0]}\n      - {path: robot.mass_scale, values: *mu}",
    )
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    spec, _ = load_sweep_spec(str(path))
    axes = spec.parts["grid"].grid
    assert [str(v) for v in axes[1].values] == ["0.3", "1.0"]
    assert MAX_YAML_NODES >= 1000


def test_process_counts_are_clamped_to_the_work_and_capped():
    top = max_processes()
    assert top == limits.PROCESSES_PER_CPU * (os.cpu_count() or 1)
    assert process_count("--jobs", top, 3) == min(top, 3)
    assert process_count("--jobs", 2, 100) == 2
    assert process_count("--jobs", 1, 0) == 1
    with pytest.raises(ConfigError, match=f"--jobs must be at most {top} "):
        process_count("--jobs", top + 1, 10**6)


def test_too_many_jobs_or_workers_are_refused(tmp_path, capsys):
    top = max_processes()
    argv, out = _run("field", tmp_path, "--jobs", str(top + 1))
    line = _refused(argv, capsys, out)
    assert f"--jobs must be at most {top} (4 per CPU" in line
    assert f"got --jobs={top + 1}" in line
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "sweep"
    line = _refused(
        ["sweep", str(spec), "--out", str(out), "--workers", "1000"], capsys, out
    )
    assert f"--workers must be at most {top} (4 per CPU" in line


def test_a_sweep_starts_no_more_workers_than_runs(tmp_path, monkeypatch):
    started = []

    class Started(Exception):
        pass

    def cluster(workers):
        started.append(workers)
        raise Started

    monkeypatch.setattr(sweep, "local_cluster", cluster)
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    with pytest.raises(Started):
        sweep.run_sweep(str(spec), str(tmp_path / "out"), workers=4, report=False)
    assert started == [2]  # two frictions x one controller


#: Runs whose steps barely advance simulated time, with a wall-time limit of
#: 0.5 s + 0.01 s per simulated second and one failure check at the end
#: (check_period = duration): each would take minutes to its end.
_HANG = """
import json, sys
from drake_wmr.scenario import describe_scenario, load_scenario
from drake_wmr.simulation import simulate
out = {}
limit = ["failure.wall_time_grace=0.5", "failure.max_wall_time_rate=0.01",
         "failure.check_period=10", "duration=10"]
for name, extra in [("ideal", ["control_period=1.0e-6", "plant=!IdealPlant {}"]),
                    ("contact", ["plant.multibody.time_step=1.0e-6"])]:
    result = simulate(load_scenario("field", limit + extra), "TSMC",
                      raise_on_failure=False)
    out[name] = [result.status, result.metadata.get("failure_signal"),
                 result.failure, float(result.t[-1])]
json.dump(out, sys.stdout)
"""


def test_the_wall_time_limit_stops_a_run_that_barely_advances():
    done = subprocess.run(
        [sys.executable, "-c", _HANG],
        capture_output=True,
        text=True,
        timeout=600,  # a hang guard only: the runs stop after about a second
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert done.returncode == 0, done.stderr
    for plant, (status, signal, reason, last) in json.loads(done.stdout).items():
        assert (status, signal) == ("failed", "wall_time"), (plant, reason)
        assert "of wall time for" in reason and "(limit 0.5 s + 0.01 s" in reason
        # Stopped long before the one check at t = 10 s that would have come.
        assert last < 1.0, (plant, last)
        assert math.isfinite(last)


def test_a_decimated_log_holds_the_same_samples_as_the_full_one(monkeypatch, capsys):
    # A budget of 1001 rows: a 2 s run at 1 ms (2001 samples) logs every 2nd.
    from drake_wmr.simulation import simulate  # noqa: PLC0415

    full = simulate(
        load_scenario("paper", ["duration=2", "log_period=0.001"]),
        "TSMC",
        structure="fused",
    )
    monkeypatch.setattr(limits, "LOG_BUDGET_BYTES", 1001 * LOG_COLUMNS * 8)
    scenario = load_scenario("paper", ["duration=2"])
    assert scenario.logged_period == pytest.approx(2e-3)
    thin = simulate(scenario, "TSMC", structure="fused")
    assert len(full.t) == 2001 and len(thin.t) == 1001
    # Logging less changes what is kept, not what is simulated: every kept
    # sample is the full log's sample at the same time, bit for bit.
    assert thin.t == pytest.approx(full.t[::2], abs=1e-12)
    for name, value in thin.signals.items():
        assert (value == full.signals[name][::2]).all(), name
    assert thin.metadata["log_period_s"] == pytest.approx(2e-3)
    assert thin.metadata["logging"] == (
        "every 2nd control sample logged (2 ms), to keep the log within 0.313 MiB"
    )
    assert full.metadata["logging"] == "logged every 1 ms (log_period)"
    err = capsys.readouterr().err
    assert "drake-wmr: 2 s runs: every 2nd control sample logged (2 ms)" in err
