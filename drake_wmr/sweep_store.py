"""The results store of a sweep: one row per run, safe against being killed.

Each finished run is written at once as its own one-row file,
``parts/<run_id>.parquet`` (or ``.csv``), to a temporary name and renamed,
so a file is either whole or absent, whenever the sweep is killed. When a
sweep ends, the rows are merged into ``runs.parquet`` (again written and
renamed) and the part files it now holds are removed. Reading takes
``runs.<format>`` and every part file, one row per ``run_id`` (a row found in
both, after a kill between the merge and the removal, is read once).

A file of the store that cannot be read (truncated, or not a table of rows)
is moved aside (``<name>.damaged``) and said so; the runs it held are then
not stored, so a sweep runs them again. One sweep at a time writes into a
directory: :meth:`ResultStore.lock` (``.lock``, an ``flock`` the kernel
releases when its process dies, even by SIGKILL).
"""

import contextlib
import fcntl
import os

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from drake_wmr.catalog import FORMATS
from drake_wmr.results import atomic_write
from drake_wmr.systems.validation import fail, require_choice


class ResultStore:
    """The rows of the runs of a sweep under ``out``, in Parquet or CSV.

    Args:
        out: the sweep's directory (created if missing).
        format: ``"parquet"`` (pyarrow) or ``"csv"``; a directory that holds
            a store of the other format is refused.
    """

    def __init__(self, out: str, format: str = "parquet"):
        require_choice("--format", format, FORMATS)
        self.out = os.path.abspath(out)
        self.format = format
        self.parts = os.path.join(self.out, "parts")
        self.table = os.path.join(self.out, f"runs.{format}")
        self.given = out
        #: One line per file moved aside, or lock taken over, since made.
        self.quarantined: list[str] = []
        try:
            os.makedirs(self.parts, exist_ok=True)
        except OSError as error:
            fail("--out", out, f"be a directory that can be made ({error.strerror})")
        other = [f for f in FORMATS if f != format][0]
        if os.path.exists(os.path.join(self.out, f"runs.{other}")) or any(
            name.endswith(f".{other}") for name in os.listdir(self.parts)
        ):
            fail(
                "--format",
                format,
                f"match the store already in {out} ({other}; pass --format "
                f"{other} or choose another --out)",
            )

    def append(self, row: dict) -> str:
        """Write one run's row (atomically); return its file.

        Args:
            row: column -> value, with a ``run_id``.
        """
        path = os.path.join(self.parts, f"{row['run_id']}.{self.format}")
        if self.format == "parquet":  # pyarrow alone: a few times cheaper
            table = pa.Table.from_pylist([row])
            return self.writing(
                lambda: atomic_write(
                    path, lambda handle: pq.write_table(table, handle), binary=True
                ),
                path,
            )
        frame = pd.DataFrame([row])
        return self.writing(
            lambda: atomic_write(
                path, lambda handle: self._write(frame, handle), binary=True
            ),
            path,
        )

    def write_file(self, name: str, text: str) -> str:
        """Write ``text`` to the file ``name`` of the sweep's directory (atomically).

        Args:
            name: the file's name in ``out`` (e.g. ``spec.yaml``).
            text: its whole content.
        """
        path = os.path.join(self.out, name)
        return self.writing(
            lambda: atomic_write(path, lambda handle: handle.write(text), binary=False),
            path,
        )

    def writing(self, write, path: str | None = None):
        """``write()``, an OSError it raises naming ``path`` (default: ``out``).

        A full disk fails a write with no file named (``[Errno 28] No space
        left on device``); the error then says where.

        Args:
            write: a callable writing into the store; its result is returned.
            path: the file it writes, or None for files under ``out``.
        """
        try:
            return write()
        except OSError as error:
            if error.filename is not None:
                raise
            raise OSError(error.errno, error.strerror, path or self.out) from error

    @contextlib.contextmanager
    def lock(self):
        """Hold ``out/.lock`` inside: refuse (ConfigError) if another process holds it.

        The lock is an ``flock`` of the file, which holds the holder's pid: the
        kernel releases it when that process ends however it ends, so the
        lock of a sweep that was killed is taken over (with a line in
        :attr:`quarantined`). Within one process, a second lock of the same
        directory is refused too.
        """
        with directory_lock(self.out, self.given, self.quarantined, "sweep"):
            yield self

    def read(self) -> pd.DataFrame:
        """Every stored row, one per ``run_id`` (empty if there are none)."""
        frames = []
        if os.path.exists(self.table):
            frames.append(self._read(self.table))
        for name in sorted(os.listdir(self.parts)):
            if name.endswith(f".{self.format}"):
                frames.append(self._read(os.path.join(self.parts, name)))
        frames = [f for f in frames if f is not None and len(f)]
        if not frames:
            return pd.DataFrame({"run_id": pd.Series([], dtype=object)})
        table = pd.concat(frames, ignore_index=True)
        return table.drop_duplicates("run_id", keep="first").reset_index(drop=True)

    def run_ids(self) -> set:
        """The ``run_id`` of every stored row."""
        return set(self.read()["run_id"])

    def merge(self) -> str:
        """Merge every row into ``runs.<format>`` and remove the merged part files."""
        table = self.read()
        if "index" in table:
            table = table.sort_values("index", kind="stable").reset_index(drop=True)
        merged = [n for n in os.listdir(self.parts) if n.endswith(f".{self.format}")]
        atomic_write(self.table, lambda handle: self._write(table, handle), binary=True)
        for name in merged:
            os.remove(os.path.join(self.parts, name))
        return self.table

    def _write(self, frame: pd.DataFrame, handle) -> None:
        if self.format == "parquet":
            frame.to_parquet(handle, engine="pyarrow", index=False)
        else:
            handle.write(frame.to_csv(index=False).encode())

    def _read(self, path: str) -> pd.DataFrame | None:
        """The rows of one file; None if it is damaged (then it is moved aside)."""
        try:
            if self.format == "parquet":
                frame = pd.read_parquet(path, engine="pyarrow")
            else:
                frame = pd.read_csv(path)
            if "run_id" not in frame.columns or frame["run_id"].isna().any():
                raise ValueError("it is not a table of runs: no run_id in every row")
        except OSError as error:
            if error.errno is not None:  # the system's: not the file's content
                raise
            return self._quarantine(path, error)
        except (ValueError, pa.ArrowException) as error:
            return self._quarantine(path, error)
        return frame

    def _quarantine(self, path: str, error: Exception) -> None:
        aside, n = f"{path}.damaged", 1
        while os.path.exists(aside):
            n += 1
            aside = f"{path}.damaged-{n}"
        self.writing(lambda: os.replace(path, aside), path)
        reason = " ".join(str(error).split())
        reason = reason if len(reason) <= 160 else reason[:157] + "..."
        self.quarantined.append(
            f"store: {path} is damaged ({type(error).__name__}: {reason}); moved "
            f"aside to {os.path.basename(aside)}; the runs it held are run again"
        )


