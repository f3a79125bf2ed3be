"""``beltsync bench``: the reference and fast paths measured side by side."""

from __future__ import annotations

import json

from beltsync import api
from beltsync.cli.options import positive
from beltsync.errors import BeltsyncError

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``bench`` on the command's `subparsers`."""
    bench = subparsers.add_parser("bench", help="measure the reference and fast paths")
    bench.add_argument("--runs", type=int, default=1000, help="Monte Carlo runs (1000)")
    bench.add_argument("--warm", type=int, default=5, help="warm fast-path runs (5)")
    bench.add_argument("--jobs", type=int, default=0,
                       help="worker threads of the Monte Carlo batch (0: one per core)")
    bench.add_argument("--stop-time", help="end every run at this time (s) instead of at "
                       "the catch: a quick check of the command, not the measured case")
    bench.add_argument("--startup", action="store_true",
                       help="instead: the start-up of --help, blocks, check, step and a "
                       "simulate, each a fresh process, beside baselines (python -c "
                       "'import numpy', python-control, bdsim where installed)")
    bench.add_argument("--repeats", type=int, default=3,
                       help="counted runs of each command with --startup (3)")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.set_defaults(run=run)


def run(args) -> int:
    """Measure and print (one JSON object with ``--json``); returns 0."""
    if args.startup:
        if args.repeats < 1:
            raise BeltsyncError(f"--repeats {args.repeats}: must be at least 1")
        report = api.startup_bench(repeats=args.repeats, progress=not args.json)
        if args.json:
            print(json.dumps(report, indent=2))
        return 0
    for option, value, least in (("--runs", args.runs, 0), ("--warm", args.warm, 1),
                                 ("--jobs", args.jobs, 0)):
        if value < least:
            raise BeltsyncError(f"{option} {value}: must be at least {least}")
    stop_time = positive(args.stop_time, "--stop-time") if args.stop_time else None
    report = api.run_bench(runs=args.runs, warm=args.warm, progress=not args.json,
                           jobs=args.jobs, stop_time=stop_time)
    if args.json:
        print(json.dumps(report, indent=2))
    return 0
