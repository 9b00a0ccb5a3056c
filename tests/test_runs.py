"""The run record's helpers: largest and mean ignoring gaps, one number format."""

import math

import pytest

from drake_wmr.runs import RunSummary, fmt, max_of, mean_of


def test_max_and_mean_skip_none_and_nan():
    assert max_of([1.0, None, math.nan, 3.0]) == 3.0
    assert mean_of([1.0, None, math.nan, 3.0]) == 2.0
    assert max_of(None) is None and mean_of(None) is None
    assert max_of([None, math.nan]) is None and mean_of([]) is None


@pytest.mark.parametrize(
    "value, pattern, text",
    [(1.23456, "{:.2f}", "1.23"), (None, "{:.2f}", "–"), (math.nan, "{:.3g}", "–")],
)
def test_fmt(value, pattern, text):
    assert fmt(value, pattern) == text


def test_a_summary_is_plain_data():
    summary = RunSummary("s", "ideal", "TSMC", "Tsmc", "ok", None, None, {})
    assert summary.files == {} and summary.variant is False
    assert math.isnan(summary.wall_time_s)
