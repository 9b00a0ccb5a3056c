"""A real study stopped by SIGINT, SIGTERM or SIGKILL: nothing orphaned or half-written.

Each test starts ``drake-wmr paper`` with two worker processes, waits until
the first run is reported (a condition, not a delay), sends the signal and
checks by PID that no worker survives. Timeouts here are hang guards only.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

HANG_GUARD = 300.0  # s; a loaded CI machine is slow, a hung test is not


def start_study(tmp_path, out):
    command = [sys.executable, "-m", "drake_wmr.cli", "paper", "--out", str(out)]
    command += ["--jobs", "2", "--no-replay"]
    process = subprocess.Popen(
        command,
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    # Wait for the first finished run: the pool and its workers exist then.
    deadline = time.monotonic() + HANG_GUARD
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if line.startswith("[1/"):
            break
        assert process.poll() is None, process.stderr.read()
    else:
        pytest.fail("the study reported no run")
    return process, children(process.pid)


def children(pid):
    with open(f"/proc/{pid}/task/{pid}/children") as handle:
        return [int(p) for p in handle.read().split()]


def alive(pid):
    """True while ``pid`` runs (a zombie waiting to be reaped counts as gone)."""
    try:
        with open(f"/proc/{pid}/stat") as handle:
            state = handle.read().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state not in ("Z", "X")


def wait_gone(pids):
    deadline = time.monotonic() + HANG_GUARD
    while any(alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    return [p for p in pids if alive(p)]


def leftovers(tmp_path):
    return [n for n in os.listdir(tmp_path) if ".partial-" in n or ".old-" in n]


pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="reads /proc"
)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_interrupt_stops_fast_keeps_what_finished(tmp_path, signum):
    out = tmp_path / "study"
    process, workers = start_study(tmp_path, out)
    assert len(workers) == 2
    process.send_signal(signum)
    stdout, err = process.communicate(timeout=HANG_GUARD)
    said = f"stdout:\n{stdout[-3000:]}\nstderr:\n{err[-3000:]}"
    assert process.returncode == 130, said
    assert "interrupted:" in err and "runs finished, written to" in err, said
    assert wait_gone(workers) == [], said
    # What finished is there, complete; nothing partial is left beside it.
    assert (out / "metrics.json").is_file() and (out / "report.md").is_file(), said
    assert "Interrupted:" in (out / "report.md").read_text(), said
    assert leftovers(tmp_path) == [], said
    # Workers write their runs' files: a worker killed while writing leaves
    # no temporary file, and one killed before it reported leaves no file.
    written = {p.relative_to(out) for p in out.rglob("*") if p.is_file()}
    assert [p for p in written if p.name.endswith(".tmp")] == [], said
    payload = json.loads((out / "metrics.json").read_text())
    finished = {
        Path(r["scenario"], r["plant"], r["controller"]) for r in payload["runs"]
    } | {
        Path(r["scenario"], r["plant"], "ablation", r["controller"])
        for r in payload["ablations"]
    }
    results = {p.with_suffix("") for p in written if p.suffix in (".npz", ".csv")}
    assert results - {Path("metrics")} == finished, said


def test_sigkill_takes_the_workers_and_the_next_study_cleans_up(tmp_path):
    out = tmp_path / "study"
    process, workers = start_study(tmp_path, out)
    process.kill()
    process.communicate(timeout=HANG_GUARD)
    assert wait_gone(workers) == []
    assert len(leftovers(tmp_path)) == 1  # the killed study's partial directory
    again = subprocess.run(
        [sys.executable, "-m", "drake_wmr.cli", "run", "paper", "--plant", "ideal"]
        + ["--controller", "TSMC", "--duration", "0.05", "--out", str(out)]
        + ["--no-replay", "--jobs", "1"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=HANG_GUARD,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert again.returncode == 0, again.stderr
    assert leftovers(tmp_path) == []
    assert (out / "metrics.json").is_file()


def test_a_killed_worker_fails_its_runs_and_the_study_finishes(tmp_path):
    out = tmp_path / "study"
    process, workers = start_study(tmp_path, out)
    os.kill(workers[0], signal.SIGKILL)
    stdout, err = process.communicate(timeout=HANG_GUARD)
    assert process.returncode == 0, err
    assert "the run raised BrokenProcessPool" in stdout
    assert wait_gone(workers) == []
    assert (out / "report.md").is_file() and leftovers(tmp_path) == []
