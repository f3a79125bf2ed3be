"""Where a sweep's chunks run: processes of this machine, or a Dask cluster.

Both schedulers keep a bounded window of chunks in flight (two per worker) and hand
each chunk's rows on as soon as it finishes (the part files of
:class:`~beltsync.sweep.writer.PartStore` put them in index order later), so memory
does not grow with the sweep and a crash loses only the chunks running. A worker that
dies costs only its chunks' time: on this machine the pool is started again and the
chunks it held are run again (:data:`ATTEMPTS` times at most); Dask runs a lost
worker's chunks again on its own. A chunk that still fails becomes rows with stop
reason ``error``: no run is lost. The local workers ignore Ctrl-C (the sweep's own
process stops them), so an interrupt prints no worker's traceback.
"""

from __future__ import annotations

import logging
import os
import signal
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as wait_futures
from concurrent.futures.process import BrokenProcessPool

from beltsync.errors import BeltsyncError
from beltsync.sweep.cases import cases, chunks
from beltsync.sweep.runner import run_chunk

__all__ = ["LocalScheduler", "DaskScheduler", "drive", "ATTEMPTS"]

#: Times a chunk is given to a worker before its runs become error rows (a chunk whose
#: worker died is run again: the death may be another chunk's, or the machine's).
ATTEMPTS = 3


def _ignore_interrupts() -> None:
    """A local worker's start: Ctrl-C is for the sweep's process, which ends the
    workers itself (else every worker prints its KeyboardInterrupt traceback)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _quiet_interrupts(dask_worker=None) -> None:
    """A LocalCluster worker's Ctrl-C ignored (the sweep's or search's process closes
    the cluster itself, else each worker prints its KeyboardInterrupt traceback); run
    on every worker, in its main thread."""
    import threading
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalScheduler:
    """Chunks in `jobs` processes of this machine (0: one per core)."""

    name = "local"

    def __init__(self, jobs: int = 0):
        self.workers = jobs or os.cpu_count() or 1

    def _start(self) -> None:
        self._pool = ProcessPoolExecutor(max_workers=self.workers,
                                         initializer=_ignore_interrupts)

    def __enter__(self):
        self._start()
        return self

    def __exit__(self, kind, *exc):
        if kind is None:
            self._pool.shutdown(wait=True, cancel_futures=True)
        else:                 # an interrupt or an error: the running chunks are dropped
            self._stop()

    def _stop(self) -> None:
        processes = list((getattr(self._pool, "_processes", None) or {}).values())
        self._pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            if process.is_alive():
                process.kill()
        for process in processes:
            process.join(timeout=5)

    def submit(self, spec, batch):
        return self._pool.submit(run_chunk, spec, batch)

    def retry(self, spec, batch, error):
        """The future of `batch` given again after `error`, or None if `error` is not a
        lost worker (a dead worker breaks the whole pool: it is started again)."""
        if not isinstance(error, BrokenProcessPool):
            return None
        try:
            return self.submit(spec, batch)
        except (BrokenProcessPool, RuntimeError):
            self._stop()
            self._start()
            return self.submit(spec, batch)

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
                                         # a free port: None means 8787,
                                         # whose being taken is a UserWarning
                                         dashboard_address=":0",
                                         silence_logs=logging.ERROR)
            self._client = Client(self._cluster)
            self._client.run(_quiet_interrupts)
        self.client = self._client         # for other work on the same cluster (tune)
        threads = sum(self._client.nthreads().values())
        self.workers = max(threads, 1)
        return self

    def __exit__(self, *exc):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def submit(self, spec, batch):
        return self._client.submit(run_chunk, spec, batch, pure=False)

    def retry(self, spec, batch, error):
        """None: Dask has run a lost worker's chunk again already (up to its
        ``distributed.scheduler.allowed-failures``); what fails after that is rows."""
        return None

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


def drive(spec, scheduler, write, progress=None, batches=None) -> None:
    """Run `batches` (lists of cases; default every chunk of `spec`) on `scheduler`
    (entered), calling ``write(rows)`` with each chunk's rows as it finishes and
    ``progress(n)`` with the number of runs it held. At most two chunks per worker are
    in flight. A chunk whose worker died is given again (``scheduler.retry``) up to
    :data:`ATTEMPTS` times; then, as any chunk whose call fails, its runs are rows with
    stop reason ``error`` and the failure as message."""
    if batches is None:
        batches = (cases(spec, start, stop) for start, stop in chunks(spec))
    batches = iter(batches)
    window = 2 * scheduler.workers
    pending = {}                 # future -> (batch, attempts so far)
    exhausted = False
    while pending or not exhausted:
        while not exhausted and len(pending) < window:
            batch = next(batches, None)
            if batch is None:
                exhausted = True
                break
            pending[scheduler.submit(spec, batch)] = (batch, 1)
        if not pending:
            break
        for future in scheduler.wait(pending):
            batch, attempts = pending.pop(future)
            try:
                rows = future.result()
            except Exception as error:  # noqa: BLE001 - a dead worker loses no row
                again = (scheduler.retry(spec, batch, error)
                         if attempts < ATTEMPTS and hasattr(scheduler, "retry") else None)
                if again is not None:
                    pending[again] = (batch, attempts + 1)
                    continue
                rows = _failed_rows(batch, error)
            write(rows)
            if progress is not None:
                progress(len(rows))