@contextlib.contextmanager
def directory_lock(out: str, given: str, notes: list, what: str):
    """Hold ``out/.lock`` inside (see :meth:`ResultStore.lock`).

    Args:
        out: the directory (absolute).
        given: how the user named it (the message's ``--out`` value).
        notes: a line is appended when the lock of a killed process is taken
            over.
        what: what writes into it, for the message ("sweep", "tuning").
    """
    path = os.path.join(out, ".lock")
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _pid_in(fd)
            fail(
                "--out",
                given,
                f"not be in use by another {what} (process "
                f"{holder or '(starting)'} is writing into {out} and holds "
                f"{path}; wait for it to end, or choose another --out)",
            )
        left = _pid_in(fd)
        if left:  # released only by an end that was not clean
            notes.append(
                f"store: took over the lock of {out} left by process {left}, "
                "which is no longer running"
            )
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        try:
            yield
        finally:
            os.ftruncate(fd, 0)  # released cleanly: nothing to take over
    finally:
        os.close(fd)  # releases the flock


def _pid_in(fd: int) -> str:
    """The pid written in a lock file (empty if none)."""
    text = os.pread(fd, 32, 0).decode("ascii", errors="replace").strip()
    return text if text.isdigit() else ""


__all__ = ["FORMATS", "ResultStore", "directory_lock"]
