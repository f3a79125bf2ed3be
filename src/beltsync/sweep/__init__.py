"""Sweeps as studies: many runs of one diagram, on this machine or a Dask cluster.

- :mod:`beltsync.sweep.spec`: the ``sweep:`` section of a study file, read and checked;
- :mod:`beltsync.sweep.values`: grid values given as ranges or from a scenarios file,
  and the choice of diagrams, read;
- :mod:`beltsync.sweep.diagrams`: its diagram, or a choice of diagrams, loaded;
- :mod:`beltsync.sweep.schema`: the JSON Schema of the section;
- :mod:`beltsync.sweep.metrics`: what each row measures;
- :mod:`beltsync.sweep.cases`: run ``i`` of a sweep (grid x random x seeds) by index;
- :mod:`beltsync.sweep.runner`: :func:`run_chunk`, one row per run;
- :mod:`beltsync.sweep.schedulers`: local processes or Dask distributed;
- :mod:`beltsync.sweep.writer`: the table, streamed to Parquet and CSV;
- ``beltsync sweep`` itself: :mod:`beltsync.cli.sweep`.

The optional dependencies (the ``sweep`` extra: pyarrow, tqdm, dask[distributed]) are
imported only when a sweep runs.
"""

from __future__ import annotations

import json
import time
from collections import Counter
from pathlib import Path

from beltsync.sweep.runner import run_chunk
from beltsync.sweep.spec import SweepSpec, fingerprint, load_sweep

__all__ = ["run_sweep", "run_chunk", "load_sweep", "SweepSpec", "fingerprint",
           "missing_extra", "read_table"]

_EXTRA = {"pyarrow": "pyarrow", "tqdm": "tqdm", "distributed": "dask[distributed]"}


def missing_extra(scheduler: str = "local") -> list:
    """The packages of the ``sweep`` extra that `scheduler` needs and cannot import."""
    import importlib
    names = ["pyarrow", "tqdm"] + (["distributed"] if scheduler == "dask" else [])
    missing = []
    for name in names:
        try:
            importlib.import_module(name)
        except ImportError:
            missing.append(_EXTRA[name])
    return missing


def run_sweep(spec: SweepSpec, out, scheduler: str = "local", address: str | None = None,
              jobs: int = 0, progress: bool = True) -> dict:
    """Run every case of `spec`; write ``runs.parquet``, ``runs.csv`` and
    ``summary.json`` into the folder `out`.

    Parameters
    ----------
    spec : SweepSpec
        From :func:`load_sweep`.
    out : str or Path
        Output folder (created).
    scheduler : {"local", "dask"}
        Processes of this machine, or Dask distributed.
    address : str, optional
        A running Dask scheduler (``tcp://host:8786``); without it ``dask`` starts a
        ``LocalCluster``.
    jobs : int
        Worker processes (local, or the LocalCluster's); 0: one per core.
    progress : bool
        Show a progress bar on stderr.

    Returns
    -------
    dict
        The summary: runs, seconds, runs_per_s, cpu_s_per_run (CPU time of this process
        and its local worker processes per run; None on Dask, whose workers are not
        children), workers, scheduler, stop_reasons (counts), failures (runs that ended
        in trouble, ``flag``, ``nonfinite`` or ``failed``, or raised an ``error``: each is
        a row with its message), fingerprint (:func:`~beltsync.sweep.spec.fingerprint`:
        what the rows depend on), files.
    """
    from tqdm import tqdm

    from beltsync.sweep.runner import metric_columns
    from beltsync.sweep.schedulers import DaskScheduler, LocalScheduler, drive
    from beltsync.sweep.writer import TableWriter, schema
    out = Path(out)
    table_schema = schema(spec, metric_columns(spec))
    chosen = (DaskScheduler(address, jobs) if scheduler == "dask" else LocalScheduler(jobs))
    reasons = Counter()
    start = time.perf_counter()
    cpu_start = _cpu_seconds()
    with chosen as running:
        writer = TableWriter(out, table_schema)
        bar = tqdm(total=spec.size, unit="run", disable=not progress, dynamic_ncols=True,
                   desc=f"sweep {spec.name} ({running.name}, {running.workers} workers)")

        def write(rows):
            writer.write(rows)
            reasons.update(row["stop_reason"] for row in rows)

        try:
            drive(spec, running, write, bar.update)
        except BaseException:
            writer.abort()
            raise
        finally:
            bar.close()
        files = writer.close()
    seconds = time.perf_counter() - start
    cpu = _cpu_seconds() - cpu_start
    summary = {"study": spec.name, "runs": spec.size, "seconds": seconds,
               "runs_per_s": spec.size / seconds if seconds > 0 else None,
               "cpu_s_per_run": cpu / spec.size if scheduler == "local" else None,
               "fingerprint": fingerprint(spec),
               "scheduler": scheduler, "workers": running.workers,
               "stop_reasons": dict(sorted(reasons.items())),
               "failures": sum(n for reason, n in reasons.items()
                               if reason not in ("stop_time", "condition")),
               "files": {kind: str(path) for kind, path in files.items()}}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def _cpu_seconds() -> float:
    """CPU time (s) of this process and its ended child processes (the local pool's
    workers, once the pool is shut down)."""
    import os
    times = os.times()
    return times.user + times.system + times.children_user + times.children_system


def read_table(folder) -> list:
    """The rows of a sweep's table in `folder` (``runs.parquet``), as dicts."""
    import pyarrow.parquet as pq
    return pq.read_table(Path(folder) / "runs.parquet").to_pylist()
