"""Sweeps on a real LocalCluster: results, isolation of faults, resume after
SIGKILL, determinism. Runs are short (0.4 s simulated); timeouts here are
hang guards only, never assertions on speed."""

import ipaddress
import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pandas as pd
import sweep_faults

from drake_wmr.cli import main as cli_main
from drake_wmr.results import SimulationResult
from drake_wmr.runs import run_metrics
from drake_wmr.scenario import apply_overrides, load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.sweep import TIMING_COLUMNS, run_sweep
from drake_wmr.sweep_bench import bench_spec, sweep_throughput
from drake_wmr.sweep_spec import GridAxis, SweepPart, SweepSpec, expand, load_sweep_spec
from drake_wmr.sweep_store import ResultStore

HANG_GUARD = 300.0  # s; a loaded CI machine is slow, a hung test is not
DURATION = 0.4


def small_spec(**changes):
    spec = SweepSpec(
        name="small",
        base="field",
        set=[f"duration={DURATION}"],
        controllers=["TSMC", "SMC"],
        parts={
            "grid": SweepPart(
                grid=[
                    GridAxis(
                        path="plant.friction",
                        name="friction",
                        values=[1.0, 0.3],
                        harder="smaller",
                    ),
                    GridAxis(path="torque_limit.limit", values=[2.0, 3.0]),
                ]
            )
        },
    )
    for key, value in changes.items():
        setattr(spec, key, value)
    return spec


def comparable(table):
    return table.drop(columns=[c for c in TIMING_COLUMNS if c in table])


def in_thread(function, *args, **kwargs):
    """``function(*args, **kwargs)`` in a thread: a hang fails the test
    (after HANG_GUARD) instead of stopping the suite."""
    box = {}

    def call():
        try:
            box["value"] = function(*args, **kwargs)
        except BaseException as error:  # noqa: BLE001 (raised again below)
            box["error"] = error

    thread = threading.Thread(target=call, daemon=True)
    thread.start()
    thread.join(HANG_GUARD)
    assert not thread.is_alive(), f"{function.__name__} hung"
    if "error" in box:
        raise box["error"]
    return box["value"]


def test_a_small_sweep_gives_each_run_as_simulated_alone(tmp_path):
    spec = small_spec(arrays="all")
    table = run_sweep(spec, str(tmp_path / "a"), workers=2)
    assert len(table) == 8
    timing = table.attrs["timing"]
    assert (
        timing["runs"] == 8 and 0 < timing["runs_s"] and timing["cluster_start_s"] > 0
    )
    assert list(table["controller"]) == ["TSMC", "SMC"] * 4
    assert list(table["friction"]) == [1.0, 1.0, 1.0, 1.0, 0.3, 0.3, 0.3, 0.3]
    assert table["run_id"].is_unique
    # Every row is what simulate() gives for that scenario in this process.
    base = load_scenario("field", [f"duration={DURATION}"])
    for _, row in table.iterrows():
        scenario = apply_overrides(
            base,
            [
                f"plant.friction={row['friction']}",
                f"torque_limit.limit={row['torque_limit.limit']}",
            ],
        )
        result = simulate(scenario, row["controller"], raise_on_failure=False)
        assert (row["status"], row["reason"]) == (result.status, result.reason)
        expected = run_metrics(
            result, scenario.controllers[row["controller"]], scenario.tracking
        )
        assert row["rms_error_m"] == expected["rms_error_m"]
        assert row["peak_torque_Nm_R"] == expected["peak_torque_Nm"][0]
        assert row["n_samples"] == len(result.t)
        # The arrays kept (arrays: all) are the run's own.
        saved = SimulationResult.load(
            str(tmp_path / "a" / "arrays" / f"{row['run_id']}.npz")
        )
        assert np.array_equal(saved.t, result.t)
        assert np.array_equal(saved.signals["q"], result.signals["q"])
    report = (tmp_path / "a" / "report.md").read_text()
    assert "Robustness margins" in report
    assert (tmp_path / "a" / "figures").is_dir()

    # The same spec and seed again, into a new store: the same table.
    again = run_sweep(spec, str(tmp_path / "b"), workers=1, report=False)
    pd.testing.assert_frame_equal(comparable(table), comparable(again))

    # Into the first store: nothing is run again.
    lines = []
    resumed = run_sweep(spec, str(tmp_path / "a"), progress=lines.append)
    assert "8 already stored" in lines[0] and "0 to run" in lines[0]
    pd.testing.assert_frame_equal(table, resumed)
    assert resumed.attrs["timing"] == {"cluster_start_s": 0.0, "runs_s": 0.0, "runs": 0}


