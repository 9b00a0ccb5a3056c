"""The results store of a sweep: one row per run, safe against being killed.

Each finished run is written at once as its own one-row file,
``parts/<run_id>.parquet`` (or ``.csv``), to a temporary name and renamed,
so a file is either whole or absent, whenever the sweep is killed. When a
sweep ends, the rows are merged into ``runs.parquet`` (again written and
renamed) and the part files it now holds are removed. Reading takes
``runs.<format>`` and every part file, one row per ``run_id`` (a row found in
both, after a kill between the merge and the removal, is read once).
"""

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
            return atomic_write(
                path, lambda handle: pq.write_table(table, handle), binary=True
            )
        frame = pd.DataFrame([row])
        return atomic_write(
            path, lambda handle: self._write(frame, handle), binary=True
        )

    def read(self) -> pd.DataFrame:
        """Every stored row, one per ``run_id`` (empty if there are none)."""
        frames = []
        if os.path.exists(self.table):
            frames.append(self._read(self.table))
        for name in sorted(os.listdir(self.parts)):
            if name.endswith(f".{self.format}"):
                frames.append(self._read(os.path.join(self.parts, name)))
        frames = [f for f in frames if len(f)]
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

    def _read(self, path: str) -> pd.DataFrame:
        if self.format == "parquet":
            return pd.read_parquet(path, engine="pyarrow")
        return pd.read_csv(path)


__all__ = ["FORMATS", "ResultStore"]
