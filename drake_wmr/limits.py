"""The documented ceilings on what one command reads, starts and holds.

Past any of these a command would not fail but hang, or run out of memory
after minutes: a 100 MB scenario file parsed for minutes, a YAML alias bomb
of a few lines expanding to billions of values, a thousand worker processes
for one run, a log of 7.5 GiB. Each is refused before the work starts, with
one line naming the field, the value and the rule (README, "Bad input and
faults").
"""

import math
import os

from drake_wmr.systems.validation import fail

#: Largest scenario or sweep spec file read [bytes] (the built-in ones are
#: under 10 KiB).
MAX_INPUT_BYTES = 1 << 20

#: Most YAML nodes (mappings, lists, scalars) a document may hold with its
#: aliases expanded (the built-in files hold under 2 000).
MAX_YAML_NODES = 100_000

#: Most control samples (duration / control_period) and contact-plant steps
#: (duration / plant.multibody.time_step) of one run: 10^8 is about an hour
#: of wall time at the contact plant's 30 µs a step.
MAX_RUN_SAMPLES = 10**8

#: Most memory the signal log of one run may take [bytes]: rows
#: (duration / log_period + 1) x :data:`LOG_COLUMNS` x 8 bytes; 409 s at a
#: 1 ms log period fit. A run without a ``log_period`` logs every control
#: sample up to it and every n-th past it (:func:`auto_log_period`), so its
#: process holds the log, the ~210 MB of pydrake and the figures: an hour of
#: the contact plant (a 9 ms log) peaks under 500 MB.
LOG_BUDGET_BYTES = 128 * 2**20

#: Columns of a run's log: the time and every column of
#: :data:`drake_wmr.results.SIGNALS` (a test holds the two equal).
LOG_COLUMNS = 41

#: Columns a signal logged only when asked adds (``log``; those of
#: :data:`drake_wmr.results.ASKED_SIGNALS`, a test holds them equal).
ASKED_LOG_COLUMNS = {"f_true": 2}

#: Parallel processes (``--jobs``, ``--workers``) per CPU at most.
PROCESSES_PER_CPU = 4


def max_processes() -> int:
    """The most processes ``--jobs`` or ``--workers`` may ask for:
    :data:`PROCESSES_PER_CPU` x the CPU count."""
    return PROCESSES_PER_CPU * (os.cpu_count() or 1)


def process_count(name: str, value: int, work: int) -> int:
    """``value`` processes, at most one per unit of ``work``; refused above
    :func:`max_processes`.

    Args:
        name: the option, for the message (``--jobs``).
        value: the number asked for.
        work: the number of runs to do (at least 1 process is kept).
    """
    if value < 1:
        fail(name, value, "be at least 1")
    limit = max_processes()
    if value > limit:
        fail(
            name,
            value,
            f"be at most {limit} ({PROCESSES_PER_CPU} per CPU, "
            f"{os.cpu_count() or 1} CPUs here)",
        )
    return max(1, min(value, work))


def read_input(path: str, field: str, source: str | None = None) -> str:
    """The text of the file ``path``, refused unreadable or above
    :data:`MAX_INPUT_BYTES` (before reading it).

    Args:
        path: the file.
        field: what it is, for the message (``scenario``, ``sweep``).
        source: how the user named it (default ``path``).
    """
    source = path if source is None else source
    try:
        with open(path, "rb") as handle:
            size = os.fstat(handle.fileno()).st_size
            if size > MAX_INPUT_BYTES:
                fail(
                    field,
                    source,
                    f"be a file of at most {_size(MAX_INPUT_BYTES)}, "
                    f"this one holds {_size(size)}",
                )
            data = handle.read(MAX_INPUT_BYTES + 1)
    except OSError as error:
        fail(field, source, f"be a readable text file ({error.strerror})")
    if len(data) > MAX_INPUT_BYTES:  # grew while read, or not a regular file
        fail(field, source, f"be a file of at most {_size(MAX_INPUT_BYTES)}")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        fail(field, source, f"be a UTF-8 text file (byte {error.start} is not)")


