"""The sweep's table on disk: Parquet and CSV, streamed.

Both files have the same columns, in this order: ``index``, ``diagram`` (the diagram's
name, for a sweep over a choice of diagrams), the swept parameters (float, or text for
expressions), ``seed``, ``stop_reason``, ``stop_time`` (s), ``message`` and the metrics
(:func:`beltsync.sweep.runner.metric_columns`). Rows are appended as they
come, in groups of at most ``group_rows`` (one Parquet row group each), so memory is
bounded however long the sweep. The files are written under ``.partial`` names and
renamed when the table is complete, so a file with the final name is a whole table.

While a sweep runs, each finished chunk is a part file of its own (:class:`PartStore`,
``OUT/parts/``), written whole or not at all; the table is made from the parts when
every run is done, and an interrupted sweep resumes from them.
"""

from __future__ import annotations

import os
from pathlib import Path
from beltsync.errors import BeltsyncError

__all__ = ["TableWriter", "PartStore", "schema", "write_atomic"]


def schema(spec, metrics):
    """The pyarrow schema of `spec`'s table with the metric columns `metrics`."""
    import pyarrow as pa
    fields = [pa.field("index", pa.int64(), nullable=False)]
    if spec.choices:
        fields.append(pa.field("diagram", pa.string()))
    for name, values in spec.grid:
        text = any(isinstance(v, str) for v in values)
        fields.append(pa.field(name, pa.string() if text else pa.float64()))
    for name, _, _ in spec.ranges:
        fields.append(pa.field(name, pa.float64()))
    fields += [pa.field("seed", pa.int64()), pa.field("stop_reason", pa.string()),
               pa.field("stop_time", pa.float64()), pa.field("message", pa.string())]
    for name, kind in metrics:
        types = {"bool": pa.bool_(), "text": pa.string(), "float": pa.float64()}
        fields.append(pa.field(name, types[kind]))
    return pa.schema(fields)


class TableWriter:
    """Append rows to ``DIR/NAME.parquet`` and ``DIR/NAME.csv``.

    Parameters
    ----------
    folder : str or Path
        Created if missing.
    schema : pyarrow.Schema
        From :func:`schema`.
    name : str
        File stem.
    group_rows : int
        Rows kept before they are written as one Parquet row group (and CSV block):
        large groups keep the file compact; memory holds at most this many rows.
    """

    def __init__(self, folder, schema, name: str = "runs", group_rows: int = 8192):
        import pyarrow.csv as pcsv
        import pyarrow.parquet as pq
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.schema = schema
        self.paths = {kind: self.folder / f"{name}.{kind}" for kind in ("parquet", "csv")}
        self._partial = {kind: path.with_name(path.name + ".partial")
                         for kind, path in self.paths.items()}
        self._parquet = pq.ParquetWriter(self._partial["parquet"], schema)
        self._csv = pcsv.CSVWriter(str(self._partial["csv"]), schema)
        self.rows = 0
        self.group_rows = group_rows
        self._buffer = []

    def write(self, rows: list) -> None:
        """Append `rows` (dicts; a missing column is empty)."""
        self._buffer += rows
        self.rows += len(rows)
        if len(self._buffer) >= self.group_rows:
            self._flush()

    def _flush(self) -> None:
        if not self._buffer:
            return
        rows, self._buffer = self._buffer, []
        table = _table(rows, self.schema)
        self._parquet.write_table(table)
        self._csv.write_table(table)

    def close(self) -> dict:
        """Finish both files and give them their names; returns the paths."""
        self._flush()
        self._parquet.close()
        self._csv.close()
        for kind, path in self.paths.items():
            os.replace(self._partial[kind], path)
        return dict(self.paths)

    def abort(self) -> None:
        """Close and remove the partial files (after an error or an interrupt)."""
        for closer in (self._parquet.close, self._csv.close):
            try:
                closer()
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
        for path in self._partial.values():
            path.unlink(missing_ok=True)


