"""The PDF report of a tuning study (``beltsync report TUNING.yaml``): what was tuned
toward what, the search, the before/after table, the responses with the step envelope,
the history, and the tuned values as ``--set`` lines (:mod:`beltsync.tune`)."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from beltsync.diagram.limits import MAX_FILE_BYTES
from beltsync.report.compute import versions
from beltsync.report.document import Document
from beltsync.report.sections import relative
from beltsync.tune import load_tuning, tune
from beltsync.tune.output import write_outputs

__all__ = ["is_tuning_study", "tune_report"]


def is_tuning_study(path) -> bool:
    """Whether the YAML file `path` is a tuning study (its first key is ``tune:``).
    Reads at most :data:`~beltsync.diagram.limits.MAX_FILE_BYTES` + 1 characters: a
    larger file (``/dev/zero``) is then refused by the study's loader, in one line."""
    try:
        with open(path, encoding="utf-8", errors="replace") as handle:
            head = handle.read(MAX_FILE_BYTES + 1)
            for line in head.splitlines():
                stripped = line.strip()
                if stripped and not stripped.startswith("#"):
                    return stripped.split(":", 1)[0].strip() == "tune"
    except OSError:
        return False
    return False


def format_number(value) -> str:
    from beltsync.tune.output import format_number as text
    return text(value)


def tune_report(path, output=None, progress: bool = True) -> tuple[Path, int]:
    """Run the tuning study in `path` and write its PDF (default
    ``reports/<name>.pdf``); returns the PDF and its number of pages."""
    from datetime import datetime, timezone

    spec = load_tuning(path)
    output = Path(output) if output is not None else Path("reports") / f"{spec.name}.pdf"
    started = datetime.now(timezone.utc)

    def say(line: str) -> None:
        sys.stderr.write(f"\r  report: {line}")
        sys.stderr.flush()
    outcome = tune(spec, progress=say if progress else None)
    if progress:
        sys.stderr.write(f"\n  report: writing {output}\n")
    with tempfile.TemporaryDirectory(prefix="beltsync-tune-") as scratch:
        files = write_outputs(outcome, Path(scratch))
        doc = Document(f"Tuning study {spec.name}", subject=f"beltsync tuning {spec.name}")
        doc.paragraph(f"Tuning study {spec.name}", "title")
        doc.paragraph(f"beltsync report of the tuning study '{spec.name}' "
                      f"({relative(spec.file)}), {started:%Y-%m-%d %H:%M} UTC", "subtitle")
        if spec.description:
            doc.paragraph(" ".join(spec.description.split()))
        doc.heading("Setup", 1)
        rows = [["item", "value"], ["study file", relative(spec.file)],
                ["diagram", relative(spec.diagram)],
                ["rerun with", f"beltsync report {relative(spec.file)} -o {output}"],
                ["optimizer", f"{spec.method}, at most {spec.max_evaluations} evaluations, "
                              f"tolerance {spec.tolerance:g}"],
                ["scenarios", f"{len(spec.scenarios)} ("
                              + ", ".join(s.name for s in spec.scenarios[:6])
                              + f"{', ...' if len(spec.scenarios) > 6 else ''}), objective "
                              f"combined by {spec.combine}, constraints by their worst"],
                ["fixed overrides", ", ".join(f"{k}={v}" for k, v in spec.overrides.items())
                 or "none"]]
        rows += [[name, version] for name, version in versions().items()]
        doc.table(rows, "What was run: the study, its diagram and search, and the "
                        "software.", col_widths=[0.25, 0.75], align=["left", "left"])
        doc.heading("Result", 1)
        a, b = outcome.initial, outcome.best
        doc.paragraph(f"The search ended {outcome.status.replace('_', ' ')} after "
                      f"{outcome.evaluations} evaluations ({outcome.failures} failed: "
                      f"counted infeasible and logged); {outcome.message}. The tuned "
                      f"values are {'feasible' if b.feasible else 'NOT feasible'}: every "
                      "constraint's slack is >= 0 when it is met.", "lead")
        table = [["", "initial", "tuned"]]
        table += [[n, format_number(a.values[n]), format_number(b.values[n])]
                  for n in a.values]
        table.append(["objective (" + " + ".join(
            (f"{t.weight:g} " if t.weight != 1 else "") + t.name for t in spec.objective)
            + ")", format_number(a.objective), format_number(b.objective)])
        table += [[f"slack of {n}", format_number(a.slacks.get(n)),
                   format_number(b.slacks[n])] for n in b.slacks]
        doc.table(table, "The parameters, the objective and each constraint's slack, "
                         "before and after.", col_widths=[0.5, 0.25, 0.25])
        doc.paragraph("As --set options: " + " ".join(outcome.set_lines()), "mono")
        if "responses" in files:
            doc.figure(files["responses"], "The signals the study measures (its first "
                       "scenario): initial values dashed, tuned solid; dotted lines: "
                       "the step envelope and signal bounds. Time in s.",
                       max_height_fraction=0.5)
        doc.figure(files["history_figure"], "The search: the objective of every "
                   "candidate (dots feasible, crosses infeasible) and the objective of "
                   "the best so far by the feasibility rule (line; it rises where a "
                   "candidate with a smaller violation, or the first feasible one, is "
                   "found), against the evaluation.", max_height_fraction=0.4)
        pages = doc.write(output)
    return output, pages
