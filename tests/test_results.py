"""Results save and load; files are written atomically."""

import multiprocessing
import os
import signal

import numpy as np
import pandas as pd
import pytest

from drake_wmr.results import (
    ASKED_SIGNALS,
    SIGNAL_COLUMNS,
    SIGNALS,
    SimulationResult,
    atomic_write,
    make_synthetic_result,
    remove_temporary_files,
)
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate


def test_npz_round_trip(tmp_path):
    result = make_synthetic_result("BEL-TSMC", duration=0.5)
    result.status, result.failure, result.failure_time = "failed", "it tipped", 0.42
    result.metadata["torque_limit"] = 2.0
    path = result.save(str(tmp_path / "run.npz"))
    loaded = SimulationResult.load(path)
    assert (loaded.scenario, loaded.plant, loaded.controller) == (
        "paper",
        "ideal",
        "BEL-TSMC",
    )
    assert (loaded.status, loaded.failure, loaded.failure_time) == (
        "failed",
        "it tipped",
        0.42,
    )
    assert loaded.metadata == {
        "controller_type": "BelTsmc",
        "paper_role": "bel_tsmc",
        "learner": True,
        "color": "#009E73",
        "torque_limit": 2.0,
    }
    np.testing.assert_array_equal(loaded.t, result.t)
    for name in SIGNALS:
        np.testing.assert_array_equal(getattr(loaded, name), result.signals[name])


def test_every_signal_has_one_readable_name_per_column():
    assert list(SIGNAL_COLUMNS) == [*SIGNALS, *ASKED_SIGNALS]
    for name, (width, _, _) in {**SIGNALS, **ASKED_SIGNALS}.items():
        assert len(SIGNAL_COLUMNS[name]) == width, name
    names = [c for columns in SIGNAL_COLUMNS.values() for c in columns]
    assert len(set(names)) == len(names) and "t" not in names
    assert SIGNAL_COLUMNS["G_A"] == ("G_A_v0", "G_A_v1", "G_A_w0", "G_A_w1")


def test_dataframe_has_one_row_per_sample_and_named_columns():
    result = make_synthetic_result("BEL-TSMC", duration=0.2, dt=0.1)
    result.signals["G_A"] = np.arange(12.0).reshape(3, 4)
    frame = result.to_dataframe()
    assert frame.index.name == "t"
    np.testing.assert_array_equal(frame.index, result.t)
    assert list(frame.columns[:8]) == ["x", "y", "theta", "x_r", "y_r", "theta_r"] + [
        "v",
        "w",
    ]
    assert len(frame.columns) == sum(width for width, _, _ in SIGNALS.values())
    np.testing.assert_array_equal(frame[["x", "y", "theta"]], result.q)
    np.testing.assert_array_equal(frame[["tau_R", "tau_L"]], result.wheel_torque)
    np.testing.assert_array_equal(frame["chassis_height"], result.chassis_height)
    # Channel-major: row 1 of the log, channel w, input 0.
    assert frame["G_A_w0"].iloc[1] == result.G_A[1, 2] == 6.0


def test_csv_is_the_dataframe_to_nine_digits(tmp_path):
    result = make_synthetic_result("BEL-TSMC", duration=0.5, dt=0.01)
    result.signals["saturated"][::7] = 1.0
    path = result.save_csv(str(tmp_path / "run.csv"))
    read = pd.read_csv(path, index_col="t")
    frame = result.to_dataframe()
    assert list(read.columns) == list(frame.columns)
    assert len(read) == len(result.t)
    pd.testing.assert_frame_equal(
        read, frame, check_dtype=False, check_exact=False, rtol=1e-8, atol=1e-12
    )
    assert oct(os.stat(path).st_mode & 0o777) != oct(0o600)


def test_csv_is_written_in_blocks(tmp_path, monkeypatch):
    monkeypatch.setattr("drake_wmr.results._CSV_ROWS_PER_BLOCK", 7)
    result = make_synthetic_result(duration=0.3, dt=0.01)  # 31 rows: 5 blocks
    read = pd.read_csv(result.save_csv(str(tmp_path / "run.csv")), index_col="t")
    pd.testing.assert_frame_equal(
        read, result.to_dataframe(), check_dtype=False, rtol=1e-8, atol=1e-12
    )


def test_an_empty_result_has_a_header_and_no_rows(tmp_path):
    result = make_synthetic_result(duration=0.1)
    result.t = result.t[:0]
    result.signals = {k: v[:0] for k, v in result.signals.items()}
    path = result.save_csv(str(tmp_path / "run.csv"))
    read = pd.read_csv(path, index_col="t")
    assert len(read) == 0 and list(read.columns) == list(result.to_dataframe())


