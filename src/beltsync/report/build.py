"""``beltsync report``: read a study, run it, write its PDF.

Everything is computed first (figures into a scratch folder that is removed at the
end), then the PDF is built into a temporary file beside the target and moved into
place only when complete: a run that fails, or a PDF that cannot be built, leaves any
earlier report intact and no temporary file behind.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from beltsync.report import loops, sections
from beltsync.report.compute import compute
from beltsync.report.document import Document
from beltsync.report.extensions import active
from beltsync.report.study import Study, load_study
from beltsync.report.study import sections as study_sections
from beltsync.report.tune_report import is_tuning_study, tune_report
from beltsync.resources import find_study
from beltsync.sim.semantics import TROUBLE_REASONS

__all__ = ["SECTION_WRITERS", "make_report", "render"]

#: The report's own section name -> the function that writes it (a study extension's
#: sections come with their writers: :mod:`beltsync.report.extensions`).
SECTION_WRITERS = {
    "diagram": sections.diagrams,
    "composites": sections.composites,
    "parameters": sections.parameters,
    "step": sections.step,
    "bode": loops.bode,
    "signals": sections.signals,
    "metrics": sections.metrics,
}


def render(outcome, output: Path, command: str) -> int:
    """Write the PDF of a computed study to `output`; returns the number of pages."""
    study = outcome.study
    # In the paper's study the paper's own tables and figures keep their numbers
    # (Table 3, Figure 9); the report's others are numbered R1, R2, ...
    own = any(extension.numbers_own for extension, _ in active(study))
    doc = Document(study.title, subject=f"beltsync study {study.name}",
                   prefix="R" if own else "")
    sections.front(doc, outcome, command)
    writers = study_sections()
    for name in study.include:
        (SECTION_WRITERS.get(name) or writers[name][2])(doc, outcome)
    return doc.write(output)


def make_report(study: Study | str | Path | None = None, output: str | Path | None = None,
                seeds: int | None = None, progress: bool = True,
                jobs: int = 0, on_trouble=None) -> tuple[Path, int]:
    """Run `study` (a study file, default ``studies/paper.yaml``) and write its PDF.

    Parameters
    ----------
    study : Study or path, optional
        The study, or its file.
    output : path, optional
        The PDF to write; default ``reports/beltsync-report.pdf`` for the paper's
        study, else ``reports/<study name>.pdf``.
    seeds : int, optional
        Noise realisations per paper configuration (default: the study's).
    progress : bool
        Write progress to stderr.
    jobs : int
        Processes for the paper's engagements (0: all cores).
    on_trouble : callable, optional
        Called as ``on_trouble(run_name, stop_reason, message)`` for each of the study's
        runs that ended in trouble (``flag``, ``nonfinite``, ``failed``); the report is
        written all the same, with the run's message in its Results.

    Returns
    -------
    (Path, int)
        The PDF written and its number of pages.
    """
    if not isinstance(study, Study):
        if is_tuning_study(find_study(study)):
            return tune_report(find_study(study), output, progress=progress)
        study = load_study(study)
    if output is None:
        output = Path("reports") / ("beltsync-report.pdf" if study.name == "paper"
                                    else f"{study.name}.pdf")
    output = Path(output)
    command = f"beltsync report {sections.relative(study.file)}"
    for extension, spec in active(study):
        if extension.rerun_options is not None:
            command += extension.rerun_options(spec, seeds)
    command += f" -o {output}"
    with tempfile.TemporaryDirectory(prefix="beltsync-report-") as scratch:
        outcome = compute(study, Path(scratch), seeds=seeds, progress=progress, jobs=jobs)
        if on_trouble is not None:
            for run in outcome.runs:
                if run.result.stop_reason in TROUBLE_REASONS:
                    on_trouble(run.entry.name, run.result.stop_reason, run.result.message)
        if progress:
            sys.stderr.write(f"  report: writing {output}\n")
        pages = render(outcome, output, command)
    return output, pages
