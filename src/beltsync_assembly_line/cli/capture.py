"""``beltsync capture STUDY.yaml``: run the sweeps of a capture study that have no
stored table, then write its tables, figures and summary (docs/guidance.md);
``--configurations``: print the paper's five configurations under each law of the
study's ``guidance:`` section and nothing else. (``python -m beltsync_assembly_line.capture`` is the
same command.)"""

from __future__ import annotations

from beltsync import api as toolbox
from beltsync.cli.options import add_allow_path
from beltsync.errors import BeltsyncError
from beltsync_assembly_line import api

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``capture`` on the command's `subparsers`."""
    parser = subparsers.add_parser("capture", help="run a capture study "
                                   "(default: the packaged studies/capture.yaml)")
    parser.add_argument("study", nargs="?", default="capture",
                        help="a study file or a packaged study's name (default capture)")
    parser.add_argument("--scheduler", choices=("local", "dask"), default="local",
                        help="where the sweeps run (as beltsync sweep)")
    parser.add_argument("--address", help="a running Dask scheduler (with --scheduler dask)")
    parser.add_argument("--jobs", type=int, default=0, help="worker processes (0: one "
                        "per core)")
    parser.add_argument("--out", help="output folder (default: the study's out:)")
    parser.add_argument("--no-figures", action="store_true")
    parser.add_argument("--rerun", action="store_true", help="run every sweep, even "
                        "those whose table is stored in the output folder")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.add_argument("--configurations", action="store_true", help="only print the "
                        "paper's five configurations under each law of the study "
                        "(its guidance: laws: and configurations:), run in this process")
    add_allow_path(parser)
    parser.set_defaults(run=run)


def run(args) -> int:
    """Run the capture study of `args` (or print its configurations); returns 0."""
    if args.configurations:
        print(api.capture_configurations(args.study, allow_paths=args.allow_path))
        return 0
    if args.jobs < 0:
        raise BeltsyncError(f"--jobs {args.jobs}: must be at least 0")
    missing = toolbox.missing_extra(args.scheduler)
    if missing:
        raise BeltsyncError(f"capture sweeps need the 'sweep' extra (missing: "
                            f"{', '.join(missing)})")
    study = api.load_capture(args.study, allow_paths=args.allow_path)
    outcome = api.run_capture(study, out=args.out, jobs=args.jobs,
                              progress=not args.quiet, figures=not args.no_figures,
                              rerun=args.rerun, scheduler=args.scheduler,
                              address=args.address, allow_paths=args.allow_path)
    print(outcome["text"])
    print(f"written to {outcome['out']}")
    return 0
