"""``python -m beltsync.capture STUDY.yaml [--jobs N] [--out DIR] [--no-figures]
[--reuse maps] [--reuse limits]``: run a capture study and print its summary
(docs/guidance.md)."""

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
    parser.add_argument("--jobs", type=int, default=0, help="worker processes (0: up to 2)")
    parser.add_argument("--out", help="output folder (default: the study's out:)")
    parser.add_argument("--no-figures", action="store_true")
    parser.add_argument("--reuse", action="append", choices=("maps", "limits"), default=[],
                        help="take this part's rows from the output folder where they "
                             "belong to the study (repeatable)")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    from beltsync.capture.study import load_capture, run_capture
    try:
        study = load_capture(args.study)
    except BeltsyncError as error:
        sys.stderr.write(f"beltsync: {error}\n")
        return 2
    if args.out:
        study = dataclasses.replace(study, out=Path(args.out).resolve())

    def progress(done, total):
        if not args.quiet:
            sys.stderr.write(f"\r  capture: {done}/{total} runs")
            sys.stderr.flush()
            if done == total:
                sys.stderr.write("\n")
    outcome = run_capture(study, jobs=args.jobs, progress=progress,
                          figures=not args.no_figures, reuse=tuple(args.reuse))
    print(outcome["text"])
    print(f"written to {study.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
