"""Studies and the paper from Python: ``load_study``, ``make_report``, ``reproduce``,
``reproduce_table_text``, ``paper_study``."""

from __future__ import annotations

from pathlib import Path

from beltsync.api import arguments
from beltsync.api.errors import user_errors

__all__ = ["load_study", "make_report", "reproduce", "reproduce_table_text", "paper_study"]


@user_errors
def load_study(source=None):
    """Read and check a study.

    Parameters
    ----------
    source : str or path, optional
        A study file or a packaged study's name (``"paper"``, ``"dc_motor"``); default
        the paper's study.

    Returns
    -------
    beltsync.report.study.Study
    """
    from beltsync.report.study import load_study as load
    from beltsync.resources import find_study
    return load(find_study(source))


@user_errors
def make_report(study=None, output=None, seeds: int | None = None,
                progress: bool = False, jobs: int = 0, on_trouble=None,
                allow_paths=None) -> tuple[Path, int]:
    """Run a study and write its PDF report (``beltsync report``).

    Parameters
    ----------
    study : str, path or Study, optional
        A study file, a packaged study's name, or :func:`load_study`'s result; default
        the paper's study.
    output : path, optional
        The PDF; default ``reports/beltsync-report.pdf`` for the paper's study, else
        ``reports/<study name>.pdf`` (relative to the working folder).
    seeds : int, optional
        Noise realisations per paper configuration (default: the study's).
    progress : bool
        Progress lines on stderr.
    jobs : int
        Processes for the paper's engagements (0: all cores).
    on_trouble : callable, optional
        Called as ``on_trouble(run_name, stop_reason, message)`` for each of the study's
        runs that ended in trouble (``flag``, ``nonfinite``, ``failed``: see
        :attr:`Result.ok`); the PDF is written all the same.
    allow_paths : list of path, optional
        Folders the study's diagrams' data files may be in besides each diagram's own
        (``--allow-path``), allowed to every load of the call.

    Returns
    -------
    (Path, int)
        The PDF and its number of pages.
    """
    from beltsync.report.build import make_report as build
    from beltsync.report.study import Study
    if seeds is not None and (isinstance(seeds, bool) or not isinstance(seeds, int)
                              or seeds < 0):
        from beltsync.errors import DiagramError
        raise DiagramError(f"--seeds {seeds}: expected a whole number >= 0")
    if output is not None and Path(output).suffix.lower() != ".pdf":
        from beltsync.errors import DiagramError
        raise DiagramError(f"-o {output}: expected a .pdf file")
    with arguments.allowing(allow_paths):
        if not isinstance(study, Study):
            from beltsync.report.tune_report import is_tuning_study
            from beltsync.resources import find_study
            if not is_tuning_study(find_study(study)):  # a tuning study: build runs it
                study = load_study(study)
        return build(study, output, seeds=seeds, progress=progress, jobs=jobs,
                     on_trouble=on_trouble)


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
    from beltsync.paper.reproduce import reproduce as run
    from beltsync.paper.scenarios import load_scenarios
    from beltsync.sim.results import write_atomic
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 0:
        raise DiagramError(f"--seeds {seeds}: expected a whole number >= 0")
    with arguments.allowing(allow_paths):
        loaded = load_scenarios(scenarios)
        _check_logged(loaded.diagram)
        report = run(loaded, seeds=seeds, out=None if out is None else Path(out),
                     progress=progress)
    if out is not None:
        write_atomic(Path(out) / "reproduce.json",
                     lambda handle: json.dump(report, handle, indent=2), text=True)
    return report


def _check_logged(diagram) -> None:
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
    from beltsync.paper.reproduce import table_text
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
    from beltsync.paper.scenarios import load_scenarios
    from beltsync.paper.studies import run_study
    with arguments.allowing(allow_paths):
        return run_study(name, load_scenarios(scenarios), seeds=seeds,
                         progress=progress, out=out)
