"""``beltsync reproduce``: the paper's Table 3 and Figures 9-15, or a study behind
Table 2 (``--study``)."""

from __future__ import annotations

import json

from beltsync.cli.options import add_allow_path, out_dir
from beltsync.errors import BeltsyncError
from beltsync_assembly_line import api

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``reproduce`` on the command's `subparsers`."""
    repro = subparsers.add_parser("reproduce", help="the paper's Table 3 and Figures 9-15")
    repro.add_argument("--scenarios", help="scenario file (default diagrams/scenarios.yaml)")
    repro.add_argument("--seeds", type=int, default=20,
                       help="other noise realisations per configuration (20)")
    repro.add_argument("--out", metavar="DIR", help="write figures and reproduce.json here")
    repro.add_argument("--json", action="store_true", help="print one JSON object")
    repro.add_argument("--study",
                       choices=("select", "sensitivity", "elbow", "fold", "feedforward"),
                       help="run a study behind Table 2 (docs/reproduction.md; minutes)")
    add_allow_path(repro)
    repro.set_defaults(run=run)


def run(args) -> int:
    """Table 3 beside the paper's (or the study's table); returns 0."""
    if args.seeds < 0:
        raise BeltsyncError(f"--seeds {args.seeds}: expected a whole number >= 0")
    if args.study:
        data, text = api.paper_study(args.study, args.scenarios, seeds=args.seeds,
                                     progress=not args.json,
                                     out=out_dir(args.out) if args.out else None,
                                     allow_paths=args.allow_path)
        print(json.dumps(data, indent=1) if args.json else text)
        return 0
    out = out_dir(args.out) if args.out else None
    report = api.reproduce(args.scenarios, seeds=args.seeds, out=out,
                           progress=not args.json, allow_paths=args.allow_path)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(api.reproduce_table_text(report))
        for number, file in sorted(report["figures"].items()):
            print(f"  Figure {number}: {file}")
    return 0
