"""The study's run records as one tidy table: one row per run, one column per value.

A run record is a dict as :mod:`drake_wmr.study` writes it to ``metrics.json``
(``scenario``, ``plant``, ``controller``, ``controller_type``, ``status``,
``failure``, ``failure_time_s``, ``wall_time_s`` and ``metrics``), either as
the study holds it or as read back from the JSON. Per-wheel metrics become
``<name>_R`` and ``<name>_L`` columns, other two-element per-channel metrics
``<name>_v`` and ``<name>_w``; nested metrics (``finite_time``: a dict per
channel) have no flat form and stay in ``metrics.json`` only.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from drake_wmr.results import atomic_write

#: The columns every record provides, first in the table, in this order.
RUN_COLUMNS = (
    "scenario",
    "plant",
    "controller",
    "controller_type",
    "status",
    "reason",
    "failure",
    "failure_time_s",
    "wall_time_s",
)

#: Metrics given per wheel, ``[right, left]`` (:func:`drake_wmr.compute_metrics`).
WHEEL_METRICS = (
    "peak_torque_Nm",
    "tv_rate_Nm_per_s",
    "hf_power_share",
    "peak_slip_m_s",
)

# Column suffixes of the two elements of a wheel and of a channel metric.
_WHEEL_SUFFIXES = ("_R", "_L")
_CHANNEL_SUFFIXES = ("_v", "_w")


def metrics_table(records: Iterable[Mapping]) -> pd.DataFrame:
    """One row per run: :data:`RUN_COLUMNS`, then each flat metric.

    Metric columns follow the order in which the metrics first appear in
    ``records`` (that of :func:`drake_wmr.compute_metrics` for a study), so
    the same study gives the same columns. ``None`` (a metric that does not
    apply, or never happened) reads as NaN; so does a metric a run lacks.
    Other top-level keys of a record (``meaning`` of an ablation) follow
    :data:`RUN_COLUMNS`.

    Args:
        records: run records, each a mapping with the keys of
            :data:`RUN_COLUMNS` and ``metrics``, a mapping of metric name to
            a scalar, ``None``, a list of two scalars (per wheel for
            :data:`WHEEL_METRICS`, else per channel ``[v, w]``) or a nested
            structure (left out).

    Raises:
        ValueError: a record lacks a key of :data:`RUN_COLUMNS` or
            ``metrics``; a metric is a flat list of other than two elements,
            a list in one record and a scalar in another, or a scalar for a
            wheel metric; or two columns would share a name.
    """
    records = list(records)
    for i, record in enumerate(records):
        missing = [k for k in (*RUN_COLUMNS, "metrics") if k not in record]
        if missing:
            raise ValueError(
                f"records[{i}] lacks {missing}: a run record has the keys "
                f"{[*RUN_COLUMNS, 'metrics']}"
            )
    extra = _first_seen(
        k for r in records for k in r if k not in RUN_COLUMNS and k != "metrics"
    )
    layout = _metric_layout(records)
    columns = [*RUN_COLUMNS, *extra, *(c for cs in layout.values() for c in cs)]
    repeated = sorted({c for c in columns if columns.count(c) > 1})
    if repeated:
        raise ValueError(f"columns {repeated} would appear twice in the table")
    rows = []
    for record in records:
        row = [_cell(record.get(k)) for k in (*RUN_COLUMNS, *extra)]
        for name, names in layout.items():
            value = record["metrics"].get(name)
            if len(names) == 1:
                row.append(_cell(value))
            elif value is None:
                row += [math.nan] * len(names)
            else:
                row += [_cell(v) for v in value]
        rows.append(row)
    return pd.DataFrame(rows, columns=columns)


def write_metrics_csv(records: Iterable[Mapping], path: str) -> str:
    """Write :func:`metrics_table` of ``records`` to ``path`` atomically.

    Args:
        records: run records, as :func:`metrics_table` takes them.
        path: the ``.csv`` file to write (no index column; NaN as an empty
            cell); its directory is created if missing.

    Returns:
        ``path``.
    """
    table = metrics_table(records)
    return atomic_write(
        path, lambda handle: table.to_csv(handle, index=False), binary=False
    )


def _metric_layout(records: Sequence[Mapping]) -> dict[str, tuple[str, ...]]:
    """Metric name -> its column names, for the metrics with a flat form."""
    kinds: dict[str, set[str]] = {}
    for i, record in enumerate(records):
        for name, value in record["metrics"].items():
            kinds.setdefault(name, set()).add(
                _kind(value, f"records[{i}] metrics.{name}")
            )
    layout = {}
    for name, found in kinds.items():
        found.discard("none")
        if "nested" in found:
            continue
        if name in WHEEL_METRICS or found == {"pair"}:
            if "scalar" in found:
                raise ValueError(
                    f"metrics.{name} must be a list of 2 (per wheel or channel) "
                    f"or None in every record, got a scalar in some"
                )
            suffixes = _WHEEL_SUFFIXES if name in WHEEL_METRICS else _CHANNEL_SUFFIXES
            layout[name] = tuple(name + suffix for suffix in suffixes)
        elif found == {"pair", "scalar"}:
            raise ValueError(
                f"metrics.{name} is a list of 2 in some records and a scalar in "
                f"others: it must be one or the other"
            )
        else:
            layout[name] = (name,)
    return layout


def _kind(value, where: str) -> str:
    """ "none", "scalar", "pair" (a flat list of 2) or "nested"."""
    if value is None:
        return "none"
    if isinstance(value, Mapping):
        return "nested"
    if not _is_sequence(value):
        return "scalar"
    if any(_is_sequence(v) or isinstance(v, Mapping) for v in value):
        return "nested"
    if len(value) != 2:
        raise ValueError(
            f"{where} must be a scalar, None or a list of 2 (per wheel or "
            f"channel), got {len(value)} elements: {list(value)}"
        )
    return "pair"


def _first_seen(names: Iterable[str]) -> list[str]:
    return list(dict.fromkeys(names))


def _is_sequence(value) -> bool:
    return isinstance(value, (list, tuple, np.ndarray))


def _cell(value):
    """A table cell: None as NaN, numpy scalars as Python ones."""
    if value is None:
        return math.nan
    return value.item() if isinstance(value, np.generic) else value


__all__ = ["RUN_COLUMNS", "WHEEL_METRICS", "metrics_table", "write_metrics_csv"]
