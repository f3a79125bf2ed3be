"""``beltsync tune STUDY.yaml``: run a tuning study, print the before/after table (or
the summary as JSON) and write its outputs (docs/tuning.md)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

from beltsync import api
from beltsync.cli.options import add_allow_path
from beltsync.errors import BeltsyncError

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``tune`` on the command's `subparsers`."""
    command = subparsers.add_parser(
        "tune", help="tune a diagram's parameters: an objective under constraints, "
        "over batched runs (docs/tuning.md)")
    command.add_argument("study", help="a tuning study file (or a packaged one's name, "
                         "dc_motor_tuning)")
    command.add_argument("--out", metavar="DIR", help="output folder (default "
                         "reports/tune/NAME in the current folder)")
    command.add_argument("--method", help="override the study's optimizer method")
    command.add_argument("--max-evaluations", type=int, metavar="N",
                         help="override the study's evaluation budget")
    command.add_argument("--scheduler", choices=("local", "dask"), default="local",
                         help="where the candidates' runs are: this process (default) "
                         "or chunks on Dask distributed workers (the same result)")
    command.add_argument("--address", metavar="ADDR", help="a running Dask scheduler, "
                         "e.g. tcp://10.0.0.5:8786 (default: start a LocalCluster)")
    command.add_argument("--jobs", type=int, default=0, help="worker processes of the "
                         "LocalCluster (0: one per core)")
    command.add_argument("--quiet", action="store_true", help="no progress lines")
    command.add_argument("--json", action="store_true", help="print the summary as one "
                         "JSON object: parameters, objective, constraints (slacks), "
                         "evaluations")
    add_allow_path(command)
    command.set_defaults(run=run)


def run(args) -> int:
    """Run ``beltsync tune``; returns 0 when the search ended (converged or out of
    budget; the summary says which), 130 when it was interrupted (after writing what
    it found). Problems the user can fix raise :class:`BeltsyncError` (status 2)."""
    if args.jobs < 0:
        raise BeltsyncError(f"--jobs {args.jobs}: must be at least 0")
    if args.address and args.scheduler != "dask":
        raise BeltsyncError("--address needs --scheduler dask")
    if args.scheduler == "dask" and importlib.util.find_spec("distributed") is None:
        raise BeltsyncError("tune --scheduler dask needs dask[distributed]; install it "
                            "with: pip install 'beltsync[sweep]'")
    spec = api.load_tuning(args.study, allow_paths=args.allow_path)
    if args.method is not None:
        if args.method not in api.TUNE_METHODS:
            raise BeltsyncError(f"--method {args.method}: expected one of "
                                f"{', '.join(api.TUNE_METHODS)}")
        spec.method = args.method
    if args.max_evaluations is not None:
        if not 1 <= args.max_evaluations <= api.MAX_TUNE_EVALUATIONS:
            raise BeltsyncError(f"--max-evaluations {args.max_evaluations}: expected 1 "
                                f"to {api.MAX_TUNE_EVALUATIONS}")
        spec.max_evaluations = args.max_evaluations
    out = Path(args.out) if args.out else Path("reports") / "tune" / spec.name
    if out.exists() and not out.is_dir():
        raise BeltsyncError(f"--out {out}: is a file, not a folder")
    quiet = args.quiet or args.json

    said = []

    def say(line: str) -> None:
        sys.stderr.write(f"\r  {line}")
        sys.stderr.flush()
        said.append(True)

    try:
        outcome = api.run_tuning(spec, progress=None if quiet else say,
                                 scheduler=args.scheduler, address=args.address,
                                 jobs=args.jobs, allow_paths=args.allow_path)
    finally:
        if said:                             # end the progress line, whatever happens
            sys.stderr.write("\n")
    files = api.write_tuning(outcome, out, allow_paths=args.allow_path)
    if args.json:
        print(json.dumps({**outcome.summary(),
                          "files": {k: str(v) for k, v in files.items()}}, indent=1))
    else:
        print(api.tuning_table_text(outcome))
        print(f"  wrote {out}: " + ", ".join(Path(p).name for p in files.values()))
    if outcome.status == "interrupted":
        sys.stderr.write(f"beltsync: tune: {outcome.message}; wrote {out}\n")
        return 130
    return 0
