"""Where a sweep's chunks run: processes of this machine, or a Dask cluster.

Both schedulers keep a bounded window of chunks (two per worker) in flight or finished
and waiting to be written, and write the finished chunks in index order (a chunk that
finishes early waits for the ones before it, inside the window), so the table is the same on any scheduler and memory does not
grow with the sweep. A chunk whose worker dies becomes rows with stop reason
``error``: no run is lost.
"""

from __future__ import annotations

import logging
import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as wait_futures

from beltsync.errors import BeltsyncError
from beltsync.sweep.cases import cases, chunks
from beltsync.sweep.runner import run_chunk

__all__ = ["LocalScheduler", "DaskScheduler", "drive"]


class LocalScheduler:
    """Chunks in `jobs` processes of this machine (0: one per core)."""

    name = "local"

    def __init__(self, jobs: int = 0):
        self.workers = jobs or os.cpu_count() or 1

    def __enter__(self):
        self._pool = ProcessPoolExecutor(max_workers=self.workers)
        return self

    def __exit__(self, *exc):
        self._pool.shutdown(wait=True, cancel_futures=True)

    def submit(self, spec, batch):
        return self._pool.submit(run_chunk, spec, batch)

    def wait(self, futures):
        done, _ = wait_futures(futures, return_when=FIRST_COMPLETED)
        return done


class DaskScheduler:
    """Chunks on Dask distributed workers: the scheduler at `address`, or a
    ``LocalCluster`` of `jobs` single-threaded worker processes (0: one per core)."""

    name = "dask"

    def __init__(self, address: str | None = None, jobs: int = 0):
        self.address, self.jobs = address, jobs

    def __enter__(self):
        from distributed import Client, LocalCluster
        self._cluster = None
        if self.address:
            try:
                self._client = Client(self.address, timeout="20s")
            except (OSError, TimeoutError) as error:
                raise BeltsyncError(f"--address {self.address}: cannot reach a Dask "
                                    f"scheduler there ({error})") from None
        else:
            self._cluster = LocalCluster(n_workers=self.jobs or os.cpu_count() or 1,
                                         threads_per_worker=1, processes=True,
                                         dashboard_address=None,
                                         silence_logs=logging.ERROR)
            self._client = Client(self._cluster)
        threads = sum(self._client.nthreads().values())
        self.workers = max(threads, 1)
        return self

    def __exit__(self, *exc):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def submit(self, spec, batch):
        return self._client.submit(run_chunk, spec, batch, pure=False)

    def wait(self, futures):
        from distributed import wait
        return set(wait(list(futures), return_when="FIRST_COMPLETED").done)


def _failed_rows(batch, error) -> list:
    text = " ".join(str(error).split()) or type(error).__name__
    return [{"index": case.index, "diagram": case.diagram, **case.values, "seed": case.seed,
             "stop_reason": "error",
             "stop_time": None,
             "message": f"the worker running this chunk failed: {type(error).__name__}: {text}"}
            for case in batch]


def drive(spec, scheduler, write, progress=None) -> None:
    """Run every chunk of `spec` on `scheduler` (entered), calling ``write(rows)`` in
    index order and ``progress(n)`` with the number of runs each finished chunk held."""
    window = 2 * scheduler.workers
    pending = {}                 # future -> (start, batch)
    finished = {}                # start -> rows, waiting for the chunks before them
    order = chunks(spec)
    next_start = 0
    exhausted = False
    while pending or not exhausted:
        while not exhausted and len(pending) + len(finished) < window:
            try:
                start, stop = next(order)
            except StopIteration:
                exhausted = True
                break
            batch = cases(spec, start, stop)
            pending[scheduler.submit(spec, batch)] = (start, batch)
        if not pending:
            break
        for future in scheduler.wait(pending):
            start, batch = pending.pop(future)
            try:
                rows = future.result()
            except Exception as error:  # noqa: BLE001 - a dead worker loses no row
                rows = _failed_rows(batch, error)
            finished[start] = rows
            if progress is not None:
                progress(len(rows))
        while next_start in finished:
            rows = finished.pop(next_start)
            write(rows)
            next_start += len(rows)
