"""Sweeps as studies: many runs of one diagram, on this machine or a Dask cluster.

- :mod:`beltsync.sweep.spec`: the ``sweep:`` section of a study file, read and checked;
- :mod:`beltsync.sweep.values`: grid values given as ranges or by a value source (an
  extension point: the paper's application reads them from a scenario file), and the
  choice of diagrams, read;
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
from pathlib import Path

from beltsync.sweep.runner import run_chunk
from beltsync.sweep.spec import SweepSpec, fingerprint, load_sweep

__all__ = ["run_sweep", "run_chunk", "load_sweep", "SweepSpec", "fingerprint",
           "missing_extra", "read_table", "SweepInterrupted"]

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


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM turned into it) stopped a sweep; ``str()`` says how many runs
    are kept on disk and how to resume."""


def run_sweep(spec: SweepSpec, out, scheduler: str = "local", address: str | None = None,
              jobs: int = 0, progress: bool = True, resume: bool = False) -> dict:
    """Run every case of `spec`; write ``runs.parquet``, ``runs.csv`` and
    ``summary.json`` into the folder `out`.

    Each chunk's rows are committed as they finish, as a part file in ``OUT/parts/``
    (:class:`~beltsync.sweep.writer.PartStore`: whole or not at all), so an
    interrupted sweep keeps every finished row; the table is made from the parts once
    every run is done, and the parts are then removed.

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
    resume : bool
        Continue the sweep whose parts are in ``OUT/parts/`` (the same sweep: its
        fingerprint and chunk size are checked): only the runs not on disk are run,
        and the table is the one an uninterrupted sweep writes. Without it, parts on
        disk are refused (they are finished work).

    Returns
    -------
    dict
        The summary: runs, seconds, runs_per_s, cpu_s_per_run (CPU time of this process
        and its local worker processes per run; None on Dask, whose workers are not
        children), workers, scheduler, stop_reasons (counts), failures (runs that ended
        in trouble, ``flag``, ``nonfinite`` or ``failed``, or raised an ``error``: each is
        a row with its message), fingerprint (:func:`~beltsync.sweep.spec.fingerprint`:
        what the rows depend on), resumed (runs found on disk, not run again; their
        time is not in ``seconds``), files.

    Raises
    ------
    BeltsyncError
        Parts on disk without `resume`, or parts of another sweep.
    SweepInterrupted
        Ctrl-C: the finished chunks are kept; the message says how many and how to go
        on.
    """
    from tqdm import tqdm

    from beltsync.errors import BeltsyncError
    from beltsync.sweep.cases import case, chunks
    from beltsync.sweep.runner import metric_columns
    from beltsync.sweep.schedulers import DaskScheduler, LocalScheduler, drive
    from beltsync.sweep.writer import PartStore, schema, write_atomic
    out = Path(out)
    identity = {"fingerprint": fingerprint(spec), "runs": spec.size, "chunk": spec.chunk}
    store = PartStore(out / "parts", schema(spec, metric_columns(spec)), identity)
    if store.exists() and not resume:
        raise BeltsyncError(f"--out {out}: holds the parts of an unfinished sweep; "
                            "continue it with --resume, or remove the folder "
                            f"{store.folder}")
    if resume and not store.exists() and _finished(out, identity):
        return json.loads((out / "summary.json").read_text())
    done = store.open()
    resumed = store.rows
    todo = spec.size - resumed

    def batches():
        for start, stop in chunks(spec):
            missing = [i for i in range(start, stop) if not done[i]]
            if missing:
                yield [case(spec, i) for i in missing]

    chosen = (DaskScheduler(address, jobs) if scheduler == "dask" else LocalScheduler(jobs))
    start = time.perf_counter()
    cpu_start = _cpu_seconds()
    try:
        with chosen as running:
            bar = tqdm(total=spec.size, initial=resumed, unit="run",
                       disable=not progress, dynamic_ncols=True,
                       desc=f"sweep {spec.name} ({running.name}, {running.workers} workers)")
            try:
                drive(spec, running, store.write, bar.update, batches=batches())
            finally:
                bar.close()
        seconds = time.perf_counter() - start
        cpu = _cpu_seconds() - cpu_start
        files, reasons = store.merge(out)
    except KeyboardInterrupt:
        raise SweepInterrupted(f"{store.rows} of {spec.size} runs are kept in "
                               f"{store.folder}; the same command with --resume runs the "
                               "others") from None
    summary = {"study": spec.name, "runs": spec.size, "seconds": seconds,
               "runs_per_s": todo / seconds if seconds > 0 and todo else None,
               "cpu_s_per_run": cpu / todo if scheduler == "local" and todo else None,
               "fingerprint": identity["fingerprint"], "resumed": resumed,
               "scheduler": scheduler, "workers": running.workers,
               "stop_reasons": dict(sorted(reasons.items())),
               "failures": sum(n for reason, n in reasons.items()
                               if reason not in ("stop_time", "condition")),
               "files": {kind: str(path) for kind, path in files.items()}}
    write_atomic(out / "summary.json", (json.dumps(summary, indent=2) + "\n").encode())
    store.remove()               # after the summary: a kill before it leaves the parts
    return summary


def _finished(out: Path, identity: dict) -> bool:
    """Whether `out` holds the finished table of the sweep `identity` (its summary's
    fingerprint and run count, and both files)."""
    try:
        summary = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        return False
    return (isinstance(summary, dict) and summary.get("fingerprint") == identity["fingerprint"]
            and summary.get("runs") == identity["runs"]
            and (out / "runs.parquet").exists() and (out / "runs.csv").exists())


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
