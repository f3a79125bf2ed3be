"""Sweeps and capture studies from Python (``beltsync sweep``, ``beltsync capture``).

Both need the ``sweep`` extra (pyarrow, tqdm; dask[distributed] for the Dask
scheduler): :func:`missing_extra` says what of it is missing.
"""

from __future__ import annotations

from beltsync.api import arguments
from beltsync.api.errors import user_errors

__all__ = ["load_sweep", "run_sweep", "missing_extra", "load_capture", "run_capture",
           "capture_configurations"]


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
    from beltsync.api import arguments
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


@user_errors
def load_capture(path="capture", allow_paths=None):
    """A capture study, read and checked (:class:`beltsync.capture.study.CaptureStudy`):
    a study file, or a packaged study's name (default ``capture``:
    ``studies/capture.yaml``). A packaged study's output folder (its ``out:``, relative
    to the packaged ``studies/``) is taken relative to the current folder instead, so
    that an installed package is never written into: ``../reports/capture`` becomes
    ``./reports/capture``. `allow_paths` are folders its diagrams' data files may be in
    (``--allow-path``; its sweeps keep them)."""
    import dataclasses
    import os
    from pathlib import Path

    from beltsync.capture.study import load_capture as load
    from beltsync.resources import data_folder, find_study
    file = find_study(path)
    with arguments.allowing(allow_paths):
        study = load(file)
    packaged = data_folder("studies")
    if file.resolve().parent == packaged.resolve():
        relative = os.path.relpath(study.out, packaged.resolve().parent)
        if not relative.startswith(".."):
            study = dataclasses.replace(study, out=(Path.cwd() / relative).resolve())
    return study


@user_errors
def run_capture(study, out=None, jobs: int = 0, progress: bool = True,
                figures: bool = True, rerun: bool = False, scheduler: str = "local",
                address: str | None = None, allow_paths=None) -> dict:
    """Run the sweeps of capture `study` (from :func:`load_capture`) that have no stored
    table (all with `rerun`), then write its tables, figures (unless not `figures`) and
    summary into `out` (default the study's ``out:``); `allow_paths` as
    :func:`load_capture`'s, for the figures' and configurations' runs. Returns
    :func:`beltsync.capture.study.run_capture`'s outcome (``text``: the summary) with
    ``out``, the folder written."""
    import dataclasses
    from pathlib import Path

    from beltsync.capture.study import run_capture as run
    if out is not None:
        study = dataclasses.replace(study, out=Path(out).resolve())
    with arguments.allowing(allow_paths):
        outcome = run(study, jobs=jobs, progress=progress, figures=figures, rerun=rerun,
                      scheduler=scheduler, address=address)
    return {**outcome, "out": study.out}


@user_errors
def capture_configurations(path="capture", allow_paths=None) -> str:
    """The paper's five configurations under each law of the ``guidance:`` section of
    study file `path` (or the packaged study of that name), run in this process, as the
    table the comparison report opens with (``beltsync capture STUDY --configurations``);
    `allow_paths` as :func:`load_capture`'s."""
    from beltsync.capture.report import parse_guidance
    from beltsync.capture.runs import configuration_rows, configuration_text
    from beltsync.diagram.yamlio import LineDict, load_yaml
    from beltsync.errors import BeltsyncError
    from beltsync.resources import find_study
    path = find_study(path)
    top = load_yaml(path)
    if not isinstance(top, LineDict) or "guidance" not in top:
        raise BeltsyncError(f"{path}:1: guidance: expected a study file with a "
                            "'guidance:' section")
    with arguments.allowing(allow_paths):
        spec = parse_guidance(top["guidance"], path.resolve().parent, str(path),
                              str(top.get("study", "")))
        rows = configuration_rows(spec.capture.map_sweeps[0], spec.configurations,
                                  spec.laws)
    return configuration_text(rows)
