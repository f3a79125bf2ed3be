"""What the application's study keys hold in a study and in its report's outcome: the
parsed ``paper:`` and ``guidance:`` keys (``study.extensions``) and their runs
(``outcome.extras``; :mod:`beltsync.report.extensions`), for the sections that show
them.
"""

from __future__ import annotations

__all__ = ["paper_spec", "paper_run", "paper_seeds", "fold_run", "guidance_spec",
           "guidance_run"]


def paper_spec(study):
    """The study's ``paper:`` (:class:`~beltsync_assembly_line.report.studies.PaperSpec`),
    or None."""
    return study.extensions.get("paper")


def _paper_extras(outcome) -> dict:
    return outcome.extras.get("paper") or {}


def paper_run(outcome) -> dict | None:
    """:func:`beltsync_assembly_line.paper.reproduce.reproduce`'s report of the paper's
    engagements, or None (not run: no section asked for them)."""
    return _paper_extras(outcome).get("report")


def paper_seeds(outcome) -> int | None:
    """The noise seeds per configuration the paper's engagements ran with."""
    return _paper_extras(outcome).get("seeds")


def fold_run(outcome) -> dict | None:
    """:func:`beltsync_assembly_line.paper.fold.fold_study`'s result (profiles kept), or
    None."""
    return _paper_extras(outcome).get("fold")


def guidance_spec(study):
    """The study's ``guidance:`` (:class:`~beltsync_assembly_line.capture.report.GuidanceSpec`),
    or None."""
    return study.extensions.get("guidance")


def guidance_run(outcome) -> dict | None:
    """:func:`beltsync_assembly_line.capture.report.compute_guidance`'s result, or None."""
    return outcome.extras.get("guidance")
