"""The sweep's table on disk: Parquet and CSV, streamed.

Both files have the same columns, in this order: ``index``, ``diagram`` (the diagram's
name, for a sweep over a choice of diagrams), the swept parameters (float, or text for
expressions), ``seed``, ``stop_reason``, ``stop_time`` (s), ``message`` and the metrics
(:func:`beltsync.sweep.runner.metric_columns`). Rows are appended as they
come, in groups of at most ``group_rows`` (one Parquet row group each), so memory is
bounded however long the sweep. The files are written under ``.partial`` names and
renamed when the table is complete, so a file with the final name is a whole table.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["TableWriter", "schema"]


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
        import pyarrow as pa
        if not self._buffer:
            return
        rows, self._buffer = self._buffer, []
        columns = {field.name: [row.get(field.name) for row in rows] for field in self.schema}
        table = pa.Table.from_pydict(columns, schema=self.schema)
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
