"""``beltsync report [STUDY]``: run a study and write its PDF report."""

from __future__ import annotations

import sys

from beltsync import api
from beltsync.cli.options import add_allow_path
from beltsync.errors import one_line

__all__ = ["add_command", "run"]

#: Exit status of a report with runs that ended in trouble (the PDF is written).
EXIT_TROUBLE = 3


def add_command(subparsers) -> None:
    """Register ``report`` on the command's `subparsers`."""
    report = subparsers.add_parser("report", help="run a study and write its PDF report "
                                   "(default: the paper's study)")
    report.add_argument("study", nargs="?", help="a study file or a packaged study's name "
                        "(paper, dc_motor; default paper)")
    report.add_argument("-o", "--output", metavar="FILE.pdf",
                        help="the PDF (default reports/beltsync-report.pdf for the paper's "
                        "study, reports/STUDY.pdf otherwise)")
    report.add_argument("--seeds", type=int, help="noise realisations per paper "
                        "configuration (default: the study's)")
    report.add_argument("--quiet", action="store_true", help="no progress on stderr")
    add_allow_path(report)
    report.set_defaults(run=run)


def run(args) -> int:
    """Write the report; returns 0, or 3 if one of its runs ended in trouble."""
    troubled = []
    path, pages = api.make_report(args.study, args.output, seeds=args.seeds,
                                  progress=not args.quiet,
                                  on_trouble=lambda *run: troubled.append(run),
                                  allow_paths=args.allow_path)
    print(f"wrote {path} ({pages} pages)")
    if not troubled:
        return 0
    sys.stdout.flush()
    name, reason, message = troubled[0]
    more = f" (and {len(troubled) - 1} more runs)" if len(troubled) > 1 else ""
    sys.stderr.write(f"beltsync: {one_line(str(path))}: run {one_line(name)!r} ended with "
                     f"{reason}: {one_line(message)}{more}\n")
    return EXIT_TROUBLE
