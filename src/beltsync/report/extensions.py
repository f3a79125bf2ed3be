"""Study extensions: study-file keys that other distributions add, with the report
sections they ask for and the runs behind them (the extension point
``beltsync.studies``, :mod:`beltsync.extensions`).

The paper's application adds two (``paper:``, the reproduction's engagements, and
``guidance:``, the guidance laws compared; :mod:`beltsync_assembly_line.report`); the
report reads them as it reads its own keys, and knows nothing of what they hold.

An entry point of the group, named for the key, gives a :class:`StudyExtension`. Its
hooks are called with the parsed value (`spec`: whatever :attr:`StudyExtension.parse`
returned) and the report's :class:`~beltsync.report.compute.Outcome`; what its runs
give is kept in ``outcome.extras[key]``. The report's own sections are placed by
:data:`CORE_ORDER`; an extension's are placed by their :attr:`Section.order` among
them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from beltsync.extensions import entries

__all__ = ["STUDIES_GROUP", "CORE_ORDER", "Section", "StudyExtension", "study_extensions",
           "active", "notes"]

#: The extension point's entry point group.
STUDIES_GROUP = "beltsync.studies"

#: The report's own sections and their places (an extension's section with order 30
#: comes between 'composites' and 'parameters').
CORE_ORDER = {"diagram": 10, "composites": 20, "parameters": 40, "step": 50, "bode": 60,
              "signals": 70, "metrics": 80}


@dataclass(frozen=True)
class Section:
    """A report section an extension writes.

    Attributes
    ----------
    name : str
        What a study's ``include:`` calls it.
    writer : callable
        ``writer(doc, outcome)``: writes it into the
        :class:`~beltsync.report.document.Document`.
    order : float
        Its place among the sections (:data:`CORE_ORDER`).
    needs : tuple of str
        The study-file keys of which one must be given to include it (default: the
        extension's key).
    """

    name: str
    writer: Callable
    order: float
    needs: tuple = ()


@dataclass(frozen=True)
class StudyExtension:
    """A study-file key and what the report does with it.

    Attributes
    ----------
    key : str
        The top-level key of the study file.
    parse : callable
        ``parse(value, base, file, study_name) -> spec``: the key's value checked
        (`base` the study file's folder; a problem is a
        :class:`~beltsync.errors.DiagramError` naming `file`, the line and the field).
    schema : callable
        ``schema() -> dict``: the JSON Schema of the key's value (in the study schema).
    sections : tuple of Section
        The sections it writes.
    compute : callable, optional
        ``compute(spec, outcome, seeds, progress, jobs)``: the runs its sections show,
        kept in ``outcome.extras[key]`` (`seeds`: the report's ``--seeds``, or None).
    diagrams : callable, optional
        ``diagrams(spec) -> [(path, what, label)]``: diagrams the 'diagram' and
        'composites' sections draw first (`what` opens the caption, `label` replaces the
        figure's number, or None); an extension that gives them satisfies those
        sections' need of ``runs:``.
    default_model : callable, optional
        ``default_model(spec) -> Model``: the diagram a ``choices:`` entry's
        ``param:`` is read from when it names none.
    setup_rows : callable, optional
        ``setup_rows(spec, outcome) -> [[item, value], ...]``: rows of the report's
        setup table.
    rerun_options : callable, optional
        ``rerun_options(spec, seeds) -> str``: options of the ``beltsync report``
        command the setup table prints (``" --seeds 20"``).
    notes : callable, optional
        ``notes(place, spec, doc, outcome, item)``: a paragraph of the extension's in a
        section of the report's own: ``place`` ``"step"`` (before the linear analyses;
        `item` None) or ``"bode"`` (after each loop's heading; `item` the
        :class:`~beltsync.report.compute.LoopOutcome`).
    numbers_own : bool
        Its sections carry the labels of a paper's own tables and figures, so that the
        report numbers its other ones R1, R2, ...
    """

    key: str
    parse: Callable
    schema: Callable
    sections: tuple = ()
    compute: Callable | None = None
    diagrams: Callable | None = None
    default_model: Callable | None = None
    setup_rows: Callable | None = None
    rerun_options: Callable | None = None
    notes: Callable | None = None
    numbers_own: bool = False


def study_extensions() -> dict:
    """``{key: StudyExtension}`` of the installed study extensions."""
    return entries(STUDIES_GROUP)


def active(study) -> list:
    """``[(extension, spec)]`` of the extensions `study` gives a key of, in the order
    of their keys."""
    known = study_extensions()
    return [(known[key], spec) for key, spec in sorted(study.extensions.items())]


def notes(place: str, doc, outcome, item=None) -> None:
    """Every active extension's paragraph at `place` (:attr:`StudyExtension.notes`)."""
    for extension, spec in active(outcome.study):
        if extension.notes is not None:
            extension.notes(place, spec, doc, outcome, item)
