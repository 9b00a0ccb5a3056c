"""The study's run records as one table: columns, cells, NaN, the CSV."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from drake_wmr.metrics import compute_metrics
from drake_wmr.results import atomic_write
from drake_wmr.runs import RunSummary
from drake_wmr.scenario import load_scenario
from drake_wmr.simulation import simulate
from drake_wmr.study import _jsonable, _run_record
from drake_wmr.tables import (
    RUN_COLUMNS,
    WHEEL_METRICS,
    metrics_table,
    write_metrics_csv,
)


def record(controller, metrics, **fields):
    return {
        "scenario": "paper",
        "plant": "ideal",
        "controller": controller,
        "controller_type": {"SMC": "Smc", "TSMC": "Tsmc"}.get(controller, "BelTsmc"),
        "status": "ok",
        "reason": "tracked",
        "failure": None,
        "failure_time_s": None,
        "wall_time_s": 1.5,
        "metrics": metrics,
        **fields,
    }


FINITE_TIME = [{"t_reach_s": 0.1, "ratio": 1.2}, {"t_reach_s": 0.2, "ratio": 0.9}]
RECORDS = [
    record(
        "SMC",
        {
            "n_samples": 301,
            "settling_time_s": None,
            "steady_from_source": "second_half",
            "peak_torque_Nm": [2.0, 1.5],
            "peak_slip_m_s": None,
            "finite_time": None,
            "s_final": [0.01, -0.02],
        },
    ),
    record(
        "TSMC",
        {
            "n_samples": 301,
            "settling_time_s": 0.25,
            "steady_from_source": "settled",
            "peak_torque_Nm": [1.0, 0.5],
            "peak_slip_m_s": [0.03, 0.04],
            "finite_time": FINITE_TIME,
            "s_final": None,
            "bel_rms_ec": None,
        },
        status="failed",
        failure="chassis tilt 0.9 rad > 0.5 rad",
        failure_time_s=0.18,
    ),
]


def test_one_row_per_run_with_the_columns_in_a_stable_order():
    table = metrics_table(RECORDS)
    assert list(table.columns) == [
        *RUN_COLUMNS,
        "n_samples",
        "settling_time_s",
        "steady_from_source",
        "peak_torque_Nm_R",
        "peak_torque_Nm_L",
        "peak_slip_m_s_R",
        "peak_slip_m_s_L",
        "s_final_v",
        "s_final_w",
        "bel_rms_ec",
    ]
    assert list(table.index) == [0, 1]


def test_every_cell_is_the_records_value_or_nan():
    table = metrics_table(RECORDS)
    expected = [
        {
            "controller": "SMC",
            "status": "ok",
            "failure": math.nan,
            "failure_time_s": math.nan,
            "wall_time_s": 1.5,
            "n_samples": 301,
            "settling_time_s": math.nan,
            "steady_from_source": "second_half",
            "peak_torque_Nm_R": 2.0,
            "peak_torque_Nm_L": 1.5,
            "peak_slip_m_s_R": math.nan,
            "peak_slip_m_s_L": math.nan,
            "s_final_v": 0.01,
            "s_final_w": -0.02,
            "bel_rms_ec": math.nan,  # absent from the SMC record
        },
        {
            "controller": "TSMC",
            "status": "failed",
            "failure": "chassis tilt 0.9 rad > 0.5 rad",
            "failure_time_s": 0.18,
            "wall_time_s": 1.5,
            "n_samples": 301,
            "settling_time_s": 0.25,
            "steady_from_source": "settled",
            "peak_torque_Nm_R": 1.0,
            "peak_torque_Nm_L": 0.5,
            "peak_slip_m_s_R": 0.03,
            "peak_slip_m_s_L": 0.04,
            "s_final_v": math.nan,
            "s_final_w": math.nan,
            "bel_rms_ec": math.nan,
        },
    ]
    for row, cells in enumerate(expected):
        for column, value in cells.items():
            cell = table.at[row, column]
            if isinstance(value, float) and math.isnan(value):
                assert pd.isna(cell), (row, column, cell)
            else:
                assert cell == value, (row, column, cell)
    assert table["settling_time_s"].dtype == float
    assert table["n_samples"].dtype == np.int64


def test_nested_metrics_stay_out():
    table = metrics_table(RECORDS)
    assert not any(c.startswith("finite_time") for c in table.columns)


def test_extra_keys_of_a_record_follow_the_run_columns():
    ablation = record("bel_off", {"n_samples": 3}, meaning="BEL switched off")
    table = metrics_table([ablation])
    assert list(table.columns) == [*RUN_COLUMNS, "meaning", "n_samples"]
    assert table.at[0, "meaning"] == "BEL switched off"


def test_no_records_is_an_empty_table_with_the_run_columns():
    table = metrics_table([])
    assert list(table.columns) == list(RUN_COLUMNS) and len(table) == 0


@pytest.mark.parametrize(
    ("records", "message"),
    [
        ([{"scenario": "paper"}], r"records\[0\] lacks \['plant'"),
        ([record("SMC", {"x": [1.0, 2.0, 3.0]})], r"metrics.x must be .* got 3"),
        (
            [record("SMC", {"x": [1.0, 2.0]}), record("TSMC", {"x": 1.0})],
            "metrics.x is a list of 2 in some records and a scalar",
        ),
        ([record("SMC", {"peak_torque_Nm": 2.0})], "metrics.peak_torque_Nm must"),
        ([record("SMC", {"status": 1.0})], r"columns \['status'\] would appear"),
    ],
)
def test_a_record_without_a_flat_form_is_named(records, message):
    with pytest.raises(ValueError, match=message):
        metrics_table(records)


def test_the_csv_is_the_table(tmp_path):
    path = write_metrics_csv(RECORDS, str(tmp_path / "out" / "metrics.csv"))
    read = pd.read_csv(path)
    pd.testing.assert_frame_equal(read, metrics_table(RECORDS))


def test_a_failed_write_keeps_the_old_csv(tmp_path, monkeypatch):
    target = tmp_path / "metrics.csv"
    target.write_text("old")

    def broken(path, writer, *, binary):
        return atomic_write(path, lambda handle: 1 / 0, binary=binary)

    monkeypatch.setattr("drake_wmr.tables.atomic_write", broken)
    with pytest.raises(ZeroDivisionError):
        write_metrics_csv(RECORDS, str(target))
    assert target.read_text() == "old"


@pytest.fixture(scope="module")
def real_record():
    """A record in the study's format (``_run_record``) of a short real TSMC run.

    Built from the public steps of the study's summary (simulate, then
    compute_metrics with the entry's surface), not from its private helper
    that saves files, so the test does not follow that helper's signature.
    """
    scenario = load_scenario("paper").with_plant("ideal")
    result = simulate(scenario, "TSMC", duration=0.05)
    surface = scenario.all_controllers()["TSMC"].terminal_surface()
    summary = RunSummary(
        scenario=result.scenario,
        plant=result.plant,
        controller=result.controller,
        controller_type=result.metadata["controller_type"],
        status=result.status,
        failure=result.failure,
        failure_time=result.failure_time,
        metrics=compute_metrics(result.as_mapping(), **surface),
        wall_time_s=result.metadata["wall_time_s"],
    )
    return _run_record(summary)


@pytest.mark.parametrize("as_json", [False, True], ids=["in_memory", "from_json"])
def test_a_real_study_record(real_record, as_json):
    records = [real_record]
    if as_json:  # as metrics.json holds it
        records = json.loads(json.dumps(_jsonable(records)))
    table = metrics_table(records)
    metrics = real_record["metrics"]
    assert len(table) == 1
    assert table.at[0, "controller"] == "TSMC"
    assert table.at[0, "controller_type"] == "Tsmc"
    assert table.at[0, "n_samples"] == metrics["n_samples"] == 51
    for name in WHEEL_METRICS:
        values = metrics[name] or [math.nan, math.nan]
        for suffix, value in zip(("_R", "_L"), values, strict=True):
            np.testing.assert_equal(table.at[0, name + suffix], value)
    assert "finite_time" in metrics and metrics["finite_time"] is not None
    assert not any(
        c.startswith("finite_time_") and c[-2:] in ("_v", "_w") for c in table
    )
    flat = [k for k, v in metrics.items() if not isinstance(v, (list, dict))]
    for name in flat:
        value = metrics[name]
        cell = table.at[0, name]
        if value is None or (isinstance(value, float) and math.isnan(value)):
            assert pd.isna(cell), name
        else:
            assert cell == value, name
