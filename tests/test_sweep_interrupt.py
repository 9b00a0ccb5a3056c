"""A real ``drake-wmr sweep`` stopped by SIGINT or SIGTERM: it cancels its
queued runs, closes its cluster, keeps every finished row and says so.

Each test starts the sweep on two workers, waits until three runs are stored
(a condition, not a delay), sends the signal (to the sweep, or to its whole
process group as a terminal's Ctrl-C does) and checks by PID (via /proc)
that no worker survives. Timeouts are hang guards only.
"""

import os
import re
import signal
import subprocess
import sys
import time

import pytest
from test_shutdown import HANG_GUARD, alive, wait_gone

from drake_wmr.sweep_store import ResultStore

RUNS = 60
SPEC = (
    "name: interrupted\n"
    "base: field\n"
    "set: [duration=1.0]\n"
    "controllers: [TSMC]\n"
    "parts:\n"
    "  seeds:\n"
    f"    grid: [{{path: random_seed, values: {list(range(RUNS))}}}]\n"
)

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="reads /proc"
)


def descendants(pid):
    """Child processes of every thread of ``pid`` (dask starts its workers
    from its event-loop thread, not the main one)."""
    found = []
    for task in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{task}/children") as handle:
            found += [int(p) for p in handle.read().split()]
    return found


def stored_parts(out):
    parts = out / "parts"
    if not parts.is_dir():
        return 0
    return len([n for n in os.listdir(parts) if n.endswith(".parquet")])


@pytest.mark.parametrize(
    "signum, group",
    [(signal.SIGINT, False), (signal.SIGTERM, False), (signal.SIGINT, True)],
    ids=["SIGINT", "SIGTERM", "Ctrl-C to the whole process group"],
)
def test_a_signal_stops_the_sweep_and_keeps_every_stored_run(tmp_path, signum, group):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "drake_wmr.cli", "sweep", str(spec)]
    process = subprocess.Popen(
        [*command, "--out", str(out), "--workers", "2", "--no-report"],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
        start_new_session=group,  # its own group, as a terminal's job is
    )
    try:
        deadline = time.monotonic() + HANG_GUARD
        while stored_parts(out) < 3 and time.monotonic() < deadline:
            assert process.poll() is None, process.stderr.read()
            time.sleep(0.05)
        workers = [p for p in descendants(process.pid) if alive(p)]
        if group:  # as Ctrl-C in a terminal: the workers get it too
            os.killpg(process.pid, signum)
        else:
            process.send_signal(signum)
        _, err = process.communicate(timeout=HANG_GUARD)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert len(workers) >= 2  # the two dask workers (and multiprocessing's tracker)
    assert process.returncode == 130, err
    last = err.strip().splitlines()[-1]
    found = re.fullmatch(
        rf"drake-wmr: interrupted: (\d+) of {RUNS} runs stored in (.+); run the "
        "same sweep again to resume",
        last,
    )
    assert found, err
    assert "Traceback" not in err  # the workers leave the signal to the sweep
    assert found[2] == str(out)
    assert wait_gone(workers) == []
    # Every run it counts is stored, whole; it stopped well before the end.
    rows = ResultStore(str(out)).read()
    assert int(found[1]) == len(rows) == rows["run_id"].nunique()
    assert 3 <= len(rows) < RUNS
    assert set(rows["status"]) <= {"ok", "not_converged", "failed"}
    assert rows["n_samples"].notna().all()
    assert not [n for n in os.listdir(out / "parts") if ".partial-" in n]


def spawning(pid):
    """The worker processes ``pid`` has started (multiprocessing's spawn)."""
    found = []
    for child in descendants(pid):
        try:
            with open(f"/proc/{child}/cmdline", "rb") as handle:
                if b"spawn_main" in handle.read():
                    found.append(child)
        except FileNotFoundError:
            pass
    return found


def test_ctrl_c_while_the_workers_start_is_one_line_with_the_count(tmp_path):
    # A terminal's Ctrl-C reaches every process of the group, the workers
    # too, while they are still importing: they start with SIGINT blocked,
    # so none prints a traceback, and the sweep stops once its cluster is up.
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "drake_wmr.cli", "sweep", str(spec)]
    process = subprocess.Popen(
        [*command, "--out", str(out), "--workers", "2", "--no-report"],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + HANG_GUARD
        while not spawning(process.pid) and time.monotonic() < deadline:
            assert process.poll() is None, process.stderr.read()
            time.sleep(0.01)
        workers = spawning(process.pid)
        os.killpg(process.pid, signal.SIGINT)
        _, err = process.communicate(timeout=HANG_GUARD)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert workers
    assert process.returncode == 130, err
    rows = ResultStore(str(out)).read()
    assert err.strip().splitlines() == [
        f"drake-wmr: interrupted: {len(rows)} of {RUNS} runs stored in {out}; run "
        "the same sweep again to resume"
    ]
    assert len(rows) < RUNS
    assert wait_gone(workers) == []
