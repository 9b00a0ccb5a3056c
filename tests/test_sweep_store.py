"""The sweep store's faults: a damaged file moved aside, one sweep at a time
into a directory, and OS errors that name the file."""

import errno
import os
import subprocess
import sys

import pytest

import drake_wmr.sweep_store as sweep_store
from drake_wmr.cli import main
from drake_wmr.sweep_store import ResultStore
from drake_wmr.systems.validation import ConfigError

HANG_GUARD = 300.0  # s; only an upper bound on waiting


def rows(n, start=0):
    return [
        {"run_id": f"r{i:02d}", "index": i, "status": "ok"} for i in range(start, n)
    ]


@pytest.mark.parametrize("format", ["parquet", "csv"])
def test_a_damaged_file_is_moved_aside_and_its_runs_are_not_stored(tmp_path, format):
    store = ResultStore(str(tmp_path), format)
    for row in rows(3):
        store.append(row)
    store.merge()
    for row in rows(5, start=3):
        store.append(row)
    table = tmp_path / f"runs.{format}"
    whole = table.read_bytes()
    table.write_bytes(whole[: len(whole) // 3] if format == "parquet" else b"\x00x\n")
    (tmp_path / "parts" / f"junk.{format}").write_bytes(b"PAR1 not a table")

    again = ResultStore(str(tmp_path), format)
    assert again.run_ids() == {"r03", "r04"}  # the merged three are lost
    lines = again.quarantined
    assert len(lines) == 2
    assert lines[0].startswith(f"store: {table} is damaged (")
    assert lines[0].endswith(
        f"moved aside to runs.{format}.damaged; the runs it held are run again"
    )
    assert f"parts/junk.{format} is damaged (" in lines[1]
    assert not table.exists() and (tmp_path / f"runs.{format}.damaged").is_file()
    # Moved aside once: the next read is clean, and merging makes a whole table.
    assert ResultStore(str(tmp_path), format).run_ids() == {"r03", "r04"}
    again.merge()
    assert set(again.read()["run_id"]) == {"r03", "r04"} and table.is_file()


def test_one_sweep_at_a_time_and_a_dead_holders_lock_is_taken_over(tmp_path):
    store = ResultStore(str(tmp_path))
    with store.lock():
        assert (tmp_path / ".lock").read_text() == f"{os.getpid()}\n"
        with pytest.raises(ConfigError) as refused:
            with ResultStore(str(tmp_path)).lock():
                pass
        assert f"process {os.getpid()} is writing into {tmp_path}" in str(refused.value)
    assert (tmp_path / ".lock").read_text() == ""  # released cleanly

    # A process that takes the lock and is killed: the kernel releases it.
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time; from drake_wmr.sweep_store import ResultStore\n"
            f"with ResultStore({str(tmp_path)!r}).lock():\n"
            "    print('held', flush=True); time.sleep(3600)",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline() == "held\n"
        with pytest.raises(ConfigError, match=f"process {holder.pid} is writing"):
            with ResultStore(str(tmp_path)).lock():
                pass
    finally:
        holder.kill()
        holder.communicate(timeout=HANG_GUARD)
    taker = ResultStore(str(tmp_path))
    with taker.lock():
        assert taker.quarantined == [
            f"store: took over the lock of {tmp_path} left by process {holder.pid}, "
            "which is no longer running"
        ]


def test_a_full_disk_is_one_line_naming_the_file_and_leaves_no_lock(
    tmp_path, monkeypatch, capsys
):
    # A full disk fails a write with no file named ([Errno 28]); the sweep
    # names the file it was writing (here its first, spec.yaml).
    def full(path, writer, *, binary):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(sweep_store, "atomic_write", full)
    spec = tmp_path / "spec.yaml"
    spec.write_text(
        "name: full\nbase: field\ncontrollers: [TSMC]\nparts:\n"
        "  one: {grid: [{path: random_seed, values: [0]}]}\n"
    )
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"drake-wmr: error: {out / 'spec.yaml'}: No space left on device"]
    assert sorted(os.listdir(out)) == [".lock", "parts"]
    assert (out / ".lock").read_text() == ""
