"""``python -m beltsync.capture STUDY.yaml [--scheduler local|dask] [--address ADDR]
[--jobs N] [--out DIR] [--no-figures] [--rerun]``: run the sweeps of a capture study
that have no stored table, then write its tables, figures and summary
(docs/guidance.md). ``python -m beltsync.capture STUDY.yaml --configurations``: print
the paper's five configurations under each law of the study's ``guidance:`` section
(the comparison report's first table) and nothing else."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from beltsync.errors import BeltsyncError


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m beltsync.capture",
                                     description="run a capture study (studies/capture.yaml)")
    parser.add_argument("study", nargs="?", default="studies/capture.yaml")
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
    args = parser.parse_args(argv)
    if args.configurations:
        return _configurations(args.study)
    from beltsync.capture.study import load_capture, run_capture
    from beltsync.sweep import missing_extra
    try:
        if args.jobs < 0:
            raise BeltsyncError(f"--jobs {args.jobs}: must be at least 0")
        missing = missing_extra(args.scheduler)
        if missing:
            raise BeltsyncError(f"capture sweeps need the 'sweep' extra (missing: "
                                f"{', '.join(missing)})")
        study = load_capture(args.study)
    except BeltsyncError as error:
        sys.stderr.write(f"beltsync: {error}\n")
        return 2
    if args.out:
        study = dataclasses.replace(study, out=Path(args.out).resolve())
    outcome = run_capture(study, jobs=args.jobs, progress=not args.quiet,
                          figures=not args.no_figures, rerun=args.rerun,
                          scheduler=args.scheduler, address=args.address)
    print(outcome["text"])
    print(f"written to {study.out}")
    return 0


def _configurations(path) -> int:
    """Print the five configurations under each law of the study file `path`."""
    from beltsync.capture.report import parse_guidance
    from beltsync.capture.runs import configuration_rows, configuration_text
    from beltsync.diagram.yamlio import LineDict, load_yaml
    try:
        path = Path(path)
        top = load_yaml(path)
        if not isinstance(top, LineDict) or "guidance" not in top:
            raise BeltsyncError(f"{path}:1: guidance: expected a study file with a "
                                "'guidance:' section")
        spec = parse_guidance(top["guidance"], path.resolve().parent, str(path),
                              str(top.get("study", "")))
    except BeltsyncError as error:
        sys.stderr.write(f"beltsync: {error}\n")
        return 2
    rows = configuration_rows(spec.capture.map_sweeps[0], spec.configurations, spec.laws)
    print(configuration_text(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