def test_a_signal_of_the_wrong_width_or_name_is_named():
    result = make_synthetic_result(duration=0.1)
    result.signals["V"] = result.V[:, :1]
    with pytest.raises(ValueError, match=r"signal V must have shape \(11, 2\)"):
        result.to_dataframe()
    result = make_synthetic_result(duration=0.1)
    result.signals["torque"] = result.wheel_torque
    with pytest.raises(ValueError, match=r"signals \['torque'\] are not in"):
        result.to_dataframe()


@pytest.mark.parametrize(
    ("status", "failure_time", "n", "expected"),
    [
        ("ok", None, 1001, "ok, 1001 samples, 0.000-10.000 s"),
        ("failed", 0.18, 19, "failed at 0.180 s, 19 samples, 0.000-0.180 s"),
        ("failed", None, 0, "failed, 0 samples"),
    ],
)
def test_repr_is_one_short_line(status, failure_time, n, expected):
    result = make_synthetic_result(duration=10.0, dt=0.01)
    result.t = result.t[:n] if status == "failed" else result.t
    result.signals = {k: v[: len(result.t)] for k, v in result.signals.items()}
    result.status, result.failure_time = status, failure_time
    result.failure = None if status == "ok" else "chassis tilt 0.9 rad > 0.5 rad"
    assert repr(result) == f"<SimulationResult paper/ideal/TSMC: {expected}>"


def test_failed_write_leaves_nothing_behind(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")

    def broken(handle):
        handle.write("half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        atomic_write(str(target), broken, binary=False)
    assert target.read_text() == "old"
    assert os.listdir(tmp_path) == ["out.txt"]


@pytest.mark.parametrize("name", ["SMC", "TSMC", "BEL-TSMC"])
def test_a_synthetic_result_is_named_and_styled_like_a_real_run(name):
    scenario = load_scenario("paper").with_plant("ideal")
    real = simulate(scenario, name, duration=0.01)
    fake = make_synthetic_result(name)
    assert (fake.scenario, fake.plant, fake.controller) == (
        real.scenario,
        real.plant,
        real.controller,
    )
    for key in ("controller_type", "paper_role", "learner", "color"):
        assert fake.metadata[key] == real.metadata[key], key
    assert set(fake.signals) == set(real.signals) == set(SIGNALS)


def test_a_synthetic_result_outside_the_registry_has_no_style():
    result = make_synthetic_result("my law")
    assert result.controller == "my law"
    assert "color" not in result.metadata
    assert "controller_type" not in result.metadata


def test_an_interrupted_write_is_an_interrupt_and_leaves_nothing(tmp_path):
    # What SIGTERM during np.savez did: the interrupt stops the writer and the
    # zip file's cleanup then raises its own error.
    class CleanupFails:
        def __enter__(self):
            return self

        def __exit__(self, *exc):
            raise ValueError("Can't close the ZIP file while there is an open handle")

    def writer(handle):
        handle.write(b"half")
        with CleanupFails():
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(str(tmp_path / "run.npz"), writer, binary=True)
    assert os.listdir(tmp_path) == []


def _write_and_die(path):
    def writer(handle):
        handle.write(b"half")
        handle.flush()
        os.kill(os.getpid(), signal.SIGKILL)

    atomic_write(path, writer, binary=True)


@pytest.mark.skipif(
    "fork" not in multiprocessing.get_all_start_methods(), reason="forks"
)
def test_what_a_killed_write_leaves_is_removed_and_nothing_else(tmp_path):
    (tmp_path / "group").mkdir()
    for path in ("run.npz", ".hidden", "group/notes.tmp", "group/.notes.tmp.txt"):
        (tmp_path / path).write_text("kept")
    writer = multiprocessing.get_context("fork").Process(
        target=_write_and_die, args=(str(tmp_path / "group" / "run.csv"),)
    )
    writer.start()
    writer.join()
    assert writer.exitcode == -signal.SIGKILL
    # SIGKILL left atomic_write no chance to clean up:
    left = [p for p in (tmp_path / "group").iterdir() if p.name.startswith(".run.csv.")]
    assert len(left) == 1 and left[0].read_bytes() == b"half"
    assert remove_temporary_files(str(tmp_path)) == [str(left[0])]
    assert sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*")) == [
        ".hidden",
        "group",
        "group/.notes.tmp.txt",
        "group/notes.tmp",
        "run.npz",
    ]
