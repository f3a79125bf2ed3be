"""Studies from Python: ``load_study``, ``make_report``.

(The paper's reproduction, ``reproduce`` and ``paper_study``, is the application's:
:mod:`beltsync_assembly_line.api`.)"""

from __future__ import annotations

from pathlib import Path

from beltsync.api import arguments
from beltsync.api.errors import user_errors

__all__ = ["load_study", "make_report"]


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
