"""``beltsync view FILE [-o view.html]``: run a diagram and write its interactive view,
one self-contained HTML page (docs/view.md)."""

from __future__ import annotations

import sys

from beltsync import api
from beltsync.cli.check import EXAMPLES
from beltsync.cli.options import add_model_arguments, parse_set_options, tell
from beltsync.errors import one_line

__all__ = ["add_command", "run", "ENGINES"]

#: Exit status of a run that ended in trouble (the page is written all the same).
EXIT_TROUBLE = 3
#: The engines ``view`` and ``serve`` run with (as ``simulate``'s).
ENGINES = ("auto", "compiled", "python", "reference")


def add_command(subparsers) -> None:
    """Register ``view`` on the command's `subparsers`."""
    parser = subparsers.add_parser("view", help="run a diagram and write its interactive "
                                   "view: one self-contained HTML file (docs/view.md)")
    add_model_arguments(parser, EXAMPLES)
    parser.add_argument("-o", "--output", default="view.html", metavar="FILE.html",
                        help="the page (default view.html)")
    parser.add_argument("--engine", choices=ENGINES, default="auto",
                        help="as for simulate (default auto)")
    parser.set_defaults(run=run)


def run(args) -> int:
    """Write the view of the diagram of `args`; returns 0, or 3 for a run that ended
    in trouble (the page, which says so, is written all the same)."""
    path, result = api.write_view(args.file, args.output, set=parse_set_options(args.set),
                                  library=args.library, engine=args.engine, progress=tell,
                                  allow_paths=args.allow_path)
    print(f"wrote {path}: {result.message}")
    if result.ok:
        return 0
    sys.stdout.flush()
    sys.stderr.write(f"beltsync: {one_line(result.model.file)}: the run ended with "
                     f"{result.stop_reason}: {one_line(result.message)}\n")
    return EXIT_TROUBLE