def test_a_sweep_on_a_cluster_of_your_own_gives_the_same_rows(tmp_path):
    # --scheduler ADDRESS: the sweep submits to a running scheduler (here a
    # LocalCluster the test starts, as a user would start one) and gives the
    # rows its own cluster gives; the user's cluster is left running.
    from distributed import Client, LocalCluster

    spec = small_spec()
    own = run_sweep(spec, str(tmp_path / "own"), workers=1, limit=4, report=False)
    with LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        lines = []
        theirs = run_sweep(
            spec,
            str(tmp_path / "theirs"),
            scheduler=cluster.scheduler_address,
            limit=4,
            report=False,
            progress=lines.append,
        )
        with Client(cluster.scheduler_address, timeout=HANG_GUARD) as client:
            assert len(client.scheduler_info()["workers"]) == 1  # still there
    assert any(cluster.scheduler_address in line for line in lines)
    pd.testing.assert_frame_equal(comparable(own), comparable(theirs))


def test_runs_that_raise_hang_or_kill_their_worker_become_rows(tmp_path):
    marker = tmp_path / "died_once"
    sockets = tmp_path / "sockets.json"
    faults = ["fine", "raise", "hang", "die", f"die_once:{marker}", f"listen:{sockets}"]
    spec = small_spec(
        controllers=["TSMC"],
        wall_time_limit=30.0,
        parts={
            "faults": SweepPart(
                grid=[GridAxis(path="description", values=faults, name="fault")]
            )
        },
    )
    table = run_sweep(
        spec,
        str(tmp_path / "out"),
        workers=2,
        run_function=sweep_faults.faulty_run,
        report=False,
    )
    rows = {row.fault: row for row in table.itertuples()}
    assert list(rows) == faults
    assert rows["raise"].status == "failed"
    assert rows["raise"].reason == "the run raised RuntimeError: a fault on purpose"
    assert rows["hang"].status == "failed"
    assert rows["hang"].reason.startswith("took longer than the wall-time limit")
    assert rows["die"].status == "failed"
    assert rows["die"].reason.startswith("its worker died twice")
    # Killed once, run again: the same run as the fine one.
    once = rows[f"die_once:{marker}"]
    assert marker.exists()
    assert (once.status, once.reason) == (rows["fine"].status, rows["fine"].reason)
    assert once.rms_error_m == rows["fine"].rms_error_m
    assert rows["fine"].n_samples > 0
    # While it ran, no process of the sweep listened beyond loopback: not the
    # scheduler, its HTTP server (the dashboard), nor a worker.
    seen = json.loads(sockets.read_text())
    assert rows[f"listen:{sockets}"].status == rows["fine"].status
    by_pid = {}
    for pid, ip, port in seen["listening"]:
        by_pid.setdefault(pid, []).append((ip, port))
    scheduler_port = int(seen["scheduler"].rsplit(":", 1)[1])
    assert scheduler_port in [port for _, port in by_pid[seen["sweep"]]]
    assert len(by_pid[seen["sweep"]]) >= 2  # the scheduler and its HTTP server
    assert seen["worker"] in by_pid  # and the worker that ran it
    outside = [
        a for a in seen["listening"] if not ipaddress.ip_address(a[1]).is_loopback
    ]
    assert outside == []