class PartStore:
    """A sweep's finished chunks on disk, one Parquet part file each, so that an
    interrupted sweep (Ctrl-C, ``kill -9``, a power cut) keeps every finished row and
    ``--resume`` runs only the others.

    Each part is written whole to a temporary file, flushed to the disk (``fsync``) and
    renamed into ``DIR/part-FIRST.parquet`` (FIRST the chunk's first run index); the
    folder is synced after the rename. A part therefore either exists whole or not at
    all; a temporary file left by a kill is removed on resume. ``DIR/sweep.json`` names
    the sweep the parts belong to (its :func:`~beltsync.sweep.spec.fingerprint`, runs
    and chunk size): resuming another sweep into them is refused.

    Parameters
    ----------
    folder : Path
        The parts' folder (``OUT/parts``).
    schema : pyarrow.Schema
        From :func:`schema`.
    identity : dict
        ``fingerprint``, ``runs``, ``chunk`` of the sweep.
    """

    def __init__(self, folder, schema, identity: dict):
        self.folder = Path(folder)
        self.schema = schema
        self.identity = dict(identity)
        self.rows = 0                  # rows on disk (found on resume, then written)

    @property
    def manifest(self) -> Path:
        return self.folder / "sweep.json"

    def exists(self) -> bool:
        """Whether the folder holds parts (or the manifest) of an unfinished sweep."""
        return self.manifest.exists() or any(self.folder.glob("part-*.parquet"))

    def open(self):
        """Start the store (a new one, or the one on disk: call after checking
        :meth:`exists`); returns a bool array, True for each run index found on disk."""
        import json

        import numpy as np
        done = np.zeros(self.identity["runs"], dtype=bool)
        self.folder.mkdir(parents=True, exist_ok=True)
        for leftover in self.folder.glob("*.tmp"):
            leftover.unlink(missing_ok=True)             # a write a kill interrupted
        if self.manifest.exists():
            try:
                found = json.loads(self.manifest.read_text())
            except (OSError, ValueError):
                found = None
            if found != self.identity:
                what = ("another sweep (the study, its diagram or chunk changed since)"
                        if isinstance(found, dict) else "a manifest that cannot be read")
                raise BeltsyncError(f"{self.folder}: holds the parts of {what}: remove "
                                    "the folder or give another --out")
        else:
            write_atomic(self.manifest, (json.dumps(self.identity, indent=2) + "\n").encode())
        for path in sorted(self.folder.glob("part-*.parquet")):
            indices = _part_indices(path)
            if (indices is None or indices.size == 0 or indices.min() < 0
                    or indices.max() >= done.size or done[indices].any()
                    or np.unique(indices).size != indices.size):
                path.unlink(missing_ok=True)             # cannot be trusted: run again
                continue
            done[indices] = True
            self.rows += int(indices.size)
        return done

    def write(self, rows: list) -> None:
        """One finished chunk's `rows` as a part file (atomic, synced)."""
        import pyarrow as pa
        import pyarrow.parquet as pq
        if not rows:
            return
        table = _table(rows, self.schema)
        sink = pa.BufferOutputStream()
        pq.write_table(table, sink)
        first = min(row["index"] for row in rows)
        write_atomic(self.folder / f"part-{first:012d}.parquet", sink.getvalue().to_pybytes())
        self.rows += len(rows)

    def merge(self, out, name: str = "runs") -> tuple[dict, dict]:
        """Write the parts, in index order, as the table ``OUT/NAME.parquet`` and
        ``.csv`` (:class:`TableWriter`); returns the files and the count of rows by
        stop reason. The parts stay until :meth:`remove`.

        Raises
        ------
        RuntimeError
            The parts do not hold every run exactly once (a bug).
        """
        from collections import Counter

        import pyarrow.parquet as pq
        parts = sorted(self.folder.glob("part-*.parquet"))
        reasons = Counter()
        writer = TableWriter(out, self.schema, name=name)
        expected = 0
        try:
            for path in parts:
                table = pq.read_table(path, schema=self.schema)
                rows = table.to_pylist()
                indices = [row["index"] for row in rows]
                if indices != list(range(expected, expected + len(rows))):
                    raise RuntimeError(f"{path}: runs {indices[:3]}... where run "
                                       f"{expected} was due")
                expected += len(rows)
                reasons.update(row["stop_reason"] for row in rows)
                writer.write(rows)
            if expected != self.identity["runs"]:
                raise RuntimeError(f"the parts hold {expected} of "
                                   f"{self.identity['runs']} runs")
        except BaseException:
            writer.abort()
            raise
        return writer.close(), reasons

    def remove(self) -> None:
        """Remove the parts (once the table and its summary are written)."""
        import shutil
        shutil.rmtree(self.folder, ignore_errors=True)


def _table(rows: list, schema):
    """`rows` (dicts; a missing column is empty) as a pyarrow Table of `schema`."""
    import pyarrow as pa
    columns = {field.name: [row.get(field.name) for row in rows] for field in schema}
    return pa.Table.from_pydict(columns, schema=schema)


def _part_indices(path):
    """The run indices of the part file `path` (None if it cannot be read)."""
    import numpy as np
    import pyarrow.parquet as pq
    try:
        return np.asarray(pq.read_table(path, columns=["index"])["index"].to_numpy(),
                          dtype=np.int64)
    except Exception:  # noqa: BLE001 - any damage: the part's runs are run again
        return None


def write_atomic(path: Path, data: bytes) -> None:
    """`data` into `path`, whole or not at all: a temporary file in the same folder,
    synced to the disk, renamed over `path`, then the folder synced."""
    import uuid
    tmp = path.with_name(f"{path.name}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    try:
        folder = os.open(path.parent, os.O_RDONLY)
    except OSError:                      # a platform without folder handles
        return
    try:
        os.fsync(folder)
    except OSError:
        pass
    finally:
        os.close(folder)