def check_log_size(
    duration: float,
    log_period: float,
    grid: float = 0.0,
    columns: int = LOG_COLUMNS,
) -> None:
    """Refuse a run whose log would take more than :data:`LOG_BUDGET_BYTES`.

    Args:
        duration: the run length [s].
        log_period: the logging period [s].
        grid: the control period [s]: the log_period suggested is a whole
            number of them (0: any).
        columns: the log's columns (:data:`LOG_COLUMNS` and those of the
            signals asked for, :data:`ASKED_LOG_COLUMNS`).
    """
    rows = duration / log_period + 1
    size = rows * columns * 8
    if size <= LOG_BUDGET_BYTES:
        return
    # The smallest log_period and the longest duration that fit.
    most_rows = LOG_BUDGET_BYTES // (columns * 8) - 1
    fail(
        "log_period",
        log_period,
        f"keep the log of a run within {_size(LOG_BUDGET_BYTES)}: this run would "
        f"log {_size(size)} ({rows:.4g} samples of duration={duration:g} s x "
        f"{columns} columns x 8 bytes); raise log_period to at least "
        f"{_smallest_period(duration / most_rows, grid):g} s or lower duration "
        "to at most "
        f"{_floor3(most_rows * log_period):g} s",
    )


def auto_log_period(
    duration: float, control_period: float, columns: int = LOG_COLUMNS
) -> float:
    """The log period of a run that sets none: every control sample, or every
    n-th with the smallest n whose log fits :data:`LOG_BUDGET_BYTES`.

    Args:
        duration: the run length [s].
        control_period: the control period [s].
        columns: the log's columns (as for :func:`check_log_size`).
    """
    most_rows = LOG_BUDGET_BYTES // (columns * 8)
    samples = duration / control_period
    if not math.isfinite(samples) or samples > MAX_RUN_SAMPLES:
        return control_period  # refused by check_samples, which says why
    n = max(1, math.ceil(samples / (most_rows - 1) * (1 - 1e-12)))
    return n * control_period


def check_samples(field: str, period: float, duration: float, what: str) -> None:
    """Refuse ``duration / period`` above :data:`MAX_RUN_SAMPLES`.

    Args:
        field: the period's field (``control_period``).
        period: its value [s].
        duration: the run length [s].
        what: what one period is (``control samples``).
    """
    count = duration / period
    if count > MAX_RUN_SAMPLES:
        fail(
            field,
            period,
            f"give at most {MAX_RUN_SAMPLES:,} {what} per run (duration / "
            f"{field.rsplit('.', 1)[-1]}: {count:.3g} for duration={duration:g} s); "
            f"raise it to at least {_ceil3(duration / MAX_RUN_SAMPLES):g} s or "
            "lower duration",
        )


def _smallest_period(period: float, grid: float) -> float:
    """``period`` rounded up to 3 digits, or to a whole number of ``grid``."""
    if grid > 0 and period / grid < MAX_RUN_SAMPLES:
        return math.ceil(period / grid * (1 - 1e-12)) * grid
    return _ceil3(period)


def _size(size: float) -> str:
    if not math.isfinite(size):
        return "an unbounded amount"
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if size >= scale:
            return f"{size / scale:.1f} {unit}"
    return f"{size:.0f} bytes"


def _ceil3(value: float) -> float:
    """``value`` rounded up to 3 significant digits."""
    scale = 10 ** (math.floor(math.log10(value)) - 2)
    return math.ceil(value / scale) * scale


def _floor3(value: float) -> float:
    """``value`` rounded down to 3 significant digits."""
    scale = 10 ** (math.floor(math.log10(value)) - 2)
    return math.floor(value / scale) * scale


__all__ = [
    "ASKED_LOG_COLUMNS",
    "LOG_BUDGET_BYTES",
    "LOG_COLUMNS",
    "MAX_INPUT_BYTES",
    "MAX_RUN_SAMPLES",
    "MAX_YAML_NODES",
    "PROCESSES_PER_CPU",
    "auto_log_period",
    "check_log_size",
    "check_samples",
    "max_processes",
    "process_count",
    "read_input",
]
