"""The record of one run of a study, and the number formatting its tables share."""

import math
from dataclasses import dataclass, field


@dataclass
class RunSummary:
    """One run of a study: where its files are and what it measured.

    ``controller`` is the entry's name (its label), ``controller_type`` the
    entry's type name (``"Tsmc"``), ``paper_role`` which of the paper's
    controllers it is (``"tsmc"``, or None); ``variant`` is True for an
    ablation entry.
    """

    scenario: str
    plant: str
    controller: str
    controller_type: str
    status: str
    failure: str | None
    failure_time: float | None
    metrics: dict
    files: dict = field(default_factory=dict)
    wall_time_s: float = math.nan
    # True for an entry of the scenario's ``ablation``.
    variant: bool = False
    # The entry's description (shown in the ablation table).
    description: str = ""
    # "smc", "tsmc" or "bel_tsmc" for the paper's controllers, else None.
    paper_role: str | None = None
    # The status's reason, one plain sentence (drake_wmr.status).
    reason: str = ""


def max_of(values):
    """The largest non-None, non-NaN value of ``values`` (None if there is none).

    Args:
        values: a list of numbers or None, or None.
    """
    if values is None:
        return None
    values = [v for v in values if v is not None and not math.isnan(v)]
    return max(values) if values else None


def mean_of(values):
    """The mean of the non-None, non-NaN values of ``values`` (None if none).

    Args:
        values: a list of numbers or None, or None.
    """
    if values is None:
        return None
    values = [v for v in values if v is not None and not math.isnan(v)]
    return sum(values) / len(values) if values else None


def fmt(value, pattern: str = "{:.2f}") -> str:
    """``value`` formatted with ``pattern``; "–" for None or NaN.

    Args:
        value: a number or None.
        pattern: a ``str.format`` pattern.
    """
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return pattern.format(value)


__all__ = ["RunSummary", "fmt", "max_of", "mean_of"]
