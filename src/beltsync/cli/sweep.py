"""``beltsync sweep STUDY.yaml``: run a study's sweep and write its table."""

from __future__ import annotations

import json
from pathlib import Path

from beltsync import api
from beltsync.cli.options import add_allow_path
from beltsync.errors import BeltsyncError

__all__ = ["add_command", "run"]


def add_command(subparsers) -> None:
    """Register ``sweep`` on the command's `subparsers`."""
    sweep = subparsers.add_parser(
        "sweep", help="run a study's sweep (grid, random points, seeds) and write one row "
        "per run to Parquet and CSV")
    sweep.add_argument("study", help="a study file with a 'sweep:' section")
    sweep.add_argument("--out", metavar="DIR", help="output folder (default "
                       "sweeps/STUDY in the current folder)")
    sweep.add_argument("--scheduler", choices=("local", "dask"), default="local",
                       help="local processes (default) or Dask distributed")
    sweep.add_argument("--address", metavar="ADDR", help="a running Dask scheduler, "
                       "e.g. tcp://10.0.0.5:8786 (default: start a LocalCluster)")
    sweep.add_argument("--jobs", type=int, default=0, help="worker processes on this "
                       "machine (0: one per core)")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep.add_argument("--json", action="store_true", help="print the summary as JSON")
    sweep.add_argument("--resume", action="store_true", help="continue the interrupted "
                       "sweep in --out: run only the runs missing from OUT/parts")
    sweep.add_argument("--max-runs", type=int, metavar="N", help="allow a sweep of up to "
                       "N runs (default the study's max_runs:, else 1,000,000)")
    add_allow_path(sweep)
    sweep.set_defaults(run=run)


def run(args) -> int:
    """Run ``beltsync sweep`` with the parsed `args`; returns the exit status: 0 once the
    table is written, failed runs included (each is a row, counted in the summary's
    ``failures``). Problems the user can fix raise
    :class:`~beltsync.errors.BeltsyncError` (one line, status 2)."""
    if args.jobs < 0:
        raise BeltsyncError(f"--jobs {args.jobs}: must be at least 0")
    if args.address and args.scheduler != "dask":
        raise BeltsyncError("--address needs --scheduler dask")
    missing = api.missing_extra(args.scheduler)
    if missing:
        raise BeltsyncError(f"sweep needs the 'sweep' extra (missing: {', '.join(missing)});"
                            " install it with: pip install 'beltsync[sweep]'")
    if args.max_runs is not None and args.max_runs < 1:
        raise BeltsyncError(f"--max-runs {args.max_runs}: must be at least 1")
    spec = api.load_sweep(args.study, max_runs=args.max_runs, allow_paths=args.allow_path)
    out = Path(args.out) if args.out else Path("sweeps") / spec.name
    if out.exists() and not out.is_dir():
        raise BeltsyncError(f"--out {out}: exists and is not a folder")
    summary = api.run_sweep(spec, out, scheduler=args.scheduler, address=args.address,
                            jobs=args.jobs, progress=not (args.quiet or args.json),
                            resume=args.resume)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        reasons = ", ".join(f"{n} {r}" for r, n in summary["stop_reasons"].items())
        cpu = summary["cpu_s_per_run"]
        cpu = f"{1e3 * cpu:.1f} ms CPU a run, " if cpu is not None else ""
        rate = summary["runs_per_s"]
        rate = f"{rate:.1f} runs/s, " if rate is not None else ""
        resumed = summary.get("resumed") or 0
        resumed = f", {resumed} of them found on disk" if resumed else ""
        print(f"sweep {spec.name}: {summary['runs']} runs{resumed} in "
              f"{summary['seconds']:.2f} s ({rate}{cpu}{summary['workers']} workers, "
              f"{summary['scheduler']}): {reasons}; {summary['failures']} ended in "
              "trouble (a failed run is a row: its message column says why)")
        print(f"wrote {summary['files']['parquet']}, {summary['files']['csv']}, "
              f"{out / 'summary.json'}")
    return 0
