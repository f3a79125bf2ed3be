"""The application's Python API: the paper's reproduction and the capture studies
(what ``beltsync reproduce`` and ``beltsync capture`` call), beside the toolbox's
:mod:`beltsync.api`.

Errors leave as :class:`beltsync.DiagramError`, as the toolbox's do
(:func:`beltsync.api.errors.user_errors`). The capture studies need the ``sweep`` extra
(:func:`beltsync.api.missing_extra` says what of it is missing).
"""

from __future__ import annotations

from pathlib import Path

from beltsync.api import arguments
from beltsync.api.errors import user_errors

__all__ = ["reproduce", "reproduce_table_text", "paper_study", "load_capture",
           "run_capture", "capture_configurations", "check_logged"]


@user_errors
def reproduce(scenarios=None, seeds: int = 20, out=None, progress: bool = False,
              allow_paths=None) -> dict:
    """The paper's Table 3 (configurations 1-5, seed 1 and `seeds` more realisations)
    beside the paper's, and Figures 9-15 if `out` is given (``beltsync reproduce``).

    Parameters
    ----------
    scenarios : path, optional
        A scenario file (default the packaged ``diagrams/scenarios.yaml``).
    seeds : int
        Other noise realisations per configuration.
    out : path, optional
        Folder for the figures and ``reproduce.json``.
    progress : bool
        Progress lines on stdout.
    allow_paths : list of path, optional
        Folders the scenarios' diagram's data files may be in besides each diagram's own
        (``--allow-path``), allowed to every load of the call.

    Returns
    -------
    dict
        What ``beltsync reproduce --json`` prints.
    """
    import json

    from beltsync.errors import DiagramError
    from beltsync_assembly_line.paper.reproduce import reproduce as run
    from beltsync_assembly_line.paper.scenarios import load_scenarios
    from beltsync.sim.results import write_atomic
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 0:
        raise DiagramError(f"--seeds {seeds}: expected a whole number >= 0")
    with arguments.allowing(allow_paths):
        loaded = load_scenarios(scenarios)
        check_logged(loaded.diagram)
        report = run(loaded, seeds=seeds, out=None if out is None else Path(out),
                     progress=progress)
    if out is not None:
        write_atomic(Path(out) / "reproduce.json",
                     lambda handle: json.dump(report, handle, indent=2), text=True)
    return report


def check_logged(diagram) -> None:
    """The scenarios' `diagram` logs the signals Table 3 is measured on (else a worker's
    KeyError, not a line naming the diagram)."""
    from beltsync.analysis.engagement import ENGAGEMENT_SIGNALS
    from beltsync.diagram.resolve import load_model
    from beltsync.errors import DiagramError
    logged = load_model(diagram).log
    missing = [name for name in ENGAGEMENT_SIGNALS if name not in logged]
    if missing:
        raise DiagramError(f"reproduce measures Table 3 on the logged signals "
                           f"{', '.join(ENGAGEMENT_SIGNALS)}; the diagram does not log "
                           f"{', '.join(missing)}", file=str(diagram), field="log")


def reproduce_table_text(report: dict) -> str:
    """Table 3 of :func:`reproduce`'s `report`, ours beside the paper's with the
    deviations, as ``beltsync reproduce`` prints it ('*' marks a cell outside
    tolerance)."""
    from beltsync_assembly_line.paper.reproduce import table_text
    return table_text(report)


@user_errors
def paper_study(name: str, scenarios=None, seeds: int = 20, progress: bool = True,
                out=None, allow_paths=None) -> tuple[dict, str]:
    """Run a study behind Table 2 (``beltsync reproduce --study NAME``; minutes).

    Parameters
    ----------
    name : {"select", "sensitivity", "elbow", "fold", "feedforward"}
        The study (docs/reproduction.md).
    scenarios : path, optional
        A scenario file (default the packaged ``diagrams/scenarios.yaml``).
    seeds : int
        Noise seeds per configuration.
    progress : bool
        Progress lines.
    out : path, optional
        Folder for the study's files.
    allow_paths : list of path, optional
        Folders the scenarios' diagram's data files may be in besides each diagram's own
        (``--allow-path``), allowed to every load of the call.

    Returns
    -------
    (dict, str)
        What ``--json`` prints, and the readable text.
    """
    from beltsync_assembly_line.paper.scenarios import load_scenarios
    from beltsync_assembly_line.paper.studies import run_study
    with arguments.allowing(allow_paths):
        return run_study(name, load_scenarios(scenarios), seeds=seeds,
                         progress=progress, out=out)


@user_errors
def load_capture(path="capture", allow_paths=None):
    """A capture study, read and checked (:class:`beltsync_assembly_line.capture.study.CaptureStudy`):
    a study file, or a packaged study's name (default ``capture``:
    ``studies/capture.yaml``). A packaged study's output folder (its ``out:``, relative
    to the packaged ``studies/``) is taken relative to the current folder instead, so
    that an installed package is never written into: ``../reports/capture`` becomes
    ``./reports/capture``. `allow_paths` are folders its diagrams' data files may be in
    (``--allow-path``; its sweeps keep them)."""
    import dataclasses
    import os
    from pathlib import Path

    from beltsync_assembly_line.capture.study import load_capture as load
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
    :func:`beltsync_assembly_line.capture.study.run_capture`'s outcome (``text``: the summary) with
    ``out``, the folder written."""
    import dataclasses
    from pathlib import Path

    from beltsync_assembly_line.capture.study import run_capture as run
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
    from beltsync_assembly_line.capture.report import parse_guidance
    from beltsync_assembly_line.capture.runs import configuration_rows, configuration_text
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