def test_a_run_waiting_behind_a_hung_run_is_not_blamed_for_its_restart(tmp_path):
    # One worker, two runs: too few for dask to queue them, so it gives both
    # to the worker, and the die_once run waits behind the hung one. The
    # restart that stops the hung run kills the waiting run too; that death
    # is not its own: it dies once by itself, and is then run as alone.
    marker = tmp_path / "died_once"
    faults = ["hang", f"die_once:{marker}"]
    spec = small_spec(
        controllers=["TSMC"],
        wall_time_limit=30.0,
        parts={
            "faults": SweepPart(
                grid=[GridAxis(path="description", values=faults, name="fault")]
            )
        },
    )
    table = run_sweep(
        spec,
        str(tmp_path / "out"),
        workers=1,
        run_function=sweep_faults.faulty_run,
        report=False,
    )
    rows = {row.fault: row for row in table.itertuples()}
    assert rows["hang"].reason.startswith("took longer than the wall-time limit")
    assert marker.exists()
    once = rows[f"die_once:{marker}"]
    base = load_scenario("field", [f"duration={DURATION}"])
    alone = simulate(base, "TSMC", raise_on_failure=False)
    assert (once.status, once.reason) == (alone.status, alone.reason)
    assert once.n_samples == len(alone.t)


def test_a_local_cluster_that_lost_every_worker_gets_new_ones(tmp_path, monkeypatch):
    # The one worker vanishes for good (its nanny closed, as dask closes the
    # nanny of a worker slow to come back): with no worker alive for the
    # grace period, the sweep starts a new one instead of waiting forever,
    # and both runs (the fine one waited behind the vanished one) are rows
    # as if run alone.
    monkeypatch.setattr("drake_wmr.sweep._NO_WORKER_GRACE", 10.0)
    marker = tmp_path / "vanished"
    faults = [f"vanish_once:{marker}", "fine"]
    spec = small_spec(
        controllers=["TSMC"],
        parts={
            "faults": SweepPart(
                grid=[GridAxis(path="description", values=faults, name="fault")]
            )
        },
    )
    lines = []
    table = in_thread(
        run_sweep,
        spec,
        str(tmp_path / "out"),
        workers=1,
        run_function=sweep_faults.faulty_run,
        report=False,
        progress=lines.append,
    )
    assert marker.exists()
    assert "dask: no worker alive for 10 s; starting 1 new worker" in lines
    alone = simulate(
        load_scenario("field", [f"duration={DURATION}"]), "TSMC", raise_on_failure=False
    )
    assert list(table["fault"]) == faults
    for row in table.itertuples():
        assert (row.status, row.reason) == (alone.status, alone.reason)
        assert row.n_samples == len(alone.t)


