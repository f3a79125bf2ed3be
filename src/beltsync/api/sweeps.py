"""Sweeps from Python (``beltsync sweep``).

They need the ``sweep`` extra (pyarrow, tqdm; dask[distributed] for the Dask
scheduler): :func:`missing_extra` says what of it is missing.
"""

from __future__ import annotations

from beltsync.api import arguments
from beltsync.api.errors import user_errors

__all__ = ["load_sweep", "run_sweep", "missing_extra"]


def missing_extra(scheduler: str = "local") -> list:
    """The packages of the ``sweep`` extra that `scheduler` (``"local"`` or
    ``"dask"``) needs and cannot import (pip names)."""
    from beltsync.sweep import missing_extra as missing
    return missing(scheduler)


@user_errors
def load_sweep(study, max_runs: int | None = None, allow_paths=None):
    """The ``sweep:`` section of study file `study` (a path or a packaged study's name),
    read and checked (:class:`beltsync.sweep.spec.SweepSpec`); `max_runs` raises (or
    lowers) the limit on its runs (``--max-runs``), `allow_paths` are folders its
    diagrams' data files may be in (``--allow-path``)."""
    from beltsync.resources import find_study
    from beltsync.sweep import load_sweep as load
    max_runs = arguments.whole(max_runs, "max_runs", minimum=1)
    allow_paths = arguments.folders(allow_paths, "allow_paths")
    return load(find_study(study), max_runs=max_runs, allow_paths=allow_paths)


@user_errors
def run_sweep(spec, out, scheduler: str = "local", address: str | None = None,
              jobs: int = 0, progress: bool = True, resume: bool = False) -> dict:
    """Run every case of `spec` (from :func:`load_sweep`) and write ``runs.parquet``,
    ``runs.csv`` and ``summary.json`` into folder `out`
    (:func:`beltsync.sweep.run_sweep`: each finished chunk committed to ``OUT/parts``
    as it finishes; `resume` runs only the runs missing there); returns the summary."""
    from beltsync.sweep import run_sweep as run
    return run(spec, out, scheduler=scheduler, address=address, jobs=jobs,
               progress=progress, resume=resume)