def test_a_sweep_on_a_cluster_without_workers_stops_with_one_line(tmp_path):
    # --scheduler: a cluster of the user's with no worker (none started, or
    # all lost). The sweep does not wait forever: after the grace period it
    # stops, in one line naming the scheduler and the runs stored (two, from
    # a first sweep into the same --out), and exits 2.
    from distributed import LocalCluster

    spec_file = tmp_path / "spec.yaml"
    spec_file.write_text(
        "name: stalled\n"
        "base: field\n"
        f"set: [duration={DURATION}]\n"
        "controllers: [TSMC]\n"
        "parts:\n"
        "  seeds:\n"
        "    grid:\n"
        "      - {path: random_seed, values: [0, 1, 2, 3]}\n"
    )
    out = tmp_path / "out"
    run_sweep(str(spec_file), str(out), workers=1, limit=2, report=False)
    # drake-wmr, with a grace period short enough for a test.
    command = (
        "import sys, drake_wmr.sweep, drake_wmr.cli; "
        "drake_wmr.sweep._NO_WORKER_GRACE = 2.0; "
        "sys.exit(drake_wmr.cli.main())"
    )
    with LocalCluster(n_workers=0, dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        done = subprocess.run(
            [sys.executable, "-c", command, "sweep", str(spec_file)]
            + ["--out", str(out), "--scheduler", address, "--no-report"],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=HANG_GUARD,
            env={**os.environ, "MPLBACKEND": "Agg"},
        )
    assert done.returncode == 2, done.stderr
    (line,) = done.stderr.strip().splitlines()
    assert line == (
        f"drake-wmr: error: the dask scheduler at {address} has had no worker for "
        f"2 s: stopped with 2 of 4 runs stored in {out}; run the same sweep "
        "again once it has workers"
    )
    assert len(ResultStore(str(out)).run_ids()) == 2


def test_a_sweep_killed_midway_resumes_with_every_run_once(tmp_path, capsys):
    spec_file = tmp_path / "spec.yaml"
    spec_file.write_text(
        "name: killed\n"
        "base: field\n"
        f"set: [duration={DURATION}]\n"
        "controllers: [TSMC]\n"
        "parts:\n"
        "  seeds:\n"
        "    grid:\n"
        "      - {path: random_seed, values: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]}\n"
    )
    out = tmp_path / "out"
    command = [sys.executable, "-m", "drake_wmr.cli", "sweep", str(spec_file)]
    errors = (tmp_path / "stderr.txt").open("w")
    process = subprocess.Popen(
        [*command, "--out", str(out), "--workers", "2"],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=errors,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    parts = out / "parts"
    deadline = time.monotonic() + HANG_GUARD
    while time.monotonic() < deadline and process.poll() is None:
        if (
            parts.is_dir()
            and len([n for n in os.listdir(parts) if n.endswith(".parquet")]) >= 3
        ):
            break
        time.sleep(0.05)
    assert process.poll() is None, (tmp_path / "stderr.txt").read_text()
    # A second sweep into the same --out is refused while the first runs,
    # in one line naming the directory and the process holding it.
    # (Its finished part files; a temporary one, ".name...", is the running
    # sweep's own and is renamed by it.)
    before = sorted(n for n in os.listdir(parts) if not n.startswith("."))
    assert cli_main(["sweep", str(spec_file), "--out", str(out)]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("drake-wmr: error: --out must not be in use by another")
    assert f"process {process.pid} is writing into {out}" in line
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=HANG_GUARD)
    errors.close()
    assert set(before) <= set(os.listdir(parts))  # the refused one wrote nothing
    stored = ResultStore(str(out)).run_ids()
    assert 3 <= len(stored) < 12

    # Damage the store: one run's file cut short, and a file that is no
    # table of runs. Each is moved aside, said so, and its run is run again.
    cut = sorted(parts.glob("*.parquet"))[0]
    cut.write_bytes(cut.read_bytes()[:100])
    pd.DataFrame({"x": [1]}).to_parquet(parts / "garbage.parquet")
    lines = []
    table = run_sweep(str(spec_file), str(out), workers=2, progress=lines.append)
    # The killed sweep's lock is taken over (its process is gone).
    assert lines[0] == (
        f"store: took over the lock of {out} left by process {process.pid}, which "
        "is no longer running"
    )
    damaged = sorted(line for line in lines if " is damaged " in line)
    assert len(damaged) == 2
    assert damaged[0].startswith(f"store: {cut} is damaged (")
    assert damaged[1].startswith(f"store: {parts / 'garbage.parquet'} is damaged (")
    assert "no run_id in every row" in damaged[1]
    assert f"{len(stored) - 1} already stored" in lines[3]
    assert (parts / f"{cut.name}.damaged").is_file()
    assert (parts / "garbage.parquet.damaged").is_file()
    expected = [task.run_id for task in expand(load_sweep_spec(str(spec_file))[0])]
    assert list(table["run_id"]) == expected
    assert list(table["random_seed"]) == list(range(12))
    on_disk = pd.read_parquet(out / "runs.parquet")
    assert sorted(on_disk["run_id"]) == sorted(expected)
    assert not [
        n for n in os.listdir(parts) if not n.startswith(".") and "damaged" not in n
    ]
    assert (out / ".lock").read_text() == ""  # released cleanly this time


def test_the_sweep_bench_times_cluster_start_warm_up_and_steady_state_apart():
    figures = sweep_throughput("ideal", 1, runs=3, duration=0.2)
    assert figures["cluster_start_s"] > 0 and figures["first_runs_s"] > 0
    assert figures["runs_per_min"] == 3 / figures["steady_s"] * 60
    assert figures["other_cores"] is None or figures["other_cores"] >= 0
    spec = bench_spec("contact", range(2, 5), duration=0.2)
    tasks = expand(spec)
    assert [t.scenario.random_seed for t in tasks] == [2, 3, 4]
    assert {type(t.scenario.plant).__name__ for t in tasks} == {"ContactPlant"}
    assert {t.controller for t in tasks} == {"TSMC"}
